#include "experiments/common/sysid_sections.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <iostream>
#include <limits>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <glog/logging.h>

#include "experiments/common/program.h"
#include "slds/base/file_util.h"
#include "slds/base/gnuplot.h"
#include "slds/base/numerics.h"
#include "slds/base/random.h"
#include "slds/estimation/initial_state.h"
#include "slds/estimation/invariants.h"
#include "slds/estimation/prediction_error.h"
#include "slds/estimation/random_system.h"
#include "slds/estimation/subspace_identification.h"
#include "slds/estimation/switching_refinement.h"
#include "slds/models/sequence_io.h"

namespace slds {
namespace {

constexpr int kMarkov = 10;

nlohmann::json Stats(std::vector<double> values) {
  nlohmann::json out;
  out["count"] = values.size();
  if (values.empty()) return out;
  std::sort(values.begin(), values.end());
  out["max"] = values.back();
  out["median"] = values[values.size() / 2];
  out["min"] = values.front();
  return out;
}

double Max(const std::vector<double>& values) {
  return values.empty() ? 0.0 : *std::max_element(values.begin(), values.end());
}

// The library's median, NaN (JSON null) when there is nothing to take it of.
double MedianOrNan(const std::vector<double>& values) {
  return values.empty() ? std::numeric_limits<double>::quiet_NaN() : slds::Median(values);
}

// [C; C A; ...; C A^(count-1)], (count m) x n.
Eigen::MatrixXd Observability(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C, int count) {
  const int m = static_cast<int>(C.rows());
  Eigen::MatrixXd O(count * m, A.cols());
  Eigen::MatrixXd block = C;
  for (int k = 0; k < count; ++k) {
    O.middleRows(k * m, m) = block;
    block = block * A;
  }
  return O;
}

// Relative error of the Markov parameters C A^k b of the estimate, minimized over the
// constant-shift gauge b -> b + (I - A) N z (N a basis of the null space of C), which
// leaves every output unchanged when the initial states are free.
double GaugeAlignedMarkovError(const AffineStateSpace& truth, const AffineStateSpace& estimate) {
  const Eigen::MatrixXd target = MarkovParameters(truth.A, truth.C, truth.b, kMarkov);
  const Eigen::MatrixXd O = Observability(estimate.A, estimate.C, kMarkov);
  Eigen::VectorXd markov = O * estimate.b;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(estimate.C);
  const Eigen::MatrixXd N = lu.kernel();
  if (lu.rank() < estimate.state_dim() && N.cols() > 0) {
    const int n = estimate.state_dim();
    const Eigen::MatrixXd G =
        O * (Eigen::MatrixXd::Identity(n, n) - estimate.A) * N;
    const Eigen::VectorXd z = G.colPivHouseholderQr().solve(target - markov);
    markov += G * z;
  }
  return RelativeError(target, markov);
}

// The truth's K in the estimate's state basis: x_est = T x_true with O_est T = O_true.
double AlignedGainError(const AffineStateSpace& truth, const AffineStateSpace& estimate) {
  const int count = kMarkov;
  const Eigen::MatrixXd O_true = Observability(truth.A, truth.C, count);
  const Eigen::MatrixXd O_est = Observability(estimate.A, estimate.C, count);
  const Eigen::MatrixXd T = O_est.colPivHouseholderQr().solve(O_true);
  return RelativeError(T * truth.K, estimate.K);
}

// ------------------------------------------------------------------ noise_free

nlohmann::json RunNoiseFree(const SysidAccuracyOptions& o, std::mt19937_64* generator) {
  // Integers uniform in [low, high], through base/random.h (portable draws).
  const auto draw = [generator](int low, int high) {
    return low + DrawIndex(high - low + 1, generator);
  };
  std::vector<double> eig, markov_raw, markov_gauge, steady, outputs_err;
  nlohmann::json draws = nlohmann::json::array();
  int redrawn = 0, failures = 0;
  const auto start = std::chrono::steady_clock::now();
  for (int d = 0; d < o.draws; ++d) {
    int n, m, S, T, i;
    for (;;) {
      n = draw(2, 12);
      m = draw(1, 8);
      S = draw(5, 50);
      T = draw(30, 100);
      // Smallest block rows with shift invariance for n: (i - 1) m >= n.
      i = std::max(2, (n + m - 1) / m + 1);
      const int rows = 1 + 2 * i * m;
      if (2 * i <= T && S * (T - 2 * i + 1) >= rows) break;
      ++redrawn;
    }
    RandomSystemOptions options;
    const AffineStateSpace truth = RandomSeparatedSystem(n, m, options, generator);
    std::vector<Eigen::VectorXd> x0;
    const std::vector<Eigen::MatrixXd> y =
        SimulateSegments(truth, S, T, 1.0, false, generator, &x0);
    SubspaceOptions subspace;
    subspace.order = n;
    subspace.block_rows = i;
    subspace.estimate_kalman_gain = false;
    SubspaceResult result;
    const Status status = IdentifySubspace(y, {}, subspace, &result);
    nlohmann::json row = {{"n", n}, {"m", m}, {"segments", S}, {"frames", T}, {"block_rows", i}};
    if (!status.ok()) {
      ++failures;
      row["error"] = status.message();
      draws.push_back(row);
      continue;
    }
    const double e = MaxRelativeEigenvalueError(truth.A, result.model.A);
    const double g = GaugeAlignedMarkovError(truth, result.model);
    const double so = RelativeError(SteadyOutput(truth), SteadyOutput(result.model));
    double out = 0.0;
    for (int s = 0; s < S; ++s) {
      out = std::max(out, RelativeError(y[s], Simulate(result.model, result.initial_states[s], T)));
    }
    eig.push_back(e);
    markov_gauge.push_back(g);
    steady.push_back(so);
    outputs_err.push_back(out);
    row["eigenvalue_error"] = e;
    row["markov_error_gauge_aligned"] = g;
    row["steady_output_error"] = so;
    row["output_error"] = out;
    if (n <= m) {
      const double raw =
          RelativeError(MarkovParameters(truth.A, truth.C, truth.b, kMarkov),
                        MarkovParameters(result.model.A, result.model.C, result.model.b, kMarkov));
      markov_raw.push_back(raw);
      row["markov_error"] = raw;
    }
    draws.push_back(row);
  }
  nlohmann::json out;
  out["draws"] = o.draws;
  out["redrawn_infeasible"] = redrawn;
  out["failures"] = failures;
  out["eigenvalue_error"] = Stats(eig);
  out["markov_error_identifiable_b"] = Stats(markov_raw);
  out["markov_error_gauge_aligned"] = Stats(markov_gauge);
  out["steady_output_error"] = Stats(steady);
  out["output_error"] = Stats(outputs_err);
  out["target"] = 1e-6;
  out["max_eigenvalue_error"] = Max(eig);
  out["max_markov_error"] = Max(markov_gauge);
  out["meets_target"] = failures == 0 && Max(eig) < 1e-6 && Max(markov_gauge) < 1e-6 &&
                        Max(markov_raw) < 1e-6;
  out["per_draw"] = draws;
  out["seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "noise-free: " << eig.size() << " of " << o.draws
            << " identified, max eigenvalue error " << Max(eig) << ", max Markov C A^k b error "
            << Max(markov_gauge) << " (gauge aligned), " << Max(markov_raw)
            << " (raw, n <= m), redrawn " << redrawn << "\n";
  return out;
}

// ------------------------------------------------------------ noise, refinement

struct CurvePoint {
  int segments = 0;
  std::vector<double> eig, gain, markov_k, pem_eig, pem_gain, pem_markov_k;
  std::vector<double> ratio_to_truth, ratio_to_start;
};

void RunNoiseCurve(const SysidAccuracyOptions& o, std::mt19937_64* generator,
              const std::vector<int>& counts,
              nlohmann::json* noise_json, nlohmann::json* refinement_json,
              std::vector<CurvePoint>* curve) {
  const int n = o.noise_states, m = o.noise_outputs;
  RandomSystemOptions system_options;
  system_options.gain_scale = o.gain_scale;
  system_options.noise_variance = o.noise_variance;
  std::vector<AffineStateSpace> truths;
  for (int d = 0; d < o.noise_draws; ++d) {
    truths.push_back(RandomSeparatedSystem(n, m, system_options, generator));
  }
  nlohmann::json runs = nlohmann::json::array();
  int failures = 0, above_start = 0;
  double seconds_pem = 0.0;
  for (int S : counts) {
    CurvePoint point;
    point.segments = S;
    for (int d = 0; d < o.noise_draws; ++d) {
      const AffineStateSpace& truth = truths[d];
      std::vector<Eigen::VectorXd> x0;
      const std::vector<Eigen::MatrixXd> y =
          SimulateSegments(truth, S, o.noise_frames, 1.0, true, generator, &x0);
      SubspaceOptions subspace;
      subspace.order = n;
      subspace.block_rows = o.noise_block_rows;
      SubspaceResult result;
      nlohmann::json run = {{"segments", S}, {"draw", d}};
      const Status status = IdentifySubspace(y, {}, subspace, &result);
      if (!status.ok()) {
        ++failures;
        run["error"] = status.message();
        runs.push_back(run);
        continue;
      }
      const Eigen::MatrixXd markov_true = MarkovParameters(truth.A, truth.C, truth.K, kMarkov);
      auto markov_error = [&](const AffineStateSpace& model) {
        return RelativeError(markov_true, MarkovParameters(model.A, model.C, model.K, kMarkov));
      };
      point.eig.push_back(MaxRelativeEigenvalueError(truth.A, result.model.A));
      point.gain.push_back(AlignedGainError(truth, result.model));
      point.markov_k.push_back(markov_error(result.model));
      run["subspace"] = {{"eigenvalue_error", point.eig.back()},
                         {"gain_error", point.gain.back()},
                         {"markov_k_error", point.markov_k.back()}};
      if (S <= o.pem_max_segments) {
        std::vector<PemSegment> segments;
        for (const Eigen::MatrixXd& ys : y) segments.push_back({ys, Eigen::MatrixXd(), 0});
        double truth_cost = 0.0;
        const Status cost_status = PredictionErrorCost(segments, {truth}, &truth_cost);
        PredictionErrorOptions options;
        options.max_iterations = o.pem_iterations;
        std::vector<AffineStateSpace> models = {result.model};
        std::vector<Eigen::VectorXd> states;
        PredictionErrorSummary summary;
        const Status pem = RefinePredictionError(segments, options, &models, &states, &summary);
        if (!pem.ok() || !cost_status.ok()) {
          ++failures;
          run["error"] = pem.ok() ? cost_status.message() : pem.message();
          runs.push_back(run);
          continue;
        }
        seconds_pem += summary.seconds;
        point.pem_eig.push_back(MaxRelativeEigenvalueError(truth.A, models[0].A));
        point.pem_gain.push_back(AlignedGainError(truth, models[0]));
        point.pem_markov_k.push_back(markov_error(models[0]));
        point.ratio_to_truth.push_back(summary.final_cost / truth_cost);
        // Least-squares theory: fitting d identifiable parameters to N residuals lowers
        // the cost below the truth's by the factor 1 - d / N on average; here d = 2 n m
        // (A, C, K up to similarity) + m (b up to its gauge); x0 are fitted for both.
        const double expected = 1.0 - (2.0 * n * m + m) / (static_cast<double>(m) * o.noise_frames * S);
        point.ratio_to_start.push_back(summary.final_cost / summary.initial_cost);
        if (summary.final_cost > summary.initial_cost) ++above_start;
        run["refined"] = {{"eigenvalue_error", point.pem_eig.back()},
                          {"gain_error", point.pem_gain.back()},
                          {"markov_k_error", point.pem_markov_k.back()},
                          {"cost_start", summary.initial_cost},
                          {"cost_final", summary.final_cost},
                          {"cost_truth", truth_cost},
                          {"final_over_truth", point.ratio_to_truth.back()},
                          {"expected_final_over_truth", expected},
                          {"iterations", summary.iterations},
                          {"termination", summary.termination}};
      }
      runs.push_back(run);
    }
    std::cout << "noise: " << S << " segments: median errors subspace eig "
              << MedianOrNan(point.eig) << ", K " << MedianOrNan(point.gain) << ", C A^k K "
              << MedianOrNan(point.markov_k);
    if (!point.pem_eig.empty()) {
      std::cout << "; refined eig " << MedianOrNan(point.pem_eig) << ", K " << MedianOrNan(point.pem_gain)
                << ", C A^k K " << MedianOrNan(point.pem_markov_k) << ", final/truth cost "
                << MedianOrNan(point.ratio_to_truth);
    }
    std::cout << "\n";
    curve->push_back(point);
  }
  nlohmann::json table = nlohmann::json::array();
  std::vector<double> all_ratios;
  double worst_ratio = 0.0, best_ratio = std::numeric_limits<double>::infinity();
  for (const CurvePoint& p : *curve) {
    table.push_back({{"segments", p.segments},
                     {"subspace_eigenvalue_error", MedianOrNan(p.eig)},
                     {"subspace_gain_error", MedianOrNan(p.gain)},
                     {"subspace_markov_k_error", MedianOrNan(p.markov_k)},
                     {"refined_eigenvalue_error", MedianOrNan(p.pem_eig)},
                     {"refined_gain_error", MedianOrNan(p.pem_gain)},
                     {"refined_markov_k_error", MedianOrNan(p.pem_markov_k)}});
    for (double r : p.ratio_to_truth) {
      all_ratios.push_back(r);
      worst_ratio = std::max(worst_ratio, r);
      best_ratio = std::min(best_ratio, r);
    }
  }
  (*noise_json)["states"] = n;
  (*noise_json)["outputs"] = m;
  (*noise_json)["frames"] = o.noise_frames;
  (*noise_json)["block_rows"] = o.noise_block_rows;
  (*noise_json)["noise_variance"] = o.noise_variance;
  (*noise_json)["draws_per_point"] = o.noise_draws;
  (*noise_json)["failures"] = failures;
  (*noise_json)["curve_median"] = table;
  (*noise_json)["runs"] = runs;
  (*refinement_json)["runs"] = static_cast<int>(all_ratios.size());
  (*refinement_json)["ended_above_start"] = above_start;
  (*refinement_json)["final_over_truth"] = Stats(all_ratios);
  (*refinement_json)["max_final_over_truth"] = all_ratios.empty() ? 0.0 : worst_ratio;
  (*refinement_json)["min_final_over_truth"] = all_ratios.empty() ? 0.0 : best_ratio;
  // The target, read both ways: never more than 2 % above the truth's cost, and
  // within 2 % of it on either side (ending below it is over-fitting, see expected).
  (*refinement_json)["not_above_truth_by_2_percent"] =
      !all_ratios.empty() && worst_ratio <= 1.02 && above_start == 0;
  (*refinement_json)["within_2_percent"] =
      !all_ratios.empty() && worst_ratio <= 1.02 && best_ratio >= 0.98 && above_start == 0;
  (*refinement_json)["ceres_seconds"] = seconds_pem;
}

void WriteNoiseOutputs(const SysidAccuracyOptions& o, const std::vector<CurvePoint>& curve,
                       const std::string& dir) {
  std::ostringstream csv;
  csv << "segments,subspace_eigenvalue_error,subspace_gain_error,subspace_markov_k_error,"
         "refined_eigenvalue_error,refined_gain_error,refined_markov_k_error\n";
  std::vector<Eigen::VectorXd> columns(7, Eigen::VectorXd(curve.size()));
  std::vector<Eigen::VectorXd> refined(4);
  int refined_count = 0;
  for (const CurvePoint& p : curve) refined_count += p.pem_eig.empty() ? 0 : 1;
  for (auto& c : refined) c.resize(refined_count);
  for (size_t k = 0, r = 0; k < curve.size(); ++k) {
    const CurvePoint& p = curve[k];
    const double values[] = {static_cast<double>(p.segments), MedianOrNan(p.eig), MedianOrNan(p.gain),
                             MedianOrNan(p.markov_k), MedianOrNan(p.pem_eig), MedianOrNan(p.pem_gain),
                             MedianOrNan(p.pem_markov_k)};
    csv << p.segments;
    for (int c = 1; c < 7; ++c) csv << "," << values[c];
    csv << "\n";
    for (int c = 0; c < 7; ++c) columns[c](k) = values[c];
    if (!p.pem_eig.empty()) {
      refined[0](r) = p.segments;
      refined[1](r) = values[4];
      refined[2](r) = values[5];
      refined[3](r) = values[6];
      ++r;
    }
  }
  ExitIfError(WriteFileAtomically(dir + "/noise_curve.csv", csv.str()));
  std::ostringstream script;
  script << GnuplotDataBlock("subspace", {columns[0], columns[1], columns[2], columns[3]});
  if (refined_count > 0) script << GnuplotDataBlock("refined", refined);
  script << "set logscale xy\nset grid\nset key outside right\n"
         << "set xlabel 'segments of " << o.noise_frames << " frames'\n"
         << "set ylabel 'relative error (median of " << o.noise_draws << " systems)'\n"
         << "set title 'Innovations data, n = " << o.noise_states << ", m = "
         << o.noise_outputs << ": error vs number of segments'\n"
         << "plot $subspace using 1:2 with linespoints title 'eig(A), subspace', "
         << "$subspace using 1:3 with linespoints title 'K, subspace', "
         << "$subspace using 1:4 with linespoints title 'C A^k K, subspace'";
  if (refined_count > 0) {
    script << ", $refined using 1:2 with linespoints dt 2 title 'eig(A), refined', "
           << "$refined using 1:3 with linespoints dt 2 title 'K, refined', "
           << "$refined using 1:4 with linespoints dt 2 title 'C A^k K, refined'";
  }
  script << ", 1/sqrt(x) with lines lc 'gray' title '1/sqrt(S)'\n";
  ExitIfError(RenderGnuplotPng(script.str(), dir + "/noise_curve.png"));
}

// -------------------------------------------------------------------- daisy

struct DaisySet {
  std::string name;
  std::vector<int> u_cols, y_cols;  // 0-based
  int order, block_rows;
  SubspaceWeighting weighting;
  double ref_simulation, ref_one_step, ref_radius;  // SOURCES.md (octave-control/SLICOT)
};

const std::vector<DaisySet>& DaisySets() {
  using W = SubspaceWeighting;
  static const std::vector<DaisySet> sets = {
      {"dryer", {0}, {1}, 4, 15, W::kN4sid, 86.3, 95.0, 0.917},
      {"dryer", {0}, {1}, 5, 15, W::kN4sid, 86.1, 95.0, 0.879},
      {"robot_arm", {0}, {1}, 4, 15, W::kN4sid, 96.2, 98.4, 0.999},
      {"robot_arm", {0}, {1}, 4, 15, W::kMoesp, 88.4, 96.2, 0.999},
      {"ballbeam", {0}, {1}, 2, 10, W::kN4sid, 89.5, 97.7, 1.027},
      {"flutter", {0}, {1}, 5, 15, W::kN4sid, 49.1, 76.3, 0.986},
      {"exchanger", {1}, {2}, 2, 10, W::kN4sid, 53.8, 73.2, 0.761},
      {"heating_system", {1}, {2}, 2, 10, W::kN4sid, 37.5, 89.7, 1.000},
      {"thermic_res_wall", {0, 1}, {2}, 2, 10, W::kN4sid, 84.9, 85.0, 0.820},
      {"CD_player_arm", {0, 1}, {2, 3}, 2, 10, W::kN4sid, 71.1, 81.6, 0.964},
      {"glassfurnace", {1, 2, 3}, {4, 5, 6, 7, 8, 9}, 6, 10, W::kN4sid, 49.0, 86.8, 0.997},
      {"evaporator", {0, 1, 2}, {3, 4, 5}, 3, 10, W::kN4sid, 38.1, 71.0, 0.961},
      {"evaporator", {0, 1, 2}, {3, 4, 5}, 8, 15, W::kN4sid, 40.4, 79.2, 0.986},
      {"winding", {0, 1, 2, 3, 4}, {5, 6}, 4, 10, W::kN4sid, 73.2, 79.6, 0.897},
      {"dryer2", {1, 2, 3}, {4, 5, 6}, 3, 10, W::kN4sid, -63.8, 58.9, 0.955},
  };
  return sets;
}

Eigen::MatrixXd Columns(const Eigen::MatrixXd& table, const std::vector<int>& cols, int begin,
                        int count) {
  Eigen::MatrixXd out(cols.size(), count);
  for (size_t c = 0; c < cols.size(); ++c) {
    out.row(c) = table.col(cols[c]).segment(begin, count).transpose();
  }
  return out;
}

struct Split {
  Eigen::MatrixXd u_est, y_est, u_val, y_val;
};

Split SplitAndCenter(const Eigen::MatrixXd& table, const std::vector<int>& u_cols,
                     const std::vector<int>& y_cols, int estimation_rows, int end_row) {
  Split s;
  s.u_est = Columns(table, u_cols, 0, estimation_rows);
  s.y_est = Columns(table, y_cols, 0, estimation_rows);
  s.u_val = Columns(table, u_cols, estimation_rows, end_row - estimation_rows);
  s.y_val = Columns(table, y_cols, estimation_rows, end_row - estimation_rows);
  const Eigen::VectorXd u_mean = s.u_est.rowwise().mean();
  const Eigen::VectorXd y_mean = s.y_est.rowwise().mean();
  s.u_est.colwise() -= u_mean;
  s.u_val.colwise() -= u_mean;
  s.y_est.colwise() -= y_mean;
  s.y_val.colwise() -= y_mean;
  return s;
}

// Validation fits: x0 by least squares for the simulation and the predictor separately.
Status Fits(const AffineStateSpace& model, const Split& data, double* simulation,
            double* one_step) {
  InitialStateResult sim, pred;
  SLDS_RETURN_IF_ERROR(EstimateInitialState(model, data.y_val, data.u_val, false, &sim));
  SLDS_RETURN_IF_ERROR(EstimateInitialState(model, data.y_val, data.u_val, true, &pred));
  *simulation = MeanFitPercent(data.y_val, sim.outputs);
  *one_step = MeanFitPercent(data.y_val, pred.outputs);
  return Status::Ok();
}

Status Identify(const std::vector<Eigen::MatrixXd>& ys, const std::vector<Eigen::MatrixXd>& us,
                int order, int block_rows, SubspaceWeighting weighting, SubspaceResult* result) {
  SubspaceOptions options;
  options.order = order;
  options.block_rows = block_rows;
  options.weighting = weighting;
  options.affine = false;
  return IdentifySubspace(ys, us, options, result);
}

Status Refine(const SysidAccuracyOptions& o, const std::vector<Eigen::MatrixXd>& ys,
              const std::vector<Eigen::MatrixXd>& us, AffineStateSpace* model,
              PredictionErrorSummary* summary) {
  std::vector<PemSegment> segments;
  for (size_t s = 0; s < ys.size(); ++s) segments.push_back({ys[s], us[s], 0});
  PredictionErrorOptions options;
  options.estimate_b = false;
  options.max_iterations = o.pem_iterations;
  std::vector<AffineStateSpace> models = {*model};
  std::vector<Eigen::VectorXd> x0;
  SLDS_RETURN_IF_ERROR(RefinePredictionError(segments, options, &models, &x0, summary));
  *model = models[0];
  return Status::Ok();
}

Eigen::MatrixXd ReadTableOrExit(const std::string& path) {
  Eigen::MatrixXd table;
  ExitIfError(ReadNumericMatrix(path, &table));
  return table;
}

// The dryer protocol of the design document: rows 0-599 estimate, 600-999 validate,
// estimation means removed; subspace, PEM, and the same data as 15 x 40-sample segments.
nlohmann::json DaisyDryer(const SysidAccuracyOptions& o, const std::string& dir,
                          Eigen::MatrixXd* table_out) {
  *table_out = ReadTableOrExit(dir + "/dryer.dat");
  const Eigen::MatrixXd& table = *table_out;
  if (table.rows() < 1000 || table.cols() < 2) {
    ExitWithInputError(dir + "/dryer.dat: expected 1000 x 2, got " +
                       std::to_string(table.rows()) + " x " + std::to_string(table.cols()));
  }
  const Split data = SplitAndCenter(table, {0}, {1}, 600, 1000);
  SubspaceResult result;
  ExitIfError(Identify({data.y_est}, {data.u_est}, 4, 15, SubspaceWeighting::kN4sid, &result)
                  .WithContext("dryer"));
  double sim = 0, one = 0, pem_sim = 0, pem_one = 0, seg_sim = 0, seg_one = 0;
  ExitIfError(Fits(result.model, data, &sim, &one));
  AffineStateSpace refined = result.model;
  PredictionErrorSummary pem;
  ExitIfError(Refine(o, {data.y_est}, {data.u_est}, &refined, &pem).WithContext("dryer PEM"));
  ExitIfError(Fits(refined, data, &pem_sim, &pem_one));
  std::vector<Eigen::MatrixXd> ys, us;
  for (int begin = 0; begin + 40 <= 600; begin += 40) {
    ys.push_back(data.y_est.middleCols(begin, 40));
    us.push_back(data.u_est.middleCols(begin, 40));
  }
  SubspaceResult segmented;
  ExitIfError(Identify(ys, us, 4, 5, SubspaceWeighting::kN4sid, &segmented)
                  .WithContext("dryer 40-sample segments"));
  ExitIfError(Fits(segmented.model, data, &seg_sim, &seg_one));
  const nlohmann::json dryer = {{"fit_simulation", sim},
                  {"fit_one_step", one},
                  {"pem_fit_simulation", pem_sim},
                  {"pem_fit_one_step", pem_one},
                  {"pem_cost_initial", pem.initial_cost},
                  {"pem_cost_final", pem.final_cost},
                  {"pem_iterations", pem.iterations},
                  {"segments_40_count", static_cast<int>(ys.size())},
                  {"segments_40_block_rows", 5},
                  {"segments_40_fit_simulation", seg_sim},
                  {"segments_40_fit_one_step", seg_one},
                  {"targets", {{"fit_simulation", 86.0}, {"fit_one_step", 94.9},
                               {"segments_within", 1.0}}},
                  {"meets_targets", sim >= 86.0 && one >= 94.9 && pem_sim >= sim &&
                                        pem_one >= one && std::abs(seg_sim - sim) <= 1.0}};
  std::cout << "dryer: subspace fits " << sim << " / " << one << " %, PEM " << pem_sim
            << " / " << pem_one << " %, 15 x 40-sample segments " << seg_sim << " / " << seg_one
            << " %\n";
  return dryer;
}

// SLICOT IB01AD/IB01BD example on the dryer table, compared through invariants.
nlohmann::json DaisySlicotExample(const Eigen::MatrixXd& table) {
  // 2. SLICOT IB01AD/IB01BD example: whole record, no detrending, MOESP, s = 15,
  // automatic order. Compared through invariants (SLICOT's basis differs).
  std::vector<Eigen::MatrixXd> y_all = {table.col(1).head(1000).transpose()};
  std::vector<Eigen::MatrixXd> u_all = {table.col(0).head(1000).transpose()};
  SubspaceResult slicot_like;
  ExitIfError(Identify(y_all, u_all, 0, 15, SubspaceWeighting::kMoesp, &slicot_like)
                  .WithContext("dryer SLICOT example"));
  Eigen::Matrix4d A_ref;
  A_ref << 0.8924, 0.3887, 0.1285, 0.1716, -0.0837, 0.6186, -0.6273, -0.4582, 0.0052, 0.1307,
      0.6685, -0.6755, 0.0055, 0.0734, -0.2148, 0.4788;
  Eigen::RowVector4d C_ref;
  C_ref << -0.4442, 0.6663, 0.3961, 0.4102;
  Eigen::Vector4d B_ref(-0.2142, -0.1968, 0.0525, 0.0361);
  const std::vector<double> sv_ref = {69.8841, 14.9963, 3.6675, 1.9677, 0.3000,
                                      0.2078,  0.1651,  0.1373, 0.1133, 0.1059,
                                      0.0856,  0.0784,  0.0733, 0.0678, 0.0571};
  nlohmann::json slicot;
  slicot["order"] = slicot_like.summary.order;
  slicot["order_reference"] = 4;
  slicot["singular_values"] = slicot_like.summary.singular_values;
  slicot["singular_values_reference"] = sv_ref;
  // The scale of the singular values depends on the normalization of R (SLICOT divides
  // by sqrt of the number of columns); compare the ratios s_k / s_1.
  double ratio_error = 0.0;
  for (size_t k = 0; k < sv_ref.size() && k < slicot_like.summary.singular_values.size(); ++k) {
    const double ours = slicot_like.summary.singular_values[k] /
                        slicot_like.summary.singular_values[0];
    ratio_error = std::max(ratio_error, std::abs(ours - sv_ref[k] / sv_ref[0]) /
                                            (sv_ref[k] / sv_ref[0]));
  }
  slicot["singular_value_ratio_max_relative_error"] = ratio_error;
  if (slicot_like.model.state_dim() == 4) {
    slicot["eigenvalue_error_vs_reference"] =
        MaxRelativeEigenvalueError(A_ref, slicot_like.model.A);
    // B of IB01BD comes from a different (N4SID) least squares than ours; the 4-decimal
    // rounding of the printed matrices also limits the comparison.
    slicot["markov_b_error_vs_reference"] = RelativeError(
        MarkovParameters(A_ref, C_ref, B_ref, kMarkov),
        MarkovParameters(slicot_like.model.A, slicot_like.model.C, slicot_like.model.B, kMarkov));
    Eigen::EigenSolver<Eigen::MatrixXd> ours(slicot_like.model.A), ref(A_ref);
    std::vector<std::string> ours_text, ref_text;
    for (int k = 0; k < 4; ++k) {
      std::ostringstream a, b;
      a << ours.eigenvalues()(k);
      b << ref.eigenvalues()(k);
      ours_text.push_back(a.str());
      ref_text.push_back(b.str());
    }
    slicot["eigenvalues"] = ours_text;
    slicot["eigenvalues_reference"] = ref_text;
  }
  std::cout << "SLICOT IB01AD example: order " << slicot_like.summary.order
            << ", singular value ratios within " << ratio_error << " relative\n";
  return slicot;
}

// One DaisySet: 60 % estimation (estimation means removed), 40 % validation; fits of
// both weightings and after PEM, and the CSV row.
nlohmann::json DaisySetRow(const SysidAccuracyOptions& o, const DaisySet& set,
                           const std::string& dir, std::string* csv) {
  const std::string path = dir + "/" + set.name + ".dat";
  const Eigen::MatrixXd table = ReadTableOrExit(path);
  for (int c : set.u_cols) {
    if (c >= table.cols()) ExitWithInputError(path + ": too few columns");
  }
  for (int c : set.y_cols) {
    if (c >= table.cols()) ExitWithInputError(path + ": too few columns");
  }
  const int rows = static_cast<int>(table.rows());
  const int estimation = static_cast<int>(std::floor(0.6 * rows));
  const Split data = SplitAndCenter(table, set.u_cols, set.y_cols, estimation, rows);
  nlohmann::json row = {{"data", set.name},
                        {"order", set.order},
                        {"block_rows", set.block_rows},
                        {"weighting", SubspaceWeightingName(set.weighting)},
                        {"estimation_rows", estimation},
                        {"ref_fit_simulation", set.ref_simulation},
                        {"ref_fit_one_step", set.ref_one_step},
                        {"ref_spectral_radius", set.ref_radius}};
  // The other weighting too: octave-control's method names do not map one to one to
  // ours (its n4sid may take A, C by MOESP), so both are reported.
  const SubspaceWeighting other = set.weighting == SubspaceWeighting::kN4sid
                                      ? SubspaceWeighting::kMoesp
                                      : SubspaceWeighting::kN4sid;
  SubspaceResult other_result;
  double other_sim = std::numeric_limits<double>::quiet_NaN(), other_one = other_sim;
  const Status other_status = Identify({data.y_est}, {data.u_est}, set.order, set.block_rows,
                                       other, &other_result);
  if (other_status.ok() && Fits(other_result.model, data, &other_sim, &other_one).ok()) {
    row["other_weighting"] = SubspaceWeightingName(other);
    row["other_fit_simulation"] = other_sim;
    row["other_fit_one_step"] = other_one;
  } else {
    row["other_weighting"] = SubspaceWeightingName(other);
    row["other_error"] = other_status.ok() ? "validation fit failed" : other_status.message();
  }
  SubspaceResult result;
  const Status status = Identify({data.y_est}, {data.u_est}, set.order, set.block_rows,
                                 set.weighting, &result);
  if (!status.ok()) {
    row["error"] = status.message();
    std::ostringstream line;
    line << set.name << "," << set.order << "," << set.block_rows << ","
         << SubspaceWeightingName(set.weighting) << ",nan,nan,nan,nan,nan,"
         << SubspaceWeightingName(other) << "," << other_sim << "," << other_one << ","
         << set.ref_simulation << "," << set.ref_one_step << "," << set.ref_radius << "\n";
    *csv += line.str();
    std::cout << set.name << " n " << set.order << ": " << status.message() << "; "
              << SubspaceWeightingName(other) << " " << other_sim << " / " << other_one << "\n";
    return row;
  }
  double sim = 0, one = 0;
  const Status fits = Fits(result.model, data, &sim, &one);
  if (!fits.ok()) {
    row["error"] = fits.message();
    return row;
  }
  row["fit_simulation"] = sim;
  row["fit_one_step"] = one;
  row["spectral_radius"] = result.model.SpectralRadius();
  row["predictor_spectral_radius"] = result.model.PredictorSpectralRadius();
  double pem_sim = std::numeric_limits<double>::quiet_NaN(), pem_one = pem_sim;
  AffineStateSpace refined = result.model;
  PredictionErrorSummary pem;
  const Status pem_status = Refine(o, {data.y_est}, {data.u_est}, &refined, &pem);
  if (pem_status.ok() && Fits(refined, data, &pem_sim, &pem_one).ok()) {
    row["pem_fit_simulation"] = pem_sim;
    row["pem_fit_one_step"] = pem_one;
    row["pem_cost_initial"] = pem.initial_cost;
    row["pem_cost_final"] = pem.final_cost;
  } else {
    row["pem_error"] = pem_status.ok() ? "validation fit failed" : pem_status.message();
  }
  std::ostringstream line;
  line << set.name << "," << set.order << "," << set.block_rows << ","
       << SubspaceWeightingName(set.weighting) << "," << sim << "," << one << ","
       << result.model.SpectralRadius() << "," << pem_sim << "," << pem_one << ","
       << SubspaceWeightingName(other) << "," << other_sim << "," << other_one << ","
       << set.ref_simulation << "," << set.ref_one_step << "," << set.ref_radius << "\n";
  *csv += line.str();
  std::cout << set.name << " n " << set.order << " " << SubspaceWeightingName(set.weighting)
            << ": fits " << sim << " / " << one << " % (reference " << set.ref_simulation
            << " / " << set.ref_one_step << "), PEM " << pem_sim << " / " << pem_one
            << ", rho(A) " << result.model.SpectralRadius() << " (" << set.ref_radius
            << "); " << SubspaceWeightingName(other) << " " << other_sim << " / " << other_one
            << "\n";
  return row;
}

// Evaporator, Zhu et al. (SYSID'94): 5-step-ahead prediction MSE on samples 3301-6305
// from a model of samples 1-3300 (order 8 here, means of the estimation part removed;
// the published preprocessing is not known, so this is indicative).
nlohmann::json DaisyEvaporator(const std::string& dir) {
  const std::string path = dir + "/evaporator.dat";
  const Eigen::MatrixXd table = ReadTableOrExit(path);
  const int rows = static_cast<int>(table.rows());
  const Split data = SplitAndCenter(table, {0, 1, 2}, {3, 4, 5}, 3300, rows);
  SubspaceResult result;
  const Status status =
      Identify({data.y_est}, {data.u_est}, 8, 15, SubspaceWeighting::kN4sid, &result);
  nlohmann::json evap = {{"reference_mse", {0.24, 0.39, 0.14}}, {"order", 8}};
  InitialStateResult x0;
  if (status.ok() && EstimateInitialState(result.model, data.y_val, data.u_val, true, &x0).ok()) {
    const int k = 5;
    const Eigen::MatrixXd ahead = PredictAhead(result.model, data.y_val, x0.x0, k, data.u_val);
    const int count = static_cast<int>(ahead.cols());
    const Eigen::MatrixXd error = data.y_val.rightCols(count) - ahead;
    std::vector<double> mse;
    for (int c = 0; c < error.rows(); ++c) mse.push_back(error.row(c).squaredNorm() / count);
    evap["mse_5_step"] = mse;
    std::cout << "evaporator 5-step MSE " << mse[0] << " " << mse[1] << " " << mse[2]
              << " (published 0.24 0.39 0.14)\n";
  } else {
    evap["error"] = status.ok() ? "initial state failed" : status.message();
  }
  return evap;
}

nlohmann::json RunDaisy(const SysidAccuracyOptions& o, const std::string& dir,
                        const std::set<std::string>& wanted, std::string* csv) {
  nlohmann::json out;
  Eigen::MatrixXd dryer_table;
  out["dryer"] = DaisyDryer(o, dir, &dryer_table);
  out["slicot_example"] = DaisySlicotExample(dryer_table);
  // 3. The other sets: 60 % estimation (estimation means removed), 40 % validation.
  nlohmann::json sets = nlohmann::json::array();
  *csv = "data,order,block_rows,weighting,fit_simulation,fit_one_step,spectral_radius,"
         "pem_fit_simulation,pem_fit_one_step,other_weighting,other_fit_simulation,"
         "other_fit_one_step,ref_fit_simulation,ref_fit_one_step,ref_spectral_radius\n";
  for (const DaisySet& set : DaisySets()) {
    if (!wanted.empty() && !wanted.count(set.name)) continue;
    sets.push_back(DaisySetRow(o, set, dir, csv));
  }
  out["sets"] = sets;
  if (wanted.empty() || wanted.count("evaporator")) out["evaporator_5_step"] = DaisyEvaporator(dir);
  return out;
}

// ---------------------------------------------------------------- switching

nlohmann::json RunSwitching(const SysidAccuracyOptions& o, std::mt19937_64* generator) {
  const int n = 3, m = 2, segments_per_record = 8, records = 2;
  std::vector<double> start_errors, final_errors;
  int recovered = 0, total_switches = 0, runs_all_returned = 0, failures = 0, above = 0;
  nlohmann::json runs = nlohmann::json::array();
  for (int d = 0; d < o.switching_draws; ++d) {
    RandomSystemOptions options;
    options.noise_variance = 1e-4;
    options.gain_scale = 0.2;
    std::vector<AffineStateSpace> truth;
    for (int l = 0; l < 2; ++l) truth.push_back(RandomSeparatedSystem(n, m, options, generator));
    std::vector<SwitchedRecord> data;
    for (int r = 0; r < records; ++r) {
      SwitchedRecord record;
      std::vector<Eigen::MatrixXd> pieces;
      int total = 0;
      for (int s = 0; s < segments_per_record; ++s) {
        const int T = 35 + DrawIndex(11, generator);
        Eigen::VectorXd x0(n);
        for (int k = 0; k < n; ++k) x0(k) = DrawStandardNormal(generator);
        pieces.push_back(SimulateWithInnovations(truth[s % 2], x0, T, generator));
        if (s > 0) record.switches.push_back(total);
        total += T;
      }
      record.y.resize(m, total);
      for (int s = 0, offset = 0; s < segments_per_record; ++s) {
        record.y.middleCols(offset, pieces[s].cols()) = pieces[s];
        offset += static_cast<int>(pieces[s].cols());
      }
      data.push_back(record);
    }
    SubspaceOptions subspace;
    subspace.order = n;
    subspace.block_rows = 3;
    nlohmann::json run = {{"draw", d}};
    // Known switches: joint refinement of both modes.
    SwitchingSystem system;
    Status status = InitializeSwitchingSystem(data, 2, subspace, &system);
    double start_error = 0.0, final_error = 0.0;
    if (status.ok()) {
      for (int l = 0; l < 2; ++l) {
        start_error = std::max(start_error,
                               MaxRelativeEigenvalueError(truth[l].A, system.modes[l].model.A));
      }
      SwitchingRefinementSummary summary;
      status = RefineSwitchingSystem(data, SwitchingRefinementOptions(), &system, &summary);
      if (status.ok()) {
        for (int l = 0; l < 2; ++l) {
          final_error = std::max(final_error,
                                 MaxRelativeEigenvalueError(truth[l].A, system.modes[l].model.A));
        }
        if (summary.final_cost > summary.initial_cost) ++above;
        run["cost_initial"] = summary.initial_cost;
        run["cost_final"] = summary.final_cost;
      }
    }
    if (!status.ok()) {
      ++failures;
      run["error"] = status.message();
      runs.push_back(run);
      continue;
    }
    start_errors.push_back(start_error);
    final_errors.push_back(final_error);
    run["eigenvalue_error_start"] = start_error;
    run["eigenvalue_error_final"] = final_error;
    // Switches 1-3 frames off (random sign and size), switch-time refinement on.
    std::vector<SwitchedRecord> perturbed = data;
    for (SwitchedRecord& record : perturbed) {
      for (int& tau : record.switches) {
        const int sign = DrawIndex(2, generator) == 1 ? 1 : -1;
        tau += sign * (1 + DrawIndex(3, generator));
      }
    }
    SwitchingSystem moved;
    status = InitializeSwitchingSystem(perturbed, 2, subspace, &moved);
    SwitchingRefinementSummary summary;
    if (status.ok()) {
      SwitchingRefinementOptions refine;
      refine.refine_switch_times = true;
      refine.switch_window = 4;
      status = RefineSwitchingSystem(perturbed, refine, &moved, &summary);
    }
    if (!status.ok()) {
      ++failures;
      run["switch_error"] = status.message();
      runs.push_back(run);
      continue;
    }
    int here = 0, count = 0;
    for (size_t r = 0; r < data.size(); ++r) {
      for (size_t q = 0; q < data[r].switches.size(); ++q, ++count) {
        if (summary.switches[r][q] == data[r].switches[q]) ++here;
      }
    }
    recovered += here;
    total_switches += count;
    if (here == count) ++runs_all_returned;
    if (summary.final_cost > summary.initial_cost) ++above;
    run["switches_returned"] = here;
    run["switches"] = count;
    run["switch_rounds"] = summary.rounds;
    runs.push_back(run);
    std::cout << "switching draw " << d << ": eigenvalue error " << start_error << " -> "
              << final_error << ", switches returned " << here << " of " << count << "\n";
  }
  return {{"states", n},
          {"outputs", m},
          {"records", records},
          {"segments_per_record", segments_per_record},
          {"draws", o.switching_draws},
          {"failures", failures},
          {"ended_above_start", above},
          {"eigenvalue_error_start", Stats(start_errors)},
          {"eigenvalue_error_final", Stats(final_errors)},
          {"switches_returned", recovered},
          {"switches_total", total_switches},
          {"draws_all_switches_returned", runs_all_returned},
          {"runs", runs}};
}

}  // namespace

std::vector<std::string> DaisySetNames() {
  std::vector<std::string> names;
  for (const DaisySet& set : DaisySets()) names.push_back(set.name);
  return names;
}

nlohmann::json RunNoiseFreeSection(const SysidAccuracyOptions& options,
                                   std::mt19937_64* generator) {
  return RunNoiseFree(options, generator);
}

void RunNoiseSections(const SysidAccuracyOptions& options, const std::string& output_dir,
                      std::mt19937_64* generator, nlohmann::json* noise,
                      nlohmann::json* refinement) {
  std::vector<CurvePoint> curve;
  RunNoiseCurve(options, generator, options.noise_segments, noise, refinement, &curve);
  if (!output_dir.empty()) WriteNoiseOutputs(options, curve, output_dir);
}

nlohmann::json RunDaisySection(const SysidAccuracyOptions& options, const std::string& data_dir,
                               const std::set<std::string>& wanted, std::string* csv) {
  return RunDaisy(options, data_dir, wanted, csv);
}

nlohmann::json RunSwitchingSection(const SysidAccuracyOptions& options,
                                   std::mt19937_64* generator) {
  return RunSwitching(options, generator);
}

}  // namespace slds
