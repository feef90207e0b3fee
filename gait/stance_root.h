// Stance-anchored root: the root of a synthesized motion follows its planted foot.
//
// A walk is the body vaulting over the stance foot, so while a foot stands the root's
// horizontal motion is whatever keeps that foot where it is. This rewrites the root
// translation of a motion (skeleton channels x T) from its contact mask c(f, t) (feet f
// = left, right), before any leg is bent (gait/foot_planting.h then has little left to
// do, and the skating that remains is the model's: how its legs move under the body).
//
// Stances and their weights. A stance is a run of contact frames [b, e) of one foot, at
// least min_stance_frames long. Its weight w(t) is 1 inside and ramps in and out inside
// the run with a smooth step S(u) = 3u^2 - 2u^3:
//   w(t) = min(S((t - b + 1/2) / R_in), S((e - t - 1/2) / R_out)),
// where R_in is the double support (frames until the other foot's stance that holds at b
// ends) when there is one, else edge_frames, and R_out likewise at e (frames since the
// other foot's stance that holds at e - 1 began). Across a double support the two weights
// therefore sum to 1 (S(u) + S(1 - u) = 1): the root hands over from the old foot to the
// new one. Where the weights sum to W(t) > 1 (a stance inside the other's) they are
// divided by W.
//
// Horizontal. The pivot of a standing foot is its ball (end of lfoot / rfoot) or, where
// lower, its toe tip (toe_pivot: the push-off turns the foot about the toe), blended by
// a = S(1/2 + (y_ball - y_toe) / pivot_blend_m). With P_f[t] that pivot and R[t] the
// root translation (metres, horizontal), the root's step is
//   dp[t] = sum_f w_f(t) ((R[t+1] - R[t]) - (P_f[t+1] - P_f[t])) + (1 - W(t)) dp_free[t]
// so a foot of weight 1 does not move at all (root translation moves every point alike).
// dp_free is the step between stances (flight, or frames without contacts): the anchored
// step interpolated linearly in time between the last frame of full weight before and
// the first after (a body in flight keeps its horizontal velocity), the raw step where
// no stance exists on a side. Where the correction dp - dp_raw is faster than
// max_correction_mps (when > 0) it is scaled down to it (a schedule that names a
// swinging foot would otherwise drag the body along with it). The root starts where the raw root starts. A stance goes on past the end of
// its run in the mask while the foot's pivot stays below release_height_m above the
// floor (after the lift below), for at most max_release_s and not into the foot's next
// run: the schedule lets go of the foot before its toe leaves the floor.
// stance_source "kinematic" takes the stances from the feet instead: weight
// 1 - S((h_f - ground_height_m) / ground_blend_m) of the pivot's height h_f after the
// lift, smoothed in time (not the default: held out it met fewer targets,
// docs/synthesis.md).
//
// Height. The lift is a slowly varying correction c(t) of the root height, the
// kernel-weighted mean (Gaussian in time, sigma height_smoothing_s) of what each stance
// frame asks for:
//   c(t) = sum_k G(t - k) W(k) d(k) / sum_k G(t - k) W(k)
// (0 where no stance is within 3 sigma). height_target "support" (the default): d(k) is
// the depth of the lowest foot point (ball or toe tip, either foot) below the floor
// y = f0 + f1 x + f2 z, so the support point touches the floor wherever some foot
// stands, whichever foot the schedule names; "ball": d(k) = sum_f w_f (floor + h_f -
// y(ball_f)) / W, the scheduled ball at its stance height h_f (it follows the schedule
// into a foot that is still swinging). Either fixes a root the model carries too low or
// too high and keeps the pelvis's own bob within the step.
//
//   slds::StanceRootSummary summary;
//   slds::Motion anchored;
//   SLDS_RETURN_IF_ERROR(slds::AnchorRootToStance(skeleton, raw, contacts, floor,
//       stance_height, slds::StanceRootOptions(), &anchored, &summary));
#ifndef SLDS_GAIT_STANCE_ROOT_H_
#define SLDS_GAIT_STANCE_ROOT_H_

