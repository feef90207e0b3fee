#include "slds/detection/gait_events.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <glog/logging.h>

#include "slds/base/enum_names.h"
#include "slds/base/numerics.h"
#include "slds/base/option_checks.h"

#include "slds/detection/peaks.h"

namespace slds {
namespace {

constexpr int kLeft = 0;
constexpr int kRight = 1;

// Extrema (maxima of sign * x) at least spacing apart, away from the clip edges where
// a monotone signal would fake one, and prominent: sign * (x(s) - x) reaches
// min_prominence of the signal's range somewhere in the window (standing still, or
// the wiggles of a stop, are not a stride's extremum).
std::vector<int> Extrema(const Eigen::VectorXd& x, double sign, int half_width,
                         int edge, double min_prominence, double min_swing) {
  const Eigen::VectorXd signed_x = sign * x;
  std::vector<int> result;
  const int T = static_cast<int>(x.size());
  const double range = T > 0 ? x.maxCoeff() - x.minCoeff() : 0.0;
  for (int s : WindowMaxima(signed_x, half_width)) {
    if (s < edge || s >= T - edge) continue;
    const int a = std::max(0, s - half_width);
    const int b = std::min(T - 1, s + half_width);
    const double prominence = signed_x(s) - signed_x.segment(a, b - a + 1).minCoeff();
    if (prominence < std::max(min_prominence * range, min_swing)) continue;
    result.push_back(s);
  }
  return result;
}

struct CueAnalysis {
  double stride = 0.0;
  double step = 0.0;
  std::array<std::array<std::vector<int>, kNumGaitCues>, 2> cue_frames;
  std::array<Eigen::VectorXd, 2> hip, knee;  // smoothed
};

Status AnalyzeCues(const Eigen::Ref<const Eigen::MatrixXd>& angles, double sample_rate_hz,
                   const GaitEventOptions& options, CueAnalysis* analysis) {
  if (angles.rows() != 4) {
    return Status::Error("gait events: expected 4 angle channels (left hip, right hip, "
                         "left knee, right knee), got " +
                         std::to_string(angles.rows()));
  }
  if (!(sample_rate_hz > 0.0)) {
    return Status::Error("gait events: sample rate must be positive");
  }
  const int T = static_cast<int>(angles.cols());
  const int min_lag = std::max(2, static_cast<int>(options.min_stride_seconds * sample_rate_hz));
  const int max_lag = static_cast<int>(options.max_stride_seconds * sample_rate_hz);
  const int min_frames = static_cast<int>(1.5 * min_lag) + options.smoothing_width;
  if (T < min_frames) {
    return Status::Error("gait events: series has " + std::to_string(T) +
                         " frames; at least " + std::to_string(min_frames) +
                         " (1.5 strides of " + std::to_string(options.min_stride_seconds) +
                         " s) are needed");
  }
  for (int t = 0; t < T; ++t) {
    for (int c = 0; c < 4; ++c) {
      if (!std::isfinite(angles(c, t))) {
        return Status::Error("gait events: angle channel " + std::to_string(c) +
                             " at frame " + std::to_string(t) + " is not a finite number");
      }
    }
  }
  std::array<Eigen::VectorXd, 2>& hip = analysis->hip;
  std::array<Eigen::VectorXd, 2> shank;
  for (int side = 0; side < 2; ++side) {
    hip[side] = MovingAverage(angles.row(side).transpose(), options.smoothing_width);
    analysis->knee[side] =
        MovingAverage(angles.row(2 + side).transpose(), options.smoothing_width);
    shank[side] = hip[side] + analysis->knee[side];
  }
  const Eigen::VectorXd difference = hip[kLeft] - hip[kRight];
  const double stride = EstimatePeriod(difference, min_lag, std::min(max_lag, (3 * T) / 4));
  if (!(stride > 0.0)) {
    return Status::Error("gait events: no periodic gait found (the autocorrelation of the "
                         "hip angle difference has no peak between " +
                         std::to_string(options.min_stride_seconds) + " and " +
                         std::to_string(options.max_stride_seconds) + " s)");
  }
  analysis->stride = stride;
  analysis->step = 0.5 * stride;
  const int half_width =
      std::max(1, static_cast<int>(std::lround(0.5 * options.min_extremum_spacing * stride)));
  // Near the edges the moving average is one-sided and a monotone stretch ends in a
  // fake extremum: only extrema at least the smoothing width inside count.
  const int edge = std::max(2, options.smoothing_width / 2 + 1);
  for (int side = 0; side < 2; ++side) {
    const int other = 1 - side;
    const double p = options.min_prominence;
    const double w = options.min_swing_degrees;
    analysis->cue_frames[side][kCueHipFlexion] =
        Extrema(hip[side], -1.0, half_width, edge, p, w);
    analysis->cue_frames[side][kCueShankForward] =
        Extrema(shank[side], -1.0, half_width, edge, p, w);
    analysis->cue_frames[side][kCueContralateralHip] =
        Extrema(hip[other], 1.0, half_width, edge, p, w);
    analysis->cue_frames[side][kCueToeOffHip] =
        Extrema(hip[side], 1.0, half_width, edge, p, w);
  }
  return Status::Ok();
}

double LagFrames(const CueCalibration& calibration, LagUnit unit, double step) {
  return unit == LagUnit::kFrames ? calibration.lag : calibration.lag * step;
}

}  // namespace

constexpr EnumName<EventKind> kEventKindNames[] = {{EventKind::kHeelStrike, "heel_strike"},
                                                   {EventKind::kToeOff, "toe_off"},
                                                   {EventKind::kSwitch, "switch"}};
constexpr EnumName<EventSide> kEventSideNames[] = {
    {EventSide::kLeft, "left"}, {EventSide::kRight, "right"}, {EventSide::kUnknown, "unknown"}};
constexpr EnumName<Gait> kGaitNames[] = {{Gait::kWalk, "walk"}, {Gait::kRun, "run"}};
constexpr EnumName<int> kGaitCueNames[] = {{kCueHipFlexion, "hip_flexion_min"},
                                           {kCueShankForward, "shank_forward_min"},
                                           {kCueContralateralHip, "contralateral_hip_max"},
                                           {kCueToeOffHip, "hip_extension_max"}};
constexpr EnumName<int> kGaitFeatureNames[] = {{kFeatureSupportPhase, "support_phase"},
                                               {kFeatureStanceKneeFlexion, "stance_knee_flexion"},
                                               {kFeatureKneeRange, "knee_range"},
                                               {kFeatureHipRange, "hip_range"},
                                               {kFeatureStepSeconds, "step_seconds"}};

const char* EventKindName(EventKind kind) { return NameOf(kEventKindNames, kind, "switch"); }
const char* EventSideName(EventSide side) { return NameOf(kEventSideNames, side); }
const char* GaitName(Gait gait) { return NameOf(kGaitNames, gait, "run"); }
const char* GaitCueName(int cue) { return NameOf(kGaitCueNames, cue); }

GaitEventOptions::GaitEventOptions() {
  // Learned by LearnGaitCalibration (frames) on all 19 shared CMU clips; the procedure
  // (cues, lag unit, selection rule) was chosen leave-one-subject-out, see
  // docs/detection.md and build/bin/detection_evaluation.
  auto set = [this](Gait gait, int cue, double lag, double spread, bool use) {
    calibration[static_cast<int>(gait)][cue] = {lag, spread, use};
  };
  set(Gait::kWalk, kCueHipFlexion, 10.0, 4.45, false);
  set(Gait::kWalk, kCueShankForward, 0.0, 0.5, true);
  set(Gait::kWalk, kCueContralateralHip, -9.0, 1.48, false);
  set(Gait::kWalk, kCueToeOffHip, 11.0, 1.48, true);
  set(Gait::kRun, kCueHipFlexion, 13.0, 1.48, true);
  set(Gait::kRun, kCueShankForward, -1.0, 1.48, true);
  set(Gait::kRun, kCueContralateralHip, 5.0, 1.48, true);
  set(Gait::kRun, kCueToeOffHip, 9.0, 1.48, true);
  // LearnGaitDecision on all 25 clips (shared and cmu_more); leave-one-subject-out every
  // fold chose the same feature with a threshold of 0.020-0.023 (docs/detection.md).
  decision.feature = kFeatureSupportPhase;
  decision.threshold = 0.0200;
  decision.direction = -1.0;
  decision.scale = 0.0241;
  decision.fallback_step_seconds = 0.453;
}

GaitEventOptions GaitEventOptions::AtRate(double sample_rate_hz) const {
  GaitEventOptions result = *this;
  if (sample_rate_hz == calibration_rate_hz || !(sample_rate_hz > 0.0)) return result;
  const double f = sample_rate_hz / calibration_rate_hz;
  const int width = static_cast<int>(std::lround(0.5 * (f * smoothing_width - 1.0)));
  result.smoothing_width = 2 * std::max(0, width) + 1;
  if (lag_unit == LagUnit::kFrames) {
    for (auto& gait : result.calibration) {
      for (CueCalibration& cue : gait) {
        cue.lag *= f;
        cue.spread *= f;
      }
    }
  }
  result.calibration_rate_hz = sample_rate_hz;
  return result;
}

const char* GaitFeatureName(int feature) { return NameOf(kGaitFeatureNames, feature); }

std::string GaitFeatures::BriefReport() const {
  std::ostringstream out;
  for (int f = 0; f < kNumGaitFeatures; ++f) {
    out << (f ? ", " : "") << GaitFeatureName(f) << " " << values[f];
  }
  return out.str();
}

bool GaitDecision::IsValid(std::string* error) const {
  if (feature < 0 || feature >= kNumGaitFeatures) {
    return InvalidOption(error, "decision feature must be one of the " +
                                    std::to_string(kNumGaitFeatures) + " gait features");
  }
  if (!std::isfinite(threshold) || !(direction == 1.0 || direction == -1.0) ||
      !(scale > 0.0) || !(fallback_step_seconds > 0.0)) {
    return InvalidOption(error,
                         "decision needs a finite threshold, direction +-1, positive scale and "
                         "fallback step time");
  }
  return true;
}

Gait DecideGait(const GaitFeatures& features, const GaitDecision& decision, double* margin) {
  const double value = features.values[decision.feature];
  if (std::isfinite(value)) {
    const double m = decision.direction * (value - decision.threshold) / decision.scale;
    if (margin != nullptr) *margin = m;
    return m > 0.0 ? Gait::kRun : Gait::kWalk;
  }
  if (margin != nullptr) *margin = std::numeric_limits<double>::quiet_NaN();
  const double step = features.values[kFeatureStepSeconds];
  return std::isfinite(step) && step < decision.fallback_step_seconds ? Gait::kRun
                                                                       : Gait::kWalk;
}

GaitFeatures ComputeGaitFeatures(
    const std::array<Eigen::VectorXd, 2>& hip, const std::array<Eigen::VectorXd, 2>& knee,
    const std::array<std::array<std::vector<int>, kNumGaitCues>, 2>& cue_frames,
    double stride_frames, double sample_rate_hz) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  GaitFeatures features;
  features.values.fill(nan);
  if (!(stride_frames > 0.0)) return features;
  const int T = static_cast<int>(hip[0].size());
  features.values[kFeatureStepSeconds] = 0.5 * stride_frames / sample_rate_hz;
  std::vector<double> phases, yields;
  const int stance = std::max(1, static_cast<int>(std::lround(0.25 * stride_frames)));
  for (int side = 0; side < 2; ++side) {
    for (int f : cue_frames[side][kCueShankForward]) {
      // The other hip's peak extension nearest this heel strike (within half a stride).
      double best = 1e18;
      for (int g : cue_frames[side][kCueContralateralHip]) {
        if (std::abs(g - f) < std::abs(best)) best = g - f;
      }
      if (std::abs(best) < 0.5 * stride_frames) phases.push_back(best / stride_frames);
      if (f >= 0 && f + stance < T) {
        yields.push_back(knee[side].segment(f, stance + 1).maxCoeff() - knee[side](f));
      }
    }
  }
  features.support_pairs = static_cast<int>(phases.size());
  if (!phases.empty()) features.values[kFeatureSupportPhase] = Median(phases);
  if (!yields.empty()) features.values[kFeatureStanceKneeFlexion] = Median(yields);
  if (T > 0) {
    double knee_range = 0.0, hip_range = 0.0;
    for (int side = 0; side < 2; ++side) {
      knee_range += 0.5 * (knee[side].maxCoeff() - knee[side].minCoeff());
      hip_range += 0.5 * (hip[side].maxCoeff() - hip[side].minCoeff());
    }
    features.values[kFeatureKneeRange] = knee_range;
    features.values[kFeatureHipRange] = hip_range;
  }
  return features;
}

