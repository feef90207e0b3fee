// GaitModel: everything slds_learn writes and slds_evaluate / slds_synthesize read.
//
// Joint angles a[t] (the 56 non-root channels, degrees) are reduced by PCA,
//   y[t] = basis' (a[t] - mean)      (q components, q = 8 by default),
// and y is modelled three ways at the same state dimension n:
//   switching  the paper's model: one affine mode per contact phase (2 modes: left and
//              right stance, switched at heel strikes), per-mode initial-state banks,
//              segment-length statistics and learned contact reset maps;
//   linear     a single affine state-space model of every frame;
//   var        the plain VAR(p) baseline with a constant (as an AffineStateSpace).
// The file also keeps how the clips were segmented, so evaluation segments new clips
// the same way, and the root motion needed to put synthesized angles back on a
// walking body: since format_version 2 the modes' root outputs and contact schedule
// (GaitRootModel, gait/root_motion.h); version-1 files keep only the mean root
// velocity, height and orientation of the first clip (the old root rule).
//
// Since format_version 3 the file is self-contained for synthesis: it also holds the
// skeleton of the first training clip (mocap/skeleton_json.h, every Skeleton field)
// and the realism and gait statistics of the training clips (SynthesisReference), so
// slds_synthesize reads no training file; the floor, contact and planting thresholds
// and the initial-state banks were already in it. Version-1 and -2 files are read with
// model.format_warning saying what they lack (synthesis then reads the training files
// named in them).
//
// File: JSON {"format": "slds.gait_model", "format_version": 3, "channels": [...],
// "pca_mean": [...], "pca_basis": [[...]], "switching": {slds.switching_system},
// "linear": {slds.affine_state_space}, "linear_x0": [...], "var": {...},
// "var_order": 2, "pca_residual_variance": [...] (optional), "segmentation": "robust", "mode_events": ["heel_strike:left", ...],
// "switch_latency": 10, "sample_rate_hz": 120, "training_amc": [...],
// "training_asf": [...], "root": {...}, "root_motion": {...},
// "phase_template": {...} (optional, gait/phase_template.h), "mode_family": "var" or
// "state_space", "tie_weight": the VAR modes' tie (0 for state-space modes),
// "stability": {GaitModelStability} (written for the reader; recomputed on load),
// "skeleton": {...}, "synthesis_reference": {...} (the last two since version 3),
// "full_var": {slds.affine_state_space} (optional, gait/full_var_baseline.h),
// "phase_blend": {"horizons": [...], "weights": [...]} (optional, gait/horizon_blend.h),
// "interval_calibration": {"version": 1, ...} (optional, gait/interval_calibration.h:
// the switching predictor's interval half-widths per horizon and level, learned on
// held-out folds of the training clips; files without it, e.g. those written before it
// existed, keep the Gaussian intervals and ReadGaitModel says so in interval_note)}.
#ifndef SLDS_GAIT_GAIT_MODEL_H_
#define SLDS_GAIT_GAIT_MODEL_H_

#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "slds/base/status.h"
#include "slds/gait/horizon_blend.h"
#include "slds/gait/interval_calibration.h"
#include "slds/gait/phase_template.h"
#include "slds/mocap/realism.h"
#include "slds/mocap/skeleton.h"
#include "slds/models/affine_state_space.h"
#include "slds/models/cycle_stability.h"
#include "slds/models/switching_system.h"

