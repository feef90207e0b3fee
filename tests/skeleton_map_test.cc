#include "slds/mocap/skeleton_map.h"

#include <cmath>
#include <filesystem>
#include <map>

#include <gtest/gtest.h>

#include "slds/base/file_util.h"
#include "slds/detection/switch_detector.h"
#include "slds/gait/detection_input.h"
#include "slds/mocap/angle_continuity.h"
#include "slds/mocap/bvh.h"
#include "slds/mocap/kinematics.h"
#include "tests/mocap_test_edit.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

TEST(SkeletonMapTest, BuiltInMapsAreFoundByJointNames) {
  Skeleton cmu;
  ASSERT_TRUE(ReadAsf(testing::RepoCmuDir() + "/35.asf", &cmu).ok());
  SkeletonMap map;
  ASSERT_TRUE(FindSkeletonMap(cmu, &map).ok());
  EXPECT_EQ(map.name, "cmu_asf");
  EXPECT_EQ(map.DetectionChannels(),
            (std::array<std::string, 4>{"lfemur.rx", "rfemur.rx", "ltibia.rx", "rtibia.rx"}));
  EXPECT_EQ(map.DetectionSigns(), (std::array<double, 4>{1, 1, 1, 1}));
  // The CMU map gives the kinematic stages their old defaults exactly.
  ContactReferenceOptions contacts;
  ApplySkeletonMap(map, &contacts);
  const ContactReferenceOptions defaults;
  EXPECT_EQ(contacts.pelvis_bone, defaults.pelvis_bone);
  EXPECT_EQ(contacts.left_ankle_bone, defaults.left_ankle_bone);
  EXPECT_EQ(contacts.right_toe_bone, defaults.right_toe_bone);
  RealismOptions realism;
  ApplySkeletonMap(map, &realism);
  const RealismOptions realism_defaults;
  EXPECT_EQ(realism.left_ball_bone, realism_defaults.left_ball_bone);
  EXPECT_EQ(realism.right_toe_bone, realism_defaults.right_toe_bone);
  EXPECT_EQ(realism.left_ankle_bone, realism_defaults.left_ankle_bone);

  // An unmappable skeleton: one line naming what the closest map misses.
  Skeleton renamed = cmu;
  renamed.bones[renamed.BoneIndex("ltoes")].name = "left_toes";
  renamed.bones[renamed.BoneIndex("rfemur")].name = "right_thigh";
  const Status status = FindSkeletonMap(renamed, &map);
  EXPECT_EQ(status.message(),
            "skeleton '" + cmu.name + "' fits no built-in skeleton map (closest, cmu_asf, finds "
            "no ltoes, rfemur); give one with --skeleton_map=FILE.json");
}

TEST(SkeletonMapTest, JsonMapsReadAndAreChecked) {
  const std::string path = testing::TempPath("map.json");
  const std::string leg =
      R"({"hip": "lfemur", "knee": "ltibia", "ankle": "lfoot", "toe": "ltoes",
          "hip_sagittal": "lfemur.rx", "hip_sign": 1, "knee_sagittal": "ltibia.rx", "knee_sign": -1})";
  const std::string right =
      R"({"hip": "rfemur", "knee": "rtibia", "ankle": "rfoot", "toe": "rtoes",
          "hip_sagittal": "rfemur.rx", "hip_sign": 1, "knee_sagittal": "rtibia.rx", "knee_sign": -1})";
  ASSERT_TRUE(WriteFileAtomically(path, R"({"pelvis": "root", "left": )" + leg +
                                            R"(, "right": )" + right + "}")
                  .ok());
  SkeletonMap map;
  const Status status = ReadSkeletonMap(path, &map);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(map.right.knee_sagittal, "rtibia.rx");
  EXPECT_EQ(map.left.knee_sign, -1.0);
  Skeleton cmu;
  ASSERT_TRUE(ReadAsf(testing::RepoCmuDir() + "/35.asf", &cmu).ok());
  EXPECT_TRUE(CheckSkeletonMap(cmu, map).ok());
  map.left.toe = "toe_l";
  EXPECT_EQ(CheckSkeletonMap(cmu, map).message(),
            "skeleton map " + path + ": skeleton '" + cmu.name + "' has no toe_l");
  ASSERT_TRUE(WriteFileAtomically(path, R"({"pelvis": "root", "left": )" +
                                            testing::Replace(leg, "\"knee_sign\": -1", "\"knee_sign\": 2") +
                                            R"(, "right": )" + right + "}")
                  .ok());
  EXPECT_EQ(ReadSkeletonMap(path, &map).message(), path + ": left.knee_sign: expected 1 or -1");
}

