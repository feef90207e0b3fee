// Stages 4-5 of LearnGaitModel (gait/gait_learning.h): the switching model's modes,
// their banks and segment lengths, the contact reset maps, and the tie weight of
// switching VAR modes by nested cross-validation.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <Eigen/SVD>
#include <glog/logging.h>

#include "slds/estimation/initial_state.h"
#include "slds/estimation/switching_autoregressive.h"
#include "slds/gait/gait_learning.h"
#include "slds/gait/internal/gait_learning_stages.h"
#include "slds/models/cycle_stability.h"
#include "slds/models/switching_predictor.h"

namespace slds {

using gait_internal::RecordSegments;

namespace {

// Nested cross-validation scores predictions from this frame on (as the evaluation's
// default first_frame), so that every predictor has warmed up.
constexpr int kCrossValidationFirstFrame = 10;

// Ridge regression z = G x + g over pairs (columns), ridge weight by leave-one-out
// (including the fully shrunk map). With identity_prior (x and z in the same
// coordinates) G = I + D and D is shrunk toward 0, else G itself. Returns the chosen
// weight (infinity for the fully shrunk map).
double FitResetMap(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Z_in, bool identity_prior,
                   Eigen::MatrixXd* G, Eigen::VectorXd* g) {
  const int N = static_cast<int>(X.cols());
  const Eigen::MatrixXd Z = identity_prior ? Eigen::MatrixXd(Z_in - X) : Z_in;
  const Eigen::VectorXd mean_x = X.rowwise().mean();
  const Eigen::VectorXd mean_z = Z.rowwise().mean();
  const Eigen::MatrixXd Xc = X.colwise() - mean_x;  // n x N
  const Eigen::MatrixXd Zc = Z.colwise() - mean_z;  // n' x N
  // Leave-one-out error of the mean alone: r_i / (1 - 1/N).
  const double mean_factor = static_cast<double>(N) / (N - 1);
  double best_error = Zc.squaredNorm() * mean_factor * mean_factor;
  double best_lambda = std::numeric_limits<double>::infinity();
  G->setZero(Z.rows(), X.rows());
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(Xc.transpose(), Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd& s = svd.singularValues();
  if (s.size() > 0 && s(0) > 0.0) {
    const Eigen::MatrixXd& U = svd.matrixU();  // N x r
    const Eigen::MatrixXd UtZ = U.transpose() * Zc.transpose();  // r x n'
    for (int e = -6; e <= 2; ++e) {
      const double lambda = s(0) * s(0) * std::pow(10.0, e);
      const Eigen::VectorXd shrink = s.array().square() / (s.array().square() + lambda);
      // Fitted values Zc_hat' = U diag(shrink) U' Zc'; hat diagonal + 1/N for the mean.
      const Eigen::MatrixXd fitted = U * shrink.asDiagonal() * UtZ;  // N x n'
      double error = 0.0;
      for (int k = 0; k < N; ++k) {
        const double h = U.row(k).array().square().matrix().dot(shrink) + 1.0 / N;
        if (h >= 1.0 - 1e-9) {
          error = std::numeric_limits<double>::infinity();
          break;
        }
        error += (Zc.col(k) - fitted.row(k).transpose()).squaredNorm() / ((1.0 - h) * (1.0 - h));
      }
      if (error < best_error) {
        best_error = error;
        best_lambda = lambda;
        const Eigen::VectorXd gain = s.array() / (s.array().square() + lambda);
        *G = (svd.matrixV() * gain.asDiagonal() * UtZ).transpose();
      }
    }
  }
  *g = mean_z - *G * mean_x;
  if (identity_prior) *G += Eigen::MatrixXd::Identity(G->rows(), G->cols());
  return best_lambda;
}

// The one-step predictor state one step past the end of y, from x0.
Eigen::VectorXd FilterToEnd(const AffineStateSpace& model, const Eigen::MatrixXd& y,
                            const Eigen::VectorXd& x0) {
  Eigen::VectorXd x = x0;
  for (int k = 0; k < y.cols(); ++k) {
    const Eigen::VectorXd e = y.col(k) - model.C * x;
    x = model.A * x + model.b + model.K * e;
  }
  return x;
}

}  // namespace

namespace gait_internal {

// Folds for nested cross-validation: by subject when the clips hold two or more, else by
// clip; *kind says which ("subject", "clip", or "none" for a single clip).
std::vector<std::vector<int>> CrossValidationFolds(const std::vector<std::string>& clip_names,
                                                   std::string* kind) {
  std::map<std::string, std::vector<int>> by_subject;
  for (size_t c = 0; c < clip_names.size(); ++c) by_subject[ClipSubject(clip_names[c])].push_back(static_cast<int>(c));
  std::vector<std::vector<int>> folds;
  if (by_subject.size() >= 2) {
    *kind = "subject";
    for (auto& [subject, members] : by_subject) folds.push_back(members);
  } else if (clip_names.size() >= 2) {
    *kind = "clip";
    for (size_t c = 0; c < clip_names.size(); ++c) folds.push_back({static_cast<int>(c)});
  } else {
    *kind = "none";
  }
  return folds;
}

// Fits switching VAR modes at one tie weight and makes the cycle stable.
Status FitStableAutoregressive(const std::vector<SwitchedSeries>& series, int num_modes, int order,
                               double tie_weight, const GaitLearnOptions& options,
                               SwitchingSystem* system) {
  SwitchingAutoregressiveOptions fit;
  fit.order = order;
  fit.tie_weight = tie_weight;
  SwitchingAutoregressiveSummary summary;
  SLDS_RETURN_IF_ERROR(FitSwitchingAutoregressive(series, num_modes, fit, system, &summary));
  if (options.enforce_stability) {
    double gamma = 1.0;
    SLDS_RETURN_IF_ERROR(ContractSwitchingSystem(summary.mean_states, options.max_cycle_radius, system, &gamma));
  }
  return Status::Ok();
}

}  // namespace gait_internal

using gait_internal::CrossValidationFolds;
using gait_internal::FitStableAutoregressive;

namespace {

// Squared k-step errors of the causal switching predictor on the held-out series, summed
// per horizon (PCA units), with the counts.
Status HeldOutSquaredErrors(const SwitchingSystem& system, const std::vector<Eigen::MatrixXd>& y,
                            const std::vector<ClipSegmentation>& segmentations,
                            const std::vector<int>& clips, const std::vector<int>& horizons,
                            int switch_latency, std::vector<double>* sums, std::vector<double>* counts) {
  SwitchingPredictorOptions predictor;
  predictor.switch_latency = switch_latency;
  sums->assign(horizons.size(), 0.0);
  counts->assign(horizons.size(), 0.0);
  for (int c : clips) {
    std::vector<Eigen::MatrixXd> predictions;
    SLDS_RETURN_IF_ERROR(PredictAheadSwitching(system, y[c], segmentations[c].switches,
                                               segmentations[c].segment_modes, horizons, predictor,
                                               &predictions));
    const int T = static_cast<int>(y[c].cols());
    for (size_t h = 0; h < horizons.size(); ++h) {
      for (int t = kCrossValidationFirstFrame; t + horizons[h] < T; ++t) {
        (*sums)[h] += (predictions[h].col(t) - y[c].col(t + horizons[h])).squaredNorm();
        (*counts)[h] += 1.0;
      }
    }
  }
  return Status::Ok();
}

}  // namespace

Status ChooseTieWeight(const std::vector<Eigen::MatrixXd>& y,
                       const std::vector<ClipSegmentation>& segmentations,
                       const std::vector<std::string>& clip_names, const GaitLearnOptions& options,
                       double* tie_weight, std::string* fold_kind, std::vector<double>* scores) {
  CHECK(tie_weight != nullptr);
  const std::vector<std::vector<int>> folds = CrossValidationFolds(clip_names, fold_kind);
  scores->clear();
  if (folds.empty()) {
    *tie_weight = 1.0;  // one clip: nothing to validate on; the prior as strong as the data
    return Status::Ok();
  }
  const int L = options.num_modes;
  std::vector<SwitchedSeries> all(y.size());
  for (size_t c = 0; c < y.size(); ++c) {
    all[c] = {y[c], FrameModesFromSegments(static_cast<int>(y[c].cols()), segmentations[c].switches,
                                           segmentations[c].segment_modes)};
  }
  // Candidates: the grid, then infinity (the shared VAR, the reference of the score).
  std::vector<double> weights = options.tie_weight_grid;
  weights.push_back(std::numeric_limits<double>::infinity());
  const size_t H = options.cv_horizons.size();
  std::vector<std::vector<double>> sums(weights.size(), std::vector<double>(H, 0.0));
  std::vector<std::vector<double>> counts = sums;
  for (const std::vector<int>& held_out : folds) {
    std::vector<SwitchedSeries> training;
    for (size_t c = 0; c < y.size(); ++c) {
      if (std::find(held_out.begin(), held_out.end(), static_cast<int>(c)) == held_out.end()) training.push_back(all[c]);
    }
    for (size_t w = 0; w < weights.size(); ++w) {
      SwitchingSystem system;
      SLDS_RETURN_IF_ERROR(FitStableAutoregressive(training, L, options.var_order, weights[w], options, &system)
                               .WithContext("tie weight cross-validation"));
      std::vector<double> fold_sums, fold_counts;
      SLDS_RETURN_IF_ERROR(HeldOutSquaredErrors(system, y, segmentations, held_out, options.cv_horizons,
                                                options.switch_latency, &fold_sums, &fold_counts));
      for (size_t h = 0; h < H; ++h) {
        sums[w][h] += fold_sums[h];
        counts[w][h] += fold_counts[h];
      }
    }
  }
  const size_t reference = weights.size() - 1;
  double best = std::numeric_limits<double>::infinity();
  *tie_weight = weights[reference];
  for (size_t w = 0; w < weights.size(); ++w) {
    double score = 0.0;
    int used = 0;
    for (size_t h = 0; h < H; ++h) {
      if (counts[w][h] > 0 && sums[reference][h] > 0) {
        score += sums[w][h] / sums[reference][h];
        ++used;
      }
    }
    score = used > 0 ? score / used : 1.0;
    scores->push_back(score);
    if (score < best) {
      best = score;
      *tie_weight = weights[w];
    }
  }
  return Status::Ok();
}

namespace gait_internal {

// The segments of each record, in order, with their cyclic modes.
std::vector<std::vector<PemSegment>> RecordSegments(const std::vector<SwitchedRecord>& records,
                                                    int num_modes) {
  std::vector<std::vector<PemSegment>> all;
  for (const SwitchedRecord& record : records) {
    std::vector<PemSegment> segments;
    int begin = 0;
    for (size_t s = 0; s <= record.switches.size(); ++s) {
      const int end = s < record.switches.size() ? record.switches[s] : static_cast<int>(record.y.cols());
      segments.push_back({record.y.middleCols(begin, end - begin), Eigen::MatrixXd(),
                          (record.first_mode + static_cast<int>(s)) % num_modes});
      begin = end;
    }
    all.push_back(std::move(segments));
  }
  return all;
}

// Mean one-step predictor state of each mode over its records' frames, every segment
// from its least-squares initial state (the point the stability projection keeps fixed).
std::vector<Eigen::VectorXd> MeanFilteredStates(const SwitchingSystem& system,
                                                const std::vector<SwitchedRecord>& records) {
  const int L = system.num_modes();
  std::vector<Eigen::VectorXd> sums(L);
  std::vector<double> counts(L, 0.0);
  for (int l = 0; l < L; ++l) sums[l] = Eigen::VectorXd::Zero(system.modes[l].model.state_dim());
  for (const std::vector<PemSegment>& segments : RecordSegments(records, L)) {
    for (const PemSegment& segment : segments) {
      const AffineStateSpace& model = system.modes[segment.mode].model;
      InitialStateResult fit;
      if (!EstimateInitialState(model, segment.y, Eigen::MatrixXd(), true, &fit).ok()) continue;
      const Prediction filtered = Predict(model, segment.y, fit.x0);
      sums[segment.mode] += filtered.states.leftCols(segment.y.cols()).rowwise().sum();
      counts[segment.mode] += static_cast<double>(segment.y.cols());
    }
  }
  for (int l = 0; l < L; ++l) {
    if (counts[l] > 0) sums[l] /= counts[l];
  }
  return sums;
}

// Stages 4-5 for switching VAR modes: the tie weight (given, or by nested
// cross-validation), then the fit on every clip.
Status LearnAutoregressiveModes(const std::vector<Eigen::MatrixXd>& y,
                                const std::vector<ClipSegmentation>& segmentations,
                                const std::vector<std::string>& clip_names,
                                const GaitLearnOptions& options, SwitchingSystem* system,
                                std::vector<Eigen::VectorXd>* mean_states, GaitLearnSummary* summary) {
  double weight = options.tie_weight;
  summary->tie_weight_folds = "given";
  summary->tie_weight_scores.clear();
  if (weight < 0.0) {
    SLDS_RETURN_IF_ERROR(ChooseTieWeight(y, segmentations, clip_names, options, &weight,
                                         &summary->tie_weight_folds, &summary->tie_weight_scores));
  }
  summary->tie_weight = weight;
  std::vector<SwitchedSeries> series;
  for (size_t c = 0; c < y.size(); ++c) {
    series.push_back({y[c], FrameModesFromSegments(static_cast<int>(y[c].cols()), segmentations[c].switches,
                                                   segmentations[c].segment_modes)});
  }
  SwitchingAutoregressiveOptions fit;
  fit.order = options.var_order;
  fit.tie_weight = weight;
  SwitchingAutoregressiveSummary fitted;
  SLDS_RETURN_IF_ERROR(FitSwitchingAutoregressive(series, options.num_modes, fit, system, &fitted)
                           .WithContext("switching VAR modes"));
  *mean_states = fitted.mean_states;
  return Status::Ok();
}

}  // namespace gait_internal

namespace {

// Stage 5: the contact reset maps x0_next = G x_end + g of each mode, from consecutive
// segments of the records; result.reset_ridge receives each mode's ridge weight.
Status FitContactResetMaps(const GaitLearnOptions& options, const std::vector<SwitchedRecord>& records,
                           bool shared_coordinates, SwitchingSystem* system_in,
                           GaitLearnSummary* summary) {
  const int L = options.num_modes;
  const int n = options.state_dim;
  SwitchingSystem& system = *system_in;
  GaitLearnSummary& result = *summary;
  // 5. Contact reset maps from consecutive segments of the runs.
  result.reset_ridge.assign(L, std::numeric_limits<double>::infinity());
  if (options.reset_maps) {
    std::vector<std::vector<Eigen::VectorXd>> ends(L), starts(L);
    // The records' switches as refined (switch-time refinement may have moved them).
    for (const std::vector<PemSegment>& segments : RecordSegments(records, L)) {
      Eigen::VectorXd previous_end;
      int previous_mode = -1;
      for (const PemSegment& segment : segments) {
        const AffineStateSpace& model = system.modes[segment.mode].model;
        InitialStateResult fit;
        SLDS_RETURN_IF_ERROR(EstimateInitialState(model, segment.y, Eigen::MatrixXd(), true, &fit));
        if (previous_mode >= 0) {
          ends[previous_mode].push_back(previous_end);
          starts[previous_mode].push_back(fit.x0);
        }
        previous_end = FilterToEnd(model, segment.y, fit.x0);
        previous_mode = segment.mode;
      }
    }
    for (int l = 0; l < L; ++l) {
      const int pairs = static_cast<int>(ends[l].size());
      if (pairs < 3) {
        // Too few contacts to fit or validate a map: in one state space the state
        // carries over; otherwise the predictor restarts from the bank mean.
        if (shared_coordinates) {
          system.modes[l].reset_matrix = Eigen::MatrixXd::Identity(n, n);
          system.modes[l].reset_offset = Eigen::VectorXd::Zero(n);
        }
        continue;
      }
      Eigen::MatrixXd X(ends[l][0].size(), pairs), Z(starts[l][0].size(), pairs);
      for (int k = 0; k < pairs; ++k) {
        X.col(k) = ends[l][k];
        Z.col(k) = starts[l][k];
      }
      Eigen::MatrixXd G;
      Eigen::VectorXd g;
      result.reset_ridge[l] = FitResetMap(X, Z, shared_coordinates, &G, &g);
      system.modes[l].reset_matrix = G;
      system.modes[l].reset_offset = g;
    }
  }

  if (!options.reset_maps && shared_coordinates) {
    // One state space: without a learned map the state simply carries over.
    for (SwitchingMode& mode : system.modes) {
      mode.reset_matrix = Eigen::MatrixXd::Identity(n, n);
      mode.reset_offset = Eigen::VectorXd::Zero(n);
    }
  }

  return Status::Ok();
}

}  // namespace

namespace gait_internal {

// Stages 4-5 for the paper's state-space modes: the start (every mode = the refined
// linear model with C shared, or per-mode subspace identification), the joint Ceres
// problem, banks, segment lengths and the contact reset maps.
Status LearnStateSpaceModes(const GaitLearnOptions& options, const SubspaceOptions& subspace,
                            const std::vector<Run>& runs, int min_length,
                            const AffineStateSpace& linear_model,
                            std::vector<SwitchedRecord>* records_in, SwitchingSystem* system_out,
                            GaitLearnSummary* summary) {
  const int L = options.num_modes;
  std::vector<SwitchedRecord>& records = *records_in;
  GaitLearnSummary& result = *summary;
  const std::vector<AffineStateSpace> linear_models = {linear_model};
  const bool shared_coordinates = options.mode_start == ModeStart::kFromLinear;
  SwitchingSystem system;
  if (shared_coordinates) {
    system.modes.assign(L, SwitchingMode());
    for (SwitchingMode& mode : system.modes) mode.model = linear_models[0];
  } else {
    SLDS_RETURN_IF_ERROR(InitializeSwitchingSystem(records, L, subspace, &system)
                             .WithContext("switching model, subspace step"));
  }
  std::vector<PemSegment> record_segments;
  for (std::vector<PemSegment>& segments : RecordSegments(records, L)) {
    for (PemSegment& segment : segments) record_segments.push_back(std::move(segment));
  }
  if (options.refine) {
    SwitchingRefinementOptions refinement;
    refinement.pem.max_iterations =
        options.switching_max_iterations > 0 ? options.switching_max_iterations : options.max_iterations;
    refinement.pem.log_progress = options.log_progress;
    refinement.pem.num_threads = options.num_threads;
    refinement.pem.jacobian = options.jacobian;
    refinement.pem.hold_C = shared_coordinates;
    refinement.refine_switch_times = options.refine_switch_times;
    refinement.switch_window = options.switch_window;
    refinement.min_segment_length = min_length;
    SwitchingRefinementSummary refined;
    SLDS_RETURN_IF_ERROR(RefineSwitchingSystem(records, refinement, &system, &refined)
                             .WithContext("switching model, joint refinement"));
    result.cost_initial = refined.initial_cost;
    result.cost_final = refined.final_cost;
    result.ceres_iterations += refined.ceres_iterations;
    result.switches_moved = refined.switches_moved;
    for (size_t r = 0; r < runs.size(); ++r) {
      records[r].switches = refined.switches[r];
      ClipSegmentation& seg = result.segmentations[runs[r].clip];
      for (int s = 1; s < runs[r].segments; ++s) {
        seg.switches[runs[r].first_segment + s - 1] = refined.switches[r][s - 1] + runs[r].begin;
      }
    }
  } else {
    std::vector<AffineStateSpace> models;
    for (const SwitchingMode& mode : system.modes) models.push_back(mode.model);
    std::vector<Eigen::VectorXd> x0;
    SLDS_RETURN_IF_ERROR(PredictionErrorCost(record_segments, models, &result.cost_initial, &x0));
    result.cost_final = result.cost_initial;
    // Banks and segment lengths (interior segments of the runs where a mode has them).
    std::vector<std::vector<double>> interior(L), all_lengths(L);
    for (SwitchingMode& mode : system.modes) mode.initial_states.clear();
    size_t k = 0;
    for (const SwitchedRecord& record : records) {
      for (size_t s = 0; s <= record.switches.size(); ++s, ++k) {
        const int mode = record_segments[k].mode;
        const double length = static_cast<double>(record_segments[k].y.cols());
        system.modes[mode].initial_states.push_back(x0[k]);
        all_lengths[mode].push_back(length);
        if (s > 0 && s < record.switches.size()) interior[mode].push_back(length);
      }
    }
    for (int l = 0; l < L; ++l) {
      SetLengthStatistics(interior[l].empty() ? all_lengths[l] : interior[l], &system.modes[l]);
    }
  }

  SLDS_RETURN_IF_ERROR(FitContactResetMaps(options, records, shared_coordinates, &system, &result));
  *system_out = std::move(system);
  return Status::Ok();
}

}  // namespace gait_internal
}  // namespace slds