Status ComputeClipGaitFeatures(const Eigen::Ref<const Eigen::MatrixXd>& angles,
                               double sample_rate_hz, const GaitEventOptions& raw_options,
                               GaitFeatures* features) {
  CHECK(features != nullptr);
  std::string error;
  if (!raw_options.IsValid(&error)) return Status::Error("gait features: " + error);
  const GaitEventOptions options = raw_options.AtRate(sample_rate_hz);
  CueAnalysis analysis;
  SLDS_RETURN_IF_ERROR(AnalyzeCues(angles, sample_rate_hz, options, &analysis));
  *features = ComputeGaitFeatures(analysis.hip, analysis.knee, analysis.cue_frames,
                                  analysis.stride, sample_rate_hz);
  return Status::Ok();
}

std::string GaitDecisionSummary::BriefReport() const {
  std::ostringstream out;
  for (int f = 0; f < kNumGaitFeatures; ++f) {
    out << (f ? ", " : "") << GaitFeatureName(f) << " gap/spread " << separation[f];
  }
  return out.str();
}

Status LearnGaitDecision(const std::vector<GaitFeatures>& features,
                         const std::vector<Gait>& labels, GaitDecision* decision,
                         GaitDecisionSummary* summary) {
  CHECK(decision != nullptr);
  CHECK(summary != nullptr);
  if (features.size() != labels.size()) {
    return Status::Error("gait decision: " + std::to_string(features.size()) +
                         " feature vectors but " + std::to_string(labels.size()) + " labels");
  }
  GaitDecisionSummary result;
  result.separation.fill(std::numeric_limits<double>::quiet_NaN());
  auto robust_spread = [](const std::vector<double>& v) {
    const double median = Median(v);
    std::vector<double> deviations;
    for (double x : v) deviations.push_back(std::abs(x - median));
    return 1.4826 * Median(deviations);
  };
  int best = -1;
  GaitDecision chosen = *decision;
  double shortest_walk = 1e18, longest_run = 0.0;
  for (int f = 0; f < kNumGaitFeatures; ++f) {
    std::vector<double> walk, run;
    bool complete = true;
    for (size_t k = 0; k < features.size(); ++k) {
      const double v = features[k].values[f];
      if (!std::isfinite(v)) complete = false;
      (labels[k] == Gait::kRun ? run : walk).push_back(v);
    }
    if (f == kFeatureStepSeconds) {
      for (double v : walk) if (std::isfinite(v)) shortest_walk = std::min(shortest_walk, v);
      for (double v : run) if (std::isfinite(v)) longest_run = std::max(longest_run, v);
    }
    if (!complete || walk.empty() || run.empty()) continue;
    const double direction = Median(run) > Median(walk) ? 1.0 : -1.0;
    double lowest_run = 1e18, highest_walk = -1e18, low = 1e18, high = -1e18;
    for (double v : run) lowest_run = std::min(lowest_run, direction * v);
    for (double v : walk) highest_walk = std::max(highest_walk, direction * v);
    for (double v : run) low = std::min(low, v), high = std::max(high, v);
    for (double v : walk) low = std::min(low, v), high = std::max(high, v);
    const double scale = std::max({0.5 * (robust_spread(walk) + robust_spread(run)),
                                   1e-3 * (high - low), 1e-12});
    result.separation[f] = (lowest_run - highest_walk) / scale;
    // The step time is reported but not a candidate: it measures speed, not gait (a
    // brisk walk and a slow run overlap in it); it only decides when nothing else can.
    if (f == kFeatureStepSeconds) continue;
    if (best < 0 || result.separation[f] > result.separation[best]) {
      best = f;
      chosen.feature = f;
      chosen.direction = direction;
      chosen.scale = scale;
      chosen.threshold = direction * 0.5 * (lowest_run + highest_walk);
    }
  }
  if (best < 0) {
    return Status::Error("gait decision: needs walks and runs with measurable features");
  }
  if (shortest_walk < 1e18 && longest_run > 0.0) {
    chosen.fallback_step_seconds = 0.5 * (shortest_walk + longest_run);
  }
  *decision = chosen;
  *summary = std::move(result);
  return Status::Ok();
}

