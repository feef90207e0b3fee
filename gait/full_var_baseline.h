// The full-angle VAR baseline: a VAR(p) with a constant on every joint-angle channel
// (no PCA), the plain predictor a user tries first (issue 20).
//
//   a[t] = c + A_1 a[t-1] + ... + A_p a[t-p] + e[t],     a: the 56 non-root angles,
//
// fitted by least squares over the training clips (lags inside each clip only) with a
// Tikhonov ridge on A_1..A_p of relative_ridge times the mean diagonal of Z Z' (Z the
// lagged regressors), so that near-collinear angles stay well posed, solved by
// column-pivoted QR of the stacked [Z'; sqrt(ridge) I] (estimation/autoregressive.h,
// never the normal equations). The model is the VAR's companion state-space form, so
// the k-step prediction from frame t is the VAR iterated k times from a[t], a[t-1]
// (frames before the clip taken equal to a[0]).
//
// Shapes: angles channels x T per clip. Predictions: per horizon a channels x T matrix
// whose column t predicts a[t + k] (NaN where t + k >= T).
//
//   slds::AffineStateSpace var;
//   slds::FullVarSummary fitted;
//   SLDS_RETURN_IF_ERROR(slds::FitFullVar(train_angles, slds::FullVarOptions(), &var, &fitted));
//   std::vector<Eigen::MatrixXd> predictions;
//   SLDS_RETURN_IF_ERROR(slds::PredictAheadFullVar(var, 2, angles, {1, 10, 40}, &predictions));
#ifndef SLDS_GAIT_FULL_VAR_BASELINE_H_
#define SLDS_GAIT_FULL_VAR_BASELINE_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/models/affine_state_space.h"

namespace slds {

struct FullVarOptions {
  int order = 2;                 // p >= 1
  // Ridge weight relative to the mean diagonal of the lagged regressors' Gram matrix
  // (> 0: constant or duplicated angle channels would make plain least squares singular).
  double relative_ridge = 1e-6;
  bool IsValid(std::string* error) const;
};

struct FullVarSummary {
  int equations = 0;             // fitted frames
  double ridge = 0.0;            // the absolute ridge weight used
  double residual_rms = 0.0;     // one-step training residual, RMS over frames and channels
  double spectral_radius = 0.0;  // of the companion matrix
};

Status FitFullVar(const std::vector<Eigen::MatrixXd>& angles, const FullVarOptions& options,
                  AffineStateSpace* model, FullVarSummary* summary);

// The k-step predictions of one clip (angles channels x T) with a model from FitFullVar
// of the given order.
Status PredictAheadFullVar(const AffineStateSpace& model, int order, const Eigen::MatrixXd& angles,
                           const std::vector<int>& horizons, std::vector<Eigen::MatrixXd>* predictions);

}  // namespace slds

#endif  // SLDS_GAIT_FULL_VAR_BASELINE_H_
