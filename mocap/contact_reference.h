// Kinematic contact reference: heel strikes, toe-offs and foot-contact intervals from
// forward kinematics. It is the scoring reference of the switch detector.
//
// Events (Zeni, Richards and Higginson 2008, "Two simple methods for determining gait
// events during treadmill and overground walking using kinematic data"): with d(t) the
// horizontal unit direction of travel (root displacement over +-travel_window_seconds)
// and pelvis the root position,
//
//   heel strike of foot f at the local maxima of (ankle_f(t) - pelvis(t)) . d(t)
//   toe-off     of foot f at the local minima of (toe_f(t)   - pelvis(t)) . d(t)
//
// A local extremum must be the extreme value within +-min_event_separation_seconds / 2
// (clipped to the clip), strictly beat its neighbours and lie inside the clip (not on
// its first or last frame), and a heel strike must be in front of the pelvis (> 0), a
// toe-off behind it (< 0). The ankle is the end of the tibia, the toe the end of the
// foot bone (the ball of the foot, near Zeni's toe marker on the metatarsal heads).
//
// Contact intervals: foot f touches the ground at frame t when its ankle or its toe is
// both low (height above that point's own floor level, its lowest height within
// +-floor_window_seconds, below contact_height_m) and slow (3-D speed below
// contact_speed_mps); gaps shorter than min_gap_seconds are filled and intervals shorter
// than min_contact_seconds dropped (both rounded to frames at the clip's rate; at
// 120 Hz they are CMU's former 6 and 5 frames).
//
//   slds::ContactReference reference;
//   SLDS_RETURN_IF_ERROR(slds::ComputeContactReference(skeleton, motion,
//                                                      slds::ContactReferenceOptions(),
//                                                      &reference));
//   for (const slds::ContactEvent& e : reference.events) {
//     std::cout << slds::SideName(e.side) << " " << slds::ContactKindName(e.kind) << " at frame "
//               << e.frame << "\n";
//   }
//   std::cout << reference.BriefReport() << "\n";
#ifndef SLDS_MOCAP_CONTACT_REFERENCE_H_
#define SLDS_MOCAP_CONTACT_REFERENCE_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/mocap/kinematics.h"
#include "slds/mocap/motion.h"
#include "slds/mocap/skeleton.h"

namespace slds {

enum class ContactKind { kHeelStrike, kToeOff };
enum class Side { kLeft, kRight };
const char* ContactKindName(ContactKind kind);  // "heel_strike", "toe_off".
const char* SideName(Side side);                 // "left", "right".

struct ContactEvent {
  int frame = 0;  // 0-based frame index.
  ContactKind kind = ContactKind::kHeelStrike;
  Side side = Side::kLeft;
};

struct ContactInterval {
  int begin = 0;  // First frame in contact.
  int end = 0;    // One past the last frame in contact.
  Side side = Side::kLeft;
};

struct ContactReferenceOptions {
  std::string pelvis_bone = "root";
  std::string left_ankle_bone = "ltibia";   // Its end is the ankle.
  std::string right_ankle_bone = "rtibia";
  std::string left_toe_bone = "lfoot";      // Its end is the ball of the foot.
  std::string right_toe_bone = "rfoot";
  // Direction of travel from the root displacement over +-this window.
  double travel_window_seconds = 0.5;
  // Below this mean horizontal speed over the window there is no direction of travel
  // and no event is reported at that frame.
  double min_travel_speed_mps = 0.2;
  // Two events of the same kind and foot are at least this far apart (a running
  // stride is about 0.7 s, a walking stride about 1.1 s).
  double min_event_separation_seconds = 0.4;
  // Contact intervals.
  double contact_height_m = 0.05;
  double contact_speed_mps = 0.6;
  double floor_window_seconds = 1.0;
  double min_gap_seconds = 0.05;             // 6 frames at 120 Hz
  double min_contact_seconds = 5.0 / 120.0;  // 5 frames at 120 Hz

  bool IsValid(std::string* error) const;
};

struct ContactReference {
  std::vector<ContactEvent> events;        // Sorted by frame.
  std::vector<ContactInterval> contacts;   // Sorted by begin.
  int num_frames = 0;
  double sample_rate_hz = 120.0;

  // Frames of the events of one kind (and side), sorted.
  std::vector<int> Frames(ContactKind kind, Side side) const;
  std::vector<int> Frames(ContactKind kind) const;  // Both sides.
  // in_contact(f, t) for f = 0 (left), 1 (right).
  Eigen::Matrix<bool, 2, Eigen::Dynamic> ContactMask() const;
  // "316 frames: 4 heel strikes (L 2, R 2), 4 toe-offs, 5 contact intervals".
  std::string BriefReport() const;
};

// From a motion (forward kinematics done inside).
Status ComputeContactReference(const Skeleton& skeleton, const Motion& motion,
                               const ContactReferenceOptions& options,
                               ContactReference* reference);
// From joint positions already computed (e.g. of a synthesized sequence).
Status ComputeContactReference(const Skeleton& skeleton, const JointPositions& joints,
                               double sample_rate_hz, const ContactReferenceOptions& options,
                               ContactReference* reference);

// Frames t in (0, T-1) where signal(t) is the maximum over [t - half_window,
// t + half_window] (clipped) and strictly larger than both neighbours.
std::vector<int> LocalMaxima(const Eigen::Ref<const Eigen::VectorXd>& signal, int half_window);

// Horizontal (x, z) unit direction of travel per frame from the root trajectory
// (3 x T, metres); zero where the root moves slower than min_speed_mps.
Eigen::Matrix2Xd TravelDirections(const Eigen::Ref<const Eigen::Matrix3Xd>& root,
                                  double sample_rate_hz, int half_window, double min_speed_mps);

}  // namespace slds

#endif  // SLDS_MOCAP_CONTACT_REFERENCE_H_
