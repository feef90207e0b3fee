#include "slds/detection/gait_events.h"

#include <cmath>

#include <gtest/gtest.h>

#include "slds/detection/switch_detector.h"
#include "slds/detection/switch_scoring.h"
#include "slds/gait/detection_input.h"
#include "tests/testing/synthetic_gait.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

Eigen::MatrixXd SyntheticAngles(int T, double stride) {
  return testing::SyntheticGaitAngles(T, stride);
}

TEST(GaitEventsTest, PeriodFromAutocorrelation) {
  const Eigen::MatrixXd angles = SyntheticAngles(400, 120.0);
  const Eigen::VectorXd difference = angles.row(0) - angles.row(1);
  EXPECT_NEAR(EstimatePeriod(difference, 48, 240), 120.0, 1.0);
  EXPECT_EQ(EstimatePeriod(Eigen::VectorXd::Zero(400), 48, 240), 0.0);
}

TEST(GaitEventsTest, AlternatingHeelStrikesOnePerStepOnSyntheticGait) {
  const Eigen::MatrixXd angles = SyntheticAngles(600, 120.0);
  GaitEventOptions options;
  options.force_gait = 0;
  GaitEvents events;
  ASSERT_TRUE(DetectGaitEvents(angles, 120.0, GaitMethod::kRobust, options, &events).ok());
  EXPECT_NEAR(events.stride_frames, 120.0, 1.0);
  // One heel strike per step (60 frames), sides alternating.
  ASSERT_GE(events.heel_strikes.size(), 8u);
  for (size_t k = 1; k < events.heel_strikes.size(); ++k) {
    EXPECT_NEAR(events.heel_strikes[k] - events.heel_strikes[k - 1], 60, 2);
  }
  EventSide previous = EventSide::kUnknown;
  for (const GaitEvent& event : events.events) {
    if (event.kind != EventKind::kHeelStrike) continue;
    EXPECT_NE(event.side, previous);
    previous = event.side;
  }
}

TEST(GaitEventsTest, BadInputMessages) {
  GaitEvents events;
  GaitEventOptions options;
  Status status = DetectGaitEvents(Eigen::MatrixXd::Zero(3, 400), 120.0, GaitMethod::kRobust,
                                   options, &events);
  EXPECT_EQ(status.message(), "gait events: expected 4 angle channels (left hip, right hip, "
                              "left knee, right knee), got 3");
  status = DetectGaitEvents(Eigen::MatrixXd::Zero(4, 50), 120.0, GaitMethod::kRobust, options,
                            &events);
  EXPECT_EQ(status.message(), "gait events: series has 50 frames; at least 77 (1.5 strides of "
                              "0.400000 s) are needed");
  status = DetectGaitEvents(Eigen::MatrixXd::Zero(4, 400), 120.0, GaitMethod::kRobust, options,
                            &events);
  EXPECT_EQ(status.message().rfind("gait events: no periodic gait found", 0), 0u);
  Eigen::MatrixXd angles = SyntheticAngles(400, 120.0);
  angles(2, 10) = std::nan("");
  status = DetectGaitEvents(angles, 120.0, GaitMethod::kRobust, options, &events);
  EXPECT_EQ(status.message(), "gait events: angle channel 2 at frame 10 is not a finite number");
}

TEST(GaitEventsTest, UnknownChannelNamesAreReported) {
  Sequence sequence;
  sequence.samples = SyntheticAngles(400, 120.0);
  sequence.channel_names = {"a", "b", "c", "d"};
  SwitchDetectorOptions options;
  options.channels = {"a", "nope"};
  SwitchDetection detection;
  Status status = DetectSwitches(sequence, options, &detection);
  EXPECT_EQ(status.message(), "switch detection: unknown channel 'nope'");
  options.channels.clear();
  options.method = DetectionMethod::kHipExtremum;
  status = DetectSwitches(sequence, options, &detection);
  EXPECT_EQ(status.message(), "switch detection (hip_extremum needs the gait channels): "
                              "unknown channel 'lfemur.rx'");
}