// The map's sagittal channels are the flexion hinges with CMU's signs: over a straight
// walk, a small positive step of sign * hip channel moves the knee backwards (CMU hip
// extension), of sign * knee channel moves the ankle backwards (flexion), at nearly
// every frame; and no other rotation dof of those bones moves them as far.
void ExpectSagittalChannels(const Skeleton& skeleton, const Motion& motion, const SkeletonMap& map) {
  const std::vector<std::string> names = skeleton.ChannelNames();
  auto row_of = [&](const std::string& channel) {
    return static_cast<int>(std::find(names.begin(), names.end(), channel) - names.begin());
  };
  JointPositions joints;
  ASSERT_TRUE(ComputeJointPositions(skeleton, motion, &joints).ok());
  const Eigen::Matrix3Xd& root = joints.positions[0];
  Eigen::Vector3d travel = root.col(root.cols() - 1) - root.col(0);
  travel[1] = 0.0;
  travel.normalize();
  for (const LegMap* leg : {&map.left, &map.right}) {
    // (channel, sign, bone whose end moves): the hip moves the knee (end of the hip
    // bone), the knee the ankle (end of the knee bone).
    const struct {
      std::string channel, bone;
      double sign;
    } checks[2] = {{leg->hip_sagittal, leg->hip, leg->hip_sign},
                   {leg->knee_sagittal, leg->knee, leg->knee_sign}};
    for (const auto& check : checks) {
      const int b = skeleton.BoneIndex(check.bone);
      const Bone& bone = skeleton.bones[b];
      std::map<std::string, double> moved;  // Median |forward motion| per dof.
      int backwards = 0;
      for (const Dof dof : bone.dofs) {
        const std::string channel = bone.name + "." + DofName(dof);
        std::vector<double> forward;
        for (int t = 0; t < motion.num_frames(); ++t) {
          Eigen::VectorXd values = motion.values.col(t);
          Pose before, after;
          ComputePose(skeleton, values, &before);
          values[row_of(channel)] += (channel == check.channel ? check.sign : 1.0) * 1.0;
          ComputePose(skeleton, values, &after);
          const double d = (after.end[b] - before.end[b]).dot(travel);
          forward.push_back(std::abs(d));
          if (channel == check.channel && d < 0.0) ++backwards;
        }
        std::nth_element(forward.begin(), forward.begin() + forward.size() / 2, forward.end());
        moved[channel] = forward[forward.size() / 2];
      }
      EXPECT_GE(backwards, 0.95 * motion.num_frames()) << check.channel;
      for (const auto& [channel, distance] : moved) {
        if (channel != check.channel) {
          EXPECT_GT(moved[check.channel], distance) << channel;
        }
      }
    }
  }
}

TEST(SkeletonMapTest, CmuSagittalChannelsAreTheFlexionHinges) {
  Skeleton skeleton;
  Motion motion;
  ASSERT_TRUE(ReadAsfAmc(testing::RepoCmuDir() + "/35.asf", testing::RepoCmuDir() + "/35_01.amc",
                         &skeleton, &motion)
                  .ok());
  SkeletonMap map;
  ASSERT_TRUE(FindSkeletonMap(skeleton, &map).ok());
  ExpectSagittalChannels(skeleton, motion, map);
}

