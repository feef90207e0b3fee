// Gait events (heel strikes, toe-offs, left/right) from hip and knee sagittal angles.
//
// On real motion capture the subspace residual peaks at several dynamic events per
// contact, often 5-15 frames from the heel strike (docs/design.md, "Measured facts"), so the
// detector for real gait reads the timing from the joint angles themselves. Inputs are
// four channels only, never forward kinematics or foot positions:
//
//   h_L, h_R  hip sagittal angles (CMU femur.rx: negative = flexion, leg forward)
//   k_L, k_R  knee angles         (CMU tibia.rx: positive = flexion)
//   s = h + k  shank inclination relative to the pelvis (negative = shank forward)
//
// each smoothed by a centered moving average. A cue is an extremum that occurs once per
// stride of one leg; each cue c has a lag (learned on training clips, one per gait)
// from the cue to the event it predicts:
//
//   event time = cue time + lag_c                  (LagUnit::kFrames)
//   event time = cue time + lag_c * step_period    (LagUnit::kStepFraction)
//
// Heel-strike cues for side X (other side Y): min h_X (peak hip flexion), min s_X (shank
// furthest forward), max h_Y (the other hip's peak extension). Toe-off cue: max h_X.
// The hip_extremum baseline is the single cue max h_Y -> heel strike of X (the brief's
// "maxima of femur.rx, shifted by a fixed lag"). The robust method fuses the cues of one
// stride by a weighted median (weights 1 / spread^2 learned with the lags), so one
// misleading cue does not move the estimate, then keeps left/right alternation and a
// minimum step time. The gait (walk or run) is decided from features that define the
// gaits (GaitFeatures), so no label is needed:
//
//   support_phase = median (t(max h_Y) - t(min s_X)) / stride over pairs within half a
//                   stride. The shank is furthest forward at X's heel strike, the other
//                   hip's peak extension comes just before Y's toe-off: positive means
//                   Y leaves the ground after X lands (double support: walking),
//                   negative that Y left before (flight: running).
//   stance_knee_flexion = median (max k_X over [t, t + stride / 4] - k_X(t)), t = min s_X
//                   (the knee yields under load; much more in a run).
//   knee_range, hip_range = max - min of k_X, h_X (mean of the sides, degrees).
//   step_seconds  = stride / 2 / rate (the former rule: a threshold on the step time).
//
// One feature and a threshold (GaitDecision) are chosen by LearnGaitDecision on labelled
// clips among the features that define the gaits (not the step time, which measures
// speed: brisk walks and slow runs overlap in it): the feature whose classes are
// separated by the largest gap in units of their spread; the margin of a clip is its signed distance from the threshold in those
// units (positive = run).
//
//   slds::GaitEventOptions options;          // defaults learned on the shared clips
//   slds::GaitEvents events;
//   slds::Status status = slds::DetectGaitEvents(angles, 120.0, slds::GaitMethod::kRobust,
//                                                options, &events);
//   // angles: 4 x T rows (h_L, h_R, k_L, k_R); events.heel_strikes, events.events.
#ifndef SLDS_DETECTION_GAIT_EVENTS_H_
#define SLDS_DETECTION_GAIT_EVENTS_H_

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"

