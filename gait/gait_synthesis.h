// Gait synthesis from a GaitModel (paper section 4) and its realism.
//
// Switching model: the modes in their cyclic order, each segment from an initial state
// drawn from the mode's bank. switch_timing "length" (models/switching_system.h
// Synthesize, seeded) ends a segment at a length drawn from N(mu_l, sigma_l);
// "contact" (the default) ends it when the body says so: the segment's frames k in
// [contact_window_min mu_l, contact_window_max mu_l) are put on the body (angles and
// modelled root, forward kinematics), and the switch comes at the first k where the
// ankle of the swing foot (the foot with the lower contact share in the mode's
// schedule) comes down to the training clips' mean landing ankle height above the
// model's floor (SynthesisReference, version-3 files); a segment without such a frame
// ends at its drawn length (length_fallbacks counts them). Both draw the same random
// numbers in the same order. Each segment starts from its drawn initial state, not
// where the previous one ended, so pose and root jump at every switch (pops of 15-45
// m/s at the feet); over the first switch_blend_frames frames of each segment the PCA
// components and root features cross-fade, (1 - w_k) z_prev[k] + w_k z[k] with w_k a
// smooth step, z_prev the previous segment's deterministic run continued past its end. Linear model: the deterministic simulation
// of model.linear from model.linear_x0 for the same number of frames (what a single
// linear model generates). Either output y (q x T PCA components) becomes a motion on
// the training skeleton:
//
//   angles[t]   = pca_mean + pca_basis y[t]             (the model's channels, degrees)
//   root.t*[t]  = root_mean_position + root_velocity t     (t = 0, 1, ... frames)
//   root.r*[t]  = root_mean_orientation
//
// (slds_learn stores the least-squares line of the first training clip's root path,
// intercept at frame 0, so the synthesized path covers that clip's ground and its floor
// applies). That line drops the pelvis's bob and its speed changes within a step, which
// alone gives the training clip's own angles about 4 times its foot skating, so by
// default (regress_root) the root follows the pose instead: on the first training clip
// the per-frame root r[t] = (dx[t], ty[t], dz[t], rx[t], ry[t], rz[t]), dx and dz the
// horizontal steps p[t+1] - p[t], is fitted by least squares (QR) as W [y[t]; 1] of the
// clip's own PCA components y; synthesis applies W to its components, sums the steps
// from root_mean_position (x, z) and takes height and angles as they come. A linear map
// of the pose, learned once: no foot locking, no look at the synthesized feet. Skeleton
// channels that the model does not have (other
// than the root) are held at 0 and counted.
//
// Format-version-2 models (model.root_motion present, gait/root_motion.h) replace that
// rule: the modes' root outputs give the root features of every synthesized frame
// (state map from the simulated states, or the phase map), integrated from the first
// training clip's start into a world path (root_source "modelled"). Then, by default
// (anchor_root), the root follows the stance feet (gait/stance_root.h): horizontally it
// keeps each scheduled stance foot's pivot (ball or toe tip) where it stands, handing
// over across double support, its correction no faster than anchor_correction_fraction
// of the training clips' mean speed; optionally (stance_root.height) a smooth lift of
// the root puts the lowest foot point on the floor where some foot stands
// (anchored_motion; the linear model on its low-and-slow contacts). Then, by default
// (plant_feet), the feet are planted (gait/foot_planting.h): the switching synthesis
// where its schedule says a foot stands (ScheduleContacts), the linear model, which has
// no schedule, where its foot is low and slow by the learned thresholds
// (LowAndSlowContacts); a plant whose raw ball already stands (below the learned
// contact height, slower than the training clips' own skating) is left alone
// (leave_own_plants). result.motion and linear_motion are the planted motions,
// raw_motion and linear_raw_motion the raw ones. A version-1 model is synthesized
// with the old rule, unplanted, and result.root_warning says so.
//
// Realism (mocap/realism.h): foot skating while in contact (m/s), ground penetration
// (m), contact fraction and skate ratio of both syntheses (raw and planted) and of the
// first training clip, on the training clip's fitted floor (so a synthesized motion
// cannot lower its own floor); without a readable training clip each motion's floor is
// fitted to itself. With compare_all_training also the mean over every training clip
// (each on its own floor) and gait statistics (step time, step length, speed,
// per-channel mean and range) of the training clips and of the syntheses.
//
// A version-3 model file holds the skeleton and the training clips' realism
// (gait_model.h): synthesis then reads no training file, and the training rows are the
// stored ones (reference_source "model file"). Older files are synthesized from their
// training files (training_asf[0], training_amc[0], found as given, or else relative to
// the folder of the model file, model_dir), with format_warning set.
//
// The realism table (RealismTable, RealismTableMarkdown, "realism_table" in the JSON):
// skating, penetration, contact fraction, foot-speed p99 and maximum, landing ankle
// height and skate ratio of the training clips (mean), the switching and the linear
// model, raw and planted.
//
//   slds::GaitModel model;
//   SLDS_RETURN_IF_ERROR(slds::ReadGaitModel("walk_model.json", &model));
//   slds::GaitSynthesisOptions options;
//   options.frames = 600;
//   slds::GaitSynthesisResult result;
//   SLDS_RETURN_IF_ERROR(slds::SynthesizeGait(model, ".", options, &result));
//   SLDS_RETURN_IF_ERROR(slds::WriteAmc("synth.amc", result.skeleton, result.motion));
#ifndef SLDS_GAIT_GAIT_SYNTHESIS_H_
#define SLDS_GAIT_GAIT_SYNTHESIS_H_

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "slds/base/status.h"
#include "slds/gait/foot_planting.h"
#include "slds/gait/gait_model.h"
#include "slds/gait/stance_root.h"
#include "slds/mocap/motion.h"
#include "slds/mocap/realism.h"
#include "slds/mocap/skeleton.h"

