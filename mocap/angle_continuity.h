// Angle continuity: repairs joint-angle jumps that no body can make.
//
// At 120 Hz no joint turns 90 degrees between two frames, yet motion-capture solvers
// sometimes switch an angle to another branch: a 360-degree wrap, or, for a bone with
// three rotation degrees of freedom, the other Euler solution. Both describe the same
// rotation, so they are repaired exactly, frame by frame against the repaired previous
// frame:
//   unwrap:      v[t] <- v[t] + 360 k, k the integer that brings it nearest v[t-1];
//   Euler flip:  (a, b, c) <- (a + 180, 180 - b, c + 180) for a bone whose three
//                rotation dofs are about distinct axes (m = R_c R_b R_a), when that
//                (unwrapped) triple lies nearer the previous frame: the same rotation.
// A jump that neither removes (e.g. a two-dof hand whose solver passed through a pose
// its dofs cannot express) starts a bad stretch: it ends at the first later frame u back
// within one step's bound of the last good frame, |v[u] + 360 k - v[t-1]| <= max_step
// (the rest of the channel is moved by those 360 k degrees, an exact unwrap);
// the stretch is replaced by the straight line between v[t-1] and v[u] and counted.
// A stretch that does not end within max_interpolated_seconds is left as it is and
// counted as unrepaired.
//
// The bound scales with the rate: max_step = max_step_degrees_at_120hz * 120 / rate.
// Translations (root.tx, ty, tz) are never touched.
//
//   slds::AngleContinuitySummary summary;
//   SLDS_RETURN_IF_ERROR(slds::RepairAngleContinuity(skeleton, slds::AngleContinuityOptions(),
//                                                    &motion, &summary));
//   std::cout << summary.BriefReport() << "\n";   // e.g. "2 unwraps, 6 frames interpolated"
#ifndef SLDS_MOCAP_ANGLE_CONTINUITY_H_
#define SLDS_MOCAP_ANGLE_CONTINUITY_H_

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "slds/base/status.h"
#include "slds/mocap/motion.h"
#include "slds/mocap/skeleton.h"

namespace slds {

struct AngleContinuityOptions {
  double max_step_degrees_at_120hz = 90.0;  // the largest possible step between frames
  double max_interpolated_seconds = 0.5;    // longest stretch that may be interpolated
  bool IsValid(std::string* error) const;
};

// One repaired channel.
struct ChannelRepair {
  std::string channel;            // "bone.dof"
  int unwraps = 0;                // frames shifted by a multiple of 360 degrees
  int euler_flips = 0;            // frames moved to the other Euler solution
  int interpolated_frames = 0;    // frames replaced by interpolation
  int unrepaired_jumps = 0;       // jumps left as they are
  double largest_jump_before = 0; // degrees, before the repair
  double largest_jump_after = 0;  // degrees, after it
};

struct AngleContinuitySummary {
  std::vector<ChannelRepair> channels;  // only channels that had a jump
  int unwraps() const;
  int euler_flips() const;
  int interpolated_frames() const;
  int unrepaired_jumps() const;
  bool changed() const { return unwraps() + euler_flips() + interpolated_frames() > 0; }
  std::string BriefReport() const;
  nlohmann::json ToJson() const;
};

// Repairs motion in place. Fails (motion untouched) on options out of range or a motion
// whose channels are not the skeleton's.
Status RepairAngleContinuity(const Skeleton& skeleton, const AngleContinuityOptions& options,
                             Motion* motion, AngleContinuitySummary* summary);

}  // namespace slds

#endif  // SLDS_MOCAP_ANGLE_CONTINUITY_H_
