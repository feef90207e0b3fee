// Tests of gait/stance_root on the shipped skeleton data/cmu/35.asf and walk 35_01.
#include "slds/gait/stance_root.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "slds/mocap/kinematics.h"
#include "slds/mocap/motion.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

class StanceRootTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string asf, amc;
    const std::string missing = testing::MissingShippedClip("35_01", &asf, &amc);
    if (!missing.empty()) GTEST_SKIP() << missing;
    ASSERT_TRUE(ReadAsfAmc(asf, amc, &skeleton_, &motion_).ok());
    ASSERT_EQ(motion_.channel_names[0], "root.tx");
    ASSERT_EQ(motion_.channel_names[1], "root.ty");
    ASSERT_EQ(motion_.channel_names[2], "root.tz");
  }
  Eigen::Matrix3Xd Ball(const Motion& motion, int foot) const {
    JointPositions joints;
    EXPECT_TRUE(ComputeJointPositions(skeleton_, motion, &joints).ok());
    return joints.positions[skeleton_.BoneIndex(foot == 0 ? "lfoot" : "rfoot")];
  }
  Skeleton skeleton_;
  Motion motion_;
};

TEST_F(StanceRootTest, AFullWeightStanceFootDoesNotMoveHorizontallyAndTheRootHandsOver) {
  // The captured walk with its root dragged forward 0.05 units a frame: skating feet.
  Motion raw = motion_;
  const int T = raw.num_frames();
  for (int t = 0; t < T; ++t) raw.values(0, t) += 0.05 * t;
  // Left stance [40, 100), right stance [90, 150): a double support of 10 frames.
  ContactMask contacts = ContactMask::Constant(2, T, false);
  contacts.row(0).segment(40, 60).setConstant(true);
  contacts.row(1).segment(90, 60).setConstant(true);
  StanceRootOptions options;
  options.height = false;
  options.toe_pivot = false;       // the ball is the pivot
  options.release_height_m = 0.0;  // the stances end where the mask ends
  Motion anchored;
  StanceRootSummary summary;
  ASSERT_TRUE(AnchorRootToStance(skeleton_, raw, contacts, Eigen::Vector3d::Zero(),
                                 Eigen::Vector2d::Zero(), options, &anchored, &summary)
                  .ok());
  EXPECT_EQ(summary.stances, 2);
  const Eigen::Matrix3Xd left = Ball(anchored, 0), right = Ball(anchored, 1);
  // Weight 1 from frame 40 + edge_frames (ramp in from flight) to the double support
  // (left weight S((100 - t - 1/2) / 10) < 1 from 90 on): the step t -> t + 1 carries
  // the foot exactly, so its position does not change.
  for (int t = 46; t < 90; ++t) {
    EXPECT_LT(Eigen::Vector2d(left(0, t + 1) - left(0, t), left(2, t + 1) - left(2, t)).norm(), 1e-12) << t;
  }
  for (int t = 100; t < 144; ++t) {
    EXPECT_LT(Eigen::Vector2d(right(0, t + 1) - right(0, t), right(2, t + 1) - right(2, t)).norm(), 1e-12) << t;
  }
  // Height and angles untouched; the path starts where the raw root starts.
  EXPECT_EQ((anchored.values.bottomRows(anchored.num_channels() - 3) -
             raw.values.bottomRows(raw.num_channels() - 3)).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ((anchored.values.row(1) - raw.values.row(1)).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_DOUBLE_EQ(anchored.values(0, 0), raw.values(0, 0));
  EXPECT_DOUBLE_EQ(anchored.values(2, 0), raw.values(2, 0));
}

TEST_F(StanceRootTest, BetweenStancesTheRootKeepsTheAnchoredVelocity) {
  // Without any contact the raw steps are kept exactly.
  Motion raw = motion_;
  const int T = raw.num_frames();
  ContactMask none = ContactMask::Constant(2, T, false);
  Motion anchored;
  StanceRootSummary summary;
  StanceRootOptions options;
  ASSERT_TRUE(AnchorRootToStance(skeleton_, raw, none, Eigen::Vector3d::Zero(),
                                 Eigen::Vector2d::Zero(), options, &anchored, &summary)
                  .ok());
  EXPECT_LT((anchored.values - raw.values).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(summary.stances, 0);
  EXPECT_DOUBLE_EQ(summary.height_change_mean_m, 0.0);
  // One stance [30, 60): after it the root moves by the step of its last full-weight
  // frame (53: the ramp out is S((60 - t - 1/2) / 6)), the flight's constant horizontal
  // velocity.
  ContactMask one = none;
  one.row(0).segment(30, 30).setConstant(true);
  options.height = false;
  options.release_height_m = 0.0;
  ASSERT_TRUE(AnchorRootToStance(skeleton_, raw, one, Eigen::Vector3d::Zero(),
                                 Eigen::Vector2d::Zero(), options, &anchored, &summary)
                  .ok());
  const double step_x = anchored.values(0, 54) - anchored.values(0, 53);
  const double step_z = anchored.values(2, 54) - anchored.values(2, 53);
  for (int t = 60; t + 1 < T; ++t) {
    EXPECT_NEAR(anchored.values(0, t + 1) - anchored.values(0, t), step_x, 1e-12) << t;
    EXPECT_NEAR(anchored.values(2, t + 1) - anchored.values(2, t), step_z, 1e-12) << t;
  }
}

TEST_F(StanceRootTest, TheRootRisesByTheStanceFootsDepthBelowItsStanceHeight) {
  // Both feet in contact throughout, a level floor 10 cm above the lower ball's mean
  // height: the height correction is the weighted mean depth, smoothed (a constant
  // offset of the root by 0.1 m lifts every stance ball by the same 0.1 m).
  Motion raw = motion_;
  const int T = raw.num_frames();
  ContactMask both = ContactMask::Constant(2, T, true);
  const Eigen::Matrix3Xd left = Ball(raw, 0), right = Ball(raw, 1);
  const double level = 0.5 * (left.row(1).mean() + right.row(1).mean());
  StanceRootOptions options;
  options.horizontal = false;
  options.height = true;
  options.height_target = "ball";
  options.height_smoothing_s = 1e3;  // one constant lift over the whole clip
  Motion anchored;
  StanceRootSummary summary;
  ASSERT_TRUE(AnchorRootToStance(skeleton_, raw, both, Eigen::Vector3d(level + 0.1, 0.0, 0.0),
                                 Eigen::Vector2d::Zero(), options, &anchored, &summary)
                  .ok());
  // Both stances cover the clip with weight 1/2 in the middle; the mean lift is 0.1 m
  // up to the edge ramps' weighting.
  EXPECT_NEAR(summary.height_change_mean_m, 0.1, 0.01);
  const Eigen::Matrix3Xd lifted = Ball(anchored, 0);
  EXPECT_NEAR(lifted(1, T / 2) - left(1, T / 2), summary.height_change_mean_m, 0.01);
}

TEST_F(StanceRootTest, TheSupportTargetPutsTheLowestFootPointOnTheFloor) {
  // height_target "support": the lift is the mean depth of the lowest of the four foot
  // points below the floor (weights 1 but for the 6-frame ramps at the clip's ends).
  Motion raw = motion_;
  const int T = raw.num_frames();
  JointPositions joints;
  ASSERT_TRUE(ComputeJointPositions(skeleton_, raw, &joints).ok());
  const double floor_y = 0.25;
  double depth = 0.0;
  for (int t = 0; t < T; ++t) {
    double lowest = 1e9;
    for (const char* bone : {"lfoot", "rfoot", "ltoes", "rtoes"}) {
      lowest = std::min(lowest, joints.positions[skeleton_.BoneIndex(bone)](1, t));
    }
    depth += (floor_y - lowest) / T;
  }
  StanceRootOptions options;
  options.horizontal = false;
  options.height = true;
  options.height_smoothing_s = 1e3;
  Motion anchored;
  StanceRootSummary summary;
  ASSERT_TRUE(AnchorRootToStance(skeleton_, raw, ContactMask::Constant(2, T, true),
                                 Eigen::Vector3d(floor_y, 0.0, 0.0), Eigen::Vector2d(0.5, 0.5),
                                 options, &anchored, &summary)
                  .ok());
  // The stance heights (0.5 m) do not matter for this target.
  EXPECT_NEAR(summary.height_change_mean_m, depth, 0.002);
  EXPECT_NEAR((anchored.values(1, T / 2) - raw.values(1, T / 2)) * skeleton_.MetresPerUnit(),
              summary.height_change_mean_m, 1e-4);
}

TEST_F(StanceRootTest, KinematicStancesHoldTheLowerFootsPivot) {
  // Kinematic stances: weight 1 - S((h - 0.01) / 0.02) of each foot's height h.
  Motion raw = motion_;
  const int T = raw.num_frames();
  for (int t = 0; t < T; ++t) raw.values(0, t) += 0.05 * t;
  StanceRootOptions options;
  options.height = false;
  options.stance_source = "kinematic";
  options.toe_pivot = false;
  options.weight_smoothing_frames = 0.0;
  // A floor 10 m below every foot: no weight anywhere ...
  Motion anchored;
  StanceRootSummary summary;
  ASSERT_TRUE(AnchorRootToStance(skeleton_, raw, ContactMask::Constant(2, T, false),
                                 Eigen::Vector3d(-10.0, 0.0, 0.0), Eigen::Vector2d::Zero(), options,
                                 &anchored, &summary)
                  .ok());
  // ... and the raw steps are kept.
  EXPECT_DOUBLE_EQ(summary.anchored_share, 0.0);
  EXPECT_LT((anchored.values - raw.values).cwiseAbs().maxCoeff(), 1e-9);
  // A floor at +10 m: every foot is below ground: both weights 1, divided by their sum,
  // so the root step is the mean of the two balls' anchoring steps and the balls' mean
  // horizontal position stays where it starts.
  ASSERT_TRUE(AnchorRootToStance(skeleton_, raw, ContactMask::Constant(2, T, false),
                                 Eigen::Vector3d(10.0, 0.0, 0.0), Eigen::Vector2d::Zero(), options,
                                 &anchored, &summary)
                  .ok());
  EXPECT_DOUBLE_EQ(summary.anchored_share, 1.0);
  const Eigen::Matrix3Xd middle = 0.5 * (Ball(anchored, 0) + Ball(anchored, 1));
  for (int t = 1; t < T; ++t) {
    EXPECT_NEAR(middle(0, t), middle(0, 0), 1e-9) << t;
    EXPECT_NEAR(middle(2, t), middle(2, 0), 1e-9) << t;
  }
}

TEST_F(StanceRootTest, RefusesBadInput) {
  Motion anchored;
  StanceRootSummary summary;
  StanceRootOptions options;
  ContactMask wrong = ContactMask::Constant(2, 3, false);
  EXPECT_FALSE(AnchorRootToStance(skeleton_, motion_, wrong, Eigen::Vector3d::Zero(),
                                  Eigen::Vector2d::Zero(), options, &anchored, &summary)
                   .ok());
  options.height_smoothing_s = 0.0;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  options = StanceRootOptions();
  options.left_ball_bone = "nosuchbone";
  ContactMask none = ContactMask::Constant(2, motion_.num_frames(), false);
  const Status status = AnchorRootToStance(skeleton_, motion_, none, Eigen::Vector3d::Zero(),
                                           Eigen::Vector2d::Zero(), options, &anchored, &summary);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("nosuchbone"), std::string::npos);
}

}  // namespace
}  // namespace slds
