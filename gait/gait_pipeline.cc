#include "slds/gait/gait_pipeline.h"

#include "slds/gait/contact_clock.h"
#include "slds/gait/full_var_baseline.h"
#include "slds/gait/held_out_blend.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <sstream>

#include <Eigen/SVD>
#include <glog/logging.h>

#include "slds/detection/switch_detector.h"
#include "slds/estimation/autoregressive.h"
#include "slds/estimation/initial_state.h"
#include "slds/estimation/pca.h"
#include "slds/estimation/prediction_error.h"
#include "slds/estimation/subspace_identification.h"
#include "slds/estimation/switching_autoregressive.h"
#include "slds/estimation/switching_refinement.h"
#include "slds/gait/online_segmentation.h"
#include "slds/gait/root_motion.h"
#include "slds/models/cycle_stability.h"
#include "slds/gait/predictive_intervals.h"
#include "slds/models/file_util.h"
#include "slds/models/sequence.h"
#include "slds/models/switching_predictor.h"

namespace slds {
namespace {

// Contacts closer than this are one contact (67 ms at 120 Hz); also the shortest
// segment the identification uses (>= 2 i + 2 for i <= 3).
constexpr int kMinSegmentFrames = 8;
// Nested cross-validation scores predictions from this frame on (as the evaluation's
// default first_frame), so that every predictor has warmed up.
constexpr int kCrossValidationFirstFrame = 10;

std::string EventLabel(const GaitEvent& event) {
  if (event.kind == EventKind::kSwitch) return "switch";
  return std::string(EventKindName(event.kind)) + ":" + EventSideName(event.side);
}

int AutomaticBlockRows(int q, int n) {
  int i = 2;
  while ((i - 1) * q < n + 1) ++i;
  return i;
}

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// A run of consecutive segments of one clip, usable in the joint problem.
struct Run {
  int clip = 0;
  int begin = 0;              // first frame
  int end = 0;                // one past the last frame
  int first_segment = 0;      // index into the clip's segments
  int segments = 0;
};

// Maximal runs of segments that are long enough and whose modes follow the cyclic
// order (a missed contact breaks the order; such segments are left out).
std::vector<Run> CyclicRuns(const std::vector<ClipSegmentation>& segmentations,
                            const std::vector<int>& frames, int num_modes, int min_length) {
  std::vector<Run> runs;
  for (size_t c = 0; c < segmentations.size(); ++c) {
    const ClipSegmentation& seg = segmentations[c];
    const int count = static_cast<int>(seg.segment_modes.size());
    Run run;
    bool open = false;
    for (int s = 0; s < count; ++s) {
      const int begin = s == 0 ? 0 : seg.switches[s - 1];
      const int end = s + 1 < count ? seg.switches[s] : frames[c];
      const bool usable = end - begin >= min_length && seg.segment_modes[s] >= 0;
      const bool continues = open && usable &&
                             (seg.segment_modes[s - 1] + 1) % num_modes == seg.segment_modes[s];
      if (continues) {
        run.end = end;
        ++run.segments;
        continue;
      }
      if (open) runs.push_back(run);
      open = usable;
      if (usable) run = {static_cast<int>(c), begin, end, s, 1};
    }
    if (open) runs.push_back(run);
  }
  return runs;
}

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

std::vector<PemSegment> ClipSegmentsForPem(const std::vector<Eigen::MatrixXd>& y) {
  std::vector<PemSegment> segments;
  for (const Eigen::MatrixXd& clip : y) segments.push_back({clip, Eigen::MatrixXd(), 0});
  return segments;
}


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

bool ParseSegmentationSource(const std::string& name, SegmentationSource* source) {
  if (name == "robust") *source = SegmentationSource::kRobust;
  else if (name == "paper") *source = SegmentationSource::kPaper;
  else if (name == "hip_extremum") *source = SegmentationSource::kHipExtremum;
  else if (name == "reference") *source = SegmentationSource::kReference;
  else return false;
  return true;
}

bool ParseModeFamily(const std::string& name, ModeFamily* family) {
  if (name == "var") *family = ModeFamily::kAutoregressive;
  else if (name == "state_space") *family = ModeFamily::kStateSpace;
  else return false;
  return true;
}

const char* ModeFamilyName(ModeFamily family) {
  return family == ModeFamily::kAutoregressive ? "var" : "state_space";
}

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

bool ParseModeStart(const std::string& name, ModeStart* start) {
  if (name == "from_linear") *start = ModeStart::kFromLinear;
  else if (name == "subspace_per_mode") *start = ModeStart::kSubspacePerMode;
  else return false;
  return true;
}

const char* ModeStartName(ModeStart start) {
  return start == ModeStart::kFromLinear ? "from_linear" : "subspace_per_mode";
}

const char* SegmentationSourceName(SegmentationSource source) {
  switch (source) {
    case SegmentationSource::kRobust: return "robust";
    case SegmentationSource::kPaper: return "paper";
    case SegmentationSource::kHipExtremum: return "hip_extremum";
    case SegmentationSource::kReference: return "reference";
  }
  return "robust";
}

Status DetectClipEvents(const GaitClip& clip, SegmentationSource source,
                        std::vector<GaitEvent>* events) {
  CHECK(events != nullptr);
  events->clear();
  if (source == SegmentationSource::kReference) {
    for (const ContactEvent& contact : clip.reference.events) {
      GaitEvent event;
      event.frame = contact.frame;
      event.kind = contact.kind == ContactKind::kHeelStrike ? EventKind::kHeelStrike
                                                            : EventKind::kToeOff;
      event.side = contact.side == Side::kLeft ? EventSide::kLeft : EventSide::kRight;
      events->push_back(event);
    }
    return Status::Ok();
  }
  Sequence legs;
  legs.samples = DetectionChannels(clip);
  legs.channel_names.assign(std::begin(kDetectionChannels), std::end(kDetectionChannels));
  legs.sample_rate_hz = clip.sample_rate_hz;
  SwitchDetectorOptions options;
  if (source == SegmentationSource::kPaper) {
    options.method = DetectionMethod::kPaper;
    options.residual.block_rows = 3;
    options.residual.rank = 2 * legs.num_channels();  // the paper's best rank-2m M_hat
  } else if (source == SegmentationSource::kHipExtremum) {
    options.method = DetectionMethod::kHipExtremum;
  }
  SwitchDetection detection;
  SLDS_RETURN_IF_ERROR(DetectSwitches(legs, options, &detection).WithContext(clip.spec.amc_path));
  if (detection.used_gait_cues || source == SegmentationSource::kHipExtremum) {
    *events = detection.events;
    if (events->empty()) {
      for (int s : detection.switches) events->push_back({s, EventKind::kHeelStrike, EventSide::kUnknown});
    }
  } else {
    for (int s : detection.switches) events->push_back({s, EventKind::kSwitch, EventSide::kUnknown});
  }
  return Status::Ok();
}

Status ChooseModeEvents(SegmentationSource source, int num_modes,
                        const std::vector<std::vector<GaitEvent>>& clip_events,
                        std::vector<std::string>* mode_events) {
  CHECK(mode_events != nullptr);
  bool labelled = false;
  for (const auto& events : clip_events) {
    for (const GaitEvent& e : events) labelled |= e.kind == EventKind::kHeelStrike && e.side != EventSide::kUnknown;
  }
  if (!labelled) {
    if (num_modes != 2) {
      return Status::Error(std::string("segmentation ") + SegmentationSourceName(source) +
                           " gives unlabelled contacts; " + std::to_string(num_modes) +
                           " modes need labelled heel strikes and toe-offs (use robust or reference)");
    }
    *mode_events = {"switch", "switch"};
    return Status::Ok();
  }
  if (num_modes == 2) {
    *mode_events = {"heel_strike:left", "heel_strike:right"};
    return Status::Ok();
  }
  if (num_modes != 4) return Status::Error("modes must be 2 or 4, got " + std::to_string(num_modes));
  // Which toe-off follows a left heel strike: the right one in a walk (double support
  // ends), the left one in a run (stance ends, flight begins).
  int right_follows = 0, left_follows = 0;
  for (const auto& events : clip_events) {
    for (size_t k = 0; k + 1 < events.size(); ++k) {
      if (EventLabel(events[k]) != "heel_strike:left") continue;
      const std::string next = EventLabel(events[k + 1]);
      right_follows += next == "toe_off:right";
      left_follows += next == "toe_off:left";
    }
  }
  if (right_follows + left_follows == 0) {
    return Status::Error("4 modes need toe-offs after the heel strikes; the segmentation found none");
  }
  if (right_follows >= left_follows) {
    *mode_events = {"heel_strike:left", "toe_off:right", "heel_strike:right", "toe_off:left"};
  } else {
    *mode_events = {"heel_strike:left", "toe_off:left", "heel_strike:right", "toe_off:right"};
  }
  return Status::Ok();
}

Status SegmentFromEvents(const std::vector<GaitEvent>& events,
                         const std::vector<std::string>& mode_events, int frames,
                         int min_segment_length, ClipSegmentation* segmentation) {
  CHECK(segmentation != nullptr);
  const int L = static_cast<int>(mode_events.size());
  if (L < 1) return Status::Error("no mode events");
  ClipSegmentation result;
  result.events = events;
  const bool cyclic = mode_events[0] == "switch";
  std::vector<std::pair<int, int>> starts;  // (frame, mode)
  int counter = 0;
  for (const GaitEvent& event : events) {
    if (event.frame <= 0 || event.frame >= frames) continue;
    int mode = -1;
    if (cyclic) {
      mode = counter % L;
    } else {
      const auto it = std::find(mode_events.begin(), mode_events.end(), EventLabel(event));
      if (it == mode_events.end()) continue;
      mode = static_cast<int>(it - mode_events.begin());
    }
    const int previous = starts.empty() ? 0 : starts.back().first;
    if (!starts.empty() && event.frame - previous < min_segment_length) continue;
    starts.push_back({event.frame, mode});
    ++counter;
  }
  if (starts.empty()) {
    result.segment_modes = {0};
  } else {
    result.segment_modes.push_back((starts[0].second + L - 1) % L);
    for (const auto& start : starts) {
      result.switches.push_back(start.first);
      result.segment_modes.push_back(start.second);
    }
  }
  *segmentation = std::move(result);
  return Status::Ok();
}

bool GaitLearnOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (num_modes != 2 && num_modes != 4) return fail("modes must be 2 or 4");
  if (pca_components < 1) return fail("pca_components must be >= 1");
  if (state_dim < 1) return fail("state_dim must be >= 1");
  if (block_rows < 0 || block_rows == 1) return fail("block_rows must be 0 (automatic) or >= 2");
  if (block_rows > 0 && (block_rows - 1) * pca_components < state_dim) {
    return fail("block_rows " + std::to_string(block_rows) + " too small for state_dim " +
                std::to_string(state_dim) + ": need (block_rows - 1) * pca_components >= state_dim");
  }
  if (switch_window < 1) return fail("switch_window must be >= 1");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (switching_max_iterations < 0) return fail("switching_max_iterations must be >= 0");
  if (num_threads < 1) return fail("num_threads must be >= 1");
  if (var_order < 1) return fail("var_order must be >= 1");
  if (switch_latency < 0) return fail("switch_latency must be >= 0");
  if (!(max_cycle_radius > 0.0 && max_cycle_radius <= 1.0)) return fail("max_cycle_radius must be in (0, 1]");
  if (std::isnan(tie_weight)) return fail("tie_weight must be a number (negative: cross-validated)");
  for (double w : tie_weight_grid) {
    if (!(w >= 0.0)) return fail("tie_weight_grid entries must be >= 0");
  }
  for (size_t h = 0; h < cv_horizons.size(); ++h) {
    if (cv_horizons[h] < 1) return fail("cv_horizons must be >= 1");
    if (h > 0 && cv_horizons[h] <= cv_horizons[h - 1]) return fail("cv_horizons must increase");
  }
  if (blend_folds != "auto" && blend_folds != "clip" && blend_folds != "subject") {
    return fail("blend_folds must be auto, clip or subject, got \"" + blend_folds + "\"");
  }
  if (mode_family == ModeFamily::kAutoregressive && tie_weight < 0.0 && tie_weight_grid.empty()) {
    return fail("tie_weight_grid must not be empty when the tie weight is cross-validated");
  }
  return true;
}

std::string GaitLearnSummary::BriefReport() const {
  std::ostringstream out;
  out << clips.size() << " clips, " << segments_used << "/" << segments_total
      << " segments in the joint problem, PCA keeps " << 100.0 * pca_explained_variance
      << " % of the variance, i = " << block_rows << "; switching cost " << cost_initial
      << " -> " << cost_final << " (" << ceres_iterations << " Ceres iterations, "
      << switches_moved << " switches moved), linear cost " << linear_cost_initial << " -> "
      << linear_cost_final << "; " << seconds << " s";
  return out.str();
}

// A mode without a learned map has an infinite ridge (shrunk fully to its prior); JSON
// has no infinity, so it is written as "shrunk_fully" (docs/robustness.md).
static nlohmann::json ResetRidgeJson(const std::vector<double>& ridge) {
  nlohmann::json json = nlohmann::json::array();
  for (double r : ridge) json.push_back(std::isfinite(r) ? nlohmann::json(r) : "shrunk_fully");
  return json;
}

nlohmann::json GaitLearnSummary::ToJson() const {
  nlohmann::json switches = nlohmann::json::object();
  nlohmann::json events = nlohmann::json::object();
  for (size_t c = 0; c < clips.size(); ++c) {
    switches[clips[c]] = segmentations[c].switches;
    nlohmann::json list = nlohmann::json::array();
    for (const GaitEvent& e : segmentations[c].events) {
      list.push_back({{"frame", e.frame}, {"kind", EventKindName(e.kind)}, {"side", EventSideName(e.side)}});
    }
    events[clips[c]] = list;
  }
  return {{"switches", switches},
          {"events", events},
          {"cost_initial", cost_initial},
          {"cost_final", cost_final},
          {"linear_cost_initial", linear_cost_initial},
          {"linear_cost_final", linear_cost_final},
          {"ceres_iterations", ceres_iterations},
          {"switches_moved", switches_moved},
          {"segments_used", segments_used},
          {"segments_total", segments_total},
          {"block_rows", block_rows},
          {"pca_explained_variance", pca_explained_variance},
          {"reset_ridge", ResetRidgeJson(reset_ridge)},
          {"tie_weight", std::isinf(tie_weight) ? nlohmann::json("infinity") : nlohmann::json(tie_weight)},
          {"tie_weight_folds", tie_weight_folds},
          {"tie_weight_scores", tie_weight_scores},
          {"switching_contraction", switching_contraction},
          {"linear_contraction", linear_contraction},
          {"linear_model_cached", linear_model_cached},
          {"phase_template_contacts", phase_template_contacts},
          {"phase_template_error", phase_template_error},
          {"blend_folds", blend_folds},
          {"blend_weights", blend_weights},
          {"blend_switching_sse", blend_switching_sse},
          {"blend_template_sse", blend_template_sse},
          {"blend_sse", blend_sse},
          {"blend_error", blend_error},
          {"seconds", seconds}};
}

namespace {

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

// Mean one-step predictor state of the linear model over every clip.
Eigen::VectorXd MeanLinearState(const AffineStateSpace& model, const std::vector<Eigen::MatrixXd>& y,
                                const std::vector<Eigen::VectorXd>& x0) {
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(model.state_dim());
  double count = 0.0;
  for (size_t c = 0; c < y.size(); ++c) {
    const Prediction filtered = Predict(model, y[c], x0[c]);
    sum += filtered.states.leftCols(y[c].cols()).rowwise().sum();
    count += static_cast<double>(y[c].cols());
  }
  return count > 0 ? Eigen::VectorXd(sum / count) : sum;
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

// Stages 4-5 for the paper's state-space modes: the start (every mode = the refined
// linear model with C shared, or per-mode subspace identification), the joint Ceres
// problem, banks, segment lengths and the contact reset maps.
Status LearnStateSpaceModes(const GaitLearnOptions& options, const SubspaceOptions& subspace,
                            const std::vector<Run>& runs, int min_length,
                            const AffineStateSpace& linear_model,
                            std::vector<SwitchedRecord>* records_in, SwitchingSystem* system_out,
                            GaitLearnSummary* summary) {
  const int L = options.num_modes;
  const int n = options.state_dim;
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

  *system_out = std::move(system);
  return Status::Ok();
}

// Stage 1: contacts of every clip, the event that starts each mode, segments.
Status SegmentGaitClips(const std::vector<GaitClip>& clips, const GaitLearnOptions& options,
                        std::vector<std::string>* mode_events, GaitLearnSummary* result) {
  std::vector<std::vector<GaitEvent>> clip_events(clips.size());
  for (size_t c = 0; c < clips.size(); ++c) {
    SLDS_RETURN_IF_ERROR(DetectClipEvents(clips[c], options.segmentation, &clip_events[c]));
    result->clips.push_back(clips[c].name());
  }
  SLDS_RETURN_IF_ERROR(ChooseModeEvents(options.segmentation, options.num_modes, clip_events, mode_events));
  result->segmentations.resize(clips.size());
  for (size_t c = 0; c < clips.size(); ++c) {
    SLDS_RETURN_IF_ERROR(SegmentFromEvents(clip_events[c], *mode_events, clips[c].num_frames(),
                                           kMinSegmentFrames, &result->segmentations[c]));
    result->segments_total += static_cast<int>(result->segmentations[c].segment_modes.size());
  }
  return Status::Ok();
}

// The records (runs of cyclic segments) of the joint state-space problem; every mode
// needs at least one segment in them.
Status BuildSwitchedRecords(const std::vector<Eigen::MatrixXd>& y, const std::vector<Run>& runs,
                            const std::vector<std::string>& mode_events, int min_length, int L,
                            std::vector<SwitchedRecord>* records, GaitLearnSummary* result) {
  std::vector<int> segments_per_mode(L, 0);
  for (const Run& run : runs) {
    SwitchedRecord record;
    record.y = y[run.clip].middleCols(run.begin, run.end - run.begin);
    const ClipSegmentation& seg = result->segmentations[run.clip];
    for (int s = 1; s < run.segments; ++s) {
      record.switches.push_back(seg.switches[run.first_segment + s - 1] - run.begin);
    }
    for (int s = 0; s < run.segments; ++s) ++segments_per_mode[seg.segment_modes[run.first_segment + s]];
    record.first_mode = seg.segment_modes[run.first_segment];
    records->push_back(std::move(record));
    result->segments_used += run.segments;
  }
  for (int l = 0; l < L; ++l) {
    if (segments_per_mode[l] == 0) {
      return Status::Error("mode " + std::to_string(l) + " (" + mode_events[l] +
                           ") has no segment of at least " + std::to_string(min_length) +
                           " frames in the clips");
    }
  }
  return Status::Ok();
}

// Stage 3 computed: subspace identification then prediction-error refinement.
Status LearnLinearGaitModelUncached(const std::vector<Eigen::MatrixXd>& y, const SubspaceOptions& subspace,
                                    const GaitLearnOptions& options, std::vector<AffineStateSpace>* models,
                                    std::vector<Eigen::VectorXd>* x0, GaitLearnSummary* result) {
  SubspaceResult linear;
  SLDS_RETURN_IF_ERROR(IdentifySubspace(y, {}, subspace, &linear).WithContext("linear model"));
  *models = {linear.model};
  *x0 = linear.initial_states;
  const std::vector<PemSegment> clip_segments = ClipSegmentsForPem(y);
  if (!options.refine) {
    SLDS_RETURN_IF_ERROR(PredictionErrorCost(clip_segments, *models, &result->linear_cost_initial, x0));
    result->linear_cost_final = result->linear_cost_initial;
    return Status::Ok();
  }
  PredictionErrorOptions pem;
  pem.max_iterations = options.max_iterations;
  pem.log_progress = options.log_progress;
  pem.num_threads = options.num_threads;
  pem.jacobian = options.jacobian;
  PredictionErrorSummary refined;
  SLDS_RETURN_IF_ERROR(RefinePredictionError(clip_segments, pem, models, x0, &refined)
                           .WithContext("linear model, refinement"));
  result->linear_cost_initial = refined.initial_cost;
  result->linear_cost_final = refined.final_cost;
  result->ceres_iterations += refined.iterations;
  return Status::Ok();
}

// What reaches stage 3 besides the data (the LinearModelCache key).
std::string LinearStageKey(const SubspaceOptions& subspace, const GaitLearnOptions& options) {
  std::ostringstream key;
  key << "q " << options.pca_components << " n " << subspace.order << " i " << subspace.block_rows
      << " stable " << subspace.enforce_stability << " refine " << options.refine << " iterations "
      << options.max_iterations << " jacobian " << static_cast<int>(options.jacobian);
  return key.str();
}

// Stage 3: the single linear model on whole clips, subspace identification then
// prediction-error refinement; *x0 receives each clip's initial state.
Status LearnLinearGaitModel(const std::vector<Eigen::MatrixXd>& y, const SubspaceOptions& subspace,
                            const GaitLearnOptions& options, std::vector<AffineStateSpace>* models,
                            std::vector<Eigen::VectorXd>* x0, GaitLearnSummary* result,
                            LinearModelCache* cache) {
  LinearModelCache::Result cached;
  const std::string key = cache != nullptr ? LinearStageKey(subspace, options) : std::string();
  if (cache != nullptr && cache->Find(key, y, &cached)) {
    *models = {cached.model};
    *x0 = cached.x0;
    result->linear_cost_initial = cached.cost_initial;
    result->linear_cost_final = cached.cost_final;
    result->ceres_iterations += cached.ceres_iterations;
    result->linear_model_cached = true;
    return Status::Ok();
  }
  const int iterations_before = result->ceres_iterations;
  SLDS_RETURN_IF_ERROR(LearnLinearGaitModelUncached(y, subspace, options, models, x0, result));
  if (cache != nullptr) {
    cached.model = (*models)[0];
    cached.x0 = *x0;
    cached.cost_initial = result->linear_cost_initial;
    cached.cost_final = result->linear_cost_final;
    cached.ceres_iterations = result->ceres_iterations - iterations_before;
    cache->Store(key, y, std::move(cached));
  }
  return Status::Ok();
}

}  // namespace

// Equal shapes and entries, clip by clip.
static bool SameComponents(const std::vector<Eigen::MatrixXd>& a, const std::vector<Eigen::MatrixXd>& b) {
  if (a.size() != b.size()) return false;
  for (size_t c = 0; c < a.size(); ++c) {
    if (a[c].rows() != b[c].rows() || a[c].cols() != b[c].cols() || a[c] != b[c]) return false;
  }
  return true;
}

const LinearModelCache::Entry* LinearModelCache::Lookup(const std::string& key,
                                                        const std::vector<Eigen::MatrixXd>& y) const {
  for (const Entry& stored : entries_) {
    if (stored.key == key && SameComponents(stored.y, y)) return &stored;
  }
  return nullptr;
}

bool LinearModelCache::Find(const std::string& key, const std::vector<Eigen::MatrixXd>& y,
                            Result* result) const {
  CHECK(result != nullptr);
  std::lock_guard<std::mutex> lock(mutex_);
  const Entry* stored = Lookup(key, y);
  if (stored == nullptr) {
    ++misses_;
    return false;
  }
  *result = stored->result;
  ++hits_;
  return true;
}

void LinearModelCache::Store(const std::string& key, const std::vector<Eigen::MatrixXd>& y,
                             Result result) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (Lookup(key, y) != nullptr) return;  // stored meanwhile by a concurrent learner; equal
  entries_.push_back({key, y, std::move(result)});
}

int LinearModelCache::hits() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return hits_;
}

