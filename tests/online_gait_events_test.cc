#include "slds/detection/online_gait_events.h"

#include <cmath>

#include <gtest/gtest.h>

#include "slds/detection/switch_scoring.h"
#include "slds/gait/detection_input.h"
#include "slds/gait/online_segmentation.h"
#include "tests/testing/synthetic_gait.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

Eigen::MatrixXd SyntheticAngles(int T, double stride) {
  return testing::SyntheticGaitAngles(T, stride);
}

std::vector<OnlineGaitEvent> Stream(const Eigen::MatrixXd& angles, const OnlineGaitOptions& options,
                                    int frames, bool finish) {
  OnlineGaitDetector detector;
  EXPECT_TRUE(detector.Reset(options).ok());
  std::vector<OnlineGaitEvent> events;
  for (int t = 0; t < frames; ++t) EXPECT_TRUE(detector.AddFrame(angles.col(t), &events).ok());
  if (finish) detector.Finish(&events);
  return events;
}

TEST(OnlineGaitEventsTest, EveryEventWithinTheLatencyAndFromThePastOnly) {
  const Eigen::MatrixXd angles = SyntheticAngles(720, 120.0);
  for (int latency : {5, 10, 20}) {
    OnlineGaitOptions options;
    options.latency = latency;
    options.gait.force_gait = 0;
    const std::vector<OnlineGaitEvent> events = Stream(angles, options, 720, true);
    ASSERT_GE(events.size(), 10u);
    for (const OnlineGaitEvent& e : events) {
      EXPECT_LE(e.reported_at, e.event.frame + latency) << "latency " << latency;
      // Causality: the stream cut just after the report gives the same event by then
      // (events reported by Finish come at the last frame of the stream).
      const bool at_end = e.reported_at + 1 == 720;
      const std::vector<OnlineGaitEvent> prefix =
          Stream(angles, options, e.reported_at + 1, at_end);
      bool found = false;
      for (const OnlineGaitEvent& p : prefix) {
        found |= p.event.frame == e.event.frame && p.event.kind == e.event.kind &&
                 p.event.side == e.event.side && p.reported_at == e.reported_at;
      }
      EXPECT_TRUE(found) << "event at " << e.event.frame << " reported at " << e.reported_at;
    }
  }
}

TEST(OnlineGaitEventsTest, HeelStrikesMatchTheOfflineDetectorOnSyntheticGait) {
  const Eigen::MatrixXd angles = SyntheticAngles(720, 120.0);
  GaitEventOptions gait;
  gait.force_gait = 0;
  GaitEvents offline;
  ASSERT_TRUE(DetectGaitEvents(angles, 120.0, GaitMethod::kRobust, gait, &offline).ok());
  OnlineGaitOptions options;
  options.gait = gait;
  std::vector<int> online;
  for (const OnlineGaitEvent& e : Stream(angles, options, 720, true)) {
    if (e.event.kind == EventKind::kHeelStrike) online.push_back(e.event.frame);
  }
  // The walk's heel strike is the shank-forward minimum (lag 0): on a clean sinusoid the
  // online window finds the same extremum, so every offline strike is matched exactly
  // (the first strike needs a stride of history for the spacing, hence one miss at most).
  SwitchScoreOptions score_options;
  score_options.tolerance = 0;
  SwitchScore score;
  ASSERT_TRUE(ScoreSwitches(online, offline.heel_strikes, score_options, &score).ok());
  EXPECT_EQ(score.false_positives, 0) << score.BriefReport();
  EXPECT_LE(score.false_negatives, 1) << score.BriefReport();
}

TEST(OnlineGaitEventsTest, StrideIsMeasuredAndTheDecisionRevised) {
  const Eigen::MatrixXd angles = SyntheticAngles(720, 100.0);
  OnlineGaitOptions options;
  OnlineGaitDetector detector;
  ASSERT_TRUE(detector.Reset(options).ok());
  std::vector<OnlineGaitEvent> events;
  for (int t = 0; t < 720; ++t) ASSERT_TRUE(detector.AddFrame(angles.col(t), &events).ok());
  EXPECT_NEAR(detector.stride_frames(), 100.0, 1.0);
  ASSERT_FALSE(detector.decisions().empty());
  EXPECT_EQ(detector.decisions().front().frame, 0);
}

