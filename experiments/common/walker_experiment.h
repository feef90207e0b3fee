// The paper's Figures 1 and 2 (section 5.1) on the passive walker: a single linear
// model against the switching model, and the switch-detection residual.
//
// Data: the walker's leg angles y (2 x T, models/passive_walker.h), nonlinear by
// default or linearized (then exactly 2-mode switching affine data, so the switching
// model is exact and its residual is at rounding level).
//
// Figure 1, models at the same state dimension n:
//   linear     one affine model identified on the whole record (subspace
//              identification, estimation/subspace_identification.h), then
//              prediction-error refinement (estimation/prediction_error.h);
//   switching  two modes (left / right stance) cut at the true switches (or at the
//              detected ones), InitializeSwitchingSystem + RefineSwitchingSystem
//              (estimation/switching_refinement.h); each segment restarts from its own
//              initial state (the paper's reset x_tau = xbar_tau).
// Residuals of each model, with least-squares initial states (one for the linear
// model, one per segment for the switching model; estimation/initial_state.h):
//   one step    e[k] = y[k] - yhat[k|k-1], the Kalman predictor with the model's K;
//   simulation  y[k] - yhat[k], open loop (K = 0) from the initial state.
// Reported as RMS over all samples and channels, also within +-window samples of the
// true switches, and as fit percent 100 (1 - |y - yhat| / |y - mean y|) per channel,
// averaged.
//
// Figure 2: the projection residual |E_hat(:, t)| (detection/projection_residual.h,
// i block rows, no rank constraint) against the column index t: an impulse at
// t = tau - i for a switch at tau. Peak offset of switch tau = (argmax of the column
// norms within tau - i +- i) - tau, -i predicted. Detection scores (detection/
// switch_scoring.h, tolerances 0 and 1 sample) for the paper's detector and the robust
// one (detection/switch_detector.h).
//
// Outputs in output_dir: walker_figure1.png (outputs, one-step and simulation
// residuals), walker_figure2.png (detection residual), walker_experiment.json (the
// summary) and walker_experiment.md (a report section that embeds both figures).
//
//   slds::WalkerExperimentOptions options;         // 12 steps, slope 0.009, n = 4
//   slds::WalkerExperimentSummary summary;
//   nlohmann::json json;
//   slds::Status status = slds::RunWalkerExperiment(options, "results", &summary, &json);
//   std::cout << summary.BriefReport() << "\n";
#ifndef SLDS_EXPERIMENTS_COMMON_WALKER_EXPERIMENT_H_
#define SLDS_EXPERIMENTS_COMMON_WALKER_EXPERIMENT_H_

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "slds/base/status.h"
#include "slds/detection/switch_scoring.h"
#include "slds/models/passive_walker.h"

namespace slds {

struct WalkerExperimentOptions {
  PassiveWalkerOptions walker;  // slope, steps, sample_step, snr_db, seed
  bool linearized = false;      // the linearized walker (exact 2-mode data)
  int state_dim = 4;            // n of both models, >= 1
  int block_rows = 0;           // subspace identification i; 0 automatic
  bool refine = true;           // prediction-error refinement of both models
  bool refine_switch_times = false;
  // Segment the switching model at the detected switches (robust detector) instead of
  // the true ones.
  bool detected_switches = false;
  int detection_block_rows = 3;  // i of Figure 2 (the paper uses 3), >= 1
  int near_switch_window = 3;    // samples either side of a switch for the near-switch RMS
  // Refinement rejects steps with a predictor spectral radius rho(A - K C) at or above
  // this: per mode (segments are one step long; the walker's stance is unstable,
  // rho(A) = exp(Ts)) and for the linear model over the whole record.
  double mode_spectral_radius_guard = 2.0;
  double linear_spectral_radius_guard = 1.0;

  bool IsValid(std::string* error) const;
};

// Residual figures of one model.
struct WalkerModelResiduals {
  double one_step_rms = 0.0;
  double simulation_rms = 0.0;
  double one_step_rms_near_switches = 0.0;
  double simulation_rms_near_switches = 0.0;
  double fit_one_step_percent = 0.0;
  double fit_simulation_percent = 0.0;
  double spectral_radius = 0.0;  // largest over modes
  bool kalman_gain = false;      // K estimated (false: K = 0, exact-data fallback)
  bool refined = false;          // prediction-error refinement ran (start predictor
                                 // below the spectral radius guard)
};

struct WalkerDetectionScore {
  std::vector<int> detected;
  SwitchScore exact;     // tolerance 0
  SwitchScore within_1;  // tolerance 1
};

struct WalkerExperimentSummary {
  int frames = 0;
  std::vector<int> switches;           // true
  std::vector<int> model_switches;     // used by the switching model (after refinement)
  WalkerModelResiduals linear;
  WalkerModelResiduals switching;
  double one_step_ratio = 0.0;         // linear / switching one-step RMS
  double simulation_ratio = 0.0;
  int detection_block_rows = 0;
  std::vector<int> peak_columns;       // argmax column near each true switch
  std::vector<int> peak_offsets;       // peak column - switch (expect -i)
  int peaks_at_minus_i = 0;            // how many offsets equal -i
  WalkerDetectionScore paper;
  WalkerDetectionScore robust;
  double seconds = 0.0;
  std::string figure1_png;
  std::string figure2_png;
  std::string summary_json;
  std::string markdown_path;

  std::string BriefReport() const;
};

// Runs everything and writes the files above into output_dir (created). json (may be
// null) receives the summary object that is also written to walker_experiment.json.
Status RunWalkerExperiment(const WalkerExperimentOptions& options,
                           const std::string& output_dir, WalkerExperimentSummary* summary,
                           nlohmann::json* json);

// The report section (Markdown) for a summary; figures are linked by file name, so the
// fragment belongs in the same folder as the PNGs.
std::string WalkerExperimentMarkdown(const WalkerExperimentOptions& options,
                                     const WalkerExperimentSummary& summary);

}  // namespace slds

#endif  // SLDS_EXPERIMENTS_COMMON_WALKER_EXPERIMENT_H_