int LinearModelCache::misses() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return misses_;
}

Status LearnGaitModel(const std::vector<GaitClip>& clips, const GaitLearnOptions& options,
                      GaitModel* model, GaitLearnSummary* summary, LinearModelCache* cache) {
  CHECK(model != nullptr);
  CHECK(summary != nullptr);
  const auto start = std::chrono::steady_clock::now();
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("GaitLearnOptions: " + error);
  if (clips.empty()) return Status::Error("no clips to learn from");
  for (const GaitClip& clip : clips) {
    if (clip.angle_names != clips[0].angle_names) {
      return Status::Error(clip.spec.amc_path + ": channels differ from " + clips[0].spec.amc_path +
                           " (every clip must use the same skeleton channels)");
    }
  }
  const int L = options.num_modes;
  const int q = options.pca_components;
  const int n = options.state_dim;
  if (q > static_cast<int>(clips[0].angle_names.size())) {
    return Status::Error("pca_components " + std::to_string(q) + " exceeds the " +
                         std::to_string(clips[0].angle_names.size()) + " angle channels");
  }
  const int i = options.block_rows > 0 ? options.block_rows : AutomaticBlockRows(q, n);
  const int min_length = std::max(kMinSegmentFrames, 2 * i + 2);

  GaitLearnSummary result;
  result.block_rows = i;
  // 1. Contacts.
  std::vector<std::string> mode_events;
  SLDS_RETURN_IF_ERROR(SegmentGaitClips(clips, options, &mode_events, &result));
  std::vector<int> frames;
  for (const GaitClip& clip : clips) frames.push_back(clip.num_frames());

  // 2. PCA.
  std::vector<Eigen::MatrixXd> angles;
  for (const GaitClip& clip : clips) angles.push_back(clip.angles);
  PcaOptions pca_options;
  pca_options.components = q;
  Pca pca;
  SLDS_RETURN_IF_ERROR(FitPca(angles, pca_options, &pca));
  result.pca_explained_variance = pca.explained_variance_ratio.sum();
  std::vector<Eigen::MatrixXd> y;
  for (const Eigen::MatrixXd& a : angles) y.push_back(pca.Project(a));

  // The runs of cyclic segments the state-space modes learn from.
  const std::vector<Run> runs = CyclicRuns(result.segmentations, frames, L, min_length);
  std::vector<SwitchedRecord> records;
  SLDS_RETURN_IF_ERROR(BuildSwitchedRecords(y, runs, mode_events, min_length, L, &records, &result));
  SubspaceOptions subspace;
  subspace.block_rows = i;
  subspace.order = n;
  // Gait modes have poles near the unit circle; an estimate just outside it would make
  // long open-loop predictions (and the initial-state fits over whole clips) explode.
  subspace.enforce_stability = true;

  // 3. The single linear model on whole clips.
  std::vector<AffineStateSpace> linear_models;
  std::vector<Eigen::VectorXd> linear_x0;
  SLDS_RETURN_IF_ERROR(
      LearnLinearGaitModel(y, subspace, options, &linear_models, &linear_x0, &result, cache));

  // 4-5. The switching model.
  SwitchingSystem system;
  std::vector<Eigen::VectorXd> mode_mean_states;
  if (options.mode_family == ModeFamily::kAutoregressive) {
    SLDS_RETURN_IF_ERROR(LearnAutoregressiveModes(y, result.segmentations, result.clips, options,
                                                  &system, &mode_mean_states, &result));
  } else {
    SLDS_RETURN_IF_ERROR(LearnStateSpaceModes(options, subspace, runs, min_length, linear_models[0],
                                              &records, &system, &result));
    mode_mean_states = MeanFilteredStates(system, records);
  }
  double switching_gamma = 1.0, linear_gamma = 1.0;
  if (options.enforce_stability) {
    SLDS_RETURN_IF_ERROR(ContractSwitchingSystem(mode_mean_states, options.max_cycle_radius, &system,
                                                 &switching_gamma).WithContext("switching model"));
    CycleStability cycle;
    SLDS_RETURN_IF_ERROR(AnalyzeCycleStability(system, &cycle));
    SLDS_RETURN_IF_ERROR(ContractLinearModel(MeanLinearState(linear_models[0], y, linear_x0),
                                             options.max_cycle_radius, cycle.cycle_frames,
                                             &linear_models[0], &linear_gamma).WithContext("linear model"));
  }
  result.switching_contraction = switching_gamma;
  result.linear_contraction = linear_gamma;

  // 6. The VAR baseline and root motion.
  Eigen::VectorXd mean_x0 = Eigen::VectorXd::Zero(n);
  for (const Eigen::VectorXd& x0 : linear_x0) mean_x0 += x0 / static_cast<double>(linear_x0.size());

  AutoregressiveOptions var_options;
  var_options.order = options.var_order;
  AffineStateSpace var;
  AutoregressiveSummary var_summary;
  SLDS_RETURN_IF_ERROR(FitAutoregressive(y, var_options, &var, &var_summary).WithContext("VAR baseline"));

  GaitModel learned;
  learned.channels = clips[0].angle_names;
  learned.pca_mean = pca.mean;
  learned.pca_basis = pca.basis;
  SLDS_RETURN_IF_ERROR(LeaveOneClipOutPcaResidualVariance(angles, q, &learned.pca_residual_variance));
  learned.switching = std::move(system);
  learned.mode_family = ModeFamilyName(options.mode_family);
  learned.tie_weight = options.mode_family == ModeFamily::kAutoregressive ? result.tie_weight : 0.0;
  learned.linear = linear_models[0];
  learned.linear_x0 = mean_x0;
  learned.var = var;
  learned.var_order = options.var_order;
  {
    FullVarOptions full_options;
    full_options.order = options.var_order;
    FullVarSummary full_summary;
    SLDS_RETURN_IF_ERROR(FitFullVar(angles, full_options, &learned.full_var, &full_summary));
  }
  learned.segmentation = SegmentationSourceName(options.segmentation);
  learned.mode_events = mode_events;
  learned.switch_latency = options.switch_latency;
  learned.sample_rate_hz = clips[0].sample_rate_hz;
  for (const GaitClip& clip : clips) {
    learned.training_amc.push_back(clip.spec.amc_path);
    learned.training_asf.push_back(clip.spec.asf_path);
  }
  // The contact-phase template, a comparison predictor: too few contacts leave it out
  // (said in the summary), they do not stop the learning.
  {
    std::vector<std::vector<int>> switches, modes;
    for (const ClipSegmentation& s : result.segmentations) {
      switches.push_back(s.switches);
      modes.push_back(s.segment_modes);
    }
    PhaseTemplateSummary fitted;
    const Status phase = FitPhaseTemplate(y, switches, modes, L, options.switch_latency,
                                          PhaseTemplateOptions(), &learned.phase_template, &fitted);
    if (phase.ok()) {
      result.phase_template_contacts = fitted.contacts;
    } else {
      result.phase_template_error = phase.message();
    }
  }
  // The phase blend: switching VAR modes (the learned tie weight) and the template refitted
  // on each fold's training clips, scored on its held-out clips.
  if (options.phase_blend && options.mode_family == ModeFamily::kAutoregressive &&
      !learned.phase_template.empty()) {
    std::vector<std::vector<int>> switches, modes, folds;
    for (const ClipSegmentation& s : result.segmentations) {
      switches.push_back(s.switches);
      modes.push_back(s.segment_modes);
    }
    if (options.blend_folds == "clip" && clips.size() >= 2) {
      result.blend_folds = "clip";
      for (size_t c = 0; c < clips.size(); ++c) folds.push_back({static_cast<int>(c)});
    } else {
      folds = CrossValidationFolds(result.clips, &result.blend_folds);
      if (options.blend_folds == "subject" && result.blend_folds != "subject") folds.clear();
    }
    std::vector<SwitchedSeries> series(y.size());
    for (size_t c = 0; c < y.size(); ++c) {
      series[c] = {y[c], FrameModesFromSegments(static_cast<int>(y[c].cols()), switches[c], modes[c])};
    }
    const SwitchingFitter fitter = [&](const std::vector<int>& training, SwitchingSystem* fold_system) {
      std::vector<SwitchedSeries> part;
      for (int c : training) part.push_back(series[c]);
      return FitStableAutoregressive(part, L, options.var_order, result.tie_weight, options, fold_system);
    };
    HeldOutBlendOptions blend_options;
    blend_options.horizons = options.cv_horizons;
    blend_options.clock.switch_latency = options.switch_latency;
    HeldOutBlendSummary blended;
    const Status blend = folds.empty() ? Status::Error("no " + options.blend_folds + " folds in these clips")
                                       : FitHeldOutBlend(y, switches, modes, folds, fitter, blend_options,
                                                         &learned.phase_blend, &blended);
    if (blend.ok()) {
      result.blend_weights = learned.phase_blend.weights;
      result.blend_switching_sse = blended.switching_sse;
      result.blend_template_sse = blended.template_sse;
      result.blend_sse = blended.blend_sse;
    } else {
      learned.phase_blend = HorizonBlend();
      result.blend_error = blend.message();
    }
  }
  // Root outputs of the modes and the contact schedule, from every clip.
  RootMotionSummary root_summary;
  SLDS_RETURN_IF_ERROR(LearnRootMotion(clips, result.segmentations, RootMotionOptions(),
                                       &learned, &root_summary)
                           .WithContext("root motion"));
  if (!learned.IsValid(&error)) return Status::Error("learned model invalid: " + error);
  result.seconds = Seconds(start);
  *model = std::move(learned);
  *summary = std::move(result);
  return Status::Ok();
}

