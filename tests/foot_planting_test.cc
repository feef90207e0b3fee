// Tests of gait/foot_planting on the shipped skeleton data/cmu/35.asf and walk 35_01.
#include "slds/gait/foot_planting.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "slds/mocap/kinematics.h"
#include "slds/mocap/motion.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

class FootPlantingTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string asf, amc;
    const std::string missing = testing::MissingShippedClip("35_01", &asf, &amc);
    if (!missing.empty()) GTEST_SKIP() << missing;
    ASSERT_TRUE(ReadAsfAmc(asf, amc, &skeleton_, &motion_).ok());
    ball_[0] = skeleton_.BoneIndex("lfoot");
    ball_[1] = skeleton_.BoneIndex("rfoot");
    ASSERT_GE(ball_[0], 0);
    ASSERT_GE(ball_[1], 0);
  }
  Eigen::Matrix3Xd Ball(const Motion& motion, int foot) const {
    JointPositions joints;
    EXPECT_TRUE(ComputeJointPositions(skeleton_, motion, &joints).ok());
    return joints.positions[ball_[foot]];
  }
  Eigen::Matrix3Xd Toe(const Motion& motion, int foot) const {
    JointPositions joints;
    EXPECT_TRUE(ComputeJointPositions(skeleton_, motion, &joints).ok());
    return joints.positions[skeleton_.BoneIndex(foot == 0 ? "ltoes" : "rtoes")];
  }
  Skeleton skeleton_;
  Motion motion_;
  int ball_[2] = {-1, -1};
};

TEST(ContactRunsTest, RunsOfTrueAtLeastMinLengthInTimeOrder) {
  ContactMask mask = ContactMask::Constant(2, 12, false);
  mask.row(0).segment(0, 3).setConstant(true);   // [0, 3)
  mask.row(0).segment(5, 2).setConstant(true);   // [5, 7): too short for 3
  mask.row(0).segment(9, 3).setConstant(true);   // [9, 12): runs to the end
  const std::vector<std::pair<int, int>> runs = ContactRuns(mask, 0, 3);
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0], std::make_pair(0, 3));
  EXPECT_EQ(runs[1], std::make_pair(9, 12));
  EXPECT_EQ(ContactRuns(mask, 0, 2).size(), 3u);
  EXPECT_TRUE(ContactRuns(mask, 1, 1).empty());
}

TEST_F(FootPlantingTest, APlantedBallStaysOnItsTargetAndFramesBeforeItAreUntouched) {
  // The captured walk with its root dragged forward: a skating foot.
  Motion raw = motion_;
  const int tx = 0;  // root.tx is the first channel of a CMU skeleton
  ASSERT_EQ(raw.channel_names[tx], "root.tx");
  for (int t = 0; t < raw.num_frames(); ++t) raw.values(tx, t) += 0.05 * t;
  const int T = raw.num_frames();
  ContactMask contacts = ContactMask::Constant(2, T, false);
  const int begin = 60, end = 110;
  contacts.row(0).segment(begin, end - begin).setConstant(true);
  contacts.row(1).segment(begin + 20, 15).setConstant(true);  // double support inside
  // A level floor 5 mm below every foot point of the clip, so that no point needs
  // holding above it; the plants lift the balls 3 and 3.5 cm above it.
  double lowest = 1e9;
  for (int f = 0; f < 2; ++f) {
    lowest = std::min({lowest, Ball(raw, f).row(1).minCoeff(), Toe(raw, f).row(1).minCoeff()});
  }
  const Eigen::Vector3d floor(lowest - 0.005, 0.0, 0.0);
  const Eigen::Vector2d stance(0.03, 0.035);
  FootPlantingOptions options;
  Motion planted;
  FootPlantingSummary summary;
  const Status status = PlantFeet(skeleton_, raw, contacts, floor, stance, options, &planted, &summary);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(summary.plants, 2);
  EXPECT_EQ(summary.unconverged_frames, 0);
  EXPECT_LT(summary.max_constraint_error_m, 1e-9);
  const Eigen::Matrix3Xd left = Ball(planted, 0), right = Ball(planted, 1);
  const Eigen::Matrix3Xd raw_left = Ball(raw, 0);
  for (int t = begin; t < end; ++t) {
    EXPECT_LT((left.col(t) - left.col(begin)).cwiseAbs().maxCoeff(), 1e-9) << t;
  }
  // On the floor at the stance height, horizontally where the raw ball touched down
  // (no correction before the plant).
  EXPECT_NEAR(left(1, begin), floor[0] + stance[0], 1e-9);
  EXPECT_NEAR(left(0, begin), raw_left(0, begin), 1e-9);
  EXPECT_NEAR(left(2, begin), raw_left(2, begin), 1e-9);
  for (int t = begin + 20; t < begin + 35; ++t) {
    EXPECT_LT((right.col(t) - right.col(begin + 20)).cwiseAbs().maxCoeff(), 1e-9) << t;
    EXPECT_NEAR(right(1, t), floor[0] + stance[1], 1e-9);
  }
  // Before the first blend window and the reach of the root smoothing (3 sigma)
  // nothing changes.
  const int untouched = begin - options.blend_frames - static_cast<int>(std::ceil(3 * options.root_smoothing_frames));
  ASSERT_GT(untouched, 10);
  for (int t = 0; t < untouched; ++t) {
    EXPECT_LT((planted.values.col(t) - raw.values.col(t)).cwiseAbs().maxCoeff(), 1e-12) << t;
  }
  // The pose change is the RMS of the non-root channels' differences.
  double sum = 0;
  int count = 0;
  for (int c = 0; c < raw.num_channels(); ++c) {
    if (raw.channel_names[c].rfind("root.", 0) == 0) continue;
    sum += (planted.values.row(c) - raw.values.row(c)).squaredNorm();
    count += T;
  }
  EXPECT_NEAR(summary.pose_change_rms_deg, std::sqrt(sum / count), 1e-12);
  EXPECT_GT(summary.pose_change_rms_deg, 0.0);
}

