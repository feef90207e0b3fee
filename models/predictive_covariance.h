// k-step-ahead predictive covariances of the linear and the switching model: how far
// off a prediction of models/switching_predictor.h may be, as the model itself says.
//
// Linear model in innovations form (models/affine_state_space.h),
//   x[k+1] = A x[k] + b + K e[k],   y[k] = C x[k] + e[k],   e ~ N(0, R) white.
// Having filtered y[0..t], the predictor state xhat[t+1|t] is a function of the past
// outputs, so the state error of the k-step prediction is built from the future
// innovations e[t+1], ..., e[t+k-1] only:
//   x[t+j] - xhat[t+j|t] = sum_{i=1}^{j-1} A^{j-1-i} K e[t+i],
//   P_1 = 0,   P_{j+1} = A P_j A' + K R K',
//   Sigma_k = cov(y[t+k] - yhat[t+k|t]) = C P_k C' + R.
// Sigma_1 = R (the innovation covariance) and, for a stable A, Sigma_k tends to the
// model's stationary output covariance.
//
// Switching model: the same recursion runs in the mode the prediction is in; at a
// predicted contact the state error crosses the contact map, P -> G P G' (without a
// map the next segment restarts from the bank mean: P -> the bank's covariance). The
// time of the next contact is uncertain too: the current segment's length is
// N(mu_l, sigma_l). With Gauss-Hermite nodes z_j, weights w_j (1, 3 or 5 nodes), the
// prediction is a mixture over lengths mu_l + z_j sigma_l of the current segment
// (later segments at their mean lengths after it), node j with mean m_j and covariance
// Sigma_j. The intervals stay centred on the point prediction m_0 of
// PredictAheadSwitching (the z = 0 node, the predictor the library scores), so the
// covariance reported is the mixture's second moment about it:
//   M = sum_j w_j (Sigma_j + (m_j - m_0)(m_j - m_0)').
// A node whose length has already passed switches at the next frame.
//
// Shapes: m outputs, T frames; covariances m x m.
//
//   std::vector<Eigen::MatrixXd> sigma = slds::LinearPredictiveCovariances(model, {1, 10});
//   slds::SwitchingMomentOptions options;
//   slds::PredictiveMoments moments;
//   slds::Status status = slds::PredictSwitchingMoments(system, y, switches, {}, {1, 10},
//                                                       options, &moments);
//   // moments.covariance[h][t]: m x m covariance of the prediction of y[t + horizons[h]].
#ifndef SLDS_MODELS_PREDICTIVE_COVARIANCE_H_
#define SLDS_MODELS_PREDICTIVE_COVARIANCE_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/models/affine_state_space.h"
#include "slds/models/switching_predictor.h"
#include "slds/models/switching_system.h"

namespace slds {

// Sigma_k for every horizon k >= 1 (m x m each), in the order given.
std::vector<Eigen::MatrixXd> LinearPredictiveCovariances(const AffineStateSpace& model,
                                                         const std::vector<int>& horizons);

struct SwitchingMomentOptions {
  SwitchingPredictorOptions predictor;
  // Gauss-Hermite nodes over the current segment's length: 1 (length known to be the
  // mean), 3 or 5.
  int length_nodes = 5;
  bool IsValid(std::string* error) const;
};

struct PredictiveMoments {
  // Per horizon: the point prediction (m x T, column t predicts y[t + k], NaN where
  // t + k >= T), equal to PredictAheadSwitching's.
  std::vector<Eigen::MatrixXd> mean;
  // Per horizon, per start frame t: the m x m second moment about mean (empty matrix
  // where not predicted).
  std::vector<std::vector<Eigen::MatrixXd>> covariance;
};

// Inputs as PredictAheadSwitching (models/switching_predictor.h); fails with its
// messages on bad input.
Status PredictSwitchingMoments(const SwitchingSystem& system, const Eigen::MatrixXd& y,
                               const std::vector<int>& switches,
                               const std::vector<int>& segment_modes,
                               const std::vector<int>& horizons,
                               const SwitchingMomentOptions& options,
                               PredictiveMoments* moments);

}  // namespace slds

#endif  // SLDS_MODELS_PREDICTIVE_COVARIANCE_H_
