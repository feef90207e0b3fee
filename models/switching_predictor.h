// Causal k-step-ahead prediction with a switching model on new data.
//
// At frame t the predictor has seen y[0..t] and the switches that a detector could
// have reported by then: every switch s with s + switch_latency <= t. From the last
// known switch s* (mode l*) it filters forward with the mode's Kalman predictor,
//
//   xhat[k+1] = A_l xhat[k] + b_l + K_l (y[k] - C_l xhat[k]),
//
// and wherever the current segment has lasted round(mu_l) frames without a known
// switch it assumes one (the paper's segment-length statistics): the state crosses
// the contact by the mode's reset map (x0_next = G x_end + g) or, without one, restarts
// from the mean of the next mode's initial-state bank. Ahead of t it runs open loop
// (e = 0) with the same predicted switches, so a k-step prediction crosses every
// contact it expects. Known segments are filtered once and cached, so a clip of T
// frames costs O(T (n^2 + k n^2)) per horizon.
//
// Inputs: y is m x T (the model's output space, e.g. PCA components); switches are the
// first frames of each new segment (increasing, inside (0, T)); segment_modes gives the
// mode of every segment (switches.size() + 1 entries), or is empty to alternate
// cyclically from first_mode. Output: for each horizon k, an m x T matrix whose column
// t predicts y[t + k] (NaN where t + k >= T).
//
//   slds::SwitchingPredictorOptions options;
//   options.switch_latency = 10;
//   std::vector<Eigen::MatrixXd> predictions;
//   slds::Status status = slds::PredictAheadSwitching(system, y, switches, {}, {1, 10, 40},
//                                                     options, &predictions);
#ifndef SLDS_MODELS_SWITCHING_PREDICTOR_H_
#define SLDS_MODELS_SWITCHING_PREDICTOR_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/models/switching_system.h"

namespace slds {

struct SwitchingPredictorOptions {
  // Frames after a switch before the predictor may use it (the detector's delay).
  int switch_latency = 10;
  // Mode of the first segment when segment_modes is empty.
  int first_mode = 0;
  // Assume a switch when a segment reaches its mean length without a known one.
  bool predict_switches = true;

  bool IsValid(std::string* error) const;
};

// The causal filter behind PredictAheadSwitching, for callers that predict more than
// the point forecast (models/predictive_covariance.h): (*states)[t] is the filter after
// y[0..t] (t = 0 .. T - 2): its mode, xhat[t+1|t] in that mode's coordinates and the
// first frame of the segment it is in (known or assumed at the mean length).
struct SwitchingFilterState {
  int mode = 0;
  Eigen::VectorXd x;
  int segment_start = 0;
};
Status FilterSwitchingCausally(const SwitchingSystem& system, const Eigen::MatrixXd& y,
                               const std::vector<int>& switches,
                               const std::vector<int>& segment_modes,
                               const SwitchingPredictorOptions& options,
                               std::vector<SwitchingFilterState>* states);

// Crosses a contact at frame: state->x is the state one step past the old segment;
// the next mode's segment starts from the reset map (or its bank mean without one).
void CrossContact(const SwitchingSystem& system, int frame, SwitchingFilterState* state);

// The input checks the switching predictors share (here and gait/contact_clock.h), in
// this order: a valid system whose modes have no exogenous inputs (predictor names the
// caller in that message), y with the system's outputs and finite; then switches
// increasing strictly inside (0, T) and segment_modes empty or one existing mode per
// segment (switches.size() + 1 entries).
Status CheckSwitchingData(const SwitchingSystem& system, const Eigen::MatrixXd& y, const std::string& predictor);
Status CheckSwitchingSegments(const SwitchingSystem& system, int T, const std::vector<int>& switches,
                              const std::vector<int>& segment_modes);

// The segment length the predictors assume for a mode: round(mu_l), at least 1.
int AssumedSegmentLength(const SwitchingMode& mode);

Status PredictAheadSwitching(const SwitchingSystem& system, const Eigen::MatrixXd& y,
                             const std::vector<int>& switches,
                             const std::vector<int>& segment_modes,
                             const std::vector<int>& horizons,
                             const SwitchingPredictorOptions& options,
                             std::vector<Eigen::MatrixXd>* predictions);

// The same k-step protocol for a single linear model: filter y[0..t] from x0, then
// run open loop. Returns m x T matrices (NaN where t + k >= T), one per horizon.
std::vector<Eigen::MatrixXd> PredictAheadLinear(const AffineStateSpace& model,
                                                const Eigen::MatrixXd& y,
                                                const Eigen::VectorXd& x0,
                                                const std::vector<int>& horizons);

}  // namespace slds

#endif  // SLDS_MODELS_SWITCHING_PREDICTOR_H_