// A decision that arrives within the latency sets the cues and lags of the strikes
// still pending: with the walk and run calibrations differing only in the shank cue's
// lag (0 and 3 frames) and every measured support phase deciding run, the strikes of a
// detector that starts as a walk (revised at the first support phase) equal those of
// one told the gait is a run, including a strike whose cue came before the decision.
TEST(OnlineGaitEventsTest, PendingStrikesTakeTheGaitDecidedWithinTheLatency) {
  const Eigen::MatrixXd angles = SyntheticAngles(720, 100.0);
  OnlineGaitOptions options;
  options.gait.lag_unit = LagUnit::kFrames;
  for (int gait = 0; gait < 2; ++gait) {
    for (int cue = 0; cue < kNumGaitCues; ++cue) {
      CueCalibration& c = options.gait.calibration[gait][cue];
      c.lag = cue == kCueShankForward ? 3.0 * gait : 0.0;
      c.spread = 1.0;
      c.use = cue == kCueShankForward;
    }
  }
  options.gait.decision.feature = kFeatureSupportPhase;
  options.gait.decision.direction = -1.0;  // run if below the threshold: always
  options.gait.decision.threshold = 10.0;
  options.gait.decision.fallback_step_seconds = 0.01;  // walk until a support phase
  OnlineGaitDetector revised;
  const Status reset = revised.Reset(options);
  ASSERT_TRUE(reset.ok()) << reset.message();
  std::vector<OnlineGaitEvent> events;
  for (int t = 0; t < 720; ++t) ASSERT_TRUE(revised.AddFrame(angles.col(t), &events).ok());
  revised.Finish(&events);
  ASSERT_GE(revised.decisions().size(), 2u);
  EXPECT_EQ(revised.decisions()[0].gait, Gait::kWalk);
  EXPECT_EQ(revised.decisions()[1].gait, Gait::kRun);
  const int decided_at = revised.decisions()[1].frame;
  options.gait.force_gait = static_cast<int>(Gait::kRun);
  const std::vector<OnlineGaitEvent> told = Stream(angles, options, 720, true);
  std::vector<int> strikes, told_strikes;
  bool pending_at_decision = false;
  for (const OnlineGaitEvent& e : events) {
    if (e.event.kind != EventKind::kHeelStrike) continue;
    strikes.push_back(e.event.frame);
    EXPECT_LE(e.reported_at, e.event.frame + options.latency);
    pending_at_decision |= e.event.frame - 3 < decided_at && e.reported_at >= decided_at;
  }
  for (const OnlineGaitEvent& e : told) {
    if (e.event.kind == EventKind::kHeelStrike) told_strikes.push_back(e.event.frame);
  }
  EXPECT_TRUE(pending_at_decision) << "no strike was pending when the gait was decided";
  EXPECT_EQ(strikes, told_strikes);
}

TEST(OnlineGaitEventsTest, BadInputMessages) {
  OnlineGaitDetector detector;
  std::vector<OnlineGaitEvent> events;
  EXPECT_EQ(detector.AddFrame(Eigen::Vector4d::Zero(), &events).message(),
            "online gait events: Reset() was not called");
  OnlineGaitOptions options;
  options.latency = 0;
  EXPECT_EQ(detector.Reset(options).message(),
            "online gait events: latency must be >= 1 frame, got 0");
  options.latency = 10;
  ASSERT_TRUE(detector.Reset(options).ok());
  Eigen::Vector4d bad(1.0, 2.0, std::nan(""), 0.0);
  ASSERT_TRUE(detector.AddFrame(Eigen::Vector4d::Zero(), &events).ok());
  EXPECT_EQ(detector.AddFrame(bad, &events).message(),
            "online gait events: angle channel 2 at frame 1 is not a finite number");
  EXPECT_EQ(OnlineGaitDetector::WarmUpFrames(options), 77);
}

TEST(OnlineGaitEventsTest, ClipShorterThanTheWarmUpIsRefused) {
  const std::string dir = testing::RepoCmuDir();
  SLDS_SKIP_IF_EMPTY(dir, "data/cmu");
  GaitClip clip;
  ASSERT_TRUE(LoadGaitClip({dir + "/35.asf", dir + "/35_01.amc", "35_01"}, &clip).ok());
  clip.angles = clip.angles.leftCols(50).eval();
  std::vector<GaitEvent> events;
  std::vector<int> reported_at;
  EXPECT_EQ(DetectClipEventsOnline(clip, 10, &events, &reported_at).message(),
            dir + "/35_01.amc: clip has 50 frames; the online detector needs at least 77 "
                  "(its warm-up)");
}

// Shared clips against the kinematic reference: online at L = 10 on a walk and a run.
void CheckOnline(const std::string& name, int tolerance, double min_f1) {
  const std::string dir = testing::SharedCmuDir();
  GaitClip clip;
  const std::string subject = name.substr(0, 2);
  ASSERT_TRUE(LoadGaitClip({dir + "/" + subject + ".asf", dir + "/" + name + ".amc", name}, &clip).ok());
  std::vector<GaitEvent> events;
  std::vector<int> reported_at;
  ASSERT_TRUE(DetectClipEventsOnline(clip, 10, &events, &reported_at).ok());
  ASSERT_EQ(events.size(), reported_at.size());
  std::vector<int> strikes;
  for (size_t k = 0; k < events.size(); ++k) {
    EXPECT_LE(reported_at[k], events[k].frame + 10);
    if (k > 0) EXPECT_LE(events[k - 1].frame, events[k].frame);
    if (events[k].kind == EventKind::kHeelStrike) strikes.push_back(events[k].frame);
  }
  SwitchScoreOptions options;
  options.tolerance = tolerance;
  options.begin = tolerance;
  options.end = clip.num_frames() - tolerance;
  SwitchScore score;
  ASSERT_TRUE(ScoreSwitches(strikes, ReferenceHeelStrikes(clip), options, &score).ok());
  EXPECT_GE(score.f1, min_f1) << name << ": " << score.BriefReport();
}

TEST(OnlineGaitEventsTest, SharedCmuWalkAndRunOnlineMatchTheReference) {
  SLDS_SKIP_IF_EMPTY(testing::SharedCmuDir(), "../shared/data/cmu");
  CheckOnline("07_01", 4, 0.9);
  CheckOnline("09_01", 6, 0.9);
}

}  // namespace
}  // namespace slds