namespace slds {

enum class EventKind { kHeelStrike, kToeOff, kSwitch };
enum class EventSide { kLeft, kRight, kUnknown };
const char* EventKindName(EventKind kind);  // "heel_strike", "toe_off", "switch"
const char* EventSideName(EventSide side);            // "left", "right", "unknown"

struct GaitEvent {
  int frame = 0;
  EventKind kind = EventKind::kSwitch;
  EventSide side = EventSide::kUnknown;
};

enum class Gait { kWalk = 0, kRun = 1 };
const char* GaitName(Gait gait);

// The cues, in a fixed order (indices into the lag tables).
enum GaitCue {
  kCueHipFlexion = 0,         // min h_X      -> heel strike X
  kCueShankForward = 1,       // min s_X      -> heel strike X
  kCueContralateralHip = 2,   // max h_Y      -> heel strike X   (hip_extremum baseline)
  kCueToeOffHip = 3,          // max h_X      -> toe-off X
  kNumGaitCues = 4
};
const char* GaitCueName(int cue);

enum class LagUnit { kFrames, kStepFraction };

struct CueCalibration {
  double lag = 0.0;     // in frames or step fractions (lag_unit)
  double spread = 1.0;  // robust spread of the offset on the training clips, same unit
  bool use = true;      // fused into the robust heel-strike estimate
};

// Walk/run features of a clip or window (see the top of this file).
enum GaitFeature {
  kFeatureSupportPhase = 0,
  kFeatureStanceKneeFlexion = 1,
  kFeatureKneeRange = 2,
  kFeatureHipRange = 3,
  kFeatureStepSeconds = 4,
  kNumGaitFeatures = 5
};
const char* GaitFeatureName(int feature);  // "support_phase", ...

struct GaitFeatures {
  std::array<double, kNumGaitFeatures> values{};  // NaN where not measurable
  int support_pairs = 0;                          // heel strike / hip extension pairs used
  std::string BriefReport() const;
};

// The decision: run iff direction * (value[feature] - threshold) > 0; margin =
// direction * (value - threshold) / scale (spread units, positive = run).
struct GaitDecision {
  int feature = kFeatureSupportPhase;
  double threshold = 0.0;
  double direction = -1.0;  // +1: larger values are runs
  double scale = 1.0;       // pooled robust spread of the feature
  // When the feature is not measurable (too few extrema): step times below this are
  // runs (learned as the midpoint of the training walks' shortest and runs' longest).
  double fallback_step_seconds = 0.453;
  bool IsValid(std::string* error) const;
};

// The gait and the margin; a feature that is not measurable (NaN) gives walk with
// the step-time fallback, margin NaN.
Gait DecideGait(const GaitFeatures& features, const GaitDecision& decision, double* margin);

struct GaitEventOptions {
  // Frame counts below (smoothing_width, and the lags and spreads of the calibration
  // when lag_unit is kFrames) are frames at calibration_rate_hz: a time in seconds
  // times that rate. DetectGaitEvents, ComputeClipGaitFeatures and LearnGaitCalibration
  // convert them to the clip's rate first (AtRate), so the defaults, learned on CMU at
  // 120 Hz, mean the same times at 30 Hz; at 120 Hz nothing changes.
  double calibration_rate_hz = 120.0;
  // Moving-average width for the angles (frames at calibration_rate_hz, odd; 5 = 42 ms).
  int smoothing_width = 5;
  // Extrema of a cue closer than this fraction of the stride period are one extremum.
  double min_extremum_spacing = 0.6;
  // An extremum must stand out of its window by this fraction of the signal's range
  // (the clip's; online: the last frames held): a stride swings the leg through most of
  // it, standing still or stopping only wiggles.
  double min_prominence = 0.2;
  // ... and by at least this many degrees (a hip or shank swings through tens of degrees
  // in any gait; a clip that starts standing has only a range of wiggles at first).
  double min_swing_degrees = 5.0;
  // Stride period search range in seconds (autocorrelation of h_L - h_R).
  double min_stride_seconds = 0.4;
  double max_stride_seconds = 2.0;
  // The walk/run decision (defaults learned on the shared clips, see docs).
  GaitDecision decision;
  // A heel strike estimate joins a stride's fusion only within this fraction of a step
  // period of the cue median.
  double fusion_window = 0.3;
  // Two heel strikes closer than this fraction of a step period: the later is dropped.
  double min_step_fraction = 0.5;
  // Two heel strikes of one foot closer than this fraction of a stride: the one with
  // less cue support is dropped.
  double min_same_side_fraction = 0.0;
  LagUnit lag_unit = LagUnit::kFrames;
  // calibration[gait][cue]; defaults: learned on the shared CMU clips (see docs).
  std::array<std::array<CueCalibration, kNumGaitCues>, 2> calibration;
  // If >= 0, forces the gait instead of classifying it.
  int force_gait = -1;