bool GaitEventOptions::IsValid(std::string* error) const {
  if (!(calibration_rate_hz > 0.0) || !std::isfinite(calibration_rate_hz)) {
    return InvalidOption(error, "calibration_rate_hz must be positive");
  }
  if (smoothing_width < 1 || smoothing_width % 2 == 0) {
    return InvalidOption(error, "smoothing_width must be an odd number >= 1");
  }
  if (!(min_extremum_spacing > 0.0 && min_extremum_spacing < 1.0)) {
    return InvalidOption(error, "min_extremum_spacing must be in (0, 1)");
  }
  if (!(min_stride_seconds > 0.0 && max_stride_seconds > min_stride_seconds)) {
    return InvalidOption(
        error, "stride search range must satisfy 0 < min_stride_seconds < max_stride_seconds");
  }
  if (!decision.IsValid(error)) return false;
  if (!(min_prominence >= 0.0 && min_prominence < 1.0) || !(min_swing_degrees >= 0.0)) {
    return InvalidOption(error, "min_prominence must be in [0, 1) and min_swing_degrees >= 0");
  }
  if (!(fusion_window > 0.0 && fusion_window <= 1.0)) {
    return InvalidOption(error, "fusion_window must be in (0, 1]");
  }
  if (!(min_step_fraction >= 0.0 && min_step_fraction < 1.0)) {
    return InvalidOption(error, "min_step_fraction must be in [0, 1)");
  }
  if (force_gait < -1 || force_gait > 1) {
    return InvalidOption(error, "force_gait must be -1 (classify), 0 (walk) or 1 (run)");
  }
  for (const auto& gait : calibration) {
    for (const auto& cue : gait) {
      if (!std::isfinite(cue.lag) || !(cue.spread > 0.0)) {
        return InvalidOption(error,
                             "every cue calibration needs a finite lag and a positive spread");
      }
    }
  }
  return true;
}

