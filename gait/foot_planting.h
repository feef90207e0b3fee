// Foot planting: a synthesized motion whose stance feet stay where they touched down,
// on the floor, with the least change to the pose (in the spirit of Kovar, Schreiner
// and Gleicher 2002, "Footskate cleanup for motion capture editing": the root moves and
// the legs bend a little to meet the plants, blended in and out of each one).
//
// Input: a motion theta_raw (skeleton channels x T), contact mask c(f, t) for the feet
// f = left, right, the floor plane y = f0 + f1 x + f2 z and the stance height h_f of
// each foot's ball point (end of lfoot / rfoot) above it. A plant is a run of contact
// frames [b, e) of one foot (at least min_plant_frames long); its target is where the
// ball would be at b (raw pose at b, moved by the root correction carried so far) at
// height floor(x, z) + h_f (plant_height "stance"; "landed" keeps the height it touched
// down at, not below that). A plant whose raw ball already stands (low and slow by
// own_plant_height_m / own_plant_speed_mps in every frame) is left alone. Weights
// w_f(t) are 1 inside a plant and ramp down smoothly over blend_frames before and
// after it.
//
// Two passes, as Kovar et al. adjust the root, smooth it and then solve the legs.
// First pass, frames in order: z are the root translation and the rotation dofs of
// the legs (femur, tibia, foot, toes), z_ref the raw values with the root moved
// horizontally by the previous frame's correction, and for every foot with w_f(t) > 0
//   minimize |W (z - z_ref)|^2  subject to  ball_f(z) = w_f target_f + (1 - w_f) ball_f(z_ref)
// with W = diag(1 per degree, root_weight per ASF length unit): a Gauss-Newton / SQP
// iteration on the linearized constraints, each step the weighted minimum-norm
// solution (complete orthogonal decomposition) of J W^-1 u = r, until the constraint
// error is below tolerance_m. The root corrections of that pass are smoothed
// (Gaussian, root_smoothing_frames). Second pass: the root fixed at the raw root plus
// the smoothed correction, the same problem over the leg dofs alone, plus (active set,
// keep_above_floor) a height constraint on the floor for each toe tip, and each ball
// of an unplanted foot, that would be below it, held where it is horizontally (a
// height-only constraint let the leg swing the foot by decimetres in a frame). Inside a plant the ball is therefore
// fixed to tolerance_m wherever the leg reaches (unconverged_frames counts the rest).
//
// Pose change: RMS over frames and non-root channels of theta - theta_raw (degrees).
//
//   slds::FootPlantingSummary summary;
//   slds::Motion planted;
//   SLDS_RETURN_IF_ERROR(slds::PlantFeet(skeleton, raw, contacts, floor, stance_height,
//                                        slds::FootPlantingOptions(), &planted, &summary));
#ifndef SLDS_GAIT_FOOT_PLANTING_H_
#define SLDS_GAIT_FOOT_PLANTING_H_

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/gait/gait_model.h"
#include "slds/mocap/motion.h"
#include "slds/mocap/skeleton.h"
#include "slds/mocap/skeleton_map.h"

