#include <cmath>
#include <filesystem>
#include <iostream>
#include <random>

#include <gtest/gtest.h>

#include "slds/base/file_util.h"
#include "slds/mocap/bvh.h"
#include "slds/mocap/kinematics.h"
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

// The converted skeleton's Acclaim forward kinematics puts every BVH joint where the
// BVH's own forward kinematics puts it: joint j is the start of bone j (the end of its
// parent bone or connector), an end site the end of its leaf bone.
double WorstConversionError(const BvhMotion& bvh, const Skeleton& skeleton, const Motion& motion,
                            double metres_per_unit) {
  JointPositions amc;
  EXPECT_TRUE(ComputeJointPositions(skeleton, motion, &amc).ok());
  std::vector<Eigen::Matrix3Xd> joints, end_sites;
  ComputeBvhPositions(bvh, &joints, &end_sites);
  double worst = 0.0;
  for (size_t j = 0; j < bvh.joints.size(); ++j) {
    const int b = skeleton.BoneIndex(bvh.joints[j].name);
    if (b < 0) {
      ADD_FAILURE() << "no bone for joint " << bvh.joints[j].name;
      continue;
    }
    const Bone& bone = skeleton.bones[b];
    const Eigen::Matrix3Xd& start = amc.positions[bone.parent < 0 ? b : bone.parent];
    const double error = (joints[j] * metres_per_unit - start).cwiseAbs().maxCoeff();
    if (error > 1e-9) std::cout << "joint " << bvh.joints[j].name << ": " << error << " m\n";
    worst = std::max(worst, error);
    if (bvh.joints[j].has_end_site) {
      worst = std::max(worst,
                       (end_sites[j] * metres_per_unit - amc.positions[b]).cwiseAbs().maxCoeff());
    }
  }
  return worst;
}

const char kBranchingBvh[] =
    "HIERARCHY\n"
    "ROOT pelvis\n{\n  OFFSET 1 2 3\n"
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
    "  JOINT leg_l\n  {\n    OFFSET 10 -5 0\n    CHANNELS 3 Xrotation Yrotation Zrotation\n"
    "    JOINT shin_l\n    {\n      OFFSET 0 -40 1\n      CHANNELS 2 Zrotation Xrotation\n"
    "      End Site\n      {\n        OFFSET 0 -42 0\n      }\n    }\n  }\n"
    "  JOINT leg_r\n  {\n    OFFSET -10 -5 0\n    CHANNELS 3 Yrotation Zrotation Xrotation\n"
    "    End Site\n    {\n      OFFSET 0 -80 0\n    }\n  }\n"
    "  JOINT spine\n  {\n    OFFSET 0 0 0\n    CHANNELS 3 Zrotation Yrotation Xrotation\n"
    "    JOINT neck\n    {\n      OFFSET 0 50 0\n      CHANNELS 1 Yrotation\n"
    "      End Site\n      {\n        OFFSET 0 10 0\n      }\n    }\n"
    "    JOINT arm\n    {\n      OFFSET 20 45 0\n      CHANNELS 0\n"
    "      End Site\n      {\n        OFFSET 30 0 0\n      }\n    }\n  }\n"
    "}\n"
    "MOTION\nFrames: 2\nFrame Time: 0.0333333\n";