namespace slds {

// Root outputs of one model (a switching mode or the linear model): the six root
// features r[t] (gait/root_motion.h: forward and lateral step in the heading frame,
// height, yaw rate, pitch, roll; ASF length units per frame and degrees) as
//   state map:  r[t] = C x[t] + d               (C 6 x n, d 6)
//   phase map:  r[t] = phase_mean(:, bin(t))    (6 x bins over the segment's phase)
struct RootOutputMap {
  Eigen::MatrixXd C;
  Eigen::VectorXd d;
  Eigen::MatrixXd phase_mean;  // empty for the linear model (no segments)
};

// What synthesis needs to move and plant the body (format_version 2).
struct GaitRootModel {
  bool present = false;             // false: a version-1 file (old root rule)
  std::string kind = "state";       // the map synthesis uses: "state" or "phase"
  std::vector<RootOutputMap> modes; // one per switching mode
  RootOutputMap linear;
  Eigen::Vector3d start_position = Eigen::Vector3d::Zero();  // root.t* at frame 0
  double start_heading_deg = 0.0;
  Eigen::Vector3d floor = Eigen::Vector3d::Zero();  // first clip's floor (realism.h)
  // Low-and-slow contact of a foot's ball point, thresholds learned from the clips.
  double contact_height_m = 0.0;    // above the floor
  double contact_speed_mps = 0.0;   // horizontal
  Eigen::Vector2d stance_height_m = Eigen::Vector2d::Zero();  // left, right ball
  // Median over the training swings of the lowest height (toe tip or ball) a swinging
  // foot reaches: where synthesis holds a swinging foot that would go lower.
  double swing_clearance_m = 0.0;
  // Per mode, 2 x bins: the share of training segments with the foot (row 0 left,
  // row 1 right) in contact in each phase bin of the segment.
  std::vector<Eigen::MatrixXd> contact_phase;
  int phase_bins() const {
    return contact_phase.empty() ? 0 : static_cast<int>(contact_phase[0].cols());
  }
};

// The training clips' realism (mocap/realism.h, default RealismOptions, each clip on
// its own fitted floor) and gait statistics, what synthesis compares against.
struct SynthesisReference {
  bool present = false;
  RealismSummary first_clip;   // training_amc[0]; its floor scores the syntheses
  RealismSummary mean;         // mean over the clips (max for penetration_max_m and
                               // foot_speed_max_mps, sums for the frame counts)
  GaitStatistics statistics;   // means over the clips (channel names not stored)
  int clips = 0;
};

struct GaitModel {
  std::vector<std::string> channels;  // modelled joint-angle channels (degrees)
  Eigen::VectorXd pca_mean;           // channels
  Eigen::MatrixXd pca_basis;          // channels x q, orthonormal columns
  // Per-channel variance (degrees^2) of what the q components cannot represent, on
  // clips left out of the PCA (gait/predictive_intervals.h); empty in model files
  // written before it existed (predictive intervals then leave the floor out).
  Eigen::VectorXd pca_residual_variance;

  SwitchingSystem switching;
  // "var": switching VAR(var_order) modes in the state-space form of
  // estimation/switching_autoregressive.h; "state_space": the paper's affine modes.
  std::string mode_family = "state_space";
  double tie_weight = 0.0;            // "var": the tie of the modes to the shared VAR
  AffineStateSpace linear;
  Eigen::VectorXd linear_x0;          // start state of the linear predictor on new data
  AffineStateSpace var;
  int var_order = 2;
  // The contact-phase template predictor (a comparison beside the dynamics; empty in
  // files written before it existed or when the clips had too few contacts).
  PhaseTemplate phase_template;
  // The plain VAR(var_order) on every channel (gait/full_var_baseline.h), a comparison
  // beside the models (state dimension 0 in files written before it existed).
  AffineStateSpace full_var;
  // Per-horizon weight of the switching prediction against the phase template
  // (gait/horizon_blend.h; empty: the switching prediction alone).
  HorizonBlend phase_blend;
  // Half-widths of the switching predictor's intervals per horizon and level, learned on
  // held-out folds (gait/interval_calibration.h); empty: Gaussian intervals.
  IntervalCalibration interval_calibration;

  // How segments were found and which event starts each mode's segment
  // ("heel_strike:left" starts mode 0 ...); empty entries: cyclic order only.
  std::string segmentation = "robust";
  std::vector<std::string> mode_events;
  int switch_latency = 10;            // frames before a detected switch may be used
  double sample_rate_hz = 120.0;

