// SkeletonMap: which bones of a skeleton are the pelvis and, for each leg, the hip, knee,
// ankle and toe, and which channels are the sagittal hip and knee angles the gait
// detector reads (detection/gait_events.h), so that nothing below the programs needs
// CMU's bone names.
//
// A joint is named by the bone that rotates at it (mocap/bvh.h: a BVH joint becomes the
// bone of the same name): hip = the thigh (ASF lfemur, BVH LeftUpLeg or UpperLeg_L),
// knee = the shank (ltibia, LeftLeg, LowerLeg_L), ankle = the foot (lfoot, LeftFoot,
// Foot_L), toe = the toes (ltoes, LeftToeBase, Toes_L). In forward kinematics the end
// of the knee bone is the ankle joint, the end of the ankle bone the ball of the foot,
// the end of the toe bone the toe tip; pelvis is the bone whose end is the pelvis (the
// root: "root" in an ASF, the file's root joint name, e.g. "Hips", in a BVH).
//
// Sagittal channels: the detector expects CMU's signs, hip negative = flexion (thigh
// forward), knee positive = flexion. A map names for each leg the channel of the hip
// bone and of the knee bone whose rotation axis is the flexion hinge (perpendicular
// to the plane of walking, i.e. the body's left-right axis in the pose) and a sign,
// +1 or -1, that the detector multiplies the channel by to get CMU's convention. How to
// choose them for a new skeleton: the hinge channel is the one of the knee bone with by
// far the largest range over a walk (a knee barely moves about the other two axes);
// the hip's is the hip bone channel about the same local axis (for the Bandai-Namco
// skeleton, Y up with its bones along their local X and channels Z X Y, both are "ry",
// not the "rx" a Y-up, world-aligned skeleton like CMU's uses); the sign is the one
// that makes a positive step of the knee channel move the ankle backwards, and of the
// hip channel move the knee backwards (tests/skeleton_map_test.cc checks the built-in
// maps this way on the shared clips).
//
// Built-in maps, found from the joint names (FindSkeletonMap): "cmu_asf" (CMU's ASF:
// root, lfemur, ltibia, lfoot, ltoes; lfemur.rx, ltibia.rx), "cmu_bvh" (CMU's BVH
// conversion: Hips, LeftUpLeg, LeftLeg, LeftFoot, LeftToeBase; LeftUpLeg.rx,
// LeftLeg.rx) and "bandai" (Bandai-Namco: Hips, UpperLeg_L, LowerLeg_L, Foot_L, Toes_L;
// UpperLeg_L.ry, LowerLeg_L.ry, hip sign -1). Any other skeleton: a JSON file,
//
//   {"pelvis": "Hips",
//    "left":  {"hip": "UpperLeg_L", "knee": "LowerLeg_L", "ankle": "Foot_L", "toe": "Toes_L",
//              "hip_sagittal": "UpperLeg_L.ry", "hip_sign": -1,
//              "knee_sagittal": "LowerLeg_L.ry", "knee_sign": 1},
//    "right": {...}}
//
// (every key required), read by ReadSkeletonMap and given to programs as
// --skeleton_map=FILE.json.
//
//   slds::SkeletonMap map;
//   SLDS_RETURN_IF_ERROR(slds::FindSkeletonMap(skeleton, &map));  // or ReadSkeletonMap
//   std::array<std::string, 4> channels = map.DetectionChannels();  // h_L h_R k_L k_R
#ifndef SLDS_MOCAP_SKELETON_MAP_H_
#define SLDS_MOCAP_SKELETON_MAP_H_

#include <array>
#include <string>
#include <vector>

#include "slds/base/status.h"
#include "slds/mocap/contact_reference.h"
#include "slds/mocap/realism.h"
#include "slds/mocap/skeleton.h"

namespace slds {

struct LegMap {
  std::string hip, knee, ankle, toe;  // Bones rotating at those joints.
  std::string hip_sagittal, knee_sagittal;  // Channels "bone.dof".
  double hip_sign = 1.0, knee_sign = 1.0;   // +1 or -1 (see above).
};

struct SkeletonMap {
  std::string name;    // "cmu_asf", "cmu_bvh", "bandai", or the JSON file's path.
  std::string pelvis;
  LegMap left, right;

  // Rows of the detector's input: h_L, h_R, k_L, k_R and the sign of each.
  std::array<std::string, 4> DetectionChannels() const;
  std::array<double, 4> DetectionSigns() const;
  // The joints and channels the map names that the skeleton lacks (empty: it fits).
  std::vector<std::string> Missing(const Skeleton& skeleton) const;
};

// The three built-in maps, in the order FindSkeletonMap tries them.
const std::vector<SkeletonMap>& BuiltInSkeletonMaps();

// The first built-in map that fits the skeleton. Otherwise an error in one line naming
// the joints the closest built-in map could not find.
Status FindSkeletonMap(const Skeleton& skeleton, SkeletonMap* map);
// A JSON map (see above). Errors name the file and the key.
Status ReadSkeletonMap(const std::string& path, SkeletonMap* map);
// The map must fit the skeleton: an error naming the missing joints and channels.
Status CheckSkeletonMap(const Skeleton& skeleton, const SkeletonMap& map);

// The map's bones in the options of the kinematic stages (other fields untouched).
void ApplySkeletonMap(const SkeletonMap& map, ContactReferenceOptions* options);
void ApplySkeletonMap(const SkeletonMap& map, RealismOptions* options);

}  // namespace slds

#endif  // SLDS_MOCAP_SKELETON_MAP_H_
