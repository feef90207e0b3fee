// Root motion and contact schedule of a gait model: what moves the synthesized body
// over the ground and which foot stands on it.
//
// Root features. The root's rotation R[t] (its Acclaim dofs, skeleton order) is split
// into the heading psi (rotation about the vertical y) and a tilt,
//   R = Ry(psi) Rx(pitch) Rz(roll)          (psi: the horizontal direction of R e_z),
// and its translation p[t] (root.tx, ty, tz, ASF length units) into steps in the
// heading frame, h(psi) = (sin psi, cos psi), h_perp(psi) = (cos psi, -sin psi) on (x, z):
//   r[t] = (forward, lateral, height, yaw_rate, pitch, roll)
//        = ((p[t+1] - p[t]) . h(psi[t]), (p[t+1] - p[t]) . h_perp(psi[t]), p_y[t],
//           psi[t+1] - psi[t], pitch[t], roll[t])          (degrees for the angles)
// (the last frame repeats the previous step). Integration inverts this exactly:
//   p[t+1] = p[t] + forward h(psi[t]) + lateral h_perp(psi[t]),  psi[t+1] = psi[t] + yaw_rate.
// Features are invariant to where a clip starts and which way it walks, so every
// training clip contributes, whatever its direction.
//
// Root outputs of the modes (LearnRootMotion). For each mode l, from the frames of its
// segments with their filtered states x[t] (Kalman predictor from the segment's
// least-squares initial state), by least squares (QR):
//   state map  r[t] = C_root,l x[t] + d_root,l
//   phase map  r[t] = mean of r over the training segments of mode l in phase bin
//              floor(B (k + 0.5) / T_s) (frame k of a segment of T_s frames; interior
//              segments only, the clips' first and last segments are cut)
// and for the linear model the state map over whole clips. Which map synthesis uses
// (kind "auto") is chosen by leave-one-clip-out error of the root features, the sum over
// features of the held-out mean squared error over the feature's variance.
//
// Contacts. A foot's ball point (end of lfoot / rfoot) is in contact when it is low
// (height above the clip's fitted floor, mocap/realism.h, below contact_height_m) and
// slow (horizontal speed below contact_speed_mps). Both thresholds are learned from the
// training clips as Otsu thresholds (the split maximizing the between-class variance):
// height over every frame of both feet, then speed over the low frames. The schedule
// contact_phase[l](f, b) is the share of mode l's interior training segments whose foot
// f is in contact in phase bin b; synthesis plants foot f where that share is > 1/2.
// The swing clearance is the median over training swings (runs out of contact) of the
// lowest height the foot's toe tip or ball reaches while faster than the contact speed.
//
//   slds::RootMotionSummary summary;
//   SLDS_RETURN_IF_ERROR(slds::LearnRootMotion(clips, segmentations,
//                                              slds::RootMotionOptions(), &model, &summary));
//   Eigen::MatrixXd root;   // 6 x T: root.tx, ty, tz, rx, ry, rz (skeleton units, degrees)
//   SLDS_RETURN_IF_ERROR(slds::IntegrateRootFeatures(skeleton, features, start, 0.0, &root));
#ifndef SLDS_GAIT_ROOT_MOTION_H_
#define SLDS_GAIT_ROOT_MOTION_H_

#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "slds/base/status.h"
#include "slds/gait/gait_data.h"
#include "slds/gait/gait_model.h"
#include "slds/gait/gait_pipeline.h"
#include "slds/mocap/motion.h"
#include "slds/mocap/realism.h"
#include "slds/mocap/skeleton.h"