// The analytic leg Jacobian (world axes of the dofs) against forward differences: the
// same plants solved either way give the same motion.
TEST_F(FootPlantingTest, AnalyticJacobianAgreesWithNumericDerivatives) {
  Motion raw = motion_;
  for (int t = 0; t < raw.num_frames(); ++t) raw.values(0, t) += 0.05 * t;
  ContactMask contacts = ContactMask::Constant(2, raw.num_frames(), false);
  contacts.row(0).segment(40, 40).setConstant(true);
  contacts.row(1).segment(70, 30).setConstant(true);
  const Eigen::Vector3d floor(Ball(raw, 0).row(1).minCoeff() - 0.02, 0.0, 0.0);
  FootPlantingOptions analytic, numeric;
  numeric.analytic_jacobian = false;
  Motion a, n;
  FootPlantingSummary sa, sn;
  ASSERT_TRUE(PlantFeet(skeleton_, raw, contacts, floor, Eigen::Vector2d(0.02, 0.02), analytic, &a, &sa).ok());
  ASSERT_TRUE(PlantFeet(skeleton_, raw, contacts, floor, Eigen::Vector2d(0.02, 0.02), numeric, &n, &sn).ok());
  EXPECT_LT(sa.max_constraint_error_m, 1e-9);
  EXPECT_LT(sn.max_constraint_error_m, 1e-9);
  // Both meet the same constraints with the least weighted change; they differ only
  // through the finite-difference error of the numeric steps (about 1e-6 degrees).
  EXPECT_LT((a.values - n.values).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_NEAR(sa.pose_change_rms_deg, sn.pose_change_rms_deg, 1e-4);
}

TEST_F(FootPlantingTest, AFootAlreadyStandingOnItsTargetIsNotMoved) {
  // One frame held still: the ball does not move; put the floor at its stance height.
  const int T = 40;
  Motion still = motion_;
  still.values = motion_.values.col(30).replicate(1, T);
  const Eigen::Matrix3Xd ball = Ball(still, 0);
  // The floor 1 mm below the lowest foot point, the stance height the ball's height.
  double lowest = 1e9;
  for (int f = 0; f < 2; ++f) {
    lowest = std::min({lowest, Ball(still, f)(1, 0), Toe(still, f)(1, 0)});
  }
  const Eigen::Vector3d floor(lowest - 0.001, 0.0, 0.0);
  const Eigen::Vector2d stance(ball(1, 0) - floor[0], 0.02);
  ContactMask contacts = ContactMask::Constant(2, T, false);
  contacts.row(0).segment(10, 20).setConstant(true);
  Motion planted;
  FootPlantingSummary summary;
  ASSERT_TRUE(PlantFeet(skeleton_, still, contacts, floor, stance, FootPlantingOptions(), &planted,
                        &summary).ok());
  EXPECT_LT((planted.values - still.values).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(summary.pose_change_rms_deg, 1e-9);
  EXPECT_EQ(summary.planted_frames, 20);
}

// The horizontal speed of a ball track at frame t (central differences, m/s).
double Speed(const Eigen::Matrix3Xd& p, int t, double rate) {
  const int a = std::max(0, t - 1), c = std::min(static_cast<int>(p.cols()) - 1, t + 1);
  return Eigen::Vector2d(p(0, c) - p(0, a), p(2, c) - p(2, a)).norm() * rate / (c - a);
}

TEST_F(FootPlantingTest, ALandedBallStaysAtTheHeightItTouchedDownAt) {
  Motion raw = motion_;
  for (int t = 0; t < raw.num_frames(); ++t) raw.values(0, t) += 0.05 * t;
  ContactMask contacts = ContactMask::Constant(2, raw.num_frames(), false);
  const int begin = 60, end = 110;
  contacts.row(0).segment(begin, end - begin).setConstant(true);
  double lowest = 1e9;
  for (int f = 0; f < 2; ++f) {
    lowest = std::min({lowest, Ball(raw, f).row(1).minCoeff(), Toe(raw, f).row(1).minCoeff()});
  }
  const Eigen::Vector3d floor(lowest - 0.005, 0.0, 0.0);
  // A stance height of 0: the ball landed above it, so it stays where it landed
  // ("landed"); "stance" would drop it to the floor.
  FootPlantingOptions options;
  options.plant_height = "landed";
  Motion planted;
  FootPlantingSummary summary;
  ASSERT_TRUE(PlantFeet(skeleton_, raw, contacts, floor, Eigen::Vector2d::Zero(), options, &planted,
                        &summary).ok());
  const Eigen::Matrix3Xd left = Ball(planted, 0), raw_left = Ball(raw, 0);
  ASSERT_GT(raw_left(1, begin), floor[0] + 0.01);
  for (int t = begin; t < end; ++t) {
    EXPECT_LT((left.col(t) - raw_left.col(begin)).cwiseAbs().maxCoeff(), 1e-9) << t;
  }
}

TEST_F(FootPlantingTest, APlantWhereTheRawFootAlreadyStandsIsLeftAlone) {
  // The captured walk: find a run of 20 frames where the left ball is slow and low.
  const Eigen::Matrix3Xd ball = Ball(motion_, 0);
  // The floor 2 mm below every foot point, so that no point needs holding above it.
  double floor_height = 1e9;
  for (int f = 0; f < 2; ++f) {
    floor_height = std::min({floor_height, Ball(motion_, f).row(1).minCoeff(), Toe(motion_, f).row(1).minCoeff()});
  }
  floor_height -= 0.002;
  const double rate = motion_.sample_rate_hz;
  int begin = -1;
  for (int t = 1; t + 20 < motion_.num_frames() && begin < 0; ++t) {
    bool stands = true;
    for (int k = t; k < t + 20 && stands; ++k) {
      stands = Speed(ball, k, rate) < 0.3 && ball(1, k) - floor_height < 0.06;
    }
    if (stands) begin = t;
  }
  ASSERT_GE(begin, 0) << "no standing left foot in 35_01";
  ContactMask contacts = ContactMask::Constant(2, motion_.num_frames(), false);
  contacts.row(0).segment(begin, 20).setConstant(true);
  const Eigen::Vector3d floor(floor_height, 0.0, 0.0);
  FootPlantingOptions options;
  options.own_plant_height_m = 0.06;
  options.own_plant_speed_mps = 0.3;
  Motion planted;
  FootPlantingSummary summary;
  ASSERT_TRUE(PlantFeet(skeleton_, motion_, contacts, floor, Eigen::Vector2d(0.02, 0.02), options,
                        &planted, &summary).ok());
  EXPECT_EQ(summary.plants, 1);
  EXPECT_EQ(summary.own_plants, 1);
  EXPECT_EQ(summary.planted_frames, 0);
  // keep_above_floor may still lift a toe below the floor: none is, by the floor chosen.
  EXPECT_LT((planted.values - motion_.values).cwiseAbs().maxCoeff(), 1e-12);
  // Without the thresholds the same plant is enforced (the captured foot creeps).
  options.own_plant_height_m = options.own_plant_speed_mps = 0.0;
  ASSERT_TRUE(PlantFeet(skeleton_, motion_, contacts, floor, Eigen::Vector2d(0.02, 0.02), options,
                        &planted, &summary).ok());
  EXPECT_EQ(summary.own_plants, 0);
  EXPECT_GT((planted.values - motion_.values).cwiseAbs().maxCoeff(), 1e-6);
}

TEST_F(FootPlantingTest, BadInputGetsAClearError) {
  Motion planted;
  FootPlantingSummary summary;
  ContactMask contacts = ContactMask::Constant(2, 3, false);
  Status status = PlantFeet(skeleton_, motion_, contacts, Eigen::Vector3d::Zero(),
                            Eigen::Vector2d::Zero(), FootPlantingOptions(), &planted, &summary);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("contact mask has 3 frames"), std::string::npos) << status.message();
  FootPlantingOptions options;
  options.left_leg_bones = {"no_such_bone"};
  contacts = ContactMask::Constant(2, motion_.num_frames(), false);
  status = PlantFeet(skeleton_, motion_, contacts, Eigen::Vector3d::Zero(), Eigen::Vector2d::Zero(),
                     options, &planted, &summary);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("no_such_bone"), std::string::npos) << status.message();
  options = FootPlantingOptions();
  options.plant_height = "floating";
  status = PlantFeet(skeleton_, motion_, contacts, Eigen::Vector3d::Zero(), Eigen::Vector2d::Zero(),
                     options, &planted, &summary);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("plant_height must be \"landed\" or \"stance\""), std::string::npos)
      << status.message();
}

}  // namespace
}  // namespace slds