Status SegmentWithModel(const GaitModel& model, const GaitClip& clip,
                        ClipSegmentation* segmentation) {
  SegmentationSource source;
  if (!ParseSegmentationSource(model.segmentation, &source)) {
    return Status::Error("model segmentation \"" + model.segmentation + "\" unknown");
  }
  std::vector<GaitEvent> events;
  SLDS_RETURN_IF_ERROR(DetectClipEvents(clip, source, &events));
  return SegmentFromEvents(events, model.mode_events, clip.num_frames(), kMinSegmentFrames,
                           segmentation);
}

Status ComputeTrainingResiduals(const GaitModel& model, const GaitClip& clip,
                                const ClipSegmentation& segmentation, int near_radius,
                                TrainingResiduals* residuals) {
  CHECK(residuals != nullptr);
  if (clip.angle_names != model.channels) {
    return Status::Error(clip.spec.amc_path + ": channels differ from the model's");
  }
  const Eigen::MatrixXd y = model.Project(clip.angles);
  const int T = static_cast<int>(y.cols());
  TrainingResiduals result;
  result.switching.resize(y.rows(), T);
  const int count = static_cast<int>(segmentation.segment_modes.size());
  for (int s = 0; s < count; ++s) {
    const int begin = s == 0 ? 0 : segmentation.switches[s - 1];
    const int end = s + 1 < count ? segmentation.switches[s] : T;
    const int mode = segmentation.segment_modes[s];
    if (mode < 0 || mode >= model.switching.num_modes()) {
      return Status::Error("segment " + std::to_string(s) + " has mode " + std::to_string(mode));
    }
    InitialStateResult fit;
    SLDS_RETURN_IF_ERROR(EstimateInitialState(model.switching.modes[mode].model,
                                              y.middleCols(begin, end - begin), Eigen::MatrixXd(),
                                              true, &fit)
                             .WithContext(clip.name() + " segment " + std::to_string(s)));
    result.switching.middleCols(begin, end - begin) = fit.residuals;
  }
  InitialStateResult linear;
  SLDS_RETURN_IF_ERROR(EstimateInitialState(model.linear, y, Eigen::MatrixXd(), true, &linear)
                           .WithContext(clip.name() + " linear model"));
  result.linear = linear.residuals;
  result.switches = segmentation.switches;
  result.reference_heel_strikes = ReferenceHeelStrikes(clip);
  const std::vector<bool> near = NearSwitchMask(T, result.reference_heel_strikes, near_radius);
  // RMS in degrees per joint angle: the basis is orthonormal, so |U e| = |e|.
  const double channels = static_cast<double>(model.channels.size());
  double s_all = 0, l_all = 0, s_near = 0, l_near = 0, n_near = 0;
  for (int k = 0; k < T; ++k) {
    const double se = result.switching.col(k).squaredNorm();
    const double le = result.linear.col(k).squaredNorm();
    s_all += se;
    l_all += le;
    if (near[k]) {
      s_near += se;
      l_near += le;
      ++n_near;
    }
  }
  result.switching_rms = std::sqrt(s_all / (channels * T));
  result.linear_rms = std::sqrt(l_all / (channels * T));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  result.switching_near_rms = n_near > 0 ? std::sqrt(s_near / (channels * n_near)) : nan;
  result.linear_near_rms = n_near > 0 ? std::sqrt(l_near / (channels * n_near)) : nan;
  *residuals = std::move(result);
  return Status::Ok();
}

