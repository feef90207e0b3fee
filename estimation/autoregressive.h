// Vector autoregressive baseline: a VAR(p) with a constant, fitted by least squares,
// and returned as an AffineStateSpace in companion form so that every predictor of
// the library (Predict, PredictAhead, PredictAheadLinear) applies to it unchanged.
//
//   y[t] = c + A_1 y[t-1] + ... + A_p y[t-p] + e[t]
//
// Over several segments (clips), lagged regressors are formed inside each segment only.
// The least-squares problem  min |Y - Theta Z|  is solved by column-pivoted QR of Z'
// (never the normal equations). The state-space form (n = m p) carries the one-step
// prediction and the last p - 1 frames,
//   x[t] = [yhat[t]; y[t-1]; ...; y[t-p+1]],   yhat[t] = c + A_1 y[t-1] + ... + A_p y[t-p],
//   y[t] = C x[t] + e[t],  C = [I 0 ... 0],
//   x[t+1] = A x[t] + b + K e[t],  A = [A_1 A_2 ... A_p; I 0 ... 0; 0 I 0 ...; ...],
//   b = [c; 0; ...],  K = [A_1; I; 0; ...],
// so the Kalman-form predictor of the model is exactly the VAR's one-step predictor and
// A - K C is nilpotent (always a stable predictor).
//
//   slds::AutoregressiveOptions options;
//   options.order = 2;
//   slds::AffineStateSpace var;
//   slds::AutoregressiveSummary summary;
//   slds::Status status = slds::FitAutoregressive({clip_a, clip_b}, options, &var, &summary);
//   // Start the predictor on a new clip y (m x T) at frame 0:
//   Eigen::VectorXd x0 = slds::AutoregressiveInitialState(var, y, options.order);
#ifndef SLDS_ESTIMATION_AUTOREGRESSIVE_H_
#define SLDS_ESTIMATION_AUTOREGRESSIVE_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/models/affine_state_space.h"

namespace slds {

struct AutoregressiveOptions {
  int order = 2;                 // p >= 1
  bool fit_constant = true;      // the affine term c
  double ridge = 0.0;            // Tikhonov weight on A_1..A_p (0: plain least squares)

  bool IsValid(std::string* error) const;
};

struct AutoregressiveSummary {
  int equations = 0;             // number of fitted frames
  double residual_rms = 0.0;     // RMS of e over all fitted frames and channels
  double spectral_radius = 0.0;  // of the companion matrix
  std::string BriefReport() const;
};

// segments: each m x T_s; every one needs T_s > order. Fails on too few frames for
// the number of unknowns, non-finite data or mismatched channel counts.
Status FitAutoregressive(const std::vector<Eigen::MatrixXd>& segments,
                         const AutoregressiveOptions& options, AffineStateSpace* model,
                         AutoregressiveSummary* summary);

// The state x[0] for running the predictor over y from frame 0, taking the unseen
// frames before it equal to y[0] (y[-1] = ... = y[-p] = y[0]); from frame p on the
// predictions are the VAR's exactly.
Eigen::VectorXd AutoregressiveInitialState(const AffineStateSpace& model,
                                           const Eigen::MatrixXd& y, int order);

}  // namespace slds

#endif  // SLDS_ESTIMATION_AUTOREGRESSIVE_H_