std::string GaitEvents::BriefReport() const {
  std::ostringstream out;
  int toe_offs = 0;
  for (const GaitEvent& event : events) toe_offs += event.kind == EventKind::kToeOff;
  out << "gait " << GaitName(gait) << ", stride " << stride_frames << " frames, "
      << heel_strikes.size() << " heel strikes, " << toe_offs << " toe-offs";
  return out.str();
}

double EstimatePeriod(const Eigen::Ref<const Eigen::VectorXd>& x, int min_lag, int max_lag) {
  const int T = static_cast<int>(x.size());
  if (min_lag < 1 || max_lag <= min_lag || max_lag >= T - 1) return 0.0;
  const Eigen::VectorXd centered = x.array() - x.mean();
  const double energy = centered.squaredNorm() / T;
  if (!(energy > 0.0)) return 0.0;
  Eigen::VectorXd r = Eigen::VectorXd::Zero(max_lag + 2);
  for (int lag = std::max(1, min_lag - 1); lag <= max_lag + 1 && lag < T; ++lag) {
    // Biased estimate (divided by T): long lags with few overlapping samples cannot
    // produce a spurious maximum, and multiples of the period come out lower.
    r(lag) = centered.head(T - lag).dot(centered.tail(T - lag)) / T / energy;
  }
  // The first local maximum that reaches 80 % of the largest one: a multiple of the
  // period has about the same autocorrelation, the period itself comes first.
  double best = 0.0;
  for (int lag = min_lag; lag <= max_lag; ++lag) best = std::max(best, r(lag));
  if (!(best > 0.05)) return 0.0;
  for (int lag = min_lag; lag <= max_lag; ++lag) {
    if (r(lag) >= 0.8 * best && r(lag) >= r(lag - 1) && r(lag) >= r(lag + 1)) {
      const double a = r(lag - 1), b = r(lag), c = r(lag + 1);
      const double denominator = a - 2.0 * b + c;
      const double shift = std::abs(denominator) > 1e-12 ? 0.5 * (a - c) / denominator : 0.0;
      return lag + std::max(-0.5, std::min(0.5, shift));
    }
  }
  return 0.0;
}

