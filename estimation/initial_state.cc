#include "slds/estimation/initial_state.h"

#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/QR>
#include <glog/logging.h>

namespace slds {

Status EstimateInitialState(const AffineStateSpace& model, const Eigen::MatrixXd& y,
                            const Eigen::MatrixXd& u, bool use_gain,
                            InitialStateResult* result) {
  CHECK(result != nullptr);
  const int n = model.state_dim(), m = model.output_dim(), p = model.input_dim();
  const int T = static_cast<int>(y.cols());
  if (y.rows() != m) {
    std::ostringstream message;
    message << "initial state: record has " << y.rows() << " output rows, the model has "
            << m;
    return Status::Error(message.str());
  }
  if (p > 0 && (u.rows() != p || u.cols() != T)) {
    std::ostringstream message;
    message << "initial state: input is " << u.rows() << " x " << u.cols() << ", expected "
            << p << " x " << T;
    return Status::Error(message.str());
  }
  if (!y.allFinite() || (p > 0 && !u.allFinite())) {
    return Status::Error("initial state: record has a non-finite sample");
  }
  if (T < 1) return Status::Error("initial state: empty record");
  const Eigen::MatrixXd G = use_gain ? model.K : Eigen::MatrixXd::Zero(n, m);
  const Eigen::MatrixXd F = model.A - G * model.C;
  // Zero-state response e0 and the regressor O (rows C F^k), in one pass.
  Eigen::VectorXd e0(static_cast<Eigen::Index>(m) * T);
  Eigen::MatrixXd O(static_cast<Eigen::Index>(m) * T, n);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  Eigen::MatrixXd Phi = Eigen::MatrixXd::Identity(n, n);  // F^k
  for (int k = 0; k < T; ++k) {
    Eigen::VectorXd yhat = model.C * x;
    if (p > 0) yhat += model.D * u.col(k);
    const Eigen::VectorXd e = y.col(k) - yhat;
    e0.segment(static_cast<Eigen::Index>(k) * m, m) = e;
    O.middleRows(static_cast<Eigen::Index>(k) * m, m) = model.C * Phi;
    Eigen::VectorXd next = model.A * x + model.b + G * e;
    if (p > 0) next += model.B * u.col(k);
    x = std::move(next);
    Phi = F * Phi;
  }
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod;
  cod.setThreshold(1e-12);  // before compute(): the decomposition depends on the rank
  cod.compute(O);
  result->rank = static_cast<int>(cod.rank());
  result->x0 = cod.solve(e0);
  if (!result->x0.allFinite()) {
    return Status::Error("initial state: least-squares solution is not finite "
                         "(unstable model over a long record?)");
  }
  const Eigen::VectorXd r = e0 - O * result->x0;
  result->residuals = Eigen::Map<const Eigen::MatrixXd>(r.data(), m, T);
  result->outputs = y - result->residuals;
  result->cost = 0.5 * r.squaredNorm();
  return Status::Ok();
}

Eigen::VectorXd FitPercent(const Eigen::MatrixXd& y, const Eigen::MatrixXd& yhat) {
  CHECK_EQ(y.rows(), yhat.rows());
  CHECK_EQ(y.cols(), yhat.cols());
  Eigen::VectorXd fit(y.rows());
  for (Eigen::Index c = 0; c < y.rows(); ++c) {
    const double error = (y.row(c) - yhat.row(c)).norm();
    const double spread = (y.row(c).array() - y.row(c).mean()).matrix().norm();
    if (spread == 0.0) {
      fit(c) = error == 0.0 ? 100.0 : -std::numeric_limits<double>::infinity();
    } else {
      fit(c) = 100.0 * (1.0 - error / spread);
    }
  }
  return fit;
}

double MeanFitPercent(const Eigen::MatrixXd& y, const Eigen::MatrixXd& yhat) {
  return FitPercent(y, yhat).mean();
}

}  // namespace slds