namespace slds {

// Largest number of frames one synthesis may ask for (bounded work).
constexpr int kMaxSynthesisFrames = 100000;

struct GaitSynthesisOptions {
  int frames = 600;              // in [2, kMaxSynthesisFrames]
  uint64_t seed = 1;             // same seed, same motion
  int first_mode = 0;
  bool add_innovations = false;  // the paper's synthesis is deterministic per segment
  bool compare_training = true;  // realism of the first training clip (when readable)
  bool compare_linear = true;    // synthesize and score the linear model too
  bool regress_root = true;      // root from the model (above); false: the straight line
  bool plant_feet = true;        // version-2 models: plant the feet (above)
  // Version-2 models: before planting, the root follows the stance feet (horizontally)
  // and the stance legs (height), gait/stance_root.h (above).
  bool anchor_root = true;
  StanceRootOptions stance_root;
  // With a version-3 model, the anchor's correction speed is limited to this fraction
  // of the training clips' mean speed (stance_root.max_correction_mps; 0: no limit).
  double anchor_correction_fraction = 0.25;
  // When a segment ends: "length" (at its drawn length, the paper's rule) or
  // "contact" (when the swing foot reaches the ground, below; needs a version-3 model).
  // "length" is the default by the measurements in docs/synthesis.md (six models, four
  // people: "contact" raises the foot-speed percentiles).
  std::string switch_timing = "length";
  // Each switch cross-fades the previous segment, continued past its end, into the new
  // one over this many frames (0: none; below).
  int switch_blend_frames = 12;
  // Leave a plant alone where the raw foot already stands (above).
  bool leave_own_plants = true;
  // "contact": the switch is searched in [min, max) times the mode's mean length.
  double contact_window_min = 0.5;
  double contact_window_max = 1.5;
  FootPlantingOptions planting;
  // Realism and gait statistics of every training clip (their mean), not just the first.
  bool compare_all_training = true;
  RealismOptions realism;        // fit_floor is managed as described above