Status DetectGaitEvents(const Eigen::Ref<const Eigen::MatrixXd>& angles,
                        double sample_rate_hz, GaitMethod method,
                        const GaitEventOptions& raw_options, GaitEvents* events) {
  CHECK(events != nullptr);
  std::string error;
  if (!raw_options.IsValid(&error)) return Status::Error("gait events: " + error);
  const GaitEventOptions options = raw_options.AtRate(sample_rate_hz);
  CueAnalysis analysis;
  SLDS_RETURN_IF_ERROR(AnalyzeCues(angles, sample_rate_hz, options, &analysis));
  const int T = static_cast<int>(angles.cols());
  GaitEvents result;
  result.stride_frames = analysis.stride;
  result.step_frames = analysis.step;
  result.cue_frames = analysis.cue_frames;
  result.features = ComputeGaitFeatures(analysis.hip, analysis.knee, analysis.cue_frames,
                                        analysis.stride, sample_rate_hz);
  if (options.force_gait >= 0) {
    result.gait = static_cast<Gait>(options.force_gait);
    result.gait_margin = std::numeric_limits<double>::quiet_NaN();
  } else {
    result.gait = DecideGait(result.features, options.decision, &result.gait_margin);
  }
  const auto& calibration = options.calibration[static_cast<int>(result.gait)];
  const double step = analysis.step;

  // Heel strikes per side: candidates from the cues, clustered, fused.
  struct Strike {
    double frame;
    int side;
    double weight;  // summed weights of the fused cues
  };
  std::vector<Strike> strikes;
  for (int side = 0; side < 2; ++side) {
    std::vector<std::pair<double, double>> candidates;  // (frame, weight)
    for (int cue = 0; cue < kNumGaitCues; ++cue) {
      if (cue == kCueToeOffHip) continue;
      const bool wanted = method == GaitMethod::kHipExtremum
                              ? cue == kCueContralateralHip
                              : calibration[cue].use;
      if (!wanted) continue;
      const double lag = LagFrames(calibration[cue], options.lag_unit, step);
      const double spread = options.lag_unit == LagUnit::kFrames
                                ? calibration[cue].spread
                                : calibration[cue].spread * step;
      const double weight = 1.0 / std::max(1e-6, spread * spread);
      for (int frame : analysis.cue_frames[side][cue]) {
        candidates.emplace_back(frame + lag, weight);
      }
    }
    std::sort(candidates.begin(), candidates.end());
    const double window = options.fusion_window * step;
    size_t begin = 0;
    while (begin < candidates.size()) {
      size_t end = begin + 1;
      while (end < candidates.size() &&
             candidates[end].first - candidates[end - 1].first <= window) {
        ++end;
      }
      std::vector<std::pair<double, double>> cluster(candidates.begin() + begin,
                                                     candidates.begin() + end);
      double weight = 0.0;
      for (const auto& c : cluster) weight += c.second;
      strikes.push_back({WeightedMedian(cluster), side, weight});
      begin = end;
    }
  }
  // Cadence: strikes of one foot are a stride apart; of two closer than
  // min_same_side_fraction strides keep the better supported (edge artifacts and
  // spurious extrema have fewer cues behind them).
  auto prune = [](std::vector<Strike>* list, auto too_close) {
    bool changed = true;
    while (changed) {
      changed = false;
      for (size_t k = 0; k + 1 < list->size(); ++k) {
        for (size_t l = k + 1; l < list->size(); ++l) {
          if (!too_close((*list)[k], (*list)[l])) continue;
          list->erase(list->begin() + ((*list)[k].weight >= (*list)[l].weight ? l : k));
          changed = true;
          break;
        }
        if (changed) break;
      }
    }
  };
  std::sort(strikes.begin(), strikes.end(),
            [](const Strike& a, const Strike& b) { return a.frame < b.frame; });
  const double stride = analysis.stride;
  prune(&strikes, [&](const Strike& a, const Strike& b) {
    return a.side == b.side && std::abs(b.frame - a.frame) < options.min_same_side_fraction * stride;
  });
  // Minimum step time between any two strikes (alternation).
  prune(&strikes, [&](const Strike& a, const Strike& b) {
    return std::abs(b.frame - a.frame) < options.min_step_fraction * step;
  });
  const std::vector<Strike>& kept = strikes;
  for (const Strike& strike : kept) {
    const int frame = static_cast<int>(std::lround(strike.frame));
    if (frame < 0 || frame >= T) continue;
    result.heel_strikes.push_back(frame);
    result.events.push_back({frame, EventKind::kHeelStrike,
                             strike.side == kLeft ? EventSide::kLeft : EventSide::kRight});
  }
  for (int side = 0; side < 2; ++side) {
    const double lag = LagFrames(calibration[kCueToeOffHip], options.lag_unit, step);
    for (int frame : analysis.cue_frames[side][kCueToeOffHip]) {
      const int t = static_cast<int>(std::lround(frame + lag));
      if (t < 0 || t >= T) continue;
      result.events.push_back(
          {t, EventKind::kToeOff, side == kLeft ? EventSide::kLeft : EventSide::kRight});
    }
  }
  std::sort(result.events.begin(), result.events.end(),
            [](const GaitEvent& a, const GaitEvent& b) { return a.frame < b.frame; });
  *events = std::move(result);
  return Status::Ok();
}

