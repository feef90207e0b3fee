#include <cmath>

#include <gtest/gtest.h>

#include "slds/mocap/kinematics.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

// Root, thigh (direction +z, 10 units, local frame rotated 90 degrees about z, dof rx),
// shin (direction +x, 5 units, dof rz).
const char kTwoBoneAsf[] =
    ":units\n  length 0.45\n  angle deg\n"
    ":root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n  orientation 0 0 0\n"
    ":bonedata\n"
    "  begin\n    name thigh\n    direction 0 0 1\n    length 10\n    axis 0 0 90 XYZ\n"
    "    dof rx\n  end\n"
    "  begin\n    name shin\n    direction 1 0 0\n    length 5\n    axis 0 0 0 XYZ\n"
    "    dof rz\n  end\n"
    ":hierarchy\n  begin\n    root thigh\n    thigh shin\n  end\n";

TEST(KinematicsTest, EulerRotationAppliesTheFirstAxisFirst) {
  const Eigen::Vector3d y(0, 1, 0);
  const Eigen::Vector3d angles(M_PI / 2, M_PI / 2, 0);
  // XYZ: Rx(90) takes y to z, then Ry(90) takes z to x.
  EXPECT_LT((EulerRotation(angles, "XYZ") * y - Eigen::Vector3d(1, 0, 0)).norm(), 1e-15);
  // YXZ: Ry(90) leaves y, then Rx(90) takes it to z.
  EXPECT_LT((EulerRotation(angles, "YXZ") * y - Eigen::Vector3d(0, 0, 1)).norm(), 1e-15);
  EXPECT_LT((AxisRotation(2, M_PI / 2) * Eigen::Vector3d(1, 0, 0) - y).norm(), 1e-15);
}

TEST(KinematicsTest, TwoBoneSkeletonMatchesHandComputedPositions) {
  Skeleton skeleton;
  ASSERT_TRUE(ParseAsf(kTwoBoneAsf, "two.asf", &skeleton).ok());
  Motion motion;
  motion.channel_names = skeleton.ChannelNames();
  motion.values.resize(8, 2);
  // Frame 0: rest pose at the origin.
  motion.values.col(0) << 0, 0, 0, 0, 0, 0, 0, 0;
  // Frame 1: root at (1, 20, 3) turned 90 degrees about y; thigh rx = 90; shin rz = 90.
  motion.values.col(1) << 1, 20, 3, 0, 90, 0, 90, 90;
  JointPositions joints;
  ASSERT_TRUE(ComputeJointPositions(skeleton, motion, &joints).ok());
  const double s = 0.0254 / 0.45;
  const int root = 0, thigh = skeleton.BoneIndex("thigh"), shin = skeleton.BoneIndex("shin");
  // Rest: thigh end at 10 units along z, shin end 5 further along x.
  EXPECT_LT((joints.positions[thigh].col(0) - s * Eigen::Vector3d(0, 0, 10)).norm(), 1e-12);
  EXPECT_LT((joints.positions[shin].col(0) - s * Eigen::Vector3d(5, 0, 10)).norm(), 1e-12);
  // Frame 1 by hand: the thigh's rx acts about C x = Rz(90) x = y, so
  // L_thigh = Ry(90) and R_thigh = Ry(90) Ry(90) = Ry(180): thigh end = root + 10 (0,0,-1).
  // R_shin = Ry(180) Rz(90): Rz(90) x = y, Ry(180) y = y: shin end = thigh end + 5 (0,1,0).
  EXPECT_LT((joints.positions[root].col(1) - s * Eigen::Vector3d(1, 20, 3)).norm(), 1e-12);
  EXPECT_LT((joints.positions[thigh].col(1) - s * Eigen::Vector3d(1, 20, -7)).norm(), 1e-12);
  EXPECT_LT((joints.positions[shin].col(1) - s * Eigen::Vector3d(1, 25, -7)).norm(), 1e-12);
}

TEST(KinematicsTest, ChannelCountMismatchIsAnError) {
  Skeleton skeleton;
  ASSERT_TRUE(ParseAsf(kTwoBoneAsf, "two.asf", &skeleton).ok());
  JointPositions joints;
  const Status status = ComputeJointPositions(skeleton, Eigen::MatrixXd::Zero(7, 3), &joints);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(), "forward kinematics: expected 8 channels, found 7");
}

TEST(KinematicsTest, CmuWalkHasHumanProportions) {
  const std::string dir = testing::SharedCmuDir();
  SLDS_SKIP_IF_EMPTY(dir, "shared CMU data");
  Skeleton skeleton;
  Motion motion;
  ASSERT_TRUE(ReadAsfAmc(dir + "/35.asf", dir + "/35_01.amc", &skeleton, &motion).ok());
  JointPositions joints;
  ASSERT_TRUE(ComputeJointPositions(skeleton, motion, &joints).ok());
  const Eigen::Matrix3Xd& head = joints.positions[skeleton.BoneIndex("head")];
  const Eigen::Matrix3Xd& ankle = joints.positions[skeleton.BoneIndex("ltibia")];
  // y is up: the head of an adult at 1.5-1.8 m, the ankle within 30 cm of the floor.
  EXPECT_GT(head.row(1).minCoeff(), 1.5);
  EXPECT_LT(head.row(1).maxCoeff(), 1.8);
  EXPECT_GT(ankle.row(1).minCoeff(), 0.0);
  EXPECT_LT(ankle.row(1).maxCoeff(), 0.3);
  // Bone lengths are preserved: |ankle - knee| = tibia length * scale in every frame.
  const Eigen::Matrix3Xd& knee = joints.positions[skeleton.BoneIndex("lfemur")];
  const Bone& bone = skeleton.bones[skeleton.BoneIndex("ltibia")];
  // The ASF direction is unit only to 6 digits, so the length is |direction| * length.
  const double tibia = bone.direction.norm() * bone.length * skeleton.MetresPerUnit();
  for (int t = 0; t < motion.num_frames(); t += 17) {
    EXPECT_NEAR((ankle.col(t) - knee.col(t)).norm(), tibia, 1e-12);
  }
}

}  // namespace
}  // namespace slds