  bool IsValid(std::string* error) const;
};

struct GaitSynthesisResult {
  Skeleton skeleton;                 // training_asf[0]
  Motion motion;                     // the switching model's synthesis (planted if planted)
  Motion raw_motion;                 // before the root is anchored and the feet planted
  Motion anchored_motion;            // raw_motion with the root anchored (when anchored)
  Eigen::MatrixXd components;        // q x T, its PCA components
  std::vector<int> switches;         // first frame of every new segment
  std::vector<int> modes;            // mode of every segment
  Motion linear_motion;              // when compare_linear (planted if planted)
  Motion linear_raw_motion;
  Motion linear_anchored_motion;
  int missing_channels = 0;          // skeleton channels held at 0
  bool planted = false;
  bool anchored = false;             // the root anchored to the stance feet
  StanceRootSummary stance_root, linear_stance_root;
  ContactMask contacts;              // planted frames per foot (switching: the schedule)
  ContactMask linear_contacts;       // low and slow frames of the linear model
  FootPlantingSummary planting;
  FootPlantingSummary linear_planting;
  RealismSummary realism;            // of motion
  RealismSummary raw_realism;        // of raw_motion
  RealismSummary anchored_realism;   // of anchored_motion
  RealismSummary linear_anchored_realism;
  RealismSummary linear_realism;
  RealismSummary linear_raw_realism;
  RealismSummary training_realism;   // the first training clip
  // Mean over the training clips (compare_all_training), each on its own floor.
  RealismSummary training_mean_realism;
  GaitStatistics statistics, raw_statistics, linear_statistics, linear_raw_statistics;
  GaitStatistics training_statistics;  // means over the training clips
  int training_clips = 0;
  bool has_linear = false;
  bool has_training = false;
  bool has_statistics = false;
  std::string training_amc;          // the clip compared (resolved path)
  std::string floor_source;          // "training" or "fitted"
  std::string root_source;           // "modelled", "regressed" or "line"
  std::string root_warning;          // why a version-1 model was synthesized the old way
  std::string format_warning;        // a model file before version 3 (what it lacks)
  std::string switch_timing;         // the rule used: "length" or "contact"
  std::string switch_timing_warning; // why "contact" was asked for and "length" used
  int length_fallbacks = 0;          // "contact": segments without a landing in the window
  std::string reference_source;      // training realism from the "model file" or "training files"

  // "600 frames, 9 switches; skating 0.10 m/s (training 0.08, linear 0.4), ..."
  std::string BriefReport() const;
};

// The root map W (6 x (q + 1)) of regress_root, fitted on a training motion.
struct RootMap {
  Eigen::MatrixXd W;
};
Status FitRootMap(const GaitModel& model, const Motion& training, RootMap* map);

// A motion on the skeleton from PCA components (q x T) as described above; root_map
// null: the straight line.
Status ComponentsToMotion(const GaitModel& model, const Skeleton& skeleton,
                          const Eigen::MatrixXd& components, const RootMap* root_map,
                          Motion* motion, int* missing_channels);

Status SynthesizeGait(const GaitModel& model, const std::string& model_dir,
                      const GaitSynthesisOptions& options, GaitSynthesisResult* result);

// The realism table of a result: the training clips' mean (or the first clip), the
// switching model raw and planted, the linear model raw and planted.
struct RealismTableRow {
  std::string label;
  RealismSummary realism;
};
std::vector<RealismTableRow> RealismTable(const GaitSynthesisResult& result);
// As a Markdown table: skating, penetration (mm), contact fraction, foot speed p99 and
// max, landing ankle (cm), skate ratio.
std::string RealismTableMarkdown(const GaitSynthesisResult& result);

// The summary object: frames, switches, modes, seed, realism {switching, linear,
// training, switching_raw, linear_raw, training_mean} (each skating_mean_mps,
// skating_p95_mps, penetration_mean_m, penetration_max_m, contact_frames, frames,
// contact_fraction, skate_ratio), ratios to the training clip, floor, planting
// {switching, linear} (pose_change_rms_deg, ...), gait_statistics {...}, root_warning.
nlohmann::json GaitSynthesisJson(const GaitSynthesisOptions& options,
                                 const GaitSynthesisResult& result);

}  // namespace slds

#endif  // SLDS_GAIT_GAIT_SYNTHESIS_H_