  // The clips the model was learned from (paths as given), for synthesis on the same
  // skeleton and realism comparisons.
  std::vector<std::string> training_amc;
  std::vector<std::string> training_asf;

  // Root motion for synthesis (ASF length units / frame and degrees).
  Eigen::Vector3d root_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector3d root_mean_position = Eigen::Vector3d::Zero();
  Eigen::Vector3d root_mean_orientation = Eigen::Vector3d::Zero();

  // Root outputs and contact schedule (absent in version-1 files).
  GaitRootModel root_motion;
  // Since version 3: the first training clip's skeleton and the training realism.
  bool has_skeleton = false;
  Skeleton skeleton;
  SynthesisReference reference;
  // Set by ReadGaitModel for files before version 3 (what synthesis must still read).
  std::string format_warning;
  // Set by ReadGaitModel for files without root_motion (why synthesis uses the old rule).
  std::string root_warning;
  // Set by ReadGaitModel for files without interval_calibration (Gaussian intervals).
  std::string interval_note;

  int components() const { return static_cast<int>(pca_basis.cols()); }

  // PCA coordinates of angles (channels x T) and back.
  Eigen::MatrixXd Project(const Eigen::MatrixXd& angles) const;
  Eigen::MatrixXd Reconstruct(const Eigen::MatrixXd& components) const;

  bool IsValid(std::string* error) const;
};

// Stability of the model's dynamics (models/cycle_stability.h): the switching model's
// cycle map, the linear model and the VAR baseline over a cycle of the same number of
// frames (rho(A)^N). Written into the model file and the programs' summaries.
struct GaitModelStability {
  CycleStability switching;
  double linear_radius = 0.0;        // rho(A) per frame
  double linear_cycle_radius = 0.0;  // rho(A)^N
  double var_radius = 0.0;
  double var_cycle_radius = 0.0;
  nlohmann::json ToJson() const;
};
Status AnalyzeGaitModelStability(const GaitModel& model, GaitModelStability* stability);

// Ok when the switching model's worst cycle radius and the linear model's cycle radius
// are below 1 (+ tolerance 1e-9); otherwise an error that names the unstable model and
// its radius, for programs to refuse the model unless told --allow_unstable. (The VAR
// baseline is the plain least-squares fit and is only reported.)
Status CheckGaitModelStability(const GaitModel& model);

// Writing refuses a model with a non-finite number (JSON would hold null); reading
// checks the format version, every shape and that every number is finite and at most
// 1e12 in magnitude (docs/robustness.md).
Status WriteGaitModel(const GaitModel& model, const std::string& path);
Status ReadGaitModel(const std::string& path, GaitModel* model);
// The same checks on JSON already parsed; messages start with path.
Status GaitModelFromJson(const nlohmann::json& json, const std::string& path,
                         GaitModel* model);

// Largest spectral radius of the VAR baseline's companion matrix a program accepts
// without --allow_unstable. Above 1 the free response grows: 1.05^120 = 350 over the
// longest scored horizon (one second), while rho = 1.5 reaches 1e21 and synthesis
// writes angles of 1e13 degrees. The plain least-squares VAR sits near 1 (1.006 on the
// shared runs), hence the margin.
constexpr double kMaxSpectralRadius = 1.05;

// Whether the model may be used for prediction or synthesis (unless allow_unstable):
// CheckGaitModelStability (the switching model's cycle map and the linear model's
// cycle, below 1; single modes may be unstable, the paper's point), and the VAR
// baseline's spectral radius at most kMaxSpectralRadius. The message names the part
// and its radius.
Status CheckGaitModelForUse(const GaitModel& model, bool allow_unstable);

}  // namespace slds

#endif  // SLDS_GAIT_GAIT_MODEL_H_
