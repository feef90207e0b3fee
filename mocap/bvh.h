// BVH (Biovision hierarchy) output of an Acclaim skeleton and motion, so synthesized
// motion opens in Blender and other tools, and a small BVH reader with its own forward
// kinematics to check what was written.
//
// Mapping: one BVH joint per ASF bone, at the bone's start; the root joint is "root"
// with channels Xposition Yposition Zposition Zrotation Yrotation Xrotation, every other
// joint has Zrotation Yrotation Xrotation (bones without dofs get zeros). The offset of
// each child of bone b is b's rest vector s * direction_b * length_b (the parent's bone
// vector, in the parent's rest frame = the world frame), and a leaf bone ends in an
// "End Site" with its own vector. The joint rotation is the Acclaim local rotation
// L_b = C_b M_b C_b^-1 decomposed as Rz(z) Ry(y) Rx(x) (BVH applies the listed channels
// left to right), so BVH forward kinematics,
//
//   G_j = G_parent(j) * Rz Ry Rx,   p_j = p_parent(j) + G_parent(j) * offset_j,
//
// reproduces the Acclaim joint positions. Lengths are written in metres by default
// (length_scale = skeleton.MetresPerUnit()); frame time 1 / sample_rate_hz.
//
//   SLDS_RETURN_IF_ERROR(slds::WriteBvh("walk.bvh", skeleton, motion, slds::BvhWriteOptions()));
//   slds::BvhMotion bvh;
//   SLDS_RETURN_IF_ERROR(slds::ReadBvh("walk.bvh", &bvh));
//   std::vector<Eigen::Matrix3Xd> joints, end_sites;
//   slds::ComputeBvhPositions(bvh, &joints, &end_sites);   // metres
#ifndef SLDS_MOCAP_BVH_H_
#define SLDS_MOCAP_BVH_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/mocap/motion.h"
#include "slds/mocap/skeleton.h"
#include "slds/models/status.h"

namespace slds {

enum class BvhChannel { kXposition, kYposition, kZposition, kXrotation, kYrotation, kZrotation };

struct BvhJoint {
  std::string name;
  int parent = -1;                                       // -1 for the root.
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();      // From the parent joint.
  std::vector<BvhChannel> channels;
  bool has_end_site = false;
  Eigen::Vector3d end_site = Eigen::Vector3d::Zero();    // Offset of the end site.
};

struct BvhMotion {
  std::vector<BvhJoint> joints;  // Parents before children (file order).
  Eigen::MatrixXd values;        // Total channels x frames, file order; degrees.
  double frame_time = 1.0 / 120.0;
  int num_frames() const { return static_cast<int>(values.cols()); }
  int NumChannels() const;
};

struct BvhWriteOptions {
  double length_scale = 0.0;  // Units per ASF unit; 0 means skeleton.MetresPerUnit().
  int precision = 9;          // Significant digits.
  bool IsValid(std::string* error) const;
};

// Builds the BVH of a skeleton and motion (see the mapping above).
Status MotionToBvh(const Skeleton& skeleton, const Motion& motion, const BvhWriteOptions& options,
                   BvhMotion* bvh);
Status FormatBvh(const BvhMotion& bvh, int precision, std::string* text);
// MotionToBvh then FormatBvh, written atomically.
Status WriteBvh(const std::string& path, const Skeleton& skeleton, const Motion& motion,
                const BvhWriteOptions& options = BvhWriteOptions());

// Reads HIERARCHY (ROOT, JOINT, End Site, OFFSET, CHANNELS) and MOTION (Frames, Frame
// Time, one line of values per frame). Errors name the file and line.
Status ReadBvh(const std::string& path, BvhMotion* bvh);
Status ParseBvh(const std::string& contents, const std::string& path, BvhMotion* bvh);

// Global positions of every joint (3 x T each) and of every end site (3 x T; empty
// matrices for joints without one), in the file's length unit.
void ComputeBvhPositions(const BvhMotion& bvh, std::vector<Eigen::Matrix3Xd>* joints,
                         std::vector<Eigen::Matrix3Xd>* end_sites);

// Euler angles (x, y, z), radians, with R = Rz(z) Ry(y) Rx(x).
Eigen::Vector3d EulerZyxAngles(const Eigen::Matrix3d& rotation);

}  // namespace slds

#endif  // SLDS_MOCAP_BVH_H_