namespace {

// Column t: the mean of columns max(0, t - window + 1) .. t (causal).
Eigen::MatrixXd CausalWindowMean(const Eigen::MatrixXd& x, int window) {
  const int T = static_cast<int>(x.cols());
  Eigen::MatrixXd mean(x.rows(), T);
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(x.rows());
  for (int t = 0; t < T; ++t) {
    sum += x.col(t);
    if (t >= window) sum -= x.col(t - window);
    mean.col(t) = sum / static_cast<double>(std::min(t + 1, window));
  }
  return mean;
}

// Per horizon, what the evaluation adds to the predictions made at t (column t) outside
// the model's subspace (GaitEvaluateOptions::residual_carry); residual is channels x T.
std::vector<Eigen::MatrixXd> CarriedResiduals(const Eigen::MatrixXd& residual, const GaitEvaluateOptions& options,
                                              double sample_rate_hz) {
  const int T = static_cast<int>(residual.cols());
  const size_t H = options.horizons.size();
  if (options.residual_carry == ResidualCarry::kNone) {
    return std::vector<Eigen::MatrixXd>(H, Eigen::MatrixXd::Zero(residual.rows(), T));
  }
  if (options.residual_carry == ResidualCarry::kLast) return std::vector<Eigen::MatrixXd>(H, residual);
  const int window = std::max(1, static_cast<int>(std::lround(options.residual_window_seconds * sample_rate_hz)));
  const Eigen::MatrixXd mean = CausalWindowMean(residual, window);
  if (options.residual_carry == ResidualCarry::kWindowMean) return std::vector<Eigen::MatrixXd>(H, mean);
  // kAdaptive: mean + g_k(t) (r[t] - mean[t]), g_k(t) from the pairs (s, s + k), s + k <= t.
  const Eigen::MatrixXd deviation = residual - mean;
  std::vector<Eigen::MatrixXd> carried(H, mean);
  for (size_t h = 0; h < H; ++h) {
    const int k = options.horizons[h];
    double numerator = 0.0, denominator = 0.0;
    for (int t = 0; t < T; ++t) {
      if (t - k >= 0) {
        numerator += deviation.col(t - k).dot(residual.col(t) - mean.col(t - k));
        denominator += deviation.col(t - k).squaredNorm();
      }
      const double gain = denominator > 0.0 ? std::clamp(numerator / denominator, 0.0, 1.0) : 0.0;
      carried[h].col(t) += gain * deviation.col(t);
    }
  }
  return carried;
}

}  // namespace

