// Forward kinematics of an Acclaim skeleton: global joint positions in metres, y up.
//
// For bone b with parent p, local frame C_b (its ASF axis) and dof rotation M_b (its
// dofs applied in their listed order, e.g. M = Rz(rz) Ry(ry) Rx(rx)):
//
//   L_b      = C_b * M_b * C_b^-1                  (the Acclaim convention)
//   R_b      = R_p * L_b                           (R_root = L_root)
//   start_b  = end_p                               (start_root = end_root)
//   end_b    = start_b + s * R_b * direction_b * length_b
//   end_root = s * (root_position + (tx, ty, tz))
//
// with s = skeleton.MetresPerUnit() (CMU: 0.0254 / 0.45). Angles of the channel values
// are in degrees. positions[b] is the 3 x T trajectory of the end of bone b (the joint
// where its children start): the end of "ltibia" is the left ankle, of "lfoot" the
// ball of the left foot, of "ltoes" the tip of the toes.
//
//   slds::JointPositions joints;
//   SLDS_RETURN_IF_ERROR(slds::ComputeJointPositions(skeleton, motion, &joints));
//   Eigen::Vector3d ankle = joints.positions[skeleton.BoneIndex("ltibia")].col(10);
#ifndef SLDS_MOCAP_KINEMATICS_H_
#define SLDS_MOCAP_KINEMATICS_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/mocap/motion.h"
#include "slds/mocap/skeleton.h"

namespace slds {

// R(angles) for three angles (radians) applied in the given order of axes: "XYZ" ->
// Rz(angles[2]) * Ry(angles[1]) * Rx(angles[0]). angles[i] always belongs to axis i.
Eigen::Matrix3d EulerRotation(const Eigen::Vector3d& angles, const std::string& order);

// Rotation by angle (radians) about axis 0, 1 or 2.
Eigen::Matrix3d AxisRotation(int axis, double angle);

struct Pose {
  std::vector<Eigen::Matrix3d> rotation;  // R_b per bone (world from rest).
  std::vector<Eigen::Vector3d> end;       // End of each bone, metres.
};

// One frame. channels holds skeleton.NumChannels() values in skeleton channel order.
void ComputePose(const Skeleton& skeleton, const Eigen::Ref<const Eigen::VectorXd>& channels,
                 Pose* pose);

struct JointPositions {
  std::vector<Eigen::Matrix3Xd> positions;  // Per bone, 3 x T, metres.
  int num_frames() const {
    return positions.empty() ? 0 : static_cast<int>(positions[0].cols());
  }
};

// Every frame of a motion (checked against the skeleton first).
Status ComputeJointPositions(const Skeleton& skeleton, const Motion& motion,
                             JointPositions* joints);
// Every column of a C x T matrix in skeleton channel order.
Status ComputeJointPositions(const Skeleton& skeleton, const Eigen::Ref<const Eigen::MatrixXd>& values,
                             JointPositions* joints);

}  // namespace slds

#endif  // SLDS_MOCAP_KINEMATICS_H_
