// sysid: subspace identification (then optionally prediction-error refinement) of a
// linear state-space model from a numeric matrix file, with validation fits.
//
//   build/bin/sysid --input=../shared/data/sysid/dryer.dat --u_cols=0 --y_cols=1 \
//       --order=4 --block_rows=15 --estimation_rows=0:600 --validation_rows=600:1000 \
//       --model_out=dryer.json --summary_json=dryer_summary.json
//
// Protocol (docs/design.md, "Measured facts", SLICOT reference): the means of the estimation rows are
// removed from both parts; the model has no constant term; the validation initial state
// is fitted by least squares, for the simulation (K = 0) and the one-step predictor
// separately. Fit = 100 (1 - |y - yhat| / |y - mean(y)|) per output, averaged. Row
// ranges a:b are half-open (rows a..b-1, 0-based). --segment_length cuts the estimation
// rows into independent segments identified together (each with its own x0).
//
// Uncertainty (with --pem; docs/uncertainty.md): standard deviations of the eigenvalues
// of A and of the validation fits from the estimate's gauge-fixed Fisher covariance
// (estimation/parameter_covariance.h): keys "eigenvalues" ([{re, im, abs, re_sd, im_sd,
// abs_sd}]), "fit_simulation_sd", "fit_one_step_sd". --bootstrap_replicates=N checks
// them against a parametric bootstrap (simulate from the estimate, identify again):
// key "bootstrap" with the same standard deviations.
#include <chrono>
#include <limits>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include <gflags/gflags.h>
#include <glog/logging.h>
#include <nlohmann/json.hpp>

#include "slds/estimation/initial_state.h"
#include "slds/estimation/parameter_covariance.h"
#include "slds/estimation/prediction_error.h"
#include "slds/estimation/subspace_identification.h"
#include "experiments/common/program.h"
#include "slds/base/file_util.h"
#include "slds/models/model_io.h"
#include "slds/models/sequence_io.h"

DEFINE_string(input, "", "Numeric matrix file (whitespace or commas), one sample per row.");
DEFINE_string(u_cols, "", "0-based input columns, comma list (empty: no input).");
DEFINE_string(y_cols, "", "0-based output columns, comma list (required).");
DEFINE_int32(order, 0, "State dimension; 0 chooses it from the singular values.");
DEFINE_int32(max_order, 0, "Upper bound of the automatic order (0: (i - 1) outputs).");
DEFINE_int32(block_rows, 10, "Block rows i of the Hankel matrices, >= 2.");
DEFINE_string(weighting, "n4sid", "n4sid, moesp or cva.");
DEFINE_string(estimation_rows, "", "a:b, rows for estimation (default: all rows).");
DEFINE_string(validation_rows, "", "c:d, rows for validation (default: the estimation rows).");
DEFINE_int32(segment_length, 0, "Cut the estimation rows into independent segments of "
             "this many rows (0: one record); a remainder shorter than 2 i is dropped.");
DEFINE_bool(remove_means, true, "Remove the estimation means from inputs and outputs.");
DEFINE_bool(enforce_stability, false, "Re-estimate A to be stable if it is not.");
DEFINE_bool(pem, false, "Refine by prediction-error minimization (Ceres) after N4SID.");
DEFINE_int32(pem_iterations, 100, "Maximum Ceres iterations with --pem, >= 1.");
DEFINE_string(jacobian, "autodiff", "Jacobians of --pem: autodiff, analytic or compressed.");
DEFINE_int32(num_threads, 1, "Ceres threads of --pem.");
DEFINE_int32(timing_repeats, 1, "Identify this many times and report the fastest in "
             "identification_seconds (the subspace step alone, for comparisons).");
DEFINE_bool(uncertainty, true, "With --pem: standard deviations of the eigenvalues and fits.");
DEFINE_int32(bootstrap_replicates, 0, "With --pem: parametric bootstrap replicates checking "
             "the standard deviations (0: none).");
DEFINE_uint64(bootstrap_seed, 1, "Seed of the parametric bootstrap.");
DEFINE_string(model_out, "", "JSON model (models/model_io.h): A, B, C, D, K, b, R as nested "
              "row-major arrays.");
DEFINE_string(summary_json, "", "Summary JSON (order, fit_simulation, fit_one_step, seconds).");

