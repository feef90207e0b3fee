// AffineStateSpace: one mode of the switching model, a linear system with a constant
// input (the paper's eq. 2 and 10), in innovations form:
//
//   x[k+1] = A x[k] + b + B u[k] + K e[k]      x in R^n
//   y[k]   = C x[k]     + D u[k] +   e[k]      y in R^m,  e ~ N(0, R)
//
// b (the paper's "B") is the constant term: gravity on a slope makes the walker's
// linearization affine. B, D are an optional exogenous input u in R^p (p = 0 for gait
// models), so ordinary system-identification data fit the same type.
//
// Shapes: A n x n, b n, B n x p, C m x n, D m x p, K n x m, R m x m (symmetric PSD).
//
// The one-step predictor (Kalman filter in innovations form) is
//   yhat[k] = C xhat[k] + D u[k],   e[k] = y[k] - yhat[k],
//   xhat[k+1] = A xhat[k] + b + B u[k] + K e[k],          xhat[0] = x0,
// which is stable when the spectral radius of A - K C is below 1.
//
//   slds::AffineStateSpace model(2, 1);           // n = 2, m = 1, p = 0.
//   model.A << 0.9, 0.2, -0.2, 0.9;
//   model.b << 0.1, 0.0;
//   model.C << 1.0, 0.0;
//   Eigen::MatrixXd y = slds::Simulate(model, Eigen::Vector2d(1, 0), 100);  // 1 x 100
//   slds::Prediction prediction = slds::Predict(model, y, Eigen::Vector2d(1, 0));
#ifndef SLDS_MODELS_AFFINE_STATE_SPACE_H_
#define SLDS_MODELS_AFFINE_STATE_SPACE_H_

#include <ostream>
#include <random>
#include <string>

#include <Eigen/Core>

#include "slds/base/status.h"

namespace slds {

struct AffineStateSpace {
  AffineStateSpace() = default;
  // All matrices zero except R = I (a valid model of the given size).
  AffineStateSpace(int state_dim, int output_dim, int input_dim = 0);

  Eigen::MatrixXd A;  // n x n
  Eigen::VectorXd b;  // n
  Eigen::MatrixXd B;  // n x p
  Eigen::MatrixXd C;  // m x n
  Eigen::MatrixXd D;  // m x p
  Eigen::MatrixXd K;  // n x m
  Eigen::MatrixXd R;  // m x m, innovation covariance

  int state_dim() const { return static_cast<int>(A.rows()); }
  int output_dim() const { return static_cast<int>(C.rows()); }
  int input_dim() const { return static_cast<int>(B.cols()); }

  // Dimensions consistent, every entry finite, R symmetric positive semidefinite.
  // On failure *error names the field and what was expected.
  bool IsValid(std::string* error) const;

  // Spectral radius of A and of the predictor matrix A - K C.
  double SpectralRadius() const;
  double PredictorSpectralRadius() const;

  std::string ToString() const;
};

std::ostream& operator<<(std::ostream& os, const AffineStateSpace& model);


// Deterministic simulation (e = 0) for T frames from x[0] = x0: returns y, m x T.
// u is p x T (may be empty when p = 0). If states is given it receives x, n x T.
Eigen::MatrixXd Simulate(const AffineStateSpace& model, const Eigen::VectorXd& x0, int T,
                         const Eigen::MatrixXd& u = Eigen::MatrixXd(),
                         Eigen::MatrixXd* states = nullptr);

// Stochastic simulation: innovations e[k] ~ N(0, R) drawn from the generator with
// base/random.h (so a seeded generator gives bit-identical output everywhere).
// innovations, if given, receives e (m x T).
Eigen::MatrixXd SimulateWithInnovations(const AffineStateSpace& model,
                                        const Eigen::VectorXd& x0, int T,
                                        std::mt19937_64* generator,
                                        const Eigen::MatrixXd& u = Eigen::MatrixXd(),
                                        Eigen::MatrixXd* innovations = nullptr,
                                        Eigen::MatrixXd* states = nullptr);

// One-step-ahead predictor outputs for measured y (m x T).
struct Prediction {
  Eigen::MatrixXd outputs;      // yhat[k|k-1], m x T
  Eigen::MatrixXd innovations;  // e[k] = y[k] - yhat[k|k-1], m x T
  Eigen::MatrixXd states;       // xhat[k|k-1], n x (T + 1); the last is xhat[T|T-1]
};
Prediction Predict(const AffineStateSpace& model, const Eigen::MatrixXd& y,
                   const Eigen::VectorXd& x0, const Eigen::MatrixXd& u = Eigen::MatrixXd());

// k-step-ahead prediction: for each t with t + k < T, filter y[0..t] with the
// predictor, then run the model open loop (e = 0) to frame t + k. Column t of the
// result predicts y[t + k] (m x (T - k)); k = 1 is Predict's yhat shifted by one.
Eigen::MatrixXd PredictAhead(const AffineStateSpace& model, const Eigen::MatrixXd& y,
                             const Eigen::VectorXd& x0, int k,
                             const Eigen::MatrixXd& u = Eigen::MatrixXd());

// Steady-state Kalman filter from noise covariances: for
//   x[k+1] = A x[k] + w[k],  y[k] = C x[k] + v[k],  cov([w; v]) = [Q S; S' Rv],
// solves the filter-form discrete algebraic Riccati equation
//   P = A P A' + Q - (A P C' + S)(C P C' + Rv)^-1 (A P C' + S)'
// for the stabilizing P, and returns the innovations-form gain
// K = (A P C' + S)(C P C' + Rv)^-1 and innovation covariance Re = C P C' + Rv.
struct RiccatiSolution {
  Eigen::MatrixXd P;   // n x n, symmetric PSD
  Eigen::MatrixXd K;   // n x m
  Eigen::MatrixXd Re;  // m x m
  double residual = 0.0;  // Frobenius norm of the Riccati residual, relative to |P|
  int iterations = 0;
};
// Fails (with a message) if Rv is not positive definite, the shapes disagree, or the
// pair (A, C) is not detectable so that no stabilizing solution exists.
Status SolveKalmanRiccati(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C,
                          const Eigen::MatrixXd& Q, const Eigen::MatrixXd& Rv,
                          const Eigen::MatrixXd& S, RiccatiSolution* solution);

}  // namespace slds

#endif  // SLDS_MODELS_AFFINE_STATE_SPACE_H_