bool ParseResidualCarry(const std::string& name, ResidualCarry* carry) {
  if (name == "none") *carry = ResidualCarry::kNone;
  else if (name == "last") *carry = ResidualCarry::kLast;
  else if (name == "window_mean") *carry = ResidualCarry::kWindowMean;
  else if (name == "adaptive") *carry = ResidualCarry::kAdaptive;
  else return false;
  return true;
}

const char* ResidualCarryName(ResidualCarry carry) {
  switch (carry) {
    case ResidualCarry::kNone: return "none";
    case ResidualCarry::kLast: return "last";
    case ResidualCarry::kWindowMean: return "window_mean";
    case ResidualCarry::kAdaptive: return "adaptive";
  }
  return "none";
}

bool GaitEvaluateOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (horizons.empty()) return fail("horizons must not be empty");
  for (int k : horizons) {
    if (k < 1) return fail("horizons must be >= 1, got " + std::to_string(k));
  }
  if (near_radius < 0) return fail("near_radius must be >= 0");
  if (first_frame < 0) return fail("first_frame must be >= 0");
  if (!(residual_window_seconds > 0.0) || residual_window_seconds > 1e3) {
    return fail("residual_window_seconds must be in (0, 1000]");
  }
  if (!(subspace_offset_cycles >= 0.0) || subspace_offset_cycles > 1e3) {
    return fail("subspace_offset_cycles must be in [0, 1000]");
  }
  if (!(min_stride_seconds > 0.0) || !(max_stride_seconds > min_stride_seconds)) {
    return fail("need 0 < min_stride_seconds < max_stride_seconds");
  }
  return true;
}

