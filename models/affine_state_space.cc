#include "slds/models/affine_state_space.h"

#include <cmath>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <glog/logging.h>

#include "slds/base/numerics.h"
#include "slds/base/option_checks.h"
#include "slds/base/random.h"

namespace slds {
namespace {

bool AllFinite(const Eigen::MatrixXd& matrix) { return matrix.allFinite(); }

bool CheckShape(const char* name, const Eigen::MatrixXd& matrix, Eigen::Index rows,
                Eigen::Index cols, std::string* error) {
  if (matrix.rows() != rows || matrix.cols() != cols) {
    std::ostringstream message;
    message << "model field " << name << " is " << matrix.rows() << " x " << matrix.cols()
            << ", expected " << rows << " x " << cols;
    *error = message.str();
    return false;
  }
  if (!AllFinite(matrix)) {
    return InvalidOption(error, std::string("model field ") + name + " has a non-finite entry");
  }
  return true;
}

// Input matrix u, or p x T zeros when p = 0 and u is empty.
Eigen::MatrixXd InputOrEmpty(const AffineStateSpace& model, const Eigen::MatrixXd& u,
                             int T) {
  if (model.input_dim() == 0) return Eigen::MatrixXd::Zero(0, T);
  CHECK_EQ(u.rows(), model.input_dim()) << "input has the wrong number of rows";
  CHECK_GE(u.cols(), T) << "input is shorter than the requested horizon";
  return u;
}

}  // namespace

AffineStateSpace::AffineStateSpace(int state_dim, int output_dim, int input_dim)
    : A(Eigen::MatrixXd::Zero(state_dim, state_dim)),
      b(Eigen::VectorXd::Zero(state_dim)),
      B(Eigen::MatrixXd::Zero(state_dim, input_dim)),
      C(Eigen::MatrixXd::Zero(output_dim, state_dim)),
      D(Eigen::MatrixXd::Zero(output_dim, input_dim)),
      K(Eigen::MatrixXd::Zero(state_dim, output_dim)),
      R(Eigen::MatrixXd::Identity(output_dim, output_dim)) {
  CHECK_GE(state_dim, 1);
  CHECK_GE(output_dim, 1);
  CHECK_GE(input_dim, 0);
}

bool AffineStateSpace::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  const Eigen::Index n = A.rows(), m = C.rows(), p = B.cols();
  if (n < 1) {
    return InvalidOption(error,
                         "model field A is empty, expected a square n x n matrix with n >= 1");
  }
  if (m < 1) return InvalidOption(error, "model field C is empty, expected m x n with m >= 1");
  if (!CheckShape("A", A, n, n, error) || !CheckShape("b", b, n, 1, error) ||
      !CheckShape("B", B, n, p, error) || !CheckShape("C", C, m, n, error) ||
      !CheckShape("D", D, m, p, error) || !CheckShape("K", K, n, m, error) ||
      !CheckShape("R", R, m, m, error)) {
    return false;
  }
  if ((R - R.transpose()).cwiseAbs().maxCoeff() > 1e-9 * (1.0 + R.cwiseAbs().maxCoeff())) {
    return InvalidOption(error, "model field R is not symmetric");
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(R, Eigen::EigenvaluesOnly);
  if (eigen.eigenvalues().minCoeff() < -1e-9 * (1.0 + R.cwiseAbs().maxCoeff())) {
    return InvalidOption(error, "model field R is not positive semidefinite");
  }
  return true;
}

double AffineStateSpace::SpectralRadius() const { return slds::SpectralRadius(A); }

double AffineStateSpace::PredictorSpectralRadius() const {
  return slds::SpectralRadius(A - K * C);
}

std::string AffineStateSpace::ToString() const {
  std::ostringstream os;
  const Eigen::IOFormat format(6, 0, ", ", "\n", "    [", "]");
  os << "AffineStateSpace(n = " << state_dim() << ", m = " << output_dim()
     << ", p = " << input_dim() << ", spectral radius " << SpectralRadius()
     << ", predictor " << PredictorSpectralRadius() << ")\n";
  os << "  A =\n" << A.format(format) << "\n  b =\n" << b.transpose().format(format)
     << "\n  C =\n" << C.format(format) << "\n  K =\n" << K.format(format) << "\n  R =\n"
     << R.format(format);
  if (input_dim() > 0) {
    os << "\n  B =\n" << B.format(format) << "\n  D =\n" << D.format(format);
  }
  return os.str();
}

std::ostream& operator<<(std::ostream& os, const AffineStateSpace& model) {
  return os << model.ToString();
}

Eigen::MatrixXd Simulate(const AffineStateSpace& model, const Eigen::VectorXd& x0, int T,
                         const Eigen::MatrixXd& u, Eigen::MatrixXd* states) {
  CHECK_EQ(x0.size(), model.state_dim());
  CHECK_GE(T, 0);
  const Eigen::MatrixXd input = InputOrEmpty(model, u, T);
  Eigen::MatrixXd y(model.output_dim(), T);
  if (states != nullptr) states->resize(model.state_dim(), T);
  Eigen::VectorXd x = x0;
  for (int k = 0; k < T; ++k) {
    if (states != nullptr) states->col(k) = x;
    y.col(k) = model.C * x;
    Eigen::VectorXd next = model.A * x + model.b;
    if (model.input_dim() > 0) {
      y.col(k) += model.D * input.col(k);
      next += model.B * input.col(k);
    }
    x = std::move(next);
  }
  return y;
}

Eigen::MatrixXd SimulateWithInnovations(const AffineStateSpace& model,
                                        const Eigen::VectorXd& x0, int T,
                                        std::mt19937_64* generator, const Eigen::MatrixXd& u,
                                        Eigen::MatrixXd* innovations,
                                        Eigen::MatrixXd* states) {
  CHECK(generator != nullptr);
  CHECK_EQ(x0.size(), model.state_dim());
  const Eigen::MatrixXd input = InputOrEmpty(model, u, T);
  const int m = model.output_dim();
  // e = L z with L L' = R; LDLT handles a semidefinite R.
  Eigen::LDLT<Eigen::MatrixXd> ldlt(model.R);
  const Eigen::MatrixXd L = ldlt.transpositionsP().transpose() *
                            Eigen::MatrixXd(ldlt.matrixL()) *
                            ldlt.vectorD().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  Eigen::MatrixXd y(m, T);
  if (innovations != nullptr) innovations->resize(m, T);
  if (states != nullptr) states->resize(model.state_dim(), T);
  Eigen::VectorXd x = x0;
  Eigen::VectorXd z(m);
  for (int k = 0; k < T; ++k) {
    for (int i = 0; i < m; ++i) z(i) = DrawStandardNormal(generator);
    const Eigen::VectorXd e = L * z;
    if (innovations != nullptr) innovations->col(k) = e;
    if (states != nullptr) states->col(k) = x;
    y.col(k) = model.C * x + e;
    Eigen::VectorXd next = model.A * x + model.b + model.K * e;
    if (model.input_dim() > 0) {
      y.col(k) += model.D * input.col(k);
      next += model.B * input.col(k);
    }
    x = std::move(next);
  }
  return y;
}

Prediction Predict(const AffineStateSpace& model, const Eigen::MatrixXd& y,
                   const Eigen::VectorXd& x0, const Eigen::MatrixXd& u) {
  CHECK_EQ(y.rows(), model.output_dim());
  CHECK_EQ(x0.size(), model.state_dim());
  const int T = static_cast<int>(y.cols());
  const Eigen::MatrixXd input = InputOrEmpty(model, u, T);
  Prediction prediction;
  prediction.outputs.resize(model.output_dim(), T);
  prediction.innovations.resize(model.output_dim(), T);
  prediction.states.resize(model.state_dim(), T + 1);
  Eigen::VectorXd x = x0;
  for (int k = 0; k < T; ++k) {
    prediction.states.col(k) = x;
    Eigen::VectorXd yhat = model.C * x;
    if (model.input_dim() > 0) yhat += model.D * input.col(k);
    const Eigen::VectorXd e = y.col(k) - yhat;
    prediction.outputs.col(k) = yhat;
    prediction.innovations.col(k) = e;
    Eigen::VectorXd next = model.A * x + model.b + model.K * e;
    if (model.input_dim() > 0) next += model.B * input.col(k);
    x = std::move(next);
  }
  prediction.states.col(T) = x;
  return prediction;
}

Eigen::MatrixXd PredictAhead(const AffineStateSpace& model, const Eigen::MatrixXd& y,
                             const Eigen::VectorXd& x0, int k, const Eigen::MatrixXd& u) {
  CHECK_GE(k, 1);
  const int T = static_cast<int>(y.cols());
  const Eigen::MatrixXd input = InputOrEmpty(model, u, T);
  const Prediction filtered = Predict(model, y, x0, u);
  const int columns = std::max(0, T - k);
  Eigen::MatrixXd ahead(model.output_dim(), columns);
  for (int t = 0; t < columns; ++t) {
    // xhat[t+1|t] is filtered.states.col(t + 1); run k - 1 more steps open loop.
    Eigen::VectorXd x = filtered.states.col(t + 1);
    for (int j = t + 1; j < t + k; ++j) {
      Eigen::VectorXd next = model.A * x + model.b;
      if (model.input_dim() > 0) next += model.B * input.col(j);
      x = std::move(next);
    }
    ahead.col(t) = model.C * x;
    if (model.input_dim() > 0) ahead.col(t) += model.D * input.col(t + k);
  }
  return ahead;
}

Status SolveKalmanRiccati(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C,
                          const Eigen::MatrixXd& Q, const Eigen::MatrixXd& Rv,
                          const Eigen::MatrixXd& S, RiccatiSolution* solution) {
  CHECK(solution != nullptr);
  const Eigen::Index n = A.rows(), m = C.rows();
  if (A.cols() != n || C.cols() != n || Q.rows() != n || Q.cols() != n || Rv.rows() != m ||
      Rv.cols() != m || S.rows() != n || S.cols() != m) {
    return Status::Error("Riccati: inconsistent shapes (A n x n, C m x n, Q n x n, "
                         "R m x m, S n x m expected)");
  }
  if (!A.allFinite() || !C.allFinite() || !Q.allFinite() || !Rv.allFinite() ||
      !S.allFinite()) {
    return Status::Error("Riccati: non-finite entry in A, C, Q, R or S");
  }
  Eigen::LLT<Eigen::MatrixXd> rv_chol(0.5 * (Rv + Rv.transpose()));
  if (rv_chol.info() != Eigen::Success) {
    return Status::Error("Riccati: measurement covariance R is not positive definite");
  }
  // Remove the cross term: with Abar = A - S R^-1 C and Qbar = Q - S R^-1 S' the
  // equation has S = 0. Then duality makes it the control-form equation solved by the
  // structured doubling algorithm (Chu, Fan, Lin 2005), quadratically convergent:
  //   A_{j+1} = A_j (I + G_j H_j)^-1 A_j
  //   G_{j+1} = G_j + A_j (I + G_j H_j)^-1 G_j A_j'
  //   H_{j+1} = H_j + A_j' H_j (I + G_j H_j)^-1 A_j,     H_j -> P.
  const Eigen::MatrixXd rinv_c = rv_chol.solve(C);               // R^-1 C
  const Eigen::MatrixXd rinv_st = rv_chol.solve(S.transpose());  // R^-1 S'
  const Eigen::MatrixXd Abar = A - S * rinv_c;
  Eigen::MatrixXd Qbar = Q - S * rinv_st;
  Qbar = 0.5 * (Qbar + Qbar.transpose());
  Eigen::MatrixXd Aj = Abar.transpose();
  Eigen::MatrixXd Gj = C.transpose() * rinv_c;
  Gj = 0.5 * (Gj + Gj.transpose());
  Eigen::MatrixXd Hj = Qbar;
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(n, n);
  int iteration = 0;
  bool converged = false;
  for (; iteration < 200; ++iteration) {
    Eigen::PartialPivLU<Eigen::MatrixXd> lu(I + Gj * Hj);
    const Eigen::MatrixXd W = lu.solve(Aj);            // (I + G H)^-1 A
    const Eigen::MatrixXd V = lu.solve(Gj);            // (I + G H)^-1 G
    Eigen::MatrixXd H_next = Hj + Aj.transpose() * Hj * W;
    Eigen::MatrixXd G_next = Gj + Aj * V * Aj.transpose();
    Eigen::MatrixXd A_next = Aj * W;
    H_next = 0.5 * (H_next + H_next.transpose());
    G_next = 0.5 * (G_next + G_next.transpose());
    if (!H_next.allFinite()) break;
    const double change = (H_next - Hj).norm();
    Hj = std::move(H_next);
    Gj = std::move(G_next);
    Aj = std::move(A_next);
    if (change <= 1e-15 * std::max(1.0, Hj.norm())) {
      converged = true;
      ++iteration;
      break;
    }
  }
  if (!converged || !Hj.allFinite()) {
    return Status::Error("Riccati: no stabilizing solution (is (A, C) detectable and "
                         "the noise covariance positive semidefinite?)");
  }
  const Eigen::MatrixXd& P = Hj;
  const Eigen::MatrixXd Re = C * P * C.transpose() + Rv;
  Eigen::LLT<Eigen::MatrixXd> re_chol(0.5 * (Re + Re.transpose()));
  const Eigen::MatrixXd K =
      re_chol.solve((A * P * C.transpose() + S).transpose()).transpose();
  const Eigen::MatrixXd G = A * P * C.transpose() + S;
  const Eigen::MatrixXd residual = A * P * A.transpose() + Q - G * re_chol.solve(G.transpose()) - P;
  if (slds::SpectralRadius(A - K * C) >= 1.0) {
    return Status::Error("Riccati: the solution found is not stabilizing "
                         "(spectral radius of A - K C >= 1)");
  }
  solution->P = P;
  solution->K = K;
  solution->Re = 0.5 * (Re + Re.transpose());
  solution->residual = residual.norm() / std::max(1.0, P.norm());
  solution->iterations = iteration;
  return Status::Ok();
}

}  // namespace slds