// Two shared CMU clips against the kinematic heel-strike reference (the targets of
// the issue: walks F1 >= 0.9 at +-4 frames, runs >= 0.95 at +-6).
void CheckClip(const std::string& clip, const std::string& subject, int tolerance,
               double min_f1, double min_hip_f1) {
  const std::string dir = testing::SharedCmuDir();
  DetectionInputOptions input_options;
  input_options.input = dir + "/" + clip + ".amc";
  input_options.asf = dir + "/" + subject + ".asf";
  DetectionInput input;
  ASSERT_TRUE(ReadDetectionInput(input_options, &input).ok());
  SwitchScoreOptions score_options;
  score_options.tolerance = tolerance;
  score_options.begin = tolerance;
  score_options.end = input.sequence.num_frames() - tolerance;
  for (DetectionMethod method : {DetectionMethod::kRobust, DetectionMethod::kHipExtremum}) {
    SwitchDetectorOptions options;
    options.method = method;
    options.channels = input.default_channels;
    SwitchDetection detection;
    ASSERT_TRUE(DetectSwitches(input.sequence, options, &detection).ok());
    SwitchScore score;
    ASSERT_TRUE(
        ScoreSwitches(detection.switches, input.reference_heel_strikes, score_options, &score)
            .ok());
    EXPECT_GE(score.f1, method == DetectionMethod::kRobust ? min_f1 : min_hip_f1)
        << clip << " " << DetectionMethodName(method) << ": " << score.BriefReport();
  }
}

TEST(GaitEventsTest, SharedCmuWalk0701MatchesKinematicReference) {
  SLDS_SKIP_IF_EMPTY(testing::SharedCmuDir(), "../shared/data/cmu");
  CheckClip("07_01", "07", 4, 0.9, 0.85);
}

TEST(GaitEventsTest, SharedCmuRun0901MatchesKinematicReference) {
  SLDS_SKIP_IF_EMPTY(testing::SharedCmuDir(), "../shared/data/cmu");
  CheckClip("09_01", "09", 6, 0.95, 0.95);
}

// A brisk walk and a slow run: the shared 07_01 walk played 1.3 times faster (step
// 0.40 s, shorter than any training run's step) and the 09_01 run 1.5 times slower
// (step 0.53 s, a walk's). Time scaling leaves the support phase (a fraction of the
// stride) unchanged, so the decision does not flip, while a step-time threshold would.
Eigen::MatrixXd Resample(const Eigen::MatrixXd& x, double speed) {
  const int T = static_cast<int>((x.cols() - 1) / speed);
  Eigen::MatrixXd y(x.rows(), T);
  for (int t = 0; t < T; ++t) {
    const double u = t * speed;
    const int k = std::min(static_cast<int>(u), static_cast<int>(x.cols()) - 2);
    const double a = u - k;
    y.col(t) = (1.0 - a) * x.col(k) + a * x.col(k + 1);
  }
  return y;
}

void CheckTimeScaled(const std::string& clip, const std::string& subject, double speed,
                     Gait expected) {
  const std::string dir = testing::SharedCmuDir();
  DetectionInputOptions input_options;
  input_options.input = dir + "/" + clip + ".amc";
  input_options.asf = dir + "/" + subject + ".asf";
  DetectionInput input;
  ASSERT_TRUE(ReadDetectionInput(input_options, &input).ok());
  Sequence legs;
  ASSERT_TRUE(input.sequence.SelectChannels(input.default_channels, &legs).ok());
  GaitEventOptions options;
  GaitEvents original, scaled;
  ASSERT_TRUE(DetectGaitEvents(legs.samples, 120.0, GaitMethod::kRobust, options, &original).ok());
  ASSERT_TRUE(DetectGaitEvents(Resample(legs.samples, speed), 120.0, GaitMethod::kRobust, options,
                               &scaled).ok());
  EXPECT_EQ(original.gait, expected) << clip;
  EXPECT_EQ(scaled.gait, expected) << clip << " x" << speed << ": " << scaled.features.BriefReport();
  const double step = scaled.features.values[kFeatureStepSeconds];
  EXPECT_NEAR(step, original.features.values[kFeatureStepSeconds] / speed, 0.02);
  // The step-time rule would have flipped.
  EXPECT_EQ(step < options.decision.fallback_step_seconds, expected == Gait::kWalk) << step;
  EXPECT_NEAR(scaled.features.values[kFeatureSupportPhase],
              original.features.values[kFeatureSupportPhase], 0.02);
}

