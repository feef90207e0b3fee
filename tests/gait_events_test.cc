#include "slds/detection/gait_events.h"

#include <cmath>

#include <gtest/gtest.h>

#include "slds/detection/switch_detector.h"
#include "slds/detection/switch_scoring.h"
#include "slds/gait/detection_input.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

// Synthetic gait: hip h = -30 sin(w t) (flexion negative), knee k peaks in swing; the
// right leg half a stride later. The shank h + k is most forward (minimum) once per
// stride.
Eigen::MatrixXd SyntheticAngles(int T, double stride) {
  Eigen::MatrixXd angles(4, T);
  const double w = 2.0 * M_PI / stride;
  for (int t = 0; t < T; ++t) {
    for (int side = 0; side < 2; ++side) {
      const double phase = w * t + side * M_PI;
      angles(side, t) = -30.0 * std::sin(phase);
      angles(2 + side, t) = 30.0 + 30.0 * std::cos(phase + 0.3);
    }
  }
  return angles;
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

}  // namespace
}  // namespace slds
