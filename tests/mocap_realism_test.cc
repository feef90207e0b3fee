#include <cmath>

#include <gtest/gtest.h>

#include "slds/mocap/realism.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

// The subject-35 skeleton standing in its rest pose for 30 frames.
void StandingMotion(Skeleton* skeleton, Motion* motion) {
  Motion clip;
  ASSERT_TRUE(ReadAsfAmc(testing::RepoCmuDir() + "/35.asf", testing::RepoCmuDir() + "/35_17.amc",
                         skeleton, &clip)
                  .ok());
  motion->channel_names = skeleton->ChannelNames();
  motion->values = Eigen::MatrixXd::Zero(skeleton->NumChannels(), 30);
}

TEST(MocapRealismTest, StandingStillNeitherSkatesNorPenetrates) {
  Skeleton skeleton;
  Motion motion;
  StandingMotion(&skeleton, &motion);
  RealismSummary summary;
  ASSERT_TRUE(ComputeRealism(skeleton, motion, RealismOptions(), &summary).ok());
  // In 35.asf's rest pose the legs spread and the right foot is 2.6 cm lower than the
  // left, so only the right foot (every frame) is within 2 cm of the floor.
  EXPECT_EQ(summary.contact_frames, 30);
  EXPECT_NEAR(summary.skating_mean_mps, 0.0, 1e-12);
  EXPECT_NEAR(summary.penetration_max_m, 0.0, 1e-12);
}

TEST(MocapRealismTest, SlidingAtHalfAMetrePerSecondSkatesAtHalfAMetrePerSecond) {
  Skeleton skeleton;
  Motion motion;
  StandingMotion(&skeleton, &motion);
  RealismSummary standing;
  ASSERT_TRUE(ComputeRealism(skeleton, motion, RealismOptions(), &standing).ok());
  const int tx = skeleton.ChannelOffsets()[0];  // root.tx
  const double units_per_frame = 0.5 / 120.0 / skeleton.MetresPerUnit();
  for (int t = 0; t < motion.num_frames(); ++t) motion.values(tx, t) = units_per_frame * t;
  RealismSummary summary;
  // A foot never stands still, so no floor can be fitted: the standing floor is given.
  const Status status = ComputeRealism(skeleton, motion, RealismOptions(), &summary);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(), "realism: fewer than 3 frames with a foot standing still "
                              "(slower than 0.300000 m/s); cannot fit a floor");
  RealismOptions options;
  options.fit_floor = false;
  options.floor = standing.floor;
  ASSERT_TRUE(ComputeRealism(skeleton, motion, options, &summary).ok());
  EXPECT_EQ(summary.contact_frames, 30);
  EXPECT_NEAR(summary.skating_mean_mps, 0.5, 1e-9);
  EXPECT_NEAR(summary.skating_p95_mps, 0.5, 1e-9);
}

TEST(MocapRealismTest, SinkingThreeCentimetresPenetratesThreeCentimetres) {
  Skeleton skeleton;
  Motion motion;
  StandingMotion(&skeleton, &motion);
  RealismSummary standing;
  ASSERT_TRUE(ComputeRealism(skeleton, motion, RealismOptions(), &standing).ok());
  const int ty = skeleton.ChannelOffsets()[0] + 1;  // root.ty
  motion.values.row(ty).setConstant(-0.03 / skeleton.MetresPerUnit());
  RealismOptions options;
  options.fit_floor = false;
  options.floor = standing.floor;
  RealismSummary sunk;
  ASSERT_TRUE(ComputeRealism(skeleton, motion, options, &sunk).ok());
  EXPECT_NEAR(sunk.penetration_mean_m, 0.03, 1e-9);
  EXPECT_NEAR(sunk.penetration_max_m, 0.03, 1e-9);
  // With its own fitted floor the sunken body stands on the ground again.
  ASSERT_TRUE(ComputeRealism(skeleton, motion, RealismOptions(), &sunk).ok());
  EXPECT_NEAR(sunk.penetration_max_m, 0.0, 1e-9);
}