namespace slds {
namespace {

struct RowRange {
  int begin = 0, end = 0;
};

RowRange ParseRowsOrExit(const std::string& flag, const std::string& text, int rows) {
  RowRange range{0, rows};
  if (text.empty()) return range;
  const size_t colon = text.find(':');
  if (colon == std::string::npos) ExitWithFlagError(flag, "expected a:b, got '" + text + "'");
  // a:b, a: (to the last row) or :b (from the first), like a Python slice.
  try {
    size_t used = 0;
    const std::string begin = text.substr(0, colon);
    const std::string end = text.substr(colon + 1);
    if (!begin.empty()) {
      range.begin = std::stoi(begin, &used);
      if (used != begin.size()) throw std::invalid_argument(text);
    }
    if (!end.empty()) {
      range.end = std::stoi(end, &used);
      if (used != end.size()) throw std::invalid_argument(text);
    }
  } catch (const std::exception&) {
    ExitWithFlagError(flag, "expected a:b, a: or :b with integers a < b, got '" + text + "'");
  }
  if (range.begin < 0 || range.end <= range.begin || range.end > rows) {
    ExitWithFlagError(flag, "rows " + text + " are not a non-empty range inside the file's " +
                                std::to_string(rows) + " rows");
  }
  // Identification and the validation fits need the block Hankel rows: 2 i frames.
  if (range.end - range.begin < 2 * FLAGS_block_rows) {
    ExitWithFlagError(flag, "rows " + text + " hold " + std::to_string(range.end - range.begin) +
                                " frames; need at least 2 * --block_rows = " +
                                std::to_string(2 * FLAGS_block_rows));
  }
  return range;
}

Eigen::MatrixXd Columns(const Eigen::MatrixXd& table, const std::vector<int>& columns,
                        const RowRange& rows) {
  Eigen::MatrixXd out(columns.size(), rows.end - rows.begin);
  for (size_t c = 0; c < columns.size(); ++c) {
    out.row(c) = table.col(columns[c]).segment(rows.begin, rows.end - rows.begin).transpose();
  }
  return out;
}

nlohmann::json FitsJson(const Eigen::VectorXd& fits) {
  return std::vector<double>(fits.data(), fits.data() + fits.size());
}

struct Fits {
  Eigen::VectorXd simulation, one_step;
};

Fits ComputeFits(const AffineStateSpace& model, const Eigen::MatrixXd& y,
                 const Eigen::MatrixXd& u) {
  InitialStateResult simulation, one_step;
  ExitIfError(EstimateInitialState(model, y, u, false, &simulation).WithContext("validation"));
  ExitIfError(EstimateInitialState(model, y, u, true, &one_step).WithContext("validation"));
  return {FitPercent(y, simulation.outputs), FitPercent(y, one_step.outputs)};
}

// Eigenvalues of A (and C A^k K, k < 3) plus the two validation fits, as one
// gauge-invariant function of the model.
InvariantFunction SysidInvariants(const AffineStateSpace& model, const Eigen::MatrixXd& y_val,
                                  const Eigen::MatrixXd& u_val) {
  InvariantFunction standard = StandardInvariants({model}, 3);
  InvariantFunction f;
  f.names = standard.names;
  f.names.push_back("fit_simulation");
  f.names.push_back("fit_one_step");
  f.evaluate = [standard, y_val, u_val](const std::vector<AffineStateSpace>& models) {
    const Eigen::VectorXd base = standard.evaluate(models);
    Eigen::VectorXd out(base.size() + 2);
    out << base, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN();
    InitialStateResult simulation, one_step;
    if (EstimateInitialState(models[0], y_val, u_val, false, &simulation).ok() &&
        EstimateInitialState(models[0], y_val, u_val, true, &one_step).ok()) {
      out(base.size()) = FitPercent(y_val, simulation.outputs).mean();
      out(base.size() + 1) = FitPercent(y_val, one_step.outputs).mean();
    }
    return out;
  };
  return f;
}

// The summary keys of the uncertainty: eigenvalues with standard deviations, fit sds.
nlohmann::json UncertaintyJson(const InvariantFunction& f, const Eigen::VectorXd& values,
                               const Eigen::VectorXd& sd, int n) {
  nlohmann::json eigenvalues = nlohmann::json::array();
  for (int i = 0; i < n; ++i) {
    eigenvalues.push_back({{"re", values(3 * i)}, {"im", values(3 * i + 1)}, {"abs", values(3 * i + 2)},
                           {"re_sd", sd(3 * i)}, {"im_sd", sd(3 * i + 1)}, {"abs_sd", sd(3 * i + 2)}});
  }
  const int last = static_cast<int>(f.names.size()) - 1;
  return {{"eigenvalues", eigenvalues}, {"fit_simulation_sd", sd(last - 1)}, {"fit_one_step_sd", sd(last)}};
}

// The flag checks in their order (the first failing one exits 2): the Jacobians of --pem and
// the subspace weighting; the outputs are declared and opened among them.
void CheckFlagsOrExit(Outputs* outputs, JacobianMethod* jacobian, SubspaceWeighting* weighting) {
  if (FLAGS_input.empty()) ExitWithFlagError("input", "required (a numeric matrix file)");
  if (FLAGS_y_cols.empty()) ExitWithFlagError("y_cols", "required (0-based output columns)");
  if (FLAGS_block_rows < 2) ExitWithFlagError("block_rows", "expected an integer >= 2");
  if (FLAGS_order < 0) ExitWithFlagError("order", "expected an integer >= 0");
  if (FLAGS_max_order < 0) ExitWithFlagError("max_order", "expected an integer >= 0");
  if (FLAGS_segment_length < 0) ExitWithFlagError("segment_length", "expected an integer >= 0");
  if (FLAGS_pem_iterations < 1) ExitWithFlagError("pem_iterations", "expected an integer >= 1");
  CheckFlagRangeOrExit("block_rows", FLAGS_block_rows, 2, 1000);
  CheckFlagRangeOrExit("order", FLAGS_order, 0, 1000);
  CheckFlagRangeOrExit("max_order", FLAGS_max_order, 0, 1000);
  CheckFlagRangeOrExit("pem_iterations", FLAGS_pem_iterations, 1, 100000);
  outputs->Declare("model_out", FLAGS_model_out);
  outputs->Declare("summary_json", FLAGS_summary_json);
  outputs->OpenOrExit();
  if (FLAGS_num_threads < 1) ExitWithFlagError("num_threads", "expected an integer >= 1");
  if (FLAGS_timing_repeats < 1) ExitWithFlagError("timing_repeats", "expected an integer >= 1");
  *jacobian = JacobianMethod::kAutodiff;
  if (!ParseJacobianMethod(FLAGS_jacobian, jacobian)) {
    ExitWithFlagError("jacobian", "expected autodiff, analytic or compressed, got '" +
                                      FLAGS_jacobian + "'");
  }
  if (FLAGS_bootstrap_replicates < 0 || FLAGS_bootstrap_replicates == 1) {
    ExitWithFlagError("bootstrap_replicates", "expected 0 or an integer >= 2");
  }
  // Each replicate identifies and refines again: 15 ms of CPU on dryer (1000 rows), about
  // 1 s on evaporator (6305 rows, 3 x 3).
  CheckFlagRangeOrExit("bootstrap_replicates", FLAGS_bootstrap_replicates, 0, 200);
  if (!ParseSubspaceWeighting(FLAGS_weighting, weighting)) {
    ExitWithFlagError("weighting", "expected n4sid, moesp or cva, got '" + FLAGS_weighting + "'");
  }
}

// The estimation and validation parts of the file, means removed, and the estimation
// segments identified together.
struct SysidData {
  bool has_input = false;
  Eigen::MatrixXd y_est, u_est, y_val, u_val;
  std::vector<Eigen::MatrixXd> ys, us;  // us empty without inputs
  int dropped = 0;                      // estimation rows in a dropped short remainder
};

SysidData ReadDataOrExit() {
  const std::vector<int> y_cols = ParseIntListOrExit("y_cols", FLAGS_y_cols);
  const std::vector<int> u_cols =
      FLAGS_u_cols.empty() ? std::vector<int>() : ParseIntListOrExit("u_cols", FLAGS_u_cols);
  Eigen::MatrixXd table;
  ExitIfError(ReadNumericMatrix(FLAGS_input, &table));
  for (const auto& [flag, list] : {std::make_pair("y_cols", &y_cols), std::make_pair("u_cols", &u_cols)}) {
    for (int c : *list) {
      if (c < 0 || c >= table.cols()) {
        ExitWithFlagError(flag, "column " + std::to_string(c) + " is outside the file's " +
                                    std::to_string(table.cols()) + " columns");
      }
    }
  }
  const RowRange estimation = ParseRowsOrExit("estimation_rows", FLAGS_estimation_rows,
                                              static_cast<int>(table.rows()));
  const RowRange validation =
      FLAGS_validation_rows.empty()
          ? estimation
          : ParseRowsOrExit("validation_rows", FLAGS_validation_rows,
                            static_cast<int>(table.rows()));
  SysidData data;
  data.has_input = !u_cols.empty();
  data.y_est = Columns(table, y_cols, estimation);
  data.u_est = Columns(table, u_cols, estimation);
  data.y_val = Columns(table, y_cols, validation);
  data.u_val = Columns(table, u_cols, validation);
  if (FLAGS_remove_means) {
    const Eigen::VectorXd y_mean = data.y_est.rowwise().mean();
    const Eigen::VectorXd u_mean = data.u_est.rowwise().mean();
    data.y_est.colwise() -= y_mean;
    data.y_val.colwise() -= y_mean;
    if (data.has_input) {
      data.u_est.colwise() -= u_mean;
      data.u_val.colwise() -= u_mean;
    }
  }
  const int T = static_cast<int>(data.y_est.cols());
  const int length = FLAGS_segment_length > 0 ? FLAGS_segment_length : T;
  for (int begin = 0; begin < T; begin += length) {
    const int count = std::min(length, T - begin);
    if (count < 2 * FLAGS_block_rows && begin > 0) {
      data.dropped += count;
      continue;
    }
    data.ys.push_back(data.y_est.middleCols(begin, count));
    if (data.has_input) data.us.push_back(data.u_est.middleCols(begin, count));
  }
  return data;
}

// The "bootstrap" summary key: the parametric bootstrap of the refined models (each
// replicate identified at their order, then refined quietly).
nlohmann::json BootstrapJsonOrExit(const SysidData& data, const SubspaceOptions& options,
                                   const PredictionErrorOptions& pem_options,
                                   const std::vector<PemSegment>& segments,
                                   const std::vector<AffineStateSpace>& models,
                                   const std::vector<Eigen::VectorXd>& x0, const InvariantFunction& f) {
  const AffineStateSpace& model = models[0];
  BootstrapOptions bootstrap_options;
  bootstrap_options.replicates = FLAGS_bootstrap_replicates;
  bootstrap_options.seed = FLAGS_bootstrap_seed;
  const IdentifyFunction identify = [&](const std::vector<PemSegment>& simulated,
                                        std::vector<AffineStateSpace>* estimate) {
    std::vector<Eigen::MatrixXd> sim_y, sim_u;
    for (const PemSegment& segment : simulated) {
      sim_y.push_back(segment.y);
      if (data.has_input) sim_u.push_back(segment.u);
    }
    // Identified at the estimate's order: an automatic order could differ per
    // replicate, and the invariants compare like with like.
    SubspaceOptions fixed_order = options;
    fixed_order.order = model.state_dim();
    SubspaceResult start;
    SLDS_RETURN_IF_ERROR(IdentifySubspace(sim_y, sim_u, fixed_order, &start));
    *estimate = {start.model};
    std::vector<Eigen::VectorXd> sim_x0;
    PredictionErrorOptions quiet = pem_options;
    quiet.log_progress = false;
    PredictionErrorSummary ignored;
    return RefinePredictionError(simulated, quiet, estimate, &sim_x0, &ignored);
  };
  BootstrapResult bootstrap;
  ExitIfError(ParametricBootstrap(segments, models, x0, f, identify, bootstrap_options, &bootstrap)
                  .WithContext("bootstrap"));
  // Standard deviations over the replicates that are not identification failures
  // (estimation/parameter_covariance.h); "all_replicates" keeps every one.
  nlohmann::json json = UncertaintyJson(f, bootstrap.mean, bootstrap.inlier_sd, model.state_dim());
  json["all_replicates"] = UncertaintyJson(f, bootstrap.mean, bootstrap.sd, model.state_dim());
  json["replicates"] = FLAGS_bootstrap_replicates - bootstrap.failed;
  json["failed"] = bootstrap.failed;
  json["outliers"] = bootstrap.outliers;
  return json;
}

// --pem: refines *model on the estimation segments, recomputes *fits and adds the
// refinement's keys (and with --uncertainty the standard deviations) to *summary.
void RefineOrExit(const SysidData& data, const SubspaceOptions& options, JacobianMethod jacobian,
                  AffineStateSpace* model, Fits* fits, nlohmann::json* summary) {
  std::vector<PemSegment> segments;
  for (size_t s = 0; s < data.ys.size(); ++s) {
    segments.push_back({data.ys[s], data.has_input ? data.us[s] : Eigen::MatrixXd(), 0});
  }
  PredictionErrorOptions pem_options;
  pem_options.estimate_b = false;
  pem_options.max_iterations = FLAGS_pem_iterations;
  pem_options.log_progress = true;
  pem_options.jacobian = jacobian;
  pem_options.num_threads = FLAGS_num_threads;
  std::vector<AffineStateSpace> models = {*model};
  std::vector<Eigen::VectorXd> x0;
  PredictionErrorSummary pem_summary;
  ExitIfError(RefinePredictionError(segments, pem_options, &models, &x0, &pem_summary)
                  .WithContext(FLAGS_input));
  LOG(INFO) << pem_summary.BriefReport();
  *model = models[0];
  *fits = ComputeFits(*model, data.y_val, data.u_val);
  (*summary)["pem_cost_initial"] = pem_summary.initial_cost;
  (*summary)["pem_cost_final"] = pem_summary.final_cost;
  (*summary)["pem_iterations"] = pem_summary.iterations;
  (*summary)["pem_termination"] = pem_summary.termination;
  if (!FLAGS_uncertainty) return;
  const InvariantFunction f = SysidInvariants(*model, data.y_val, data.u_val);
  ParameterCovarianceOptions covariance_options;
  covariance_options.estimate_b = false;
  InvariantCovariance covariance;
  ExitIfError(EstimateInvariantCovariance(segments, models, x0, f, covariance_options, &covariance)
                  .WithContext(FLAGS_input));
  summary->update(UncertaintyJson(f, covariance.values, covariance.sd, model->state_dim()));
  (*summary)["uncertainty_seconds"] = covariance.seconds;
  if (FLAGS_bootstrap_replicates > 0) {
    (*summary)["bootstrap"] = BootstrapJsonOrExit(data, options, pem_options, segments, models, x0, f);
  }
}

int Run() {
  const auto start = std::chrono::steady_clock::now();
  Outputs outputs;
  JacobianMethod jacobian = JacobianMethod::kAutodiff;
  SubspaceOptions options;
  CheckFlagsOrExit(&outputs, &jacobian, &options.weighting);
  const SysidData data = ReadDataOrExit();
  options.order = FLAGS_order;
  options.max_order = FLAGS_max_order;
  options.block_rows = FLAGS_block_rows;
  options.affine = false;
  options.enforce_stability = FLAGS_enforce_stability;
  SubspaceResult result;
  double identification_seconds = std::numeric_limits<double>::infinity();
  for (int repeat = 0; repeat < FLAGS_timing_repeats; ++repeat) {
    const auto identify_start = std::chrono::steady_clock::now();
    ExitIfError(IdentifySubspace(data.ys, data.us, options, &result).WithContext(FLAGS_input));
    identification_seconds = std::min(
        identification_seconds,
        std::chrono::duration<double>(std::chrono::steady_clock::now() - identify_start).count());
  }
  LOG(INFO) << result.summary.BriefReport();
  const Fits subspace_fits = ComputeFits(result.model, data.y_val, data.u_val);
  AffineStateSpace model = result.model;
  nlohmann::json summary;
  summary["subspace_fit_simulation"] = subspace_fits.simulation.mean();
  summary["subspace_fit_one_step"] = subspace_fits.one_step.mean();
  Fits fits = subspace_fits;
  if (FLAGS_pem) RefineOrExit(data, options, jacobian, &model, &fits, &summary);
  if (!FLAGS_model_out.empty()) {
    // The shared model format: A, B, C, D, K (and b = 0, R) as nested row-major arrays.
    ExitIfError(WriteAffineStateSpace(model, outputs.Path("model_out")));
  }
  summary["order"] = model.state_dim();
  summary["block_rows"] = result.summary.block_rows;
  summary["weighting"] = SubspaceWeightingName(options.weighting);
  summary["singular_values"] = result.summary.singular_values;
  summary["segments"] = static_cast<int>(data.ys.size());
  summary["dropped_rows"] = data.dropped;
  summary["fit_simulation"] = fits.simulation.mean();
  summary["fit_one_step"] = fits.one_step.mean();
  summary["fit_simulation_per_output"] = FitsJson(fits.simulation);
  summary["fit_one_step_per_output"] = FitsJson(fits.one_step);
  summary["spectral_radius"] = model.SpectralRadius();
  summary["predictor_spectral_radius"] = model.PredictorSpectralRadius();
  summary["pem"] = FLAGS_pem;
  summary["identification_seconds"] = identification_seconds;
  summary["seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  WriteSummaryOrExit(FLAGS_summary_json, summary);
  outputs.CommitOrExit();
  std::cout << "order " << model.state_dim() << ", validation fit: simulation "
            << fits.simulation.mean() << " %, one step " << fits.one_step.mean() << " %\n";
  return 0;
}

}  // namespace
}  // namespace slds

int main(int argc, char** argv) {
  slds::ParseFlagsOrExit("Subspace identification (N4SID, then PEM with --pem) of a numeric "
                         "matrix file; see the header of experiments/sysid.cc.",
                         &argc, &argv);
  slds::RequireFlagsOrExit({});  // its own checks name what is missing
  return slds::Run();
}
