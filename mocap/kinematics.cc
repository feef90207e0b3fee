#include "slds/mocap/kinematics.h"

#include <cmath>

#include <glog/logging.h>

namespace slds {

Eigen::Matrix3d AxisRotation(int axis, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;
  r(i, i) = c;
  r(i, j) = -s;
  r(j, i) = s;
  r(j, j) = c;
  return r;
}

Eigen::Matrix3d EulerRotation(const Eigen::Vector3d& angles, const std::string& order) {
  CHECK_EQ(order.size(), 3u) << "rotation order must have three axes";
  Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
  for (const char letter : order) {
    const int axis = letter - 'X';
    CHECK(axis >= 0 && axis < 3) << "bad rotation order " << order;
    r = AxisRotation(axis, angles[axis]) * r;
  }
  return r;
}

void ComputePose(const Skeleton& skeleton, const Eigen::Ref<const Eigen::VectorXd>& channels,
                 Pose* pose) {
  CHECK_EQ(channels.size(), skeleton.NumChannels());
  const int num_bones = skeleton.num_bones();
  pose->rotation.resize(num_bones);
  pose->end.resize(num_bones);
  const double scale = skeleton.MetresPerUnit();
  const double to_radians = M_PI / 180.0;
  int channel = 0;
  std::vector<int> offsets(num_bones);
  for (int b = 0; b < num_bones; ++b) {
    offsets[b] = channel;
    channel += static_cast<int>(skeleton.bones[b].dofs.size());
  }
  for (const int b : skeleton.parents_first) {
    const Bone& bone = skeleton.bones[b];
    Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
    Eigen::Vector3d translation = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < bone.dofs.size(); ++i) {
      const double value = channels[offsets[b] + static_cast<int>(i)];
      const Dof dof = bone.dofs[i];
      if (IsRotation(dof)) {
        m = AxisRotation(DofAxis(dof), value * to_radians) * m;
      } else {
        translation[DofAxis(dof)] += value;
      }
    }
    const Eigen::Matrix3d c = EulerRotation(bone.axis, bone.axis_order);
    const Eigen::Matrix3d local = c * m * c.transpose();
    if (bone.parent < 0) {
      pose->rotation[b] = local;
      pose->end[b] = scale * (skeleton.root_position + translation);
    } else {
      pose->rotation[b] = pose->rotation[bone.parent] * local;
      pose->end[b] = pose->end[bone.parent] +
                     scale * bone.length * (pose->rotation[b] * bone.direction);
    }
  }
}

Status ComputeJointPositions(const Skeleton& skeleton,
                             const Eigen::Ref<const Eigen::MatrixXd>& values,
                             JointPositions* joints) {
  SLDS_RETURN_IF_ERROR(skeleton.Validate());
  if (values.rows() != skeleton.NumChannels()) {
    return Status::Error("forward kinematics: expected " +
                         std::to_string(skeleton.NumChannels()) + " channels, found " +
                         std::to_string(values.rows()));
  }
  if (!values.allFinite()) return Status::Error("forward kinematics: values must be finite");
  const int num_frames = static_cast<int>(values.cols());
  JointPositions result;
  result.positions.assign(skeleton.num_bones(), Eigen::Matrix3Xd(3, num_frames));
  Pose pose;
  for (int t = 0; t < num_frames; ++t) {
    ComputePose(skeleton, values.col(t), &pose);
    for (int b = 0; b < skeleton.num_bones(); ++b) result.positions[b].col(t) = pose.end[b];
  }
  *joints = std::move(result);
  return Status::Ok();
}

Status ComputeJointPositions(const Skeleton& skeleton, const Motion& motion,
                             JointPositions* joints) {
  SLDS_RETURN_IF_ERROR(motion.Validate(skeleton));
  return ComputeJointPositions(skeleton, motion.values, joints);
}

}  // namespace slds
