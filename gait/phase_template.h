// Contact-phase template: the mean trajectory after a contact, as a predictor.
//
// What the contact information gives without any dynamics: gait is nearly periodic and
// every step starts at a contact, so the mean of the outputs tau frames after a contact
// that starts mode l,
//   M_l(tau) = mean over contacts c of mode l of y[c + tau],   tau = 0 .. max_frames - 1,
// aligned at the contact (not time-normalized: a prediction cannot know the step's
// length), is a forecast of where the body will be. From a frame t whose last known
// contact is s (known once t >= s + switch_latency, as the switching predictor uses it)
// of mode l, tau = t - s, the k-step prediction carries the current deviation from the
// template forward with a learned gain:
//   yhat[t + k] = M_l(tau + k) + alpha_k (y[t] - M_l(tau)),
// alpha_k = sum d0' dk / sum d0' d0 over every (t, k) of the training clips (d0 the
// deviation at t, dk at t + k; the least-squares gain of one scalar per horizon).
// Where fewer than min_contacts contacts reach tau, the template repeats itself one
// mean gait cycle earlier (M_l(tau) = M_l(tau - P), P the mean cycle length in frames)
// and holds its last averaged frame when even that is not averaged. Before a clip's
// first known contact there is no phase: the prediction is the fallback given (the
// evaluation passes the VAR baseline's; it says so).
//
// Shapes: y is q x T (PCA components); switches are the first frames of each new segment
// and segment_modes has switches.size() + 1 entries (gait_pipeline.h ClipSegmentation).
//
//   slds::PhaseTemplate phase;
//   slds::PhaseTemplateSummary fitted;
//   SLDS_RETURN_IF_ERROR(slds::FitPhaseTemplate(y, switches, modes, 2, 10,
//                                               slds::PhaseTemplateOptions(), &phase, &fitted));
//   std::vector<Eigen::MatrixXd> predictions;  // per horizon, q x T
//   SLDS_RETURN_IF_ERROR(slds::PredictAheadPhaseTemplate(phase, y[0], switches[0], modes[0],
//                                                        {1, 10, 40}, 10, var, &predictions));
#ifndef SLDS_GAIT_PHASE_TEMPLATE_H_
#define SLDS_GAIT_PHASE_TEMPLATE_H_

#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "slds/base/status.h"

namespace slds {

struct PhaseTemplateOptions {
  // Template length after a contact: 3 s at 120 Hz, more than two gait cycles of a walk,
  // so that tau + k stays inside it for every scored horizon (k <= 120) of any step.
  int max_frames = 360;
  // Longest horizon with its own deviation gain (longer ones use the last gain).
  int max_horizon = 240;
  // A template frame is the mean of at least this many contacts, else repeated from a
  // cycle earlier.
  int min_contacts = 3;
  bool IsValid(std::string* error) const;
};

struct PhaseTemplate {
  std::vector<Eigen::MatrixXd> mean;  // per mode: q x max_frames
  Eigen::VectorXd deviation_gain;     // alpha_k, k = 0 .. max_horizon (alpha_0 = 1)
  int cycle_frames = 0;               // P, the mean gait cycle (sum of mean step lengths)
  bool empty() const { return mean.empty(); }
  int num_modes() const { return static_cast<int>(mean.size()); }
  int components() const { return mean.empty() ? 0 : static_cast<int>(mean[0].rows()); }
  nlohmann::json ToJson() const;
  // Checks every shape and that every number is finite; messages start with context.
  static Status FromJson(const nlohmann::json& json, const std::string& context, PhaseTemplate* phase);
};

struct PhaseTemplateSummary {
  std::vector<int> contacts;        // per mode: contacts averaged
  std::vector<int> averaged_frames; // per mode: template frames with >= min_contacts contacts
};

// From training clips y[c] (q x T_c) with their segmentations.
Status FitPhaseTemplate(const std::vector<Eigen::MatrixXd>& y,
                        const std::vector<std::vector<int>>& switches,
                        const std::vector<std::vector<int>>& segment_modes, int num_modes,
                        int switch_latency, const PhaseTemplateOptions& options,
                        PhaseTemplate* phase, PhaseTemplateSummary* summary);

// For each horizon k, a q x T matrix whose column t predicts y[t + k] (NaN where t + k >=
// T); columns before the first known contact are copied from fallback (one q x T matrix
// per horizon, e.g. the VAR baseline's predictions).
Status PredictAheadPhaseTemplate(const PhaseTemplate& phase, const Eigen::MatrixXd& y,
                                 const std::vector<int>& switches,
                                 const std::vector<int>& segment_modes,
                                 const std::vector<int>& horizons, int switch_latency,
                                 const std::vector<Eigen::MatrixXd>& fallback,
                                 std::vector<Eigen::MatrixXd>* predictions);

}  // namespace slds

#endif  // SLDS_GAIT_PHASE_TEMPLATE_H_
