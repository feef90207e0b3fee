#include <cmath>
#include <filesystem>
#include <iostream>
#include <random>

#include <gtest/gtest.h>

#include "slds/mocap/bvh.h"
#include "slds/mocap/kinematics.h"
#include "slds/models/file_util.h"
#include "tests/mocap_test_edit.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

TEST(BvhTest, EulerZyxAnglesRebuildTheRotation) {
  std::mt19937_64 generator(11);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Matrix3d r = AxisRotation(2, angle(generator)) *
                              AxisRotation(1, angle(generator) / 2) *
                              AxisRotation(0, angle(generator));
    const Eigen::Vector3d xyz = EulerZyxAngles(r);
    const Eigen::Matrix3d back = AxisRotation(2, xyz[2]) * AxisRotation(1, xyz[1]) *
                                 AxisRotation(0, xyz[0]);
    EXPECT_LT((back - r).norm(), 1e-12);
  }
  // Gimbal lock: y = +-90 degrees.
  for (const double y : {M_PI / 2, -M_PI / 2}) {
    const Eigen::Matrix3d r = AxisRotation(2, 0.3) * AxisRotation(1, y) * AxisRotation(0, -0.7);
    const Eigen::Vector3d xyz = EulerZyxAngles(r);
    const Eigen::Matrix3d back = AxisRotation(2, xyz[2]) * AxisRotation(1, xyz[1]) *
                                 AxisRotation(0, xyz[0]);
    EXPECT_LT((back - r).norm(), 1e-9);
  }
}

