// EvaluateGaitClip and the training residuals (gait/gait_evaluation.h).
#include "slds/gait/gait_evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <glog/logging.h>

#include "slds/base/enum_names.h"
#include "slds/base/file_util.h"
#include "slds/base/string_printf.h"
#include "slds/estimation/autoregressive.h"
#include "slds/estimation/initial_state.h"
#include "slds/gait/full_var_baseline.h"
#include "slds/gait/online_segmentation.h"
#include "slds/gait/predictive_intervals.h"
#include "slds/models/switching_predictor.h"

namespace slds {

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

constexpr EnumName<ResidualCarry> kResidualCarryNames[] = {
    {ResidualCarry::kNone, "none"},
    {ResidualCarry::kLast, "last"},
    {ResidualCarry::kWindowMean, "window_mean"},
    {ResidualCarry::kAdaptive, "adaptive"}};

bool ParseResidualCarry(const std::string& name, ResidualCarry* carry) {
  return ParseName(kResidualCarryNames, name, carry);
}

const char* ResidualCarryName(ResidualCarry carry) {
  return NameOf(kResidualCarryNames, carry, "none");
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

namespace {

// The options at the clip's rate after the checks: frame counts of the options are frames
// at 120 Hz (CMU), converted to the same times at the clip's rate.
Status EvaluationOptionsForClip(const GaitModel& model, const GaitClip& clip,
                                const GaitEvaluateOptions& raw_options, GaitEvaluateOptions* options) {
  std::string error;
  if (!raw_options.IsValid(&error)) return Status::Error("GaitEvaluateOptions: " + error);
  if (clip.sample_rate_hz != model.sample_rate_hz) {
    return Status::Error(clip.spec.amc_path +
                         StringPrintf(": %g Hz, but the model was learned at %g Hz",
                                      clip.sample_rate_hz, model.sample_rate_hz) +
                         " (resample the clip first)");
  }
  *options = raw_options;
  options->near_radius = FramesAtRate(raw_options.near_radius, clip.sample_rate_hz, 0);
  options->first_frame = FramesAtRate(raw_options.first_frame, clip.sample_rate_hz, 0);
  if (clip.angle_names != model.channels) {
    return Status::Error(clip.spec.amc_path + ": channels differ from the model's (" +
                         std::to_string(clip.angle_names.size()) + " vs " +
                         std::to_string(model.channels.size()) + ")");
  }
  return Status::Ok();
}

// The clip's segments: from the contacts detected online when the options ask for them and
// the model segments by contacts ("robust"), otherwise as the model segments training clips.
Status SegmentForEvaluation(const GaitModel& model, const GaitClip& clip, const GaitEvaluateOptions& options,
                            ClipSegmentation* segmentation) {
  if (options.online_contacts && model.segmentation == "robust") {
    std::vector<GaitEvent> events;
    std::vector<int> reported_at;
    SLDS_RETURN_IF_ERROR(DetectClipEventsOnline(clip, std::max(1, model.switch_latency), &events, &reported_at));
    return SegmentFromEvents(events, model.mode_events, clip.num_frames(), MinSegmentFrames(clip.sample_rate_hz),
                             segmentation);
  }
  return SegmentWithModel(model, clip, segmentation);
}

// The clip split at the model's subspace: what the subspace predictors predict and what
// they leave out.
struct SubspaceSplit {
  Eigen::MatrixXd y;                     // the components, d x T
  Eigen::MatrixXd floor;                 // y reconstructed, channels x T
  // What lies outside the model's subspace, carried from frame t to the predictions
  // made at t (column t of each horizon's matrix).
  std::vector<Eigen::MatrixXd> carried;
  // Inside the subspace: the models predict y_in = y - offset (offset the mean of y over the
  // last whole gait cycles, the person's posture in the components; zero when
  // subspace_offset_cycles is 0) and the offset is added back to what they predict at t.
  Eigen::MatrixXd offset;
  Eigen::MatrixXd y_in;

  // Joint angles from predicted components, per horizon.
  std::vector<Eigen::MatrixXd> Reconstruct(const GaitModel& model,
                                           const std::vector<Eigen::MatrixXd>& components) const {
    std::vector<Eigen::MatrixXd> out;
    for (size_t h = 0; h < components.size(); ++h) {
      out.push_back(model.Reconstruct(components[h] + offset) + carried[h]);
    }
    return out;
  }
};

SubspaceSplit SplitAtSubspace(const GaitModel& model, const GaitClip& clip, const GaitEvaluateOptions& options) {
  SubspaceSplit split;
  const int T = clip.num_frames();
  split.y = model.Project(clip.angles);
  split.floor = model.Reconstruct(split.y);
  split.carried = CarriedResiduals(clip.angles - split.floor, options, clip.sample_rate_hz);
  split.offset = Eigen::MatrixXd::Zero(split.y.rows(), T);
  if (options.subspace_offset_cycles > 0.0) {
    double cycle = 0.0;
    for (const SwitchingMode& mode : model.switching.modes) cycle += mode.length_mean;
    const int window = std::max(1, static_cast<int>(std::lround(options.subspace_offset_cycles * cycle)));
    if (window <= T) {
      split.offset.rightCols(T - window + 1) = CausalWindowMean(split.y, window).rightCols(T - window + 1);
    }
  }
  split.y_in = split.y - split.offset;
  return split;
}

SwitchingPredictorOptions SwitchingOptionsFor(const GaitModel& model, const GaitEvaluateOptions& options) {
  SwitchingPredictorOptions switching_options;
  switching_options.switch_latency = model.switch_latency;
  switching_options.predict_switches = options.predict_switches;
  return switching_options;
}

// "switching" (its components in *switching) and, with clock_diagnostics, the switching
// predictor under each contact schedule.
Status AddSwitchingPredictions(const GaitModel& model, const GaitClip& clip, const GaitEvaluateOptions& options,
                               const ClipSegmentation& segmentation, const SubspaceSplit& split,
                               std::vector<Eigen::MatrixXd>* switching, ClipPredictions* all) {
  const std::vector<int>& horizons = options.horizons;
  if (options.contact_clock) {
    ContactClockOptions clock = options.clock;
    clock.switch_latency = model.switch_latency;
    SLDS_RETURN_IF_ERROR(PredictAheadContactClock(model.switching, split.y_in, segmentation.switches,
                                                  segmentation.segment_modes, horizons, clock, switching)
                             .WithContext(clip.name()));
  } else {
    SLDS_RETURN_IF_ERROR(PredictAheadSwitching(model.switching, split.y_in, segmentation.switches,
                                               segmentation.segment_modes, horizons,
                                               SwitchingOptionsFor(model, options), switching)
                             .WithContext(clip.name()));
  }
  (*all)["switching"] = split.Reconstruct(model, *switching);
  if (!options.clock_diagnostics) return Status::Ok();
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
    SLDS_RETURN_IF_ERROR(PredictAheadContactClock(model.switching, split.y_in, segmentation.switches,
                                                  segmentation.segment_modes, horizons, clock, &p)
                             .WithContext(clip.name()));
    (*all)[row.name] = split.Reconstruct(model, p);
  }
  return Status::Ok();
}

// "linear", "var" and, with the model's phase template, "phase_template" (and with its
// phase blend "switching" blended, "switching_unblended" the switching predictor's).
Status AddSubspacePredictions(const GaitModel& model, const GaitClip& clip, const GaitEvaluateOptions& options,
                              const ClipSegmentation& segmentation, const SubspaceSplit& split,
                              const std::vector<Eigen::MatrixXd>& switching, ClipPredictions* all) {
  const std::vector<int>& horizons = options.horizons;
  const Eigen::MatrixXd& y_in = split.y_in;
  (*all)["linear"] = split.Reconstruct(model, PredictAheadLinear(model.linear, y_in, model.linear_x0, horizons));
  const std::vector<Eigen::MatrixXd> var = PredictAheadLinear(
      model.var, y_in, AutoregressiveInitialState(model.var, y_in, model.var_order), horizons);
  (*all)["var"] = split.Reconstruct(model, var);
  if (model.phase_template.empty()) return Status::Ok();
  // Before the clip's first known contact it has no phase and predicts as the VAR.
  std::vector<Eigen::MatrixXd> phase;
  SLDS_RETURN_IF_ERROR(PredictAheadPhaseTemplate(model.phase_template, y_in, segmentation.switches,
                                                 segmentation.segment_modes, horizons,
                                                 model.switch_latency, var, &phase)
                           .WithContext(clip.name()));
  (*all)["phase_template"] = split.Reconstruct(model, phase);
  if (!options.phase_blend || model.phase_blend.empty()) return Status::Ok();
  // The template falls back to the switching prediction (not the VAR's) before the
  // first known contact, as the blend was fitted (gait/held_out_blend.h).
  std::vector<Eigen::MatrixXd> phase_of_switching, blended;
  SLDS_RETURN_IF_ERROR(PredictAheadPhaseTemplate(model.phase_template, y_in, segmentation.switches,
                                                 segmentation.segment_modes, horizons,
                                                 model.switch_latency, switching, &phase_of_switching)
                           .WithContext(clip.name()));
  for (size_t h = 0; h < horizons.size(); ++h) {
    blended.push_back(model.phase_blend.Combine(horizons[h], switching[h], phase_of_switching[h]));
  }
  (*all)["switching_unblended"] = (*all)["switching"];
  (*all)["switching"] = split.Reconstruct(model, blended);
  return Status::Ok();
}

// The joint-angle baselines: "zero_velocity", "full_var" (with the model's), "previous_stride",
// "pca_floor" (the subspace's floor k frames ahead) and with a residual carry "pca_floor_carried".
Status AddJointAnglePredictions(const GaitModel& model, const GaitClip& clip, const GaitEvaluateOptions& options,
                                const SubspaceSplit& split, ClipPredictions* all) {
  const Eigen::MatrixXd& angles = clip.angles;
  const std::vector<int>& horizons = options.horizons;
  const int T = clip.num_frames();
  (*all)["zero_velocity"] = ZeroVelocityPredictions(angles, horizons);
  if (model.full_var.state_dim() > 0) {
    std::vector<Eigen::MatrixXd> full;
    SLDS_RETURN_IF_ERROR(PredictAheadFullVar(model.full_var, model.var_order, angles, horizons, &full)
                             .WithContext(clip.name()));
    (*all)["full_var"] = std::move(full);
  }
  const int min_period = static_cast<int>(std::lround(options.min_stride_seconds * clip.sample_rate_hz));
  const int max_period = static_cast<int>(std::lround(options.max_stride_seconds * clip.sample_rate_hz));
  (*all)["previous_stride"] = PreviousStridePredictions(angles, split.y, horizons, min_period, max_period);
  std::vector<Eigen::MatrixXd> floor_predictions, carried_floor_predictions;
  for (size_t h = 0; h < horizons.size(); ++h) {
    const int k = horizons[h];
    Eigen::MatrixXd p = Eigen::MatrixXd::Constant(angles.rows(), T, std::numeric_limits<double>::quiet_NaN());
    if (k < T) p.leftCols(T - k) = split.floor.rightCols(T - k);
    floor_predictions.push_back(p);
    carried_floor_predictions.push_back(p + split.carried[h]);
  }
  (*all)["pca_floor"] = floor_predictions;
  if (options.residual_carry != ResidualCarry::kNone) (*all)["pca_floor_carried"] = carried_floor_predictions;
  return Status::Ok();
}

}  // namespace

Status EvaluateGaitClip(const GaitModel& model, const GaitClip& clip,
                        const GaitEvaluateOptions& raw_options, PredictionErrors* errors,
                        ClipPredictions* predictions) {
  CHECK(errors != nullptr);
  GaitEvaluateOptions options;
  SLDS_RETURN_IF_ERROR(EvaluationOptionsForClip(model, clip, raw_options, &options));
  ClipSegmentation segmentation;
  SLDS_RETURN_IF_ERROR(SegmentForEvaluation(model, clip, options, &segmentation));
  const SubspaceSplit split = SplitAtSubspace(model, clip, options);
  ClipPredictions all;
  std::vector<Eigen::MatrixXd> switching;
  SLDS_RETURN_IF_ERROR(AddSwitchingPredictions(model, clip, options, segmentation, split, &switching, &all));
  SLDS_RETURN_IF_ERROR(AddSubspacePredictions(model, clip, options, segmentation, split, switching, &all));
  SLDS_RETURN_IF_ERROR(AddJointAnglePredictions(model, clip, options, split, &all));

  const std::vector<int>& horizons = options.horizons;
  const std::vector<bool> near = NearSwitchMask(clip.num_frames(), ReferenceHeelStrikes(clip), options.near_radius);
  for (const auto& [name, list] : all) {
    for (size_t h = 0; h < horizons.size(); ++h) {
      errors->Add(name, horizons[h], list[h], clip.angles, options.first_frame, near);
    }
  }
  if (options.predictive_sds) {
    // Added after the errors: "switching_sd" and "linear_sd" are not predictions.
    SLDS_RETURN_IF_ERROR(PredictiveSds(model, split.y, segmentation.switches, segmentation.segment_modes,
                                       horizons, SwitchingOptionsFor(model, options), &all)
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
