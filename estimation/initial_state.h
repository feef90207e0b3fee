// Initial states by linear least squares, and the fit percentages of system
// identification.
//
// For a model with gain G (G = K for the one-step predictor, G = 0 for simulation) the
// output error of a record y (m x T) is affine in the initial state x0:
//
//   xhat[k+1] = (A - G C) xhat[k] + b + (B - G D) u[k] + G y[k],   xhat[0] = x0
//   e[k]      = y[k] - C xhat[k] - D u[k] = e0[k] - C (A - G C)^k x0,
//
// so the x0 minimizing sum_k |e[k]|^2 solves a least-squares problem with the regressor
// O = [C; C F; C F^2; ...] (F = A - G C), computed here by a column-pivoted QR (never
// normal equations). This is how the validation x0 of `sysid` is chosen (SLICOT IB01CD
// protocol) and how per-segment initial states are re-fitted during switch search.
//
// Fit (MATLAB `compare` convention), per output channel c:
//   fit_c = 100 (1 - |y_c - yhat_c| / |y_c - mean(y_c)|),
// and MeanFitPercent averages over channels.
//
//   slds::InitialStateResult fit;
//   slds::Status status = slds::EstimateInitialState(model, y, u, /*use_gain=*/false, &fit);
//   Eigen::MatrixXd yhat = slds::Simulate(model, fit.x0, y.cols(), u);
//   double percent = slds::MeanFitPercent(y, yhat);
#ifndef SLDS_ESTIMATION_INITIAL_STATE_H_
#define SLDS_ESTIMATION_INITIAL_STATE_H_

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/models/affine_state_space.h"

namespace slds {

struct InitialStateResult {
  Eigen::VectorXd x0;          // n
  Eigen::MatrixXd outputs;     // yhat with that x0, m x T
  Eigen::MatrixXd residuals;   // y - yhat, m x T
  double cost = 0.0;           // 0.5 sum |y - yhat|^2
  int rank = 0;                // numerical rank of the regressor O (n when observable)
};

// Least-squares x0 of the predictor with gain K (use_gain = true) or of the
// deterministic simulation (use_gain = false). u is p x T (empty when p = 0). When O
// is rank deficient (record too short, (A, C) unobservable) the minimum-norm x0 is
// returned and result->rank < n. Fails on shape mismatch or non-finite data.
Status EstimateInitialState(const AffineStateSpace& model, const Eigen::MatrixXd& y,
                            const Eigen::MatrixXd& u, bool use_gain,
                            InitialStateResult* result);

// Per-channel fits in percent (see the header comment); a constant channel gives
// -infinity unless it is predicted exactly (then 100).
Eigen::VectorXd FitPercent(const Eigen::MatrixXd& y, const Eigen::MatrixXd& yhat);
double MeanFitPercent(const Eigen::MatrixXd& y, const Eigen::MatrixXd& yhat);

}  // namespace slds

#endif  // SLDS_ESTIMATION_INITIAL_STATE_H_
