// slds_evaluate: k-step-ahead prediction errors of a gait model on clips.
//
//   build/bin/slds_evaluate --model=walk.json --inputs=data/cmu/35_04.amc \
//       --asf=data/cmu/35.asf --horizons=1,10,20,40,48,120 --summary_json=eval.json
//
// For each clip: the model's segmentation finds the contacts, the causal predictors
// filter up to frame t and predict t + k (docs/design.md, "Scoring"); errors are RMS degrees
// over the 56 non-root angles for the switching model, the linear model, the VAR
// baseline, zero velocity, the previous-stride copy and the PCA floor, overall and
// within +-near_radius frames of the reference heel strikes. --predictions_out=DIR
// writes DIR/CLIP_h<k>_<switching|linear>.csv. Sharding: --shard_index/--num_shards
// select clips i with i mod num_shards = shard_index; slds_merge combines the shard
// summaries ("errors" holds exact sums of squares).
//
// Uncertainty (docs/uncertainty.md): with --intervals each switching and linear
// prediction carries a predictive standard deviation per angle; horizons[] gains
// coverage50 / coverage95 (share of (frame, angle) truths inside the 50 % / 95 %
// intervals: for the switching model those calibrated on held-out folds at learning time
// (gait/interval_calibration.h; "switching_gaussian" the Gaussian ones beside them), for
// the linear model and older model files Gaussian), log_likelihood (mean nats per angle) and
// switching_minus_linear_ci / switching_minus_var_ci (95 % paired bootstrap over the
// clips, two-stage over subjects when there are several; degrees). --predictions_out
// then also writes CLIP_h<k>_<switching|linear>_sd.csv. --figures_out=DIR draws
// DIR/bands.png (first clip, --band_horizon, a hip and a knee channel, both models) and
// DIR/calibration.png (nominal vs empirical coverage per horizon).
#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>

#include <gflags/gflags.h>

#include "slds/base/file_util.h"
#include "slds/gait/gait_data.h"
#include "slds/gait/gait_pipeline.h"
#include "slds/gait/paired_bootstrap.h"
#include "slds/gait/predictive_intervals.h"
#include "experiments/common/program.h"
#include "experiments/common/shards.h"
#include "experiments/common/uncertainty_figures.h"

DEFINE_string(model, "", "Gait model JSON from slds_learn (required).");
DEFINE_string(inputs, "", "Comma-separated AMC or BVH clips to evaluate on.");
SLDS_DEFINE_CLIP_INPUT_FLAGS();
DEFINE_string(horizons, "1,10,20,40,48,120", "Prediction horizons in frames.");
DEFINE_int32(near_radius, 5, "Frames at 120 Hz around reference heel strikes scored separately (converted to the clip's rate).");
DEFINE_int32(first_frame, 10, "First start frame scored (filter warm-up), in frames at 120 Hz (converted to the clip's rate).");
DEFINE_bool(predict_switches, true,
            "Switching predictor assumes a contact at the mean segment length (false: only "
            "detected contacts).");
DEFINE_string(residual_carry, "adaptive",
              "What model predictions add outside their PCA subspace: none, last, window_mean or adaptive "
              "(the mean residual of the last --residual_window_seconds).");
DEFINE_double(residual_window_seconds, 1.0, "Window of --residual_carry=window_mean (seconds).");
DEFINE_double(subspace_offset_cycles, 1.0,
              "Model predictors run on the components minus their mean over this many "
              "recent mean gait cycles and add it back (0: off).");
DEFINE_string(predictions_out, "", "Folder for CLIP_h<k>_<switching|linear>.csv (optional).");
DEFINE_bool(intervals, true,
            "Predictive intervals of the switching and linear predictions: coverage, "
            "log-likelihood, _sd.csv companions.");
DEFINE_int32(bootstrap_replicates, 2000, "Paired bootstrap replicates for the *_ci keys.");
DEFINE_uint64(bootstrap_seed, 1, "Seed of the paired bootstrap.");
DEFINE_string(figures_out, "", "Folder for bands.png and calibration.png (needs --intervals).");
DEFINE_int32(band_horizon, 10, "Horizon (one of --horizons) of the band figure.");
DEFINE_string(band_channels, "lfemur.rx,ltibia.rx", "Channels of the band figure.");
DEFINE_int32(shard_index, 0, "This shard's index in [0, num_shards).");
DEFINE_int32(num_shards, 1, "Number of shards the clip list is split into.");
DEFINE_string(summary_json, "", "Summary JSON.");
DEFINE_bool(allow_unstable, false,
            "Evaluate a model whose gait cycle (or linear model) is unstable; refused otherwise.");

