#include "experiments/common/walker_experiment.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <sstream>

#include <glog/logging.h>

#include "slds/base/file_util.h"
#include "slds/base/gnuplot.h"
#include "slds/base/option_checks.h"
#include "slds/detection/projection_residual.h"
#include "slds/detection/switch_detector.h"
#include "slds/estimation/initial_state.h"
#include "slds/estimation/prediction_error.h"
#include "slds/estimation/subspace_identification.h"
#include "slds/estimation/switching_refinement.h"

namespace slds {
namespace {

// Residuals of one model on the whole record: per-sample one-step and simulation
// errors (2 x T) and the summary numbers.
struct ModelTrace {
  Eigen::MatrixXd one_step_outputs;
  Eigen::MatrixXd simulation_outputs;
  WalkerModelResiduals residuals;
};

// Segment boundaries [starts[s], starts[s + 1]) of a record of T frames.
std::vector<int> SegmentBounds(const std::vector<int>& switches, int T) {
  std::vector<int> bounds = {0};
  bounds.insert(bounds.end(), switches.begin(), switches.end());
  bounds.push_back(T);
  return bounds;
}

double Rms(const Eigen::MatrixXd& e) {
  return e.size() == 0 ? 0.0 : std::sqrt(e.squaredNorm() / static_cast<double>(e.size()));
}

// RMS over the columns within +-window of any switch.
double RmsNearSwitches(const Eigen::MatrixXd& e, const std::vector<int>& switches,
                       int window) {
  std::vector<bool> near(e.cols(), false);
  for (int s : switches) {
    for (int k = std::max(0, s - window); k <= std::min<int>(e.cols() - 1, s + window); ++k) {
      near[k] = true;
    }
  }
  double sum = 0.0;
  int count = 0;
  for (Eigen::Index k = 0; k < e.cols(); ++k) {
    if (!near[k]) continue;
    sum += e.col(k).squaredNorm();
    count += static_cast<int>(e.rows());
  }
  return count == 0 ? 0.0 : std::sqrt(sum / count);
}

// One-step and simulation outputs of a piecewise model: segment s of the record runs
// models[mode_of_segment[s]] from its own least-squares initial state.
Status TraceModel(const Eigen::MatrixXd& y, const std::vector<int>& segment_switches,
                  const std::vector<AffineStateSpace>& models,
                  const std::vector<int>& mode_of_segment, const std::vector<int>& true_switches,
                  int window, ModelTrace* trace) {
  const int T = static_cast<int>(y.cols());
  const std::vector<int> bounds = SegmentBounds(segment_switches, T);
  trace->one_step_outputs.resize(y.rows(), T);
  trace->simulation_outputs.resize(y.rows(), T);
  for (size_t s = 0; s + 1 < bounds.size(); ++s) {
    const Eigen::MatrixXd segment = y.middleCols(bounds[s], bounds[s + 1] - bounds[s]);
    const AffineStateSpace& model = models[mode_of_segment[s]];
    InitialStateResult one_step, simulation;
    SLDS_RETURN_IF_ERROR(EstimateInitialState(model, segment, Eigen::MatrixXd(), true,
                                              &one_step));
    SLDS_RETURN_IF_ERROR(EstimateInitialState(model, segment, Eigen::MatrixXd(), false,
                                              &simulation));
    trace->one_step_outputs.middleCols(bounds[s], segment.cols()) = one_step.outputs;
    trace->simulation_outputs.middleCols(bounds[s], segment.cols()) = simulation.outputs;
  }
  const Eigen::MatrixXd e1 = y - trace->one_step_outputs;
  const Eigen::MatrixXd es = y - trace->simulation_outputs;
  WalkerModelResiduals& r = trace->residuals;
  r.one_step_rms = Rms(e1);
  r.simulation_rms = Rms(es);
  r.one_step_rms_near_switches = RmsNearSwitches(e1, true_switches, window);
  r.simulation_rms_near_switches = RmsNearSwitches(es, true_switches, window);
  r.fit_one_step_percent = MeanFitPercent(y, trace->one_step_outputs);
  r.fit_simulation_percent = MeanFitPercent(y, trace->simulation_outputs);
  r.spectral_radius = 0.0;
  for (const AffineStateSpace& model : models) {
    r.spectral_radius = std::max(r.spectral_radius, model.SpectralRadius());
  }
  return Status::Ok();
}

SubspaceOptions MakeSubspaceOptions(const WalkerExperimentOptions& options,
                                    bool kalman_gain) {
  SubspaceOptions subspace;
  subspace.order = options.state_dim;
  subspace.block_rows = options.block_rows;
  subspace.estimate_kalman_gain = kalman_gain;
  return subspace;
}

// Identification with a Kalman gain first; on noise-free data (exactly for the
// linearized walker) the state residuals are at or near rounding level, the Riccati
// equation on them has no stabilizing solution, and then K = 0 (the exact predictor
// for exact data) is used. *kalman_gain says which.
Status IdentifyLinear(const WalkerExperimentOptions& options, const Eigen::MatrixXd& y,
                      AffineStateSpace* model, bool* kalman_gain, bool* refined) {
  SubspaceResult result;
  *kalman_gain = true;
  if (!IdentifySubspace({y}, {}, MakeSubspaceOptions(options, true), &result).ok()) {
    *kalman_gain = false;
    SLDS_RETURN_IF_ERROR(IdentifySubspace({y}, {}, MakeSubspaceOptions(options, false), &result));
  }
  std::vector<AffineStateSpace> models = {result.model};
  // Refinement needs a stable start predictor over the whole record; a subspace
  // estimate without one is kept as it is.
  *refined = options.refine &&
             result.model.PredictorSpectralRadius() < options.linear_spectral_radius_guard;
  if (*refined) {
    std::vector<PemSegment> segments(1);
    segments[0].y = y;
    std::vector<Eigen::VectorXd> x0 = result.initial_states;
    PredictionErrorOptions pem;
    pem.hold_K_zero = !*kalman_gain;
    pem.max_predictor_spectral_radius = options.linear_spectral_radius_guard;
    PredictionErrorSummary pem_summary;
    Status status = RefinePredictionError(segments, pem, &models, &x0, &pem_summary);
    if (!status.ok()) return Status::Error("linear model refinement: " + status.message());
  }
  *model = models[0];
  return Status::Ok();
}

Status IdentifySwitching(const WalkerExperimentOptions& options, const Eigen::MatrixXd& y,
                         const std::vector<int>& switches, SwitchingSystem* system,
                         std::vector<int>* refined_switches, bool* kalman_gain,
                         bool* refined) {
  std::vector<SwitchedRecord> records = {{y, switches, 0}};
  *kalman_gain = true;
  if (!InitializeSwitchingSystem(records, 2, MakeSubspaceOptions(options, true), system)
           .ok()) {
    *kalman_gain = false;
    SLDS_RETURN_IF_ERROR(
        InitializeSwitchingSystem(records, 2, MakeSubspaceOptions(options, false), system));
  }
  *refined_switches = switches;
  *refined = options.refine;
  for (const SwitchingMode& mode : system->modes) {
    if (mode.model.PredictorSpectralRadius() >= options.mode_spectral_radius_guard) {
      *refined = false;
    }
  }
  if (*refined) {
    SwitchingRefinementOptions refinement;
    refinement.pem.hold_K_zero = !*kalman_gain;
    // The stance leg is an inverted pendulum: A has the eigenvalue exp(Ts) > 1, so the
    // noise-free predictor is unstable; over one step (about 39 samples) that growth
    // (exp(3.9) ~ 50) is well conditioned, so the guard is relaxed for the modes.
    refinement.pem.max_predictor_spectral_radius = options.mode_spectral_radius_guard;
    refinement.refine_switch_times = options.refine_switch_times;
    SwitchingRefinementSummary refinement_summary;
    Status status = RefineSwitchingSystem(records, refinement, system, &refinement_summary);
    if (!status.ok()) return Status::Error("switching model refinement: " + status.message());
    *refined_switches = refinement_summary.switches[0];
  }
  return Status::Ok();
}

WalkerDetectionScore ScoreDetection(const std::vector<int>& detected,
                                    const std::vector<int>& truth) {
  WalkerDetectionScore score;
  score.detected = detected;
  SwitchScoreOptions options;
  // Constant tolerances: an invalid option here would be a programmer error.
  options.tolerance = 0;
  CHECK(ScoreSwitches(detected, truth, options, &score.exact).ok());
  options.tolerance = 1;
  CHECK(ScoreSwitches(detected, truth, options, &score.within_1).ok());
  return score;
}

nlohmann::json ScoreJson(const SwitchScore& score) {
  return {{"f1", score.f1},
          {"precision", score.precision},
          {"recall", score.recall},
          {"true_positives", score.true_positives},
          {"false_positives", score.false_positives},
          {"false_negatives", score.false_negatives},
          {"offset_mean", score.offset_mean}};
}

nlohmann::json DetectionJson(const WalkerDetectionScore& score) {
  return {{"detected", score.detected},
          {"tolerance_0", ScoreJson(score.exact)},
          {"tolerance_1", ScoreJson(score.within_1)}};
}

nlohmann::json ResidualsJson(const WalkerModelResiduals& r) {
  return {{"one_step_rms", r.one_step_rms},
          {"simulation_rms", r.simulation_rms},
          {"one_step_rms_near_switches", r.one_step_rms_near_switches},
          {"simulation_rms_near_switches", r.simulation_rms_near_switches},
          {"fit_one_step_percent", r.fit_one_step_percent},
          {"fit_simulation_percent", r.fit_simulation_percent},
          {"spectral_radius", r.spectral_radius},
          {"kalman_gain", r.kalman_gain},
          {"refined", r.refined}};
}

// Residual norms for a log-scale plot: rounding-level values are floored so that
// gnuplot draws them.
Eigen::VectorXd ColumnNorms(const Eigen::MatrixXd& e) {
  Eigen::VectorXd norms = e.colwise().norm().transpose();
  return norms.cwiseMax(1e-16);
}

std::string SwitchArrows(const std::vector<double>& positions) {
  std::ostringstream script;
  for (double x : positions) {
    script << "set arrow from " << x << ", graph 0 to " << x
           << ", graph 1 nohead dashtype 2 linecolor rgb 'gray50'\n";
  }
  return script.str();
}

Status PlotFigure1(const PassiveWalkerData& data, const ModelTrace& linear,
                   const ModelTrace& switching, const std::string& png_path) {
  const Eigen::MatrixXd& y = data.sequence.samples;
  std::vector<double> switch_times;
  for (int s : data.switches) switch_times.push_back(data.times[s]);
  std::ostringstream script;
  script << GnuplotDataBlock(
      "d", {data.times, y.row(0).transpose(), linear.simulation_outputs.row(0).transpose(),
            switching.simulation_outputs.row(0).transpose(), y.row(1).transpose(),
            linear.simulation_outputs.row(1).transpose(),
            switching.simulation_outputs.row(1).transpose(),
            ColumnNorms(y - linear.one_step_outputs),
            ColumnNorms(y - switching.one_step_outputs),
            ColumnNorms(y - linear.simulation_outputs),
            ColumnNorms(y - switching.simulation_outputs)});
  script << "set multiplot layout 3,1\nset grid\nset key outside right top vertical\n"
         << "set lmargin 10\nset rmargin 28\n" << SwitchArrows(switch_times)
         << "set title '(a) leg angles: data and simulated models (left leg; right leg offset "
            "by -0.6 rad)'\n"
         << "set ylabel 'angle (rad)'\n"
         << "plot $d using 1:2 with lines linewidth 2 linecolor rgb 'black' title 'data', "
            "$d using 1:3 with lines dashtype 2 linewidth 2 linecolor rgb 'red' title "
            "'linear model', "
            "$d using 1:4 with lines linewidth 1 linecolor rgb 'blue' title 'switching model', "
            "$d using 1:($5-0.6) with lines linewidth 2 linecolor rgb 'black' notitle, "
            "$d using 1:($6-0.6) with lines dashtype 2 linewidth 2 linecolor rgb 'red' "
            "notitle, "
            "$d using 1:($7-0.6) with lines linewidth 1 linecolor rgb 'blue' notitle\n"
         << "set logscale y\nset format y '1e%L'\n"
         << "set title '(b) one-step prediction residual |y - yhat[k|k-1]|'\n"
         << "set ylabel 'residual norm (rad)'\n"
         << "plot $d using 1:8 with lines dashtype 2 linewidth 2 linecolor rgb 'red' title "
            "'linear', $d using 1:9 with lines linewidth 1 linecolor rgb 'blue' title "
            "'switching'\n"
         << "set title '(c) simulation residual |y - yhat| (open loop)'\n"
         << "set xlabel 'time (units of sqrt(l/g)); dashed gray: switches'\n"
         << "plot $d using 1:10 with lines dashtype 2 linewidth 2 linecolor rgb 'red' title "
            "'linear', $d using 1:11 with lines linewidth 1 linecolor rgb 'blue' title "
            "'switching'\n"
         << "unset multiplot\n";
  PlotOptions plot;
  plot.width = 1100;
  plot.height = 900;
  return RenderGnuplotPng(script.str(), png_path, plot);
}

Status PlotFigure2(const ProjectionResidual& residual, const std::vector<int>& switches,
                   int block_rows, const std::string& png_path) {
  const int columns = static_cast<int>(residual.column_norms.size());
  Eigen::VectorXd t(columns);
  for (int c = 0; c < columns; ++c) t[c] = c;
  std::vector<double> positions(switches.begin(), switches.end());
  std::ostringstream script;
  script << GnuplotDataBlock("r", {t, residual.column_norms});
  script << "set grid\nset key top right\n" << SwitchArrows(positions)
         << "set title " << GnuplotQuote("Switch detection residual |E_hat(:, t)|, i = " +
                                         std::to_string(block_rows) +
                                         "; dashed: true switches tau (exact switching data peak at t = tau - i)")
         << "\nset xlabel 'column t of E_hat (= sample index of the first row of Y_p)'\n"
         << "set ylabel 'residual norm (rad)'\nset xrange [0:" << columns << "]\n"
         << "plot $r using 1:2 with impulses linewidth 2 linecolor rgb 'black' title "
            "'|E_hat(:, t)|', NaN with lines dashtype 2 linecolor rgb 'gray50' title "
            "'true switch'\n";
  PlotOptions plot;
  plot.width = 1100;
  plot.height = 450;
  return RenderGnuplotPng(script.str(), png_path, plot);
}

std::string Fixed(double value, int digits) {
  std::ostringstream text;
  text << std::setprecision(digits) << value;
  return text.str();
}

}  // namespace

bool WalkerExperimentOptions::IsValid(std::string* error) const {
  if (!walker.IsValid(error)) return false;
  if (walker.steps < 3) {
    return InvalidOption(error, "steps must be >= 3 (each mode needs segments), got " +
                                    std::to_string(walker.steps));
  }
  if (state_dim < 1) {
    return InvalidOption(error, "state_dim must be >= 1, got " + std::to_string(state_dim));
  }
  if (block_rows < 0) {
    return InvalidOption(error, "block_rows must be >= 0, got " + std::to_string(block_rows));
  }
  if (detection_block_rows < 1) {
    return InvalidOption(
        error, "detection_block_rows must be >= 1, got " + std::to_string(detection_block_rows));
  }
  if (near_switch_window < 0) {
    return InvalidOption(
        error, "near_switch_window must be >= 0, got " + std::to_string(near_switch_window));
  }
  return true;
}

std::string WalkerExperimentSummary::BriefReport() const {
  std::ostringstream text;
  text << "walker " << frames << " frames, " << switches.size()
       << " switches; one-step RMS linear " << Fixed(linear.one_step_rms, 4)
       << " switching " << Fixed(switching.one_step_rms, 4) << " (ratio "
       << Fixed(one_step_ratio, 4) << "); simulation fit linear "
       << Fixed(linear.fit_simulation_percent, 4) << "% switching "
       << Fixed(switching.fit_simulation_percent, 4) << "%; residual peaks at -i: "
       << peaks_at_minus_i << "/" << peak_offsets.size() << "; paper detector F1 "
       << Fixed(paper.exact.f1, 3) << " (+-1: " << Fixed(paper.within_1.f1, 3)
       << "), robust F1 " << Fixed(robust.exact.f1, 3) << " (+-1: "
       << Fixed(robust.within_1.f1, 3) << "); " << Fixed(seconds, 3) << " s";
  return text.str();
}

Status RunWalkerExperiment(const WalkerExperimentOptions& options,
                           const std::string& output_dir, WalkerExperimentSummary* summary,
                           nlohmann::json* json) {
  CHECK(summary != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  const auto start = std::chrono::steady_clock::now();
  WalkerExperimentSummary result;

  PassiveWalkerData data;
  PassiveWalkerSummary walk;
  SLDS_RETURN_IF_ERROR(options.linearized
                           ? SimulateLinearizedWalker(options.walker, &data, &walk)
                           : SimulatePassiveWalker(options.walker, &data, &walk));
  const Eigen::MatrixXd& y = data.sequence.samples;
  const int T = static_cast<int>(y.cols());
  result.frames = T;
  result.switches = data.switches;

  // Figure 2 first: the detection residual and the detectors.
  const int i = options.detection_block_rows;
  result.detection_block_rows = i;
  ProjectionResidualOptions residual_options;
  residual_options.block_rows = i;
  ProjectionResidual residual;
  SLDS_RETURN_IF_ERROR(ComputeProjectionResidual(y, residual_options, &residual));
  const int columns = static_cast<int>(residual.column_norms.size());
  for (int tau : data.switches) {
    const int lo = std::max(0, tau - 2 * i);
    const int hi = std::min(columns - 1, tau);
    if (lo > hi) continue;
    Eigen::Index best = 0;
    residual.column_norms.segment(lo, hi - lo + 1).maxCoeff(&best);
    const int column = lo + static_cast<int>(best);
    result.peak_columns.push_back(column);
    result.peak_offsets.push_back(column - tau);
    if (column - tau == -i) ++result.peaks_at_minus_i;
  }
  SwitchDetectorOptions detector;
  detector.residual.block_rows = i;
  SwitchDetection detection;
  detector.method = DetectionMethod::kPaper;
  SLDS_RETURN_IF_ERROR(DetectSwitches(data.sequence, detector, &detection));
  result.paper = ScoreDetection(detection.switches, data.switches);
  detector.method = DetectionMethod::kRobust;
  SLDS_RETURN_IF_ERROR(DetectSwitches(data.sequence, detector, &detection));
  result.robust = ScoreDetection(detection.switches, data.switches);

  // Figure 1: the two models.
  AffineStateSpace linear;
  bool linear_gain = false, switching_gain = false;
  bool linear_refined = false, switching_refined = false;
  SLDS_RETURN_IF_ERROR(IdentifyLinear(options, y, &linear, &linear_gain, &linear_refined));
  const std::vector<int>& segmentation =
      options.detected_switches ? result.robust.detected : data.switches;
  if (segmentation.size() < 2) {
    return Status::Error("the switching model needs >= 2 switches, the " +
                         std::string(options.detected_switches ? "detector" : "walk") +
                         " gave " + std::to_string(segmentation.size()));
  }
  SwitchingSystem system;
  SLDS_RETURN_IF_ERROR(
      IdentifySwitching(options, y, segmentation, &system, &result.model_switches,
                        &switching_gain, &switching_refined));

  ModelTrace linear_trace, switching_trace;
  SLDS_RETURN_IF_ERROR(TraceModel(y, {}, {linear}, {0}, data.switches,
                                  options.near_switch_window, &linear_trace));
  std::vector<AffineStateSpace> modes;
  for (const SwitchingMode& mode : system.modes) modes.push_back(mode.model);
  std::vector<int> mode_of_segment;
  for (size_t s = 0; s <= result.model_switches.size(); ++s) {
    mode_of_segment.push_back(static_cast<int>(s % 2));
  }
  SLDS_RETURN_IF_ERROR(TraceModel(y, result.model_switches, modes, mode_of_segment,
                                  data.switches, options.near_switch_window,
                                  &switching_trace));
  result.linear = linear_trace.residuals;
  result.switching = switching_trace.residuals;
  result.linear.kalman_gain = linear_gain;
  result.switching.kalman_gain = switching_gain;
  result.linear.refined = linear_refined;
  result.switching.refined = switching_refined;
  result.one_step_ratio = result.linear.one_step_rms / result.switching.one_step_rms;
  result.simulation_ratio = result.linear.simulation_rms / result.switching.simulation_rms;

  SLDS_RETURN_IF_ERROR(MakeDirectories(output_dir));
  result.figure1_png = output_dir + "/walker_figure1.png";
  result.figure2_png = output_dir + "/walker_figure2.png";
  result.summary_json = output_dir + "/walker_experiment.json";
  result.markdown_path = output_dir + "/walker_experiment.md";
  SLDS_RETURN_IF_ERROR(PlotFigure1(data, linear_trace, switching_trace, result.figure1_png));
  SLDS_RETURN_IF_ERROR(PlotFigure2(residual, data.switches, i, result.figure2_png));
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  nlohmann::json out = {
      {"frames", result.frames},
      {"switches", result.switches},
      {"model_switches", result.model_switches},
      {"linearized", options.linearized},
      {"slope", options.walker.slope},
      {"steps", options.walker.steps},
      {"dt", options.walker.sample_step},
      {"seed", options.walker.seed},
      {"state_dim", options.state_dim},
      {"refine", options.refine},
      {"refine_switch_times", options.refine_switch_times},
      {"segmentation", options.detected_switches ? "detected" : "true"},
      {"near_switch_window", options.near_switch_window},
      {"linear", ResidualsJson(result.linear)},
      {"switching", ResidualsJson(result.switching)},
      {"one_step_ratio", result.one_step_ratio},
      {"simulation_ratio", result.simulation_ratio},
      {"detection",
       {{"block_rows", i},
        {"peak_columns", result.peak_columns},
        {"peak_offsets", result.peak_offsets},
        {"peaks_at_minus_i", result.peaks_at_minus_i},
        {"paper", DetectionJson(result.paper)},
        {"robust", DetectionJson(result.robust)}}},
      {"figures", {{"figure1", "walker_figure1.png"}, {"figure2", "walker_figure2.png"}}},
      {"markdown", "walker_experiment.md"},
      {"seconds", result.seconds}};
  if (std::isfinite(options.walker.snr_db)) out["snr_db"] = options.walker.snr_db;  // no noise: left out
  SLDS_RETURN_IF_ERROR(WriteFileAtomically(result.summary_json, out.dump(2) + "\n"));
  SLDS_RETURN_IF_ERROR(
      WriteFileAtomically(result.markdown_path, WalkerExperimentMarkdown(options, result)));
  *summary = result;
  if (json != nullptr) *json = out;
  return Status::Ok();
}

std::string WalkerExperimentMarkdown(const WalkerExperimentOptions& options,
                                     const WalkerExperimentSummary& s) {
  std::ostringstream md;
  md << "## Passive walker: linear versus switching model (paper Figures 1 and 2)\n\n"
     << "The " << (options.linearized ? "linearized" : "nonlinear")
     << " passive walker (Garcia et al. 1998) on slope " << options.walker.slope << ", "
     << options.walker.steps << " steps, " << s.frames << " samples every "
     << options.walker.sample_step << " sqrt(l/g), " << s.switches.size()
     << " heel strikes; outputs are the two leg angles"
     << (std::isfinite(options.walker.snr_db)
             ? " with noise at " + Fixed(options.walker.snr_db, 4) + " dB SNR"
             : std::string(" without noise"))
     << ". Both models have state dimension " << options.state_dim
     << " (subspace identification" << (options.refine ? " + prediction-error refinement" : "")
     << "); the switching model has two modes cut at the "
     << (options.detected_switches ? "detected" : "true")
     << " switches, each segment from its own initial state.\n\n"
     << "![Figure 1](walker_figure1.png)\n\n"
     << "| model | one-step RMS (rad) | near switches (+-" << options.near_switch_window
     << ") | simulation RMS (rad) | simulation fit | one-step fit |\n"
     << "|---|---|---|---|---|---|\n";
  const auto row = [&md](const char* name, const WalkerModelResiduals& r) {
    md << "| " << name << " | " << Fixed(r.one_step_rms, 3) << " | "
       << Fixed(r.one_step_rms_near_switches, 3) << " | " << Fixed(r.simulation_rms, 3)
       << " | " << Fixed(r.fit_simulation_percent, 4) << " % | "
       << Fixed(r.fit_one_step_percent, 4) << " % |\n";
  };
  row("linear", s.linear);
  row("switching", s.switching);
  md << "\nThe switching model's one-step residual is " << Fixed(s.one_step_ratio, 3)
     << " times smaller than the linear model's, its simulation residual "
     << Fixed(s.simulation_ratio, 3) << " times smaller.";
  for (const auto& [name, r] : {std::make_pair("linear", s.linear),
                                std::make_pair("switching", s.switching)}) {
    if (!r.kalman_gain) {
      md << " The " << name
         << " model got no Kalman gain from its noise-free residuals (the Riccati "
            "equation had no stabilizing solution), so it has K = 0 and its one-step "
            "prediction is its simulation.";
    }
  }
  md << "\n\n"
     << "![Figure 2](walker_figure2.png)\n\n"
     << "Detection residual |E_hat(:, t)| with i = " << s.detection_block_rows
     << " block rows: the largest column near each switch lies at offsets [";
  for (size_t k = 0; k < s.peak_offsets.size(); ++k) {
    md << (k ? ", " : "") << s.peak_offsets[k];
  }
  md << "] samples from it, " << s.peaks_at_minus_i << " of " << s.peak_offsets.size()
     << " exactly -i (the paper: exactly i steps before the switch). The paper's detector "
        "(median + 3 MAD threshold) scores F1 "
     << Fixed(s.paper.exact.f1, 3) << " at tolerance 0 and " << Fixed(s.paper.within_1.f1, 3)
     << " at +-1 sample; the robust detector " << Fixed(s.robust.exact.f1, 3) << " and "
     << Fixed(s.robust.within_1.f1, 3) << ".\n";
  return md.str();
}

}  // namespace slds
