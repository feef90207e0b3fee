// Scoring a gait model on clips (docs/design.md, "Scoring"): k-step-ahead predictions
// of every predictor and their errors, and the paper's Figure 5 training residuals.
//
// On a clip with angles a (56 x T) and components y = U' (a - mean): the model's own
// segmentation method finds the contacts (online by default), the causal predictors
// (models/switching_predictor.h) use a contact only switch_latency frames after it, and
// each predictor's prediction of a[t + k] made at t is scored as RMS degrees over the 56
// angles at each horizon k, overall and within +-near_radius frames of the reference
// heel strikes.
//
//   slds::PredictionErrors errors;
//   slds::ClipPredictions predictions;
//   SLDS_RETURN_IF_ERROR(slds::EvaluateGaitClip(model, held_out, slds::GaitEvaluateOptions(),
//                                               &errors, &predictions));
#ifndef SLDS_GAIT_GAIT_EVALUATION_H_
#define SLDS_GAIT_GAIT_EVALUATION_H_

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/gait/contact_clock.h"
#include "slds/gait/gait_data.h"
#include "slds/gait/gait_model.h"
#include "slds/gait/gait_segmentation.h"
#include "slds/gait/prediction_metrics.h"

namespace slds {

// One-step residuals on training data (the paper's Figure 5): every segment of the
// switching model from its own least-squares initial state, the linear model over the
// whole clip from its own; Kalman predictors, residuals in PCA coordinates (q x T).
struct TrainingResiduals {
  Eigen::MatrixXd switching;  // q x T
  Eigen::MatrixXd linear;     // q x T
  std::vector<int> switches;
  std::vector<int> reference_heel_strikes;
  double switching_rms = 0.0;        // RMS over the clip (per component)
  double linear_rms = 0.0;
  double switching_near_rms = 0.0;   // within +-near_radius frames of the switches
  double linear_near_rms = 0.0;
};
Status ComputeTrainingResiduals(const GaitModel& model, const GaitClip& clip,
                                const ClipSegmentation& segmentation, int near_radius,
                                TrainingResiduals* residuals);

enum class ResidualCarry { kNone, kLast, kWindowMean, kAdaptive };
// "none", "last", "window_mean", "adaptive"; false if unknown.
bool ParseResidualCarry(const std::string& name, ResidualCarry* carry);
const char* ResidualCarryName(ResidualCarry carry);

struct GaitEvaluateOptions {
  std::vector<int> horizons = {1, 10, 20, 40, 48, 120};
  // near_radius and first_frame are frames at 120 Hz (CMU): a clip at another rate uses
  // the same times (gait_data.h FramesAtRate). Horizons are frames at the clip's rate.
  int near_radius = 5;            // frames around reference heel strikes
  int first_frame = 10;           // predictions from this start frame on are scored
  double min_stride_seconds = 0.5;  // previous-stride period search
  double max_stride_seconds = 1.6;
  // The switching predictor assumes a contact where a segment reaches its mean length
  // (false: it stays in the current mode until a detected contact is known).
  bool predict_switches = true;
  // Contacts for the causal switching predictor from the online detector
  // (gait/online_segmentation.h: each event computed from frames up to the one it is
  // reported at, at most switch_latency frames after it), used switch_latency frames
  // after they happen. false: the offline detector's contacts of the whole clip, delayed
  // by switch_latency (an ablation row; it sees a little of the future). Only the robust
  // segmentation has an online detector; models segmented otherwise use the offline one.
  bool online_contacts = true;
  // Also the predictive standard deviations of the switching and linear predictions
  // (gait/predictive_intervals.h), as "switching_sd" and "linear_sd" in the predictions.
  bool predictive_sds = false;
  // What the model predictors (switching, linear, var, phase_template) add outside their
  // q PCA components, where they have no dynamics: kNone nothing (the prediction lies in
  // the training subspace, the round-1 rule), kLast the current frame's residual
  // a[t] - Reconstruct(Project(a[t])) (known at t: part of filtering to t), kWindowMean
  // its mean over the last residual_window_seconds (the person's posture offset, with
  // the gait cycle averaged out). The residual is orthogonal to the subspace, so every
  // model predictor gains or loses the same; "pca_floor" stays the subspace-only floor
  // and "pca_floor_carried" is the floor with the same residual added. kAdaptive: the
  // window mean plus the current deviation from it times a gain per horizon k, the
  // least-squares gain of the clip's own past (pairs s, s + k with s + k <= t), clipped
  // to [0, 1]: r[t] where the residual persists, its mean where it oscillates.
  ResidualCarry residual_carry = ResidualCarry::kAdaptive;
  double residual_window_seconds = 1.0;
  // Inside the subspace: > 0, the model predictors run on y - offset and add offset back,
  // offset[t] the mean of the components over the last subspace_offset_cycles mean gait
  // cycles (the sum of the modes' mean segment lengths, rounded; whole cycles so that the
  // gait's own oscillation averages out), zero until that many frames have been seen (a
  // new person's posture differs from the training mean the models' constants hold); 0 off.
  // Default 1, leave-one-subject-out: walks k = 10 / 20 / 40 / 120 3.715 / 5.592 / 6.988 /
  // 7.482 -> 3.674 / 5.421 / 6.538 / 6.869 degrees (switching), runs k = 20 6.99 -> 6.77,
  // at the cost of k = 1 (walks 0.907 -> 0.913, runs 1.049 -> 1.084); on new trials of the
  // training people walks k = 20-48 are 1.5-5 % worse and k = 120 4 % better (README).
  // Windows of 2 s and more hurt runs (clips of 1.2-2 s: the mean of a partial cycle).
  double subspace_offset_cycles = 1.0;
  // The switching predictor's contact schedule: true, the gait's own clock
  // (gait/contact_clock.h with clock, whose switch_latency is replaced by the model's);
  // false, models/switching_predictor.h (a contact at each training mean length).
  // Off by default: with the default modes (tie weight 10, nearly the shared VAR) the whole
  // oracle-timing gap is 0.1-1.2 %, and the clip's clock with the expectation over the next
  // contact is within +-0.5 % of the training-mean schedule, worse at 120 frames (new trials
  // of known walkers 6.517 -> 6.548, new walkers 6.869 -> 6.891; issue 20's tables).
  bool contact_clock = false;
  ContactClockOptions clock;
  // With a model's phase blend (GaitModel::phase_blend), "switching" is the blend of the
  // switching prediction with the phase template ("switching_unblended" the former).
  bool phase_blend = true;
  // Also the switching predictor with each contact schedule of gait/contact_clock.h
  // ("switching_mean_point", "_mean_expect", "_clip_point", "_clip_expect", "_oracle").
  bool clock_diagnostics = false;
  bool IsValid(std::string* error) const;
};

// Predictions of one clip in joint-angle degrees, per predictor name ("switching",
// "linear", "var", "zero_velocity", "previous_stride", "pca_floor"), one 56 x T matrix
// per horizon (column t predicts frame t + k; NaN where not predicted); with
// predictive_sds also "switching_sd" and "linear_sd" (degrees, same layout).
using ClipPredictions = std::map<std::string, std::vector<Eigen::MatrixXd>>;

// Adds the clip's errors to *errors; predictions (optional) receives them.
Status EvaluateGaitClip(const GaitModel& model, const GaitClip& clip,
                        const GaitEvaluateOptions& options, PredictionErrors* errors,
                        ClipPredictions* predictions);

// DIR/CLIP_h<k>_<predictor>.csv for the given predictors (docs/design.md, "Programs").
// Rows are the scored start frames only: t >= first_frame with a prediction.
Status WritePredictionCsvs(const GaitClip& clip, const ClipPredictions& predictions,
                           const std::vector<int>& horizons,
                           const std::vector<std::string>& predictors,
                           const std::string& directory, int first_frame = 0);

}  // namespace slds

#endif  // SLDS_GAIT_GAIT_EVALUATION_H_
