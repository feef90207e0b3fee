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
//
// BVH in (BvhToSkeleton): any BVH becomes the library's Skeleton + Motion, so forward
// kinematics, contact reference, realism, foot planting and synthesis work unchanged.
// BVH forward kinematics is
//
//   G_j = G_parent(j) * R(c_1) R(c_2) R(c_3),   p_j = p_parent(j) + G_parent(j) * o_j,
//
// (c_1 c_2 c_3 the joint's rotation channels in file order, o_j its OFFSET; a position
// channel replaces that component of the OFFSET, as the Bandai-Namco files need: their
// non-root joints carry position channels equal to their offsets). An Acclaim bone
// rotates its own vector, a BVH joint its children's offsets, so BVH joint j becomes
// bone j with
//
//   dofs    = the rotation channels in REVERSED file order (Acclaim "dof rx ry rz" is
//             Rz Ry Rx), axis zero (C = I), so L_j = M_j = the BVH local rotation;
//   vector  = the offset of j's children when they all share one (a leaf: its End
//             Site), else zero; then each child c with a nonzero offset hangs from a
//             zero-dof connector bone "j>c" whose vector is o_c.
//
// so the end of bone j is the BVH position of j's children (the end of "LowerLeg_L" is
// the Foot_L joint, the ankle, as the end of "ltibia" in an ASF). The root joint is
// bones[0] "root" (Skeleton::root_name keeps the file's name) with its position
// channels as tx ty tz. A root joint with a zero OFFSET, one child and every channel
// zero in every frame (Bandai's joint_Root) is the identity and is dropped, its child
// becoming the root. Position channels of other joints must be constant over the clip
// (they become the offset); a joint that translates is refused. The sample rate is
// 1 / Frame Time, rounded to the nearest integer when within 1e-5 relative (files print
// 0.0333333 for 30 Hz). The length unit is not in a BVH file: metres_per_unit gives it,
// or 0 infers it from the body's size (see BvhSkeletonOptions).
//
// BVH out: MotionToBvh of a skeleton that came from a BVH writes that file's layout
// (joint names, rotation channel orders, offsets in the file's unit; connectors folded
// back into offsets, dropped identity roots not restored, non-root position channels
// not written), so a BVH-learned model synthesizes BVH on its training skeleton.
//
//   slds::Skeleton skeleton;
//   slds::Motion motion;
//   slds::BvhSkeletonSummary summary;
//   SLDS_RETURN_IF_ERROR(slds::ReadBvhClip("walk.bvh", slds::BvhSkeletonOptions(),
//                                          &skeleton, &motion, &summary));
#ifndef SLDS_MOCAP_BVH_H_
#define SLDS_MOCAP_BVH_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/mocap/motion.h"
#include "slds/mocap/skeleton.h"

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
  // Units per skeleton length unit; 0 means metres (skeleton.MetresPerUnit()) for an ASF
  // skeleton and the file's own unit (1) for a skeleton read from a BVH.
  double length_scale = 0.0;
  int precision = 9;          // Significant digits.
  bool IsValid(std::string* error) const;
};

// Builds the BVH of a skeleton and motion (see the mappings above: one joint per bone
// for an ASF skeleton, the source layout for a BVH one).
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

struct BvhSkeletonOptions {
  // Metres per file length unit (0.01: centimetres, 1: metres). 0 infers it: the body's
  // size is the median over frames of the largest extent (max - min over joints along
  // one axis) of the posed joints, and the unit is the one of metres, centimetres,
  // millimetres and inches that puts it in [1.0, 2.5] m; none or several is an error
  // asking for the unit.
  double metres_per_unit = 0.0;
  bool IsValid(std::string* error) const;
};

struct BvhSkeletonSummary {
  double metres_per_unit = 0.0;
  bool unit_inferred = false;
  double body_size_units = 0.0;             // The extent the unit was inferred from.
  std::vector<std::string> dropped_joints;  // Identity roots removed.
  int connector_bones = 0;
  double sample_rate_hz = 0.0;
  // "25 joints, 3 connector bones, dropped identity root joint_Root, 0.01 m per unit
  // (inferred: body 172.3 units), 30 Hz".
  std::string BriefReport() const;
};

// Converts a BVH into a skeleton (source kBvh) and its motion; see the mapping above.
Status BvhToSkeleton(const BvhMotion& bvh, const BvhSkeletonOptions& options,
                     Skeleton* skeleton, Motion* motion, BvhSkeletonSummary* summary);
// ReadBvh then BvhToSkeleton (skeleton name: the file stem). Errors name the file.
Status ReadBvhClip(const std::string& path, const BvhSkeletonOptions& options,
                   Skeleton* skeleton, Motion* motion, BvhSkeletonSummary* summary);

// Euler angles (x, y, z), radians, with R = Rz(z) Ry(y) Rx(x).
Eigen::Vector3d EulerZyxAngles(const Eigen::Matrix3d& rotation);

}  // namespace slds

#endif  // SLDS_MOCAP_BVH_H_
