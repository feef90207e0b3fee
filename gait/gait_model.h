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
// walking body (mean root velocity, height and orientation).
//
// File: JSON {"format": "slds.gait_model", "format_version": 1, "channels": [...],
// "pca_mean": [...], "pca_basis": [[...]], "switching": {slds.switching_system},
// "linear": {slds.affine_state_space}, "linear_x0": [...], "var": {...},
// "var_order": 2, "pca_residual_variance": [...] (optional), "segmentation": "robust", "mode_events": ["heel_strike:left", ...],
// "switch_latency": 10, "sample_rate_hz": 120, "training_amc": [...],
// "training_asf": [...], "root": {...}}.
#ifndef SLDS_GAIT_GAIT_MODEL_H_
#define SLDS_GAIT_GAIT_MODEL_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/models/affine_state_space.h"
#include "slds/models/status.h"
#include "slds/models/switching_system.h"

namespace slds {

struct GaitModel {
  std::vector<std::string> channels;  // modelled joint-angle channels (degrees)
  Eigen::VectorXd pca_mean;           // channels
  Eigen::MatrixXd pca_basis;          // channels x q, orthonormal columns
  // Per-channel variance (degrees^2) of what the q components cannot represent, on
  // clips left out of the PCA (gait/predictive_intervals.h); empty in model files
  // written before it existed (predictive intervals then leave the floor out).
  Eigen::VectorXd pca_residual_variance;

  SwitchingSystem switching;
  AffineStateSpace linear;
  Eigen::VectorXd linear_x0;          // start state of the linear predictor on new data
  AffineStateSpace var;
  int var_order = 2;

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

  int components() const { return static_cast<int>(pca_basis.cols()); }

  // PCA coordinates of angles (channels x T) and back.
  Eigen::MatrixXd Project(const Eigen::MatrixXd& angles) const;
  Eigen::MatrixXd Reconstruct(const Eigen::MatrixXd& components) const;

  bool IsValid(std::string* error) const;
};

Status WriteGaitModel(const GaitModel& model, const std::string& path);
Status ReadGaitModel(const std::string& path, GaitModel* model);

}  // namespace slds

#endif  // SLDS_GAIT_GAIT_MODEL_H_