TEST(MocapRealismTest, SharedWalkIsRealistic) {
  Skeleton skeleton;
  Motion motion;
  ASSERT_TRUE(ReadAsfAmc(testing::RepoCmuDir() + "/35.asf", testing::RepoCmuDir() + "/35_01.amc",
                         &skeleton, &motion)
                  .ok());
  RealismSummary summary;
  ASSERT_TRUE(ComputeRealism(skeleton, motion, RealismOptions(), &summary).ok());
  // Captured walking: feet in contact move slowly and stay within about 2 cm of the floor.
  EXPECT_LT(summary.skating_mean_mps, 0.4);
  EXPECT_LT(summary.penetration_max_m, 0.03);
  EXPECT_GT(summary.contact_frames, motion.num_frames() / 2);
}

TEST(MocapRealismTest, APopOfTenCentimetresIsAFootSpeedOfSixMetresPerSecond) {
  Skeleton skeleton;
  Motion motion;
  StandingMotion(&skeleton, &motion);
  motion.values = Eigen::MatrixXd::Zero(skeleton.NumChannels(), 100);
  const int tx = skeleton.ChannelOffsets()[0];  // root.tx
  // The whole body jumps 10 cm forward between frames 49 and 50: the central
  // differences of every foot point are 0.1 m / 2 frames = 6 m/s at 120 Hz at frames 49
  // and 50 and zero elsewhere, 8 of the 400 foot-point frames (2 %, so the 99th
  // percentile is a pop too).
  motion.values.row(tx).tail(50).setConstant(0.1 / skeleton.MetresPerUnit());
  RealismSummary summary;
  ASSERT_TRUE(ComputeRealism(skeleton, motion, RealismOptions(), &summary).ok());
  EXPECT_NEAR(summary.foot_speed_max_mps, 6.0, 1e-9);
  EXPECT_NEAR(summary.foot_speed_p99_mps, 6.0, 1e-9);
  // Standing still: no direction of travel, no heel strike, no landing height.
  EXPECT_EQ(summary.heel_strikes, 0);
  EXPECT_TRUE(std::isnan(summary.landing_ankle_height_m));
  // Without the jump nothing moves.
  motion.values.setZero();
  ASSERT_TRUE(ComputeRealism(skeleton, motion, RealismOptions(), &summary).ok());
  EXPECT_NEAR(summary.foot_speed_max_mps, 0.0, 1e-12);
}

TEST(MocapRealismTest, CapturedWalkLandsOnItsHeelsAFewCentimetresUp) {
  Skeleton skeleton;
  Motion motion;
  ASSERT_TRUE(ReadAsfAmc(testing::RepoCmuDir() + "/35.asf", testing::RepoCmuDir() + "/35_01.amc",
                         &skeleton, &motion)
                  .ok());
  RealismSummary summary;
  ASSERT_TRUE(ComputeRealism(skeleton, motion, RealismOptions(), &summary).ok());
  // A 2.6 s walk has about 4 heel strikes; the ankle (above the heel) lands between
  // 3 and 12 cm above the floor, and no foot point moves faster than 15 m/s.
  EXPECT_GE(summary.heel_strikes, 3);
  EXPECT_GT(summary.landing_ankle_height_m, 0.03);
  EXPECT_LT(summary.landing_ankle_height_m, 0.12);
  EXPECT_GT(summary.foot_speed_p99_mps, 1.0);
  EXPECT_LE(summary.foot_speed_p99_mps, summary.foot_speed_max_mps);
  EXPECT_LT(summary.foot_speed_max_mps, 15.0);
}

TEST(MocapRealismTest, ErrorsAreNamed) {
  Skeleton skeleton;
  Motion motion;
  StandingMotion(&skeleton, &motion);
  RealismOptions options;
  options.left_toe_bone = "lhallux";
  RealismSummary summary;
  Status status = ComputeRealism(skeleton, motion, options, &summary);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(), "realism: the skeleton has no bone 'lhallux'");
  options = RealismOptions();
  options.contact_height_m = 0.0;
  status = ComputeRealism(skeleton, motion, options, &summary);
  EXPECT_EQ(status.message(),
            "RealismOptions: floor_speed_mps and contact_height_m must be > 0");
}

}  // namespace
}  // namespace slds