// Writes the clip as BVH, reads it back with ReadBvh and checks that BVH forward
// kinematics puts every joint where Acclaim forward kinematics puts it.
void ExpectBvhMatchesAmc(const Skeleton& skeleton, const Motion& motion, const std::string& name) {
  const std::string path = testing::TempPath(name + ".bvh");
  ASSERT_TRUE(WriteBvh(path, skeleton, motion).ok());
  BvhMotion bvh;
  const Status status = ReadBvh(path, &bvh);
  ASSERT_TRUE(status.ok()) << status;
  ASSERT_EQ(bvh.num_frames(), motion.num_frames());
  ASSERT_EQ(static_cast<int>(bvh.joints.size()), skeleton.num_bones());
  EXPECT_NEAR(bvh.frame_time, 1.0 / 120.0, 1e-11);  // 9 printed digits.
  JointPositions amc;
  ASSERT_TRUE(ComputeJointPositions(skeleton, motion, &amc).ok());
  std::vector<Eigen::Matrix3Xd> joints, end_sites;
  ComputeBvhPositions(bvh, &joints, &end_sites);
  double worst = 0.0;
  for (size_t j = 0; j < bvh.joints.size(); ++j) {
    const int b = skeleton.BoneIndex(bvh.joints[j].name);
    ASSERT_GE(b, 0) << bvh.joints[j].name;
    const Bone& bone = skeleton.bones[b];
    // A BVH joint sits at the start of its bone = the end of the parent bone.
    const Eigen::Matrix3Xd& start = amc.positions[bone.parent < 0 ? b : bone.parent];
    worst = std::max(worst, (joints[j] - start).cwiseAbs().maxCoeff());
    if (bvh.joints[j].has_end_site) {
      EXPECT_TRUE(bone.children.empty());
      worst = std::max(worst, (end_sites[j] - amc.positions[b]).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst, 1e-6) << "metres";
  std::cout << name << ": largest BVH - AMC joint position difference " << worst << " m\n";
}

TEST(BvhTest, HandBuiltSkeletonRoundTrips) {
  const char asf[] =
      ":units\n  length 0.45\n  angle deg\n"
      ":root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n  orientation 0 0 0\n"
      ":bonedata\n"
      "  begin\n    name a\n    direction 0.6 0 0.8\n    length 10\n    axis 10 20 30 XYZ\n"
      "    dof rx ry rz\n  end\n"
      "  begin\n    name b\n    direction 0 -1 0\n    length 5\n    axis -90 0 40 ZXY\n"
      "    dof rz rx\n  end\n"
      "  begin\n    name c\n    direction 1 0 0\n    length 3\n    axis 0 0 0 XYZ\n  end\n"
      ":hierarchy\n  begin\n    root a c\n    a b\n  end\n";
  Skeleton skeleton;
  ASSERT_TRUE(ParseAsf(asf, "hand.asf", &skeleton).ok());
  Motion motion;
  motion.channel_names = skeleton.ChannelNames();
  std::mt19937_64 generator(2);
  std::uniform_real_distribution<double> uniform(-170.0, 170.0);
  motion.values.resize(skeleton.NumChannels(), 20);
  for (int i = 0; i < motion.values.size(); ++i) motion.values(i) = uniform(generator);
  ExpectBvhMatchesAmc(skeleton, motion, "hand");
  // The file has the structure tools expect.
  std::string text;
  ASSERT_TRUE(ReadFileToString(testing::TempPath("hand.bvh"), &text).ok());
  EXPECT_EQ(text.rfind("HIERARCHY\nROOT root\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition "
                       "Yposition Zposition Zrotation Yrotation Xrotation\n  JOINT a\n", 0),
            0u);
  EXPECT_NE(text.find("MOTION\nFrames: 20\nFrame Time: 0.00833333333\n"), std::string::npos);
}

TEST(BvhTest, SharedWalkRoundTripsWithin1e6Metres) {
  const std::string dir = testing::RepoCmuDir();
  Skeleton skeleton;
  Motion motion;
  ASSERT_TRUE(ReadAsfAmc(dir + "/35.asf", dir + "/35_01.amc", &skeleton, &motion).ok());
  ExpectBvhMatchesAmc(skeleton, motion, "35_01");
}

TEST(BvhTest, EverySharedClipRoundTripsWithin1e6Metres) {
  const std::string dir = testing::SharedCmuDir();
  SLDS_SKIP_IF_EMPTY(dir, "shared CMU data");
  int clips = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string clip = entry.path().stem().string();
    if (entry.path().extension() != ".amc") continue;
    Skeleton skeleton;
    Motion motion;
    ASSERT_TRUE(ReadAsfAmc(dir + "/" + clip.substr(0, 2) + ".asf", entry.path().string(),
                           &skeleton, &motion)
                    .ok());
    ExpectBvhMatchesAmc(skeleton, motion, clip);
    ++clips;
  }
  EXPECT_EQ(clips, 19);  // SOURCES.md: 19 trials.
}

std::string BvhError(const std::string& text) {
  BvhMotion bvh;
  const Status status = ParseBvh(text, "bad.bvh", &bvh);
  EXPECT_FALSE(status.ok());
  EXPECT_TRUE(bvh.joints.empty());
  return status.message();
}

const char kSmallBvh[] =
    "HIERARCHY\n"
    "ROOT hips\n"
    "{\n"
    "  OFFSET 0 0 0\n"
    "  CHANNELS 3 Xposition Yposition Zposition\n"
    "  End Site\n"
    "  {\n"
    "    OFFSET 0 1 0\n"
    "  }\n"
    "}\n"
    "MOTION\n"
    "Frames: 2\n"
    "Frame Time: 0.5\n"
    "1 2 3\n"
    "4 5 6\n";

TEST(BvhTest, ReaderAcceptsASmallFileAndRejectsBrokenOnes) {
  BvhMotion bvh;
  ASSERT_TRUE(ParseBvh(kSmallBvh, "small.bvh", &bvh).ok());
  EXPECT_EQ(bvh.values(2, 1), 6.0);
  std::vector<Eigen::Matrix3Xd> joints, sites;
  ComputeBvhPositions(bvh, &joints, &sites);
  EXPECT_EQ(sites[0].col(1), Eigen::Vector3d(4, 6, 6));
  using testing::Replace;
  EXPECT_EQ(BvhError(""), "bad.bvh: empty file (expected a BVH hierarchy)");
  EXPECT_EQ(BvhError(Replace(kSmallBvh, "4 5 6\n", "4 5\n")),
            "bad.bvh line 14: MOTION: expected 2 frames of 3 values, found 5 values");
  EXPECT_EQ(BvhError(Replace(kSmallBvh, "Yposition", "Wposition")),
            "bad.bvh line 5: CHANNELS: expected Xposition ... Zrotation, found 'Wposition'");
  EXPECT_EQ(BvhError(Replace(kSmallBvh, "OFFSET 0 1 0", "OFFSET 0 x 0")),
            "bad.bvh line 8: End Site OFFSET: expected a finite number, found 'x'");
  EXPECT_EQ(BvhError(Replace(kSmallBvh, "4 5 6\n", "4 5 nan\n")),
            "bad.bvh line 15: frame 2: expected a finite number, found 'nan'");
  EXPECT_EQ(BvhError(Replace(kSmallBvh, "1 2 3\n4 5 6\n", "1 2 3 4\n5 6\n")),
            "bad.bvh line 14: expected frame 2 to start a new line");
}

}  // namespace
}  // namespace slds