namespace slds {

using ContactMask = Eigen::Matrix<bool, 2, Eigen::Dynamic>;  // row 0 left, 1 right

struct FootPlantingOptions {
  std::string left_ball_bone = "lfoot";
  std::string right_ball_bone = "rfoot";
  std::string left_toe_bone = "ltoes";    // its end is the toe tip
  std::string right_toe_bone = "rtoes";
  // Bones whose rotation dofs the legs may change (hip, knee, ankle, toes).
  std::vector<std::string> left_leg_bones = {"lfemur", "ltibia", "lfoot", "ltoes"};
  std::vector<std::string> right_leg_bones = {"rfemur", "rtibia", "rfoot", "rtoes"};
  // Ramp frames before and after each plant: 6 frames (50 ms at 120 Hz) is about the
  // time a foot takes from the first floor contact to full load.
  int blend_frames = 6;
  // Cost of one ASF length unit of root translation against one degree of a leg angle:
  // a degree at the hip moves the foot about 1.6 cm, a CMU unit is 5.6 cm, so 0.5 makes
  // the root carry almost all of a correction and the legs only what it cannot.
  double root_weight = 0.5;
  // Gaussian smoothing (sigma, frames) of the first pass's root correction: the same
  // 50 ms as the blends, so a change of plant does not jerk the pelvis.
  double root_smoothing_frames = 6.0;
  // Hold toe tips, and the balls of feet that are not planted, on the floor where the
  // pose would put them below it.
  bool keep_above_floor = true;
  // A swinging foot is held this high above the floor instead, times 1 - its plant weight
  // (synthesis sets the model's learned GaitRootModel::swing_clearance_m).
  double swing_clearance_m = 0.0;
  // Height of a plant's target: "stance", the floor plus the learned stance height;
  // "landed", where the ball touched down (raw pose at the plant's first frame) but not
  // below the stance height (measured: the feet then stand 2-4 cm high, half the
  // walk's contact frames lost; docs/synthesis.md).
  std::string plant_height = "stance";
  // A plant whose raw ball is lower than own_plant_height_m above the floor (and not
  // below it) and slower than own_plant_speed_mps horizontally in every frame already
  // stands: it is left alone (0: never; synthesis sets the learned contact height and
  // the training clips' own skating speed).
  double own_plant_height_m = 0.0;
  double own_plant_speed_mps = 0.0;
  int min_plant_frames = 3;
  int max_iterations = 30;
  double max_step_deg = 10.0;  // largest change of an unknown per iteration
  // Leg Jacobians from the dofs' world axes (false: forward differences, the check).
  bool analytic_jacobian = true;
  double tolerance_m = 1e-11;
  bool IsValid(std::string* error) const;
};

struct FootPlantingSummary {
  int plants = 0;
  int own_plants = 0;                 // of them, left alone (the raw foot stands)
  int planted_frames = 0;             // frames with some foot at full weight
  double pose_change_rms_deg = 0.0;   // non-root channels against the raw motion
  double pose_change_max_deg = 0.0;
  double root_change_rms_m = 0.0;     // root translation against the raw motion
  double max_constraint_error_m = 0.0;
  int unconverged_frames = 0;         // frames that hit max_iterations
  // "12 plants over 540 frames; pose change 0.8 deg RMS (max 6.1), root 0.05 m RMS"
  std::string BriefReport() const;
};

// Runs [first, second) of true in row `row` (0 left, 1 right) of a contact mask, each at
// least min_length frames long, in time order.
std::vector<std::pair<int, int>> ContactRuns(const ContactMask& mask, int row, int min_length);

// The map's feet and legs (ball = ankle bone, toe = toe bone, legs = hip, knee, ankle,
// toe) in the options; other fields untouched.
void ApplySkeletonMap(const SkeletonMap& map, FootPlantingOptions* options);

Status PlantFeet(const Skeleton& skeleton, const Motion& raw, const ContactMask& contacts,
                 const Eigen::Vector3d& floor, const Eigen::Vector2d& stance_height_m,
                 const FootPlantingOptions& options, Motion* planted,
                 FootPlantingSummary* summary);

// Contacts of a switching synthesis from its schedule: foot f of segment s (mode l)
// is planted in the phase bins where model.root_motion.contact_phase[l](f, bin) > 1/2
// (the last, cut segment measured against the mode's mean length).
ContactMask ScheduleContacts(const GaitModel& model, const std::vector<int>& segment_starts,
                             const std::vector<int>& modes, int frames);

// Contacts where a foot's ball point is low and slow by the model's learned thresholds
// (what a user without a contact model would plant), on the model's floor.
Status LowAndSlowContacts(const Skeleton& skeleton, const Motion& motion,
                          const GaitRootModel& root, const FootPlantingOptions& options,
                          ContactMask* contacts);

}  // namespace slds

#endif  // SLDS_GAIT_FOOT_PLANTING_H_