std::string GaitCalibrationSummary::BriefReport() const {
  std::ostringstream out;
  for (int gait = 0; gait < 2; ++gait) {
    for (int cue = 0; cue < kNumGaitCues; ++cue) {
      out << GaitName(static_cast<Gait>(gait)) << " " << GaitCueName(cue) << ": "
          << offsets[gait][cue].size() << " pairs; ";
    }
  }
  out << decision.BriefReport();
  return out.str();
}

Status LearnGaitCalibration(const std::vector<GaitTrainingClip>& clips,
                            GaitEventOptions* options, GaitCalibrationSummary* summary) {
  CHECK(options != nullptr);
  CHECK(summary != nullptr);
  std::string error;
  if (!options->IsValid(&error)) return Status::Error("gait calibration: " + error);
  if (clips.empty()) return Status::Error("gait calibration: no training clips");
  for (size_t k = 1; k < clips.size(); ++k) {
    if (clips[k].sample_rate_hz != clips[0].sample_rate_hz) {
      return Status::Error("gait calibration: training clip " + std::to_string(k) + " is at " +
                           std::to_string(clips[k].sample_rate_hz) + " Hz, clip 0 at " +
                           std::to_string(clips[0].sample_rate_hz) +
                           " Hz (clips must share a frame rate)");
    }
  }
  *options = options->AtRate(clips[0].sample_rate_hz);
  // Spreads are floored at half a frame at 120 Hz (4 ms).
  const double rate_factor = clips[0].sample_rate_hz / 120.0;
  GaitCalibrationSummary result;
  std::vector<Gait> labels;
  for (size_t k = 0; k < clips.size(); ++k) {
    const GaitTrainingClip& clip = clips[k];
    CueAnalysis analysis;
    SLDS_RETURN_IF_ERROR(AnalyzeCues(clip.angles, clip.sample_rate_hz, *options, &analysis)
                             .WithContext("training clip " + std::to_string(k)));
    const int gait = static_cast<int>(clip.gait);
    result.features.push_back(ComputeGaitFeatures(analysis.hip, analysis.knee,
                                                  analysis.cue_frames, analysis.stride,
                                                  clip.sample_rate_hz));
    labels.push_back(clip.gait);
    for (int side = 0; side < 2; ++side) {
      for (int cue = 0; cue < kNumGaitCues; ++cue) {
        const std::vector<int>& reference =
            cue == kCueToeOffHip ? clip.toe_offs[side] : clip.heel_strikes[side];
        for (int frame : analysis.cue_frames[side][cue]) {
          double best = 1e18;
          for (int r : reference) {
            if (std::abs(r - frame) < std::abs(best)) best = r - frame;
          }
          if (std::abs(best) > analysis.step * 0.5) continue;
          result.offsets[gait][cue].push_back(
              options->lag_unit == LagUnit::kFrames ? best : best / analysis.step);
        }
      }
    }
  }
  for (int gait = 0; gait < 2; ++gait) {
    double best_spread = 1e18;
    for (int cue = 0; cue < kNumGaitCues; ++cue) {
      const std::vector<double>& offsets = result.offsets[gait][cue];
      CueCalibration& calibration = options->calibration[gait][cue];
      if (offsets.empty()) continue;  // keep the previous calibration for this gait
      calibration.lag = Median(offsets);
      std::vector<double> deviations;
      for (double o : offsets) deviations.push_back(std::abs(o - calibration.lag));
      const double floor = options->lag_unit == LagUnit::kFrames ? 0.5 * rate_factor : 0.01;
      calibration.spread = std::max(floor, 1.4826 * Median(deviations));
      if (cue != kCueToeOffHip) best_spread = std::min(best_spread, calibration.spread);
    }
    for (int cue = 0; cue < kNumGaitCues; ++cue) {
      if (cue == kCueToeOffHip || result.offsets[gait][cue].empty()) continue;
      CueCalibration& calibration = options->calibration[gait][cue];
      calibration.use = calibration.spread <= 2.5 * best_spread;
    }
  }
  bool both = false;
  for (Gait g : labels) both |= g != labels[0];
  if (both) {
    SLDS_RETURN_IF_ERROR(
        LearnGaitDecision(result.features, labels, &options->decision, &result.decision));
  }
  *summary = std::move(result);
  return Status::Ok();
}

}  // namespace slds