namespace {

// The clip's switching and linear intervals: those of the model's calibration where it
// has one (and the Gaussian ones beside them as PREDICTOR_gaussian), else Gaussian.
void AddClipIntervals(const slds::GaitModel& model, const slds::GaitClip& clip,
                      const slds::ClipPredictions& predictions, const slds::GaitEvaluateOptions& options,
                      slds::IntervalScores* scores) {
  const slds::IntervalCalibration& calibration = model.interval_calibration;
  for (const std::string name : {"switching", "linear"}) {
    const bool calibrated = !calibration.empty() && calibration.predictor == name;
    const std::vector<Eigen::MatrixXd>& mean = predictions.at(name);
    const std::vector<Eigen::MatrixXd>& sd = predictions.at(name + "_sd");
    for (size_t h = 0; h < options.horizons.size(); ++h) {
      const int k = options.horizons[h];
      scores->Add(name, k, mean[h], sd[h], clip.angles, options.first_frame,
                  calibrated ? calibration.HalfWidths(k) : std::vector<double>());
      if (calibrated) scores->Add(name + "_gaussian", k, mean[h], sd[h], clip.angles, options.first_frame);
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  slds::ParseFlagsOrExit("Scores k-step-ahead predictions of a gait model.", &argc, &argv);
  slds::RequireFlagsOrExit({});  // its own checks name what is missing
  if (FLAGS_model.empty()) slds::ExitWithFlagError("model", "required");
  if (FLAGS_num_shards < 1) slds::ExitWithFlagError("num_shards", "expected an integer >= 1");
  if (FLAGS_shard_index < 0 || FLAGS_shard_index >= FLAGS_num_shards) {
    slds::ExitWithFlagError("shard_index", "expected 0 <= shard_index < num_shards");
  }
  slds::GaitEvaluateOptions options;
  options.horizons = slds::ParseIntListOrExit("horizons", FLAGS_horizons);
  for (int k : options.horizons) slds::CheckFlagRangeOrExit("horizons", k, 1, 100000);
  options.near_radius = FLAGS_near_radius;
  options.first_frame = FLAGS_first_frame;
  options.predict_switches = FLAGS_predict_switches;
  options.predictive_sds = FLAGS_intervals;
  if (!slds::ParseResidualCarry(FLAGS_residual_carry, &options.residual_carry)) {
    slds::ExitWithFlagError("residual_carry", "expected none, last, window_mean or adaptive, got \"" +
                                                  FLAGS_residual_carry + "\"");
  }
  options.residual_window_seconds = FLAGS_residual_window_seconds;
  options.subspace_offset_cycles = FLAGS_subspace_offset_cycles;
  slds::PairedBootstrapOptions bootstrap;
  bootstrap.replicates = FLAGS_bootstrap_replicates;
  bootstrap.seed = FLAGS_bootstrap_seed;
  std::string error;
  if (!options.IsValid(&error)) {
    slds::ExitWithFlagError("horizons/near_radius/first_frame/residual_window_seconds/subspace_offset_cycles", error);
  }
  if (!bootstrap.IsValid(&error)) slds::ExitWithFlagError("bootstrap_replicates", error);
  const auto band_index = std::find(options.horizons.begin(), options.horizons.end(), FLAGS_band_horizon);
  if (!FLAGS_figures_out.empty()) {
    if (!FLAGS_intervals) slds::ExitWithFlagError("figures_out", "needs --intervals");
    if (band_index == options.horizons.end()) {
      slds::ExitWithFlagError("band_horizon", "expected one of --horizons");
    }
  }
  slds::Outputs outputs;
  outputs.DeclareFolder("predictions_out", FLAGS_predictions_out);
  outputs.DeclareFolder("figures_out", FLAGS_figures_out);
  outputs.DeclareFigures("figures_out");
  outputs.Declare("summary_json", FLAGS_summary_json);
  outputs.OpenOrExit();
  slds::GaitModel model;
  slds::ExitIfError(slds::ReadGaitModel(FLAGS_model, &model));
  slds::ExitIfError(slds::CheckGaitModelForUse(model, FLAGS_allow_unstable).WithContext(FLAGS_model));
  if (FLAGS_intervals && !model.interval_note.empty()) std::cout << "note: " << model.interval_note << std::endl;
  std::vector<slds::ClipSpec> specs;
  slds::ExitIfError(slds::ResolveClipSpecs(FLAGS_inputs, FLAGS_asf, FLAGS_data_dir, &specs, FLAGS_skeleton_map));
  if (specs.empty()) slds::ExitWithFlagError("inputs", "no clips given");
  specs = slds::SelectShard(specs, FLAGS_shard_index, FLAGS_num_shards);

  slds::PredictionErrors total;
  slds::IntervalScores interval_scores;
  slds::PredictionErrors by_clip;  // "PREDICTOR|CLIP": the bootstrap's units
  std::vector<std::string> clip_names;
  nlohmann::json clips = nlohmann::json::array();
  for (const slds::ClipSpec& spec : specs) {
    slds::GaitClip clip;
    slds::ExitIfError(slds::LoadGaitClip(spec, &clip));
    slds::PredictionErrors errors;
    slds::ClipPredictions predictions;
    const bool keep = !FLAGS_predictions_out.empty() || FLAGS_intervals;
    slds::ExitIfError(slds::EvaluateGaitClip(model, clip, options, &errors,
                                             keep ? &predictions : nullptr));
    std::vector<std::string> written = {"switching", "linear"};
    if (FLAGS_intervals) {
      written.insert(written.end(), {"switching_sd", "linear_sd"});
      AddClipIntervals(model, clip, predictions, options, &interval_scores);
    }
    if (!FLAGS_figures_out.empty() && clip_names.empty()) {
      slds::ExitIfError(slds::MakeDirectories(outputs.Path("figures_out")));
      slds::ExitIfError(slds::WriteBandFigure(
          clip, predictions, options.horizons, static_cast<int>(band_index - options.horizons.begin()),
          slds::ParseStringListOrExit("band_channels", FLAGS_band_channels), options.first_frame,
          outputs.Path("figures_out") + "/bands.png", model.interval_calibration));
    }
    if (!FLAGS_predictions_out.empty()) {
      slds::ExitIfError(slds::WritePredictionCsvs(clip, predictions, options.horizons, written,
                                                  outputs.Path("predictions_out"), options.first_frame));
    }
    by_clip.Merge(errors.Renamed([&](const std::string& p) { return p + "|" + clip.name(); }));
    clip_names.push_back(clip.name());
    std::cout << "== " << clip.name() << ": " << clip.num_frames() << " frames; RMS degrees";
    for (int k : options.horizons) {
      // "-" where the clip is too short for the horizon (no error exists).
      const auto shown = [&](const char* p) {
        const double rms = errors.Rms(p, k, false);
        std::ostringstream text;
        if (std::isnan(rms)) text << "-"; else text << rms;
        return text.str();
      };
      std::cout << "  k=" << k << " switching " << shown("switching") << " linear "
                << shown("linear");
    }
    std::cout << std::endl;
    clips.push_back({{"clip", clip.name()},
                     {"frames", clip.num_frames()},
                     {"continuity", clip.continuity.ToJson()},
                     {"horizons", slds::HorizonTable(errors, false)},
                     {"horizons_near_switches", slds::HorizonTable(errors, true)}});
    total.Merge(errors);
  }
  // A horizon that leaves no frame to score in any clip has no error (not NaN).
  for (int k : options.horizons) {
    if (std::isnan(total.Rms("switching", k, false))) {
      slds::ExitWithFlagError("horizons", "horizon " + std::to_string(k) + " with --first_frame=" +
                                              std::to_string(FLAGS_first_frame) +
                                              " leaves no frame to score in any clip");
    }
  }
  if (!FLAGS_figures_out.empty()) {
    slds::ExitIfError(slds::WriteCalibrationFigure(interval_scores, outputs.Path("figures_out") + "/calibration.png"));
  }
  nlohmann::json horizons = slds::HorizonTable(total, false);
  slds::AddIntervalColumns(interval_scores, &horizons);
  slds::ExitIfError(slds::AddComparisonIntervals(by_clip, {"linear", "var"}, bootstrap, &horizons));
  slds::WriteSummaryOrExit(FLAGS_summary_json,
                           {{"model", FLAGS_model},
                            // Horizons are frames at this rate (first_frame and the
                            // near-switch radius are frames at 120 Hz, converted).
                            {"sample_rate_hz", model.sample_rate_hz},
                            // Scored against the angles after the continuity repair.
                            {"truth", "angles after the continuity repair (mocap/angle_continuity.h)"},
                            {"horizons", horizons},
                            {"intervals", interval_scores.ToJson()},
                            // "held_out": the switching intervals use the model's
                            // calibration (gait/interval_calibration.h), "switching_gaussian"
                            // the Gaussian ones beside them; "gaussian": an older model file.
                            {"interval_kind", model.interval_calibration.empty() ? "gaussian" : "held_out"},
                            {"errors_by_clip", by_clip.ToJson()},
                            {"bootstrap", {{"replicates", bootstrap.replicates},
                                           {"seed", bootstrap.seed}}},
                            {"horizons_near_switches", slds::HorizonTable(total, true)},
                            {"clips", clips},
                            {"errors", total.ToJson()},
                            {"shard_index", FLAGS_shard_index},
                            {"program", "slds_evaluate"},
                            {"run_id", slds::RunIdFromFlags({"shard_index", "summary_json",
                                                             "predictions_out"})},
                            {"num_shards", FLAGS_num_shards}});
  outputs.CommitOrExit();
  return 0;
}