TEST(SkeletonMapTest, BandaiSagittalChannelsAreTheFlexionHinges) {
  const std::string dir = testing::SharedBandaiDir();
  SLDS_SKIP_IF_EMPTY(dir, "../shared/data/bandai");
  for (const char* clip : {"walk_normal_001", "walk_masculine_002", "run_youthful_001"}) {
    Skeleton skeleton;
    Motion motion;
    ASSERT_TRUE(ReadBvhClip(dir + "/" + clip + ".bvh", BvhSkeletonOptions(), &skeleton, &motion,
                            nullptr)
                    .ok());
    SkeletonMap map;
    ASSERT_TRUE(FindSkeletonMap(skeleton, &map).ok());
    EXPECT_EQ(map.name, "bandai");
    ExpectSagittalChannels(skeleton, motion, map);
  }
}

// CMU's BVH conversion names its joints Hips, LeftUpLeg, LeftLeg, ...: the shipped walk
// written as such a BVH (world-aligned joints, Z Y X channels, metres) finds the cmu_bvh
// map, and its heel strikes are the AMC's.
TEST(SkeletonMapTest, CmuBvhNamesFindTheirMapAndTheSameHeelStrikes) {
  Skeleton skeleton;
  Motion motion;
  const std::string dir = testing::RepoCmuDir();
  ASSERT_TRUE(ReadAsfAmc(dir + "/35.asf", dir + "/35_01.amc", &skeleton, &motion).ok());
  const std::map<std::string, std::string> names = {
      {"lhipjoint", "LHipJoint"}, {"lfemur", "LeftUpLeg"}, {"ltibia", "LeftLeg"},
      {"lfoot", "LeftFoot"}, {"ltoes", "LeftToeBase"}, {"rhipjoint", "RHipJoint"},
      {"rfemur", "RightUpLeg"}, {"rtibia", "RightLeg"}, {"rfoot", "RightFoot"},
      {"rtoes", "RightToeBase"}};
  for (Bone& bone : skeleton.bones) {
    if (names.count(bone.name)) bone.name = names.at(bone.name);
  }
  skeleton.root_name = "Hips";
  motion.channel_names = skeleton.ChannelNames();
  const std::string path = testing::TempPath("35_01_cmu_names.bvh");
  ASSERT_TRUE(WriteBvh(path, skeleton, motion).ok());
  Skeleton bvh_skeleton;
  Motion bvh_motion;
  BvhSkeletonSummary summary;
  ASSERT_TRUE(ReadBvhClip(path, BvhSkeletonOptions(), &bvh_skeleton, &bvh_motion, &summary).ok());
  EXPECT_EQ(summary.metres_per_unit, 1.0) << summary.BriefReport();
  SkeletonMap map;
  ASSERT_TRUE(FindSkeletonMap(bvh_skeleton, &map).ok());
  EXPECT_EQ(map.name, "cmu_bvh");
  ExpectSagittalChannels(bvh_skeleton, bvh_motion, map);

  std::vector<int> strikes[2];
  const std::string inputs[2] = {dir + "/35_01.amc", path};
  for (int i = 0; i < 2; ++i) {
    DetectionInputOptions options;
    options.input = inputs[i];
    if (i == 0) options.asf = dir + "/35.asf";
    DetectionInput input;
    ASSERT_TRUE(ReadDetectionInput(options, &input).ok());
    SwitchDetectorOptions detector;
    detector.channels = input.default_channels;
    detector.gait_channels = input.gait_channels;
    detector.gait_signs = input.gait_signs;
    SwitchDetection detection;
    const Status status = DetectSwitches(input.sequence, detector, &detection);
    ASSERT_TRUE(status.ok()) << status;
    strikes[i] = detection.switches;
  }
  ASSERT_EQ(strikes[1].size(), strikes[0].size());
  for (size_t s = 0; s < strikes[0].size(); ++s) EXPECT_NEAR(strikes[1][s], strikes[0][s], 2);
}

}  // namespace
}  // namespace slds