  GaitEventOptions();
  bool IsValid(std::string* error) const;
  // The same times at another rate: factor f = sample_rate_hz / calibration_rate_hz,
  // smoothing_width -> the nearest odd integer to f * width (>= 1), kFrames lags and
  // spreads times f, calibration_rate_hz = sample_rate_hz. An unchanged copy when the
  // rates are equal.
  GaitEventOptions AtRate(double sample_rate_hz) const;
};

struct GaitEvents {
  std::vector<int> heel_strikes;  // every heel strike, increasing
  std::vector<GaitEvent> events;  // heel strikes and toe-offs, increasing frame
  Gait gait = Gait::kWalk;
  GaitFeatures features;          // what decided the gait
  double gait_margin = 0.0;       // DecideGait's margin (positive = run; NaN if forced)
  double stride_frames = 0.0;     // estimated stride period (frames)
  double step_frames = 0.0;       // stride / 2
  // Raw cue extrema per side (for learning lags): cue_frames[side][cue].
  std::array<std::array<std::vector<int>, kNumGaitCues>, 2> cue_frames;
  std::string BriefReport() const;
};

// angles: 4 x T, rows h_L, h_R, k_L, k_R (degrees), sample rate in Hz. method
// "robust" fuses the heel-strike cues; "hip_extremum" uses the contralateral hip cue
// alone (toe-offs from the toe-off cue in both). Fails on too short (< 1.5 strides of
// the minimum stride) or non-finite input, or if no periodic gait is found.
enum class GaitMethod { kRobust, kHipExtremum };
Status DetectGaitEvents(const Eigen::Ref<const Eigen::MatrixXd>& angles,
                        double sample_rate_hz, GaitMethod method,
                        const GaitEventOptions& options, GaitEvents* events);

// Stride period (frames) from the autocorrelation of x within [min_lag, max_lag]; 0 if
// no positive autocorrelation peak exists.
double EstimatePeriod(const Eigen::Ref<const Eigen::VectorXd>& x, int min_lag, int max_lag);

// Features of one stretch of smoothed angles: hip, knee (per side, same length), the cue
// extrema inside it (frames relative to its start, cue_frames[side][cue] as in
// GaitEvents) and the stride (frames).
GaitFeatures ComputeGaitFeatures(const std::array<Eigen::VectorXd, 2>& hip,
                                 const std::array<Eigen::VectorXd, 2>& knee,
                                 const std::array<std::array<std::vector<int>, kNumGaitCues>, 2>& cue_frames,
                                 double stride_frames, double sample_rate_hz);

// Features of a whole clip (angles 4 x T as for DetectGaitEvents).
Status ComputeClipGaitFeatures(const Eigen::Ref<const Eigen::MatrixXd>& angles,
                               double sample_rate_hz, const GaitEventOptions& options,
                               GaitFeatures* features);

// Chooses the decision from labelled feature vectors (both gaits needed): for each
// feature with values for every clip, direction from the class medians, gap = the
// smallest run value minus the largest walk value (in the direction), scale = mean of
// the two classes' 1.4826 MAD (at least 1e-3 of the feature's range); of the features
// other than the step time, the one with the largest gap / scale wins, threshold at the
// middle of the gap; the step time gives the fallback threshold. separation
// receives gap / scale per feature (NaN if unusable).
struct GaitDecisionSummary {
  std::array<double, kNumGaitFeatures> separation{};
  std::string BriefReport() const;
};
Status LearnGaitDecision(const std::vector<GaitFeatures>& features,
                         const std::vector<Gait>& labels, GaitDecision* decision,
                         GaitDecisionSummary* summary);

// Learning the calibration from training clips with reference events.
struct GaitTrainingClip {
  Eigen::MatrixXd angles;  // 4 x T as above
  double sample_rate_hz = 120.0;
  std::array<std::vector<int>, 2> heel_strikes;  // reference, per side (left, right)
  std::array<std::vector<int>, 2> toe_offs;
  Gait gait = Gait::kWalk;  // label of the training clip
};
struct GaitCalibrationSummary {
  // offsets[gait][cue]: reference event - cue frame for every cue extremum paired with
  // its nearest reference event of the matching side within half a step.
  std::array<std::array<std::vector<double>, kNumGaitCues>, 2> offsets;
  std::vector<GaitFeatures> features;  // per clip
  GaitDecisionSummary decision;
  std::string BriefReport() const;
};
// Fits every cue's lag (median offset) and spread (1.4826 MAD, at least 0.5 frame or
// its fraction) per gait, with the given lag unit, and the walk/run decision
// (LearnGaitDecision, when both gaits are present). options->calibration and decision
// are overwritten; other fields kept, converted to the clips' rate (which they must
// share; calibration_rate_hz becomes it).
Status LearnGaitCalibration(const std::vector<GaitTrainingClip>& clips,
                            GaitEventOptions* options, GaitCalibrationSummary* summary);

}  // namespace slds

#endif  // SLDS_DETECTION_GAIT_EVENTS_H_
