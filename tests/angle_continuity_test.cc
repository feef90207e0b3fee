#include "slds/mocap/angle_continuity.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "slds/mocap/kinematics.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

const std::string kSample = std::string(SLDS_SOURCE_DIR) + "/data/cmu/";

int Row(const Motion& motion, const std::string& name) {
  const auto it = std::find(motion.channel_names.begin(), motion.channel_names.end(), name);
  return it == motion.channel_names.end() ? -1 : static_cast<int>(it - motion.channel_names.begin());
}

double LargestStep(const Motion& motion, int row) {
  double largest = 0.0;
  for (int t = 1; t < motion.num_frames(); ++t) {
    largest = std::max(largest, std::abs(motion.values(row, t) - motion.values(row, t - 1)));
  }
  return largest;
}

TEST(AngleContinuity, RealBranchFlipOfATwoDofHandIsInterpolatedAndUnwrapped) {
  Skeleton skeleton;
  Motion motion;
  ASSERT_TRUE(ReadAsfAmc(kSample + "35.asf", kSample + "35_19.amc", &skeleton, &motion).ok());
  const int row = Row(motion, "rhand.rz");
  ASSERT_GE(row, 0);
  ASSERT_GT(LargestStep(motion, row), 170.0);  // the flip is in the shipped file
  const Motion original = motion;
  AngleContinuitySummary summary;
  ASSERT_TRUE(RepairAngleContinuity(skeleton, AngleContinuityOptions(), &motion, &summary).ok());
  EXPECT_LT(LargestStep(motion, row), 90.0);
  // Frames 104-109 are in a branch the two dofs cannot reach continuously; from 110 on
  // the values are the first branch minus 360 degrees.
  EXPECT_EQ(summary.interpolated_frames(), 6);
  EXPECT_EQ(summary.unrepaired_jumps(), 0);
  EXPECT_EQ(summary.unwraps(), motion.num_frames() - 110);
  for (int t = 110; t < motion.num_frames(); ++t) {
    EXPECT_NEAR(motion.values(row, t), original.values(row, t) + 360.0, 1e-9);
  }
  // Nothing else changed.
  for (int c = 0; c < motion.num_channels(); ++c) {
    if (c != row) EXPECT_EQ((motion.values.row(c) - original.values.row(c)).norm(), 0.0) << motion.channel_names[c];
  }
  ASSERT_EQ(summary.channels.size(), 1u);
  EXPECT_EQ(summary.channels[0].channel, "rhand.rz");
}

TEST(AngleContinuity, EulerFlipOfAThreeDofBoneIsTheSameRotationAndIsUndone) {
  Skeleton skeleton;
  Motion motion;
  ASSERT_TRUE(ReadAsfAmc(kSample + "35.asf", kSample + "35_01.amc", &skeleton, &motion).ok());
  const int rx = Row(motion, "lfemur.rx"), ry = Row(motion, "lfemur.ry"), rz = Row(motion, "lfemur.rz");
  ASSERT_TRUE(rx >= 0 && ry == rx + 1 && rz == rx + 2);
  const Motion original = motion;
  // Frames 100-139 written as the other Euler solution (and wrapped by -360 in x).
  for (int t = 100; t < 140; ++t) {
    motion.values(rx, t) = original.values(rx, t) + 180.0 - 360.0;
    motion.values(ry, t) = 180.0 - original.values(ry, t);
    motion.values(rz, t) = original.values(rz, t) + 180.0;
  }
  // The same pose: forward kinematics agree to rounding.
  JointPositions a, b;
  ASSERT_TRUE(ComputeJointPositions(skeleton, original, &a).ok());
  ASSERT_TRUE(ComputeJointPositions(skeleton, motion, &b).ok());
  for (size_t bone = 0; bone < a.positions.size(); ++bone) {
    EXPECT_LT((a.positions[bone] - b.positions[bone]).cwiseAbs().maxCoeff(), 1e-9);
  }
  AngleContinuitySummary summary;
  ASSERT_TRUE(RepairAngleContinuity(skeleton, AngleContinuityOptions(), &motion, &summary).ok());
  EXPECT_LT((motion.values - original.values).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(summary.euler_flips(), 3 * 40);
  EXPECT_EQ(summary.interpolated_frames(), 0);
}

TEST(AngleContinuity, CleanClipsAreUntouched) {
  for (const char* clip : {"35_01", "35_17", "35_18"}) {
    Skeleton skeleton;
    Motion motion;
    ASSERT_TRUE(ReadAsfAmc(kSample + "35.asf", kSample + clip + ".amc", &skeleton, &motion).ok());
    const Motion original = motion;
    AngleContinuitySummary summary;
    ASSERT_TRUE(RepairAngleContinuity(skeleton, AngleContinuityOptions(), &motion, &summary).ok());
    EXPECT_FALSE(summary.changed()) << clip << ": " << summary.BriefReport();
    EXPECT_EQ((motion.values - original.values).norm(), 0.0);
  }
}

TEST(AngleContinuity, PersistentJumpBeyondTheWindowIsReportedNotHidden) {
  Skeleton skeleton;
  Motion motion;
  ASSERT_TRUE(ReadAsfAmc(kSample + "35.asf", kSample + "35_01.amc", &skeleton, &motion).ok());
  const int row = Row(motion, "rhand.rx");
  for (int t = 200; t < motion.num_frames(); ++t) motion.values(row, t) += 150.0;
  AngleContinuitySummary summary;
  ASSERT_TRUE(RepairAngleContinuity(skeleton, AngleContinuityOptions(), &motion, &summary).ok());
  EXPECT_EQ(summary.unrepaired_jumps(), 1);
  EXPECT_EQ(summary.interpolated_frames(), 0);
}

TEST(AngleContinuity, BadOptionsAreAStatus) {
  Skeleton skeleton;
  Motion motion;
  ASSERT_TRUE(ReadAsfAmc(kSample + "35.asf", kSample + "35_01.amc", &skeleton, &motion).ok());
  AngleContinuityOptions options;
  options.max_step_degrees_at_120hz = 0.0;
  EXPECT_FALSE(RepairAngleContinuity(skeleton, options, &motion, nullptr).ok());
  options = AngleContinuityOptions();
  options.max_interpolated_seconds = -1.0;
  EXPECT_FALSE(RepairAngleContinuity(skeleton, options, &motion, nullptr).ok());
}

}  // namespace
}  // namespace slds