TEST(BvhTest, ConvertedSkeletonReproducesBvhKinematics) {
  // Random angles and root positions on a skeleton with branching offsets (connectors),
  // an identity-offset child, mixed channel orders, a zero-channel joint and end sites.
  std::string text = kBranchingBvh;
  BvhMotion shape;
  ASSERT_TRUE(ParseBvh(text + "0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n"
                              "0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n",
                       "b.bvh", &shape)
                  .ok());
  BvhMotion bvh = shape;
  std::mt19937_64 generator(5);
  std::uniform_real_distribution<double> uniform(-170.0, 170.0);
  bvh.values.resize(bvh.NumChannels(), 30);
  for (int i = 0; i < bvh.values.size(); ++i) bvh.values(i) = uniform(generator);
  BvhSkeletonOptions options;
  options.metres_per_unit = 0.01;
  Skeleton skeleton;
  Motion motion;
  BvhSkeletonSummary summary;
  const Status status = BvhToSkeleton(bvh, options, &skeleton, &motion, &summary);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(skeleton.source, SkeletonSource::kBvh);
  EXPECT_EQ(skeleton.root_name, "pelvis");
  EXPECT_EQ(skeleton.BoneIndex("pelvis"), 0);
  EXPECT_EQ(motion.sample_rate_hz, 30.0);  // 0.0333333 s rounds to 30 Hz.
  // Root: 3 connectors (leg_l, leg_r; spine has offset 0); spine: 2 (neck, arm).
  EXPECT_EQ(summary.connector_bones, 4);
  EXPECT_GE(skeleton.BoneIndex("pelvis>leg_l"), 0);
  EXPECT_EQ(skeleton.BoneIndex("pelvis>spine"), -1);
  // Rotation dofs are the channels reversed: "Zrotation Xrotation" -> dof rx rz.
  const Bone& shin = skeleton.bones[skeleton.BoneIndex("shin_l")];
  ASSERT_EQ(shin.dofs.size(), 2u);
  EXPECT_EQ(shin.dofs[0], Dof::kRx);
  EXPECT_EQ(shin.dofs[1], Dof::kRz);
  EXPECT_LT(WorstConversionError(bvh, skeleton, motion, 0.01), 1e-9);

  // Written back (the source layout) and read again: the same file, same kinematics.
  BvhMotion back;
  ASSERT_TRUE(MotionToBvh(skeleton, motion, BvhWriteOptions(), &back).ok());
  ASSERT_EQ(back.joints.size(), bvh.joints.size());
  for (size_t j = 0; j < bvh.joints.size(); ++j) {
    EXPECT_EQ(back.joints[j].name, bvh.joints[j].name);
    EXPECT_EQ(back.joints[j].parent, bvh.joints[j].parent);
    EXPECT_EQ(back.joints[j].channels, bvh.joints[j].channels) << bvh.joints[j].name;
  }
  std::vector<Eigen::Matrix3Xd> a, a_sites, b, b_sites;
  ComputeBvhPositions(bvh, &a, &a_sites);
  ComputeBvhPositions(back, &b, &b_sites);
  for (size_t j = 0; j < a.size(); ++j) EXPECT_LT((a[j] - b[j]).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ((back.values - bvh.values).cwiseAbs().maxCoeff(), 0.0);
}

TEST(BvhTest, ConverterRefusesWhatTheSkeletonCannotHold) {
  const std::string text = kBranchingBvh;
  const std::string frames =
      "0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n";
  auto convert = [](const std::string& contents, double metres_per_unit) {
    BvhMotion bvh;
    EXPECT_TRUE(ParseBvh(contents, "b.bvh", &bvh).ok());
    BvhSkeletonOptions options;
    options.metres_per_unit = metres_per_unit;
    Skeleton skeleton;
    Motion motion;
    return BvhToSkeleton(bvh, options, &skeleton, &motion, nullptr).message();
  };
  // A non-root joint whose position channel moves.
  std::string moving = testing::Replace(text, "CHANNELS 1 Yrotation", "CHANNELS 2 Xposition Yrotation");
  EXPECT_EQ(convert(moving + "0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n"
                             "0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 3 0\n", 0.01),
            "bvh: joint 'neck' translates (its Xposition channel varies over the clip); only "
            "the root joint may");
  // The body above is 147 units tall: centimetres. One 0.3 units tall has no plausible unit.
  {
    BvhMotion bvh;
    ASSERT_TRUE(ParseBvh(text + frames, "b.bvh", &bvh).ok());
    Skeleton skeleton;
    Motion motion;
    BvhSkeletonSummary summary;
    ASSERT_TRUE(BvhToSkeleton(bvh, BvhSkeletonOptions(), &skeleton, &motion, &summary).ok());
    EXPECT_EQ(summary.metres_per_unit, 0.01);
    EXPECT_NEAR(summary.body_size_units, 147.0, 1e-12);
  }
  EXPECT_EQ(convert("HIERARCHY\nROOT a\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition "
                    "Zposition\n  JOINT b\n  {\n    OFFSET 0 0.3 0\n    CHANNELS 1 Xrotation\n"
                    "    End Site\n    {\n      OFFSET 0 0 0\n    }\n  }\n}\nMOTION\nFrames: 1\n"
                    "Frame Time: 0.01\n0 1 0 0\n",
                    0.0),
            "bvh: cannot tell the length unit: the body is 0.3 units tall, which is 1.0-2.5 m "
            "in none of m, cm, mm and inches; give the metres per unit");
}

TEST(BvhTest, BandaiClipsConvertAndKeepTheirKinematics) {
  const std::string dir = testing::SharedBandaiDir();
  SLDS_SKIP_IF_EMPTY(dir, "../shared/data/bandai");
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".bvh") continue;
    BvhMotion bvh;
    ASSERT_TRUE(ReadBvh(entry.path().string(), &bvh).ok());
    Skeleton skeleton;
    Motion motion;
    BvhSkeletonSummary summary;
    const Status status =
        ReadBvhClip(entry.path().string(), BvhSkeletonOptions(), &skeleton, &motion, &summary);
    ASSERT_TRUE(status.ok()) << status;
    // SOURCES.md: centimetres, 30 fps, joint_Root an identity above Hips.
    EXPECT_EQ(summary.metres_per_unit, 0.01) << entry.path() << ": " << summary.BriefReport();
    EXPECT_EQ(motion.sample_rate_hz, 30.0);
    ASSERT_EQ(summary.dropped_joints, std::vector<std::string>{"joint_Root"});
    EXPECT_EQ(skeleton.root_name, "Hips");
    // The dropped root has no bone; every other joint does.
    bvh.joints.erase(bvh.joints.begin());
    for (BvhJoint& joint : bvh.joints) --joint.parent;
    Eigen::MatrixXd values = bvh.values.bottomRows(bvh.values.rows() - 6);
    bvh.values = values;
    EXPECT_LT(WorstConversionError(bvh, skeleton, motion, 0.01), 1e-9) << entry.path();
    ++files;
  }
  EXPECT_EQ(files, 14);  // SOURCES.md: 14 files.
}

}  // namespace
}  // namespace slds