namespace slds {

// Angles (radians) with EulerRotation(angles, order) == R (mocap/kinematics.h), for
// three distinct axes; the middle angle in [-pi/2, pi/2].
Eigen::Vector3d EulerAnglesFromRotation(const Eigen::Matrix3d& R, const std::string& order);

// Root features r (6 x T, above) of a motion on its skeleton; heading_deg (optional)
// receives psi[t].
Status ComputeRootFeatures(const Skeleton& skeleton, const Motion& motion,
                           Eigen::MatrixXd* features, Eigen::VectorXd* heading_deg);

// Root channels (6 x T: tx, ty, tz, rx, ry, rz; ASF units and degrees, in the root's
// own rotation order, each angle continuous over time) from features, starting at
// start_position (x and z used; y comes from the height feature) and start heading.
Status IntegrateRootFeatures(const Skeleton& skeleton, const Eigen::MatrixXd& features,
                             const Eigen::Vector3d& start_position, double start_heading_deg,
                             Eigen::MatrixXd* root);

// Otsu's threshold of the values: the midpoint between consecutive sorted values that
// maximizes w0 w1 (mu0 - mu1)^2 (class shares w, class means mu). Needs >= 2 values.
double OtsuThreshold(std::vector<double> values);

struct RootMotionOptions {
  // Phase bins B of the phase map and of the contact schedule: 20 bins of a walking step
  // (about 60 frames at 120 Hz) are 3 frames each, so a bin mean still averages frames.
  int phase_bins = 20;
  std::string kind = "auto";  // "auto" (held-out choice), "state" or "phase"
  std::string left_ball_bone = "lfoot";
  std::string right_ball_bone = "rfoot";
  std::string left_toe_bone = "ltoes";   // its end is the toe tip
  std::string right_toe_bone = "rtoes";
  bool IsValid(std::string* error) const;
};

// The map's feet (ball = ankle bone, toe = toe bone) in the options.
void ApplySkeletonMap(const SkeletonMap& map, RootMotionOptions* options);

struct RootMotionSummary {
  std::string kind;                 // the map chosen
  // Leave-one-clip-out error of the root features (sum over the 6 of MSE / variance;
  // NaN with fewer than 2 clips), and per feature.
  double held_out_state_error = 0.0;
  double held_out_phase_error = 0.0;
  Eigen::VectorXd state_error_per_feature;
  Eigen::VectorXd phase_error_per_feature;
  double contact_height_m = 0.0;
  double contact_speed_mps = 0.0;
  Eigen::Vector2d stance_height_m = Eigen::Vector2d::Zero();
  double swing_clearance_m = 0.0;
  double training_contact_fraction = 0.0;  // frames with a foot in contact
  int clips = 0;
  int frames = 0;
  // "root motion from 4 clips: state map (held-out 0.41, phase 0.52); contact below
  // 0.031 m and 0.42 m/s"
  std::string BriefReport() const;
  nlohmann::json ToJson() const;
};

// Fills model->root_motion from the clips (their motions and skeletons) and their
// segmentations (one per clip, e.g. GaitLearnSummary::segmentations), the model's
// switching, linear and PCA parts already learned. Also sets the version-1 root fields
// (the first clip's line) so old readers keep working, and what makes the file
// self-contained (version 3): model->skeleton (the first clip's) and model->reference
// (ComputeSynthesisReference with default RealismOptions).
Status LearnRootMotion(const std::vector<GaitClip>& clips,
                       const std::vector<ClipSegmentation>& segmentations,
                       const RootMotionOptions& options, GaitModel* model,
                       RootMotionSummary* summary);

// Root features of a switching synthesis: segment s (segment_starts[s], modes[s])
// runs from its initial state x0[s]; the state map uses the simulated states, the
// phase map the frame's phase (the last, cut segment measured against the mode's mean
// length). 6 x T.
Eigen::MatrixXd SwitchingRootFeatures(const GaitModel& model,
                                      const std::vector<int>& segment_starts,
                                      const std::vector<int>& modes,
                                      const std::vector<Eigen::VectorXd>& x0, int frames);

// The training clips' realism and gait statistics (gait_model.h SynthesisReference):
// each clip on its own fitted floor (options.fit_floor is forced), first_clip the
// first one; mean the mean over clips of the rates and fractions, the maximum of
// penetration_max_m and foot_speed_max_mps, the sum of the counts, the landing ankle
// height averaged over all heel strikes; statistics the means over clips. The feet of
// clip i are those of maps[i] (the clips' own maps, a --skeleton_map included); without
// maps, each skeleton's built-in map found from its joint names.
Status ComputeSynthesisReference(const std::vector<Skeleton>& skeletons,
                                 const std::vector<Motion>& motions,
                                 const RealismOptions& options, SynthesisReference* reference,
                                 const std::vector<SkeletonMap>* maps = nullptr);

// Phase bin of frame k of a segment of length T_s with B bins.
int PhaseBin(int k, double segment_length, int bins);

}  // namespace slds

#endif  // SLDS_GAIT_ROOT_MOTION_H_