Status EvaluateGaitClip(const GaitModel& model, const GaitClip& clip,
                        const GaitEvaluateOptions& options, PredictionErrors* errors,
                        ClipPredictions* predictions) {
  CHECK(errors != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("GaitEvaluateOptions: " + error);
  if (clip.angle_names != model.channels) {
    return Status::Error(clip.spec.amc_path + ": channels differ from the model's (" +
                         std::to_string(clip.angle_names.size()) + " vs " +
                         std::to_string(model.channels.size()) + ")");
  }
  const Eigen::MatrixXd& angles = clip.angles;
  const int T = clip.num_frames();
  const Eigen::MatrixXd y = model.Project(angles);
  ClipSegmentation segmentation;
  if (options.online_contacts && model.segmentation == "robust") {
    std::vector<GaitEvent> events;
    std::vector<int> reported_at;
    SLDS_RETURN_IF_ERROR(DetectClipEventsOnline(clip, std::max(1, model.switch_latency), &events, &reported_at));
    SLDS_RETURN_IF_ERROR(SegmentFromEvents(events, model.mode_events, clip.num_frames(), kMinSegmentFrames,
                                           &segmentation));
  } else {
    SLDS_RETURN_IF_ERROR(SegmentWithModel(model, clip, &segmentation));
  }
  const std::vector<int>& horizons = options.horizons;
  ClipPredictions all;

  // What lies outside the model's subspace, carried from frame t to the predictions
  // made at t (column t of each horizon's matrix).
  const Eigen::MatrixXd floor = model.Reconstruct(y);
  const std::vector<Eigen::MatrixXd> carried = CarriedResiduals(angles - floor, options, clip.sample_rate_hz);
  // Inside the subspace: the models predict y - offset (offset the mean of y over the last
  // whole gait cycles, the person's posture in the components; zero when
  // subspace_offset_cycles is 0) and the offset is added back to what they predict at t.
  Eigen::MatrixXd offset = Eigen::MatrixXd::Zero(y.rows(), T);
  if (options.subspace_offset_cycles > 0.0) {
    double cycle = 0.0;
    for (const SwitchingMode& mode : model.switching.modes) cycle += mode.length_mean;
    const int window = std::max(1, static_cast<int>(std::lround(options.subspace_offset_cycles * cycle)));
    if (window <= T) {
      offset.rightCols(T - window + 1) = CausalWindowMean(y, window).rightCols(T - window + 1);
    }
  }
  const Eigen::MatrixXd y_in = y - offset;
  auto reconstruct = [&](const std::vector<Eigen::MatrixXd>& components) {
    std::vector<Eigen::MatrixXd> out;
    for (size_t h = 0; h < components.size(); ++h) {
      out.push_back(model.Reconstruct(components[h] + offset) + carried[h]);
    }
    return out;
  };
  SwitchingPredictorOptions switching_options;
  switching_options.switch_latency = model.switch_latency;
  switching_options.predict_switches = options.predict_switches;
  std::vector<Eigen::MatrixXd> switching;
  if (options.contact_clock) {
    ContactClockOptions clock = options.clock;
    clock.switch_latency = model.switch_latency;
    SLDS_RETURN_IF_ERROR(PredictAheadContactClock(model.switching, y_in, segmentation.switches,
                                                  segmentation.segment_modes, horizons, clock, &switching)
                             .WithContext(clip.name()));
  } else {
    SLDS_RETURN_IF_ERROR(PredictAheadSwitching(model.switching, y_in, segmentation.switches,
                                               segmentation.segment_modes, horizons,
                                               switching_options, &switching)
                             .WithContext(clip.name()));
  }
  all["switching"] = reconstruct(switching);
  if (options.clock_diagnostics) {
    // The switching predictor's contact schedule, part by part (gait/contact_clock.h).
    struct ClockRow { const char* name; ContactClockSource source; int points; };
    for (const ClockRow& row : {ClockRow{"switching_mean_point", ContactClockSource::kTrainingMean, 1},
                                ClockRow{"switching_mean_expect", ContactClockSource::kTrainingMean, 5},
                                ClockRow{"switching_clip_point", ContactClockSource::kClipSteps, 1},
                                ClockRow{"switching_clip_expect", ContactClockSource::kClipSteps, 5},
                                ClockRow{"switching_oracle", ContactClockSource::kOracle, 1}}) {
      ContactClockOptions clock;
      clock.source = row.source;
      clock.quadrature_points = row.points;
      clock.switch_latency = model.switch_latency;
      std::vector<Eigen::MatrixXd> p;
      SLDS_RETURN_IF_ERROR(PredictAheadContactClock(model.switching, y_in, segmentation.switches,
                                                    segmentation.segment_modes, horizons, clock, &p)
                               .WithContext(clip.name()));
      all[row.name] = reconstruct(p);
    }
  }
  all["linear"] = reconstruct(PredictAheadLinear(model.linear, y_in, model.linear_x0, horizons));
  const std::vector<Eigen::MatrixXd> var = PredictAheadLinear(
      model.var, y_in, AutoregressiveInitialState(model.var, y_in, model.var_order), horizons);
  all["var"] = reconstruct(var);
  if (!model.phase_template.empty()) {
    // Before the clip's first known contact it has no phase and predicts as the VAR.
    std::vector<Eigen::MatrixXd> phase;
    SLDS_RETURN_IF_ERROR(PredictAheadPhaseTemplate(model.phase_template, y_in, segmentation.switches,
                                                   segmentation.segment_modes, horizons,
                                                   model.switch_latency, var, &phase)
                             .WithContext(clip.name()));
    all["phase_template"] = reconstruct(phase);
    if (options.phase_blend && !model.phase_blend.empty()) {
      std::vector<Eigen::MatrixXd> blended;
      std::vector<Eigen::MatrixXd> phase_of_switching;
      // The template falls back to the switching prediction (not the VAR's) before the
      // first known contact, as the blend was fitted.
      SLDS_RETURN_IF_ERROR(PredictAheadPhaseTemplate(model.phase_template, y_in, segmentation.switches,
                                                     segmentation.segment_modes, horizons,
                                                     model.switch_latency, switching, &phase_of_switching)
                               .WithContext(clip.name()));
      for (size_t h = 0; h < horizons.size(); ++h) {
        blended.push_back(model.phase_blend.Combine(horizons[h], switching[h], phase_of_switching[h]));
      }
      all["switching_unblended"] = all["switching"];
      all["switching"] = reconstruct(blended);
    }
  }
  all["zero_velocity"] = ZeroVelocityPredictions(angles, horizons);
  if (model.full_var.state_dim() > 0) {
    std::vector<Eigen::MatrixXd> full;
    SLDS_RETURN_IF_ERROR(PredictAheadFullVar(model.full_var, model.var_order, angles, horizons, &full)
                             .WithContext(clip.name()));
    all["full_var"] = std::move(full);
  }
  const int min_period = static_cast<int>(std::lround(options.min_stride_seconds * clip.sample_rate_hz));
  const int max_period = static_cast<int>(std::lround(options.max_stride_seconds * clip.sample_rate_hz));
  all["previous_stride"] = PreviousStridePredictions(angles, y, horizons, min_period, max_period);
  std::vector<Eigen::MatrixXd> floor_predictions, carried_floor_predictions;
  for (size_t h = 0; h < horizons.size(); ++h) {
    const int k = horizons[h];
    Eigen::MatrixXd p = Eigen::MatrixXd::Constant(angles.rows(), T, std::numeric_limits<double>::quiet_NaN());
    if (k < T) p.leftCols(T - k) = floor.rightCols(T - k);
    floor_predictions.push_back(p);
    carried_floor_predictions.push_back(p + carried[h]);
  }
  all["pca_floor"] = floor_predictions;
  if (options.residual_carry != ResidualCarry::kNone) all["pca_floor_carried"] = carried_floor_predictions;

  const std::vector<bool> near = NearSwitchMask(T, ReferenceHeelStrikes(clip), options.near_radius);
  for (const auto& [name, list] : all) {
    for (size_t h = 0; h < horizons.size(); ++h) {
      errors->Add(name, horizons[h], list[h], angles, options.first_frame, near);
    }
  }
  if (options.predictive_sds) {
    // Added after the errors: "switching_sd" and "linear_sd" are not predictions.
    SLDS_RETURN_IF_ERROR(PredictiveSds(model, y, segmentation.switches, segmentation.segment_modes,
                                       horizons, switching_options, &all)
                             .WithContext(clip.name()));
  }
  if (predictions != nullptr) *predictions = std::move(all);
  return Status::Ok();
}

Status WritePredictionCsvs(const GaitClip& clip, const ClipPredictions& predictions,
                           const std::vector<int>& horizons,
                           const std::vector<std::string>& predictors,
                           const std::string& directory, int first_frame) {
  SLDS_RETURN_IF_ERROR(MakeDirectories(directory));
  for (const std::string& predictor : predictors) {
    const auto it = predictions.find(predictor);
    if (it == predictions.end()) return Status::Error("no predictions of " + predictor);
    for (size_t h = 0; h < horizons.size(); ++h) {
      const Eigen::MatrixXd& p = it->second[h];
      std::string text = "start";
      for (const std::string& name : clip.angle_names) text += "," + name;
      text += "\n";
      char buffer[32];
      for (int t = 0; t < p.cols(); ++t) {
        if (t < first_frame || !p.col(t).allFinite()) continue;
        text += std::to_string(t);
        for (int c = 0; c < p.rows(); ++c) {
          std::snprintf(buffer, sizeof(buffer), ",%.9g", p(c, t));
          text += buffer;
        }
        text += "\n";
      }
      const std::string path = directory + "/" + clip.name() + "_h" + std::to_string(horizons[h]) +
                               "_" + predictor + ".csv";
      SLDS_RETURN_IF_ERROR(WriteFileAtomically(path, text));
    }
  }
  return Status::Ok();
}

}  // namespace slds