#include <string>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/gait/foot_planting.h"
#include "slds/mocap/motion.h"
#include "slds/mocap/skeleton.h"
#include "slds/mocap/skeleton_map.h"

namespace slds {

struct StanceRootOptions {
  bool horizontal = true;  // the root follows the stance foot horizontally
  // The root height from the stance legs (the lift below). Off by default: over the six
  // CMU groups it brings the landing ankle nearer training, but it sinks the Bandai
  // walk's and run's feet (docs/synthesis.md).
  bool height = false;
  std::string left_ball_bone = "lfoot";   // its end is the ball of the foot
  std::string right_ball_bone = "rfoot";
  std::string left_toe_bone = "ltoes";    // its end is the toe tip
  std::string right_toe_bone = "rtoes";
  // The pivot of a standing foot is its ball, or its toe tip where that is lower (the
  // push-off turns the foot about the toe), blended over this height difference (m).
  bool toe_pivot = true;
  double pivot_blend_m = 0.01;
  // A stance goes on past its scheduled end while the foot's pivot is below this height
  // above the floor (m, after the lift; 0: never), for at most max_release_s.
  double release_height_m = 0.02;
  double max_release_s = 0.1;
  // Which frames stand for the horizontal anchor: "schedule" (the contact mask, above)
  // or "kinematic" (the feet's own heights after the lift: weight 1 below
  // ground_height_m, 0 above ground_height_m + ground_blend_m, smoothed in time).
  std::string stance_source = "schedule";
  double ground_height_m = 0.01;
  double ground_blend_m = 0.02;
  // The three frame counts below are frames of the motion given. Their defaults are
  // times at CMU's 120 Hz; SynthesizeGait converts them to the model's rate
  // (gait_data.h FramesAtRate; unchanged at 120 Hz), so they hold the same time at
  // any rate.
  double weight_smoothing_frames = 2.0;
  // Ramp (frames) at a stance edge without double support: 6 frames, 50 ms at 120 Hz,
  // as the foot planting's blends. Shortened to half the stance where it is shorter.
  int edge_frames = 6;
  int min_stance_frames = 3;
  // Sigma of the height correction's Gaussian (seconds): about a quarter of a walking
  // step, so a step's own bob stays and the offset follows slow drifts.
  double height_smoothing_s = 0.15;
  // What the lift puts on the floor: "ball", each scheduled stance ball at its stance
  // height (above), or "support", the lowest foot point (ball or toe tip, either foot)
  // at the floor in every frame where some foot stands (whichever foot that is).
  std::string height_target = "support";
  // Largest speed (m/s) of the horizontal correction, |dp - dp_raw| times the frame
  // rate; 0: no limit (synthesis sets a fraction of the training clips' speed).
  double max_correction_mps = 0.0;
  bool IsValid(std::string* error) const;
};

struct StanceRootSummary {
  int stances = 0;
  double anchored_share = 0.0;       // mean of W(t) over frames
  double root_change_rms_m = 0.0;    // horizontal root change against the input, RMS
  double height_change_mean_m = 0.0; // mean of c(t)
  double raw_speed_mps = 0.0;        // mean horizontal root speed before
  double speed_mps = 0.0;            // and after
  int limited_steps = 0;             // corrections scaled down to max_correction_mps
  // "18 stances (anchored 0.97 of frames); root 0.21 m RMS horizontally, lifted 0.031 m;
  // speed 1.25 -> 1.10 m/s"
  std::string BriefReport() const;
};

// The map's feet (ball = ankle bone) in the options; other fields untouched.
void ApplySkeletonMap(const SkeletonMap& map, StanceRootOptions* options);

// motion: the input motion's rate is used for the seconds of the options.
Status AnchorRootToStance(const Skeleton& skeleton, const Motion& motion,
                          const ContactMask& contacts, const Eigen::Vector3d& floor,
                          const Eigen::Vector2d& stance_height_m, const StanceRootOptions& options,
                          Motion* anchored, StanceRootSummary* summary);

}  // namespace slds

#endif  // SLDS_GAIT_STANCE_ROOT_H_