TEST(GaitEventsTest, BriskWalkAndSlowRunKeepTheirGait) {
  SLDS_SKIP_IF_EMPTY(testing::SharedCmuDir(), "../shared/data/cmu");
  CheckTimeScaled("07_01", "07", 1.3, Gait::kWalk);
  CheckTimeScaled("09_01", "09", 1.0 / 1.5, Gait::kRun);
}

TEST(GaitEventsTest, DecisionPicksTheSeparatingFeatureNotTheStepTime) {
  // Two features separate; the step time separates best but is never chosen.
  std::vector<GaitFeatures> features(4);
  const double support[4] = {0.08, 0.06, -0.05, -0.07};
  const double step[4] = {0.60, 0.58, 0.30, 0.31};
  for (int k = 0; k < 4; ++k) {
    features[k].values.fill(1.0);
    features[k].values[kFeatureSupportPhase] = support[k];
    features[k].values[kFeatureStepSeconds] = step[k];
    features[k].values[kFeatureKneeRange] = k;  // overlaps nothing: 0, 1 | 2, 3
  }
  const std::vector<Gait> labels = {Gait::kWalk, Gait::kWalk, Gait::kRun, Gait::kRun};
  GaitDecision decision;
  GaitDecisionSummary summary;
  ASSERT_TRUE(LearnGaitDecision(features, labels, &decision, &summary).ok());
  // support: gap 0.11, spread (0.01 + 0.01) / 2 * 1.4826 -> 7.42; knee range: gap 1,
  // spread 0.7413 -> 1.35.
  EXPECT_EQ(decision.feature, kFeatureSupportPhase);
  EXPECT_DOUBLE_EQ(decision.direction, -1.0);
  EXPECT_NEAR(decision.threshold, 0.005, 1e-12);
  EXPECT_NEAR(summary.separation[kFeatureSupportPhase], 0.11 / (1.4826 * 0.01), 1e-9);
  EXPECT_NEAR(summary.separation[kFeatureKneeRange], 1.0 / (1.4826 * 0.5), 1e-9);
  EXPECT_NEAR(decision.fallback_step_seconds, 0.5 * (0.58 + 0.31), 1e-12);
  double margin = 0.0;
  EXPECT_EQ(DecideGait(features[2], decision, &margin), Gait::kRun);
  EXPECT_NEAR(margin, (0.005 + 0.05) / decision.scale, 1e-9);
  GaitFeatures unknown;
  unknown.values.fill(std::nan(""));
  unknown.values[kFeatureStepSeconds] = 0.3;
  EXPECT_EQ(DecideGait(unknown, decision, &margin), Gait::kRun);
  EXPECT_TRUE(std::isnan(margin));
}

TEST(GaitEventsTest, OptionsConvertToOtherRatesAndStayPutAt120Hz) {
  const GaitEventOptions options;
  const GaitEventOptions same = options.AtRate(120.0);
  EXPECT_EQ(same.smoothing_width, options.smoothing_width);
  for (int g = 0; g < 2; ++g) {
    for (int c = 0; c < kNumGaitCues; ++c) {
      EXPECT_EQ(same.calibration[g][c].lag, options.calibration[g][c].lag);
      EXPECT_EQ(same.calibration[g][c].spread, options.calibration[g][c].spread);
    }
  }
  const GaitEventOptions slow = options.AtRate(30.0);
  EXPECT_EQ(slow.calibration_rate_hz, 30.0);
  EXPECT_EQ(slow.smoothing_width, 1);  // 42 ms: 1.25 frames -> the nearest odd width
  EXPECT_EQ(options.AtRate(240.0).smoothing_width, 11);  // 10 frames -> odd 11 (nearest: 9 or 11)
  const int run = static_cast<int>(Gait::kRun);
  EXPECT_EQ(slow.calibration[run][kCueHipFlexion].lag,
            options.calibration[run][kCueHipFlexion].lag / 4.0);
  // Step-fraction lags have no unit to convert.
  GaitEventOptions fractions;
  fractions.lag_unit = LagUnit::kStepFraction;
  EXPECT_EQ(fractions.AtRate(30.0).calibration[run][kCueHipFlexion].lag,
            fractions.calibration[run][kCueHipFlexion].lag);
}

}  // namespace
}  // namespace slds
