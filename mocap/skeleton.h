// Skeleton: an Acclaim ASF skeleton (bones, their rest directions, local axes, degrees
// of freedom and the hierarchy), and the ASF reader.
//
// Every bone b has a rest offset direction_b * length_b (world frame, ASF length units),
// a local frame C_b = R(axis_b) given by three angles applied in the order axis_order_b
// (first letter first: "XYZ" -> C = Rz * Ry * Rx), and rotational degrees of freedom
// applied in the order listed in its "dof" line (rx ry rz -> M = Rz(rz) Ry(ry) Rx(rx)).
// bones[0] is the root: its dofs are the ":root order" (translations and rotations, in
// the order of the AMC values), its axis the ":root orientation" applied in the ":root
// axis" order, and root_position its initial position.
//
// Channels: each dof of each bone is one channel named "bone.dof" ("root.tx",
// "lfemur.rx"). The channel order is fixed by the skeleton: bones in the ASF :bonedata
// order with the root first, each bone's dofs in the order of its "dof" line (the
// root's in the order of ":root order"). Bones without dofs have no channels.
//
// Units: lengths and root translations are in ASF units; one unit is 1/length_unit
// inches (CMU: length 0.45), so metres = units * MetresPerUnit() = units * 0.0254 / 0.45.
// axis angles are kept in radians; limits in the ASF's own angle unit.
//
//   slds::Skeleton skeleton;
//   slds::Status status = slds::ReadAsf("07.asf", &skeleton);
//   if (!status.ok()) std::cerr << status.message() << "\n";
//   std::vector<std::string> channels = skeleton.ChannelNames();  // 62 for CMU
//   int femur = skeleton.BoneIndex("lfemur");
#ifndef SLDS_MOCAP_SKELETON_H_
#define SLDS_MOCAP_SKELETON_H_

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"

namespace slds {

enum class Dof { kTx, kTy, kTz, kRx, kRy, kRz };

// "tx", "ty", "tz", "rx", "ry", "rz".
const char* DofName(Dof dof);
// Case-insensitive inverse of DofName; false for anything else.
bool ParseDof(const std::string& token, Dof* dof);
inline bool IsRotation(Dof dof) { return dof == Dof::kRx || dof == Dof::kRy || dof == Dof::kRz; }
// 0, 1, 2 for x, y, z.
inline int DofAxis(Dof dof) { return static_cast<int>(dof) % 3; }

struct Bone {
  std::string name;
  int id = 0;                                              // ASF "id" (root: 0).
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();     // World frame at rest.
  double length = 0.0;                                     // ASF length units.
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();          // Radians.
  std::string axis_order = "XYZ";                          // Order of the axis angles.
  std::vector<Dof> dofs;
  // One (min, max) per dof in the ASF angle unit (translations in length units), may be
  // +-infinity; empty when the ASF gives no limits.
  std::vector<std::pair<double, double>> limits;
  int parent = -1;  // Index into Skeleton::bones; -1 for the root.
  std::vector<int> children;
};

// Which file a skeleton was read from: an ASF, or the HIERARCHY of a BVH converted by
// mocap/bvh.h (BvhToSkeleton). Synthesized motion is written in the same format.
enum class SkeletonSource { kAsf, kBvh };

struct Skeleton {
  std::string name;                 // ":name".
  SkeletonSource source = SkeletonSource::kAsf;
  // The file's name of the root joint ("root" in an ASF, e.g. "Hips" in a BVH); bones[0]
  // is always called "root", and BoneIndex(root_name) also finds it.
  std::string root_name = "root";
  double mass_unit = 1.0;           // ":units mass".
  double length_unit = 1.0;         // ":units length" (CMU 0.45).
  bool angles_in_degrees = true;    // ":units angle deg|rad" (axis, limits, orientation).
  Eigen::Vector3d root_position = Eigen::Vector3d::Zero();  // ASF length units.
  std::vector<Bone> bones;          // bones[0] is "root", then the :bonedata order.
  std::vector<int> parents_first;   // Every bone index, parents before children.

  int num_bones() const { return static_cast<int>(bones.size()); }
  // Index of the named bone, or -1 (root_name and "root" both give 0).
  int BoneIndex(const std::string& name) const;
  double MetresPerUnit() const { return 0.0254 / length_unit; }

  // "bone.dof" for every channel, in the documented channel order.
  std::vector<std::string> ChannelNames() const;
  int NumChannels() const;
  // First channel of each bone (bones without dofs: the next bone's first channel).
  std::vector<int> ChannelOffsets() const;

  // Checks the invariants the readers establish (names unique, root first, parents
  // valid and acyclic, parents_first a valid order, limits sized like dofs, finite
  // numbers). Skeletons built by hand should pass it before use.
  Status Validate() const;
};

// Reads an ASF file. Accepts LF and CRLF endings, '#' comments, :version, :name,
// :units (mass, length, angle deg|rad), :documentation, :root (order, axis, position,
// orientation), :bonedata (begin/end blocks with id, name, direction, length, axis,
// dof, limits, bodymass, cofmass) and :hierarchy (begin/end). Other ":keyword" sections
// are skipped. On failure *skeleton is left untouched and the message names the file,
// the line and what was expected (missing parent, cycle, unknown bone, bad number...).
Status ReadAsf(const std::string& path, Skeleton* skeleton);

// The same from text in memory; path is only used in messages.
Status ParseAsf(const std::string& contents, const std::string& path, Skeleton* skeleton);

}  // namespace slds

#endif  // SLDS_MOCAP_SKELETON_H_
