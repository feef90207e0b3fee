#include "slds/estimation/autoregressive.h"

#include <cmath>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <glog/logging.h>

#include "slds/base/option_checks.h"

namespace slds {

bool AutoregressiveOptions::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  if (order < 1) return InvalidOption(error, "autoregressive order must be >= 1");
  if (!(ridge >= 0.0) || !std::isfinite(ridge)) {
    return InvalidOption(error, "autoregressive ridge must be a finite number >= 0");
  }
  return true;
}

std::string AutoregressiveSummary::BriefReport() const {
  std::ostringstream os;
  os << "VAR fit: " << equations << " frames, residual RMS " << residual_rms
     << ", companion spectral radius " << spectral_radius;
  return os.str();
}

Status FitAutoregressive(const std::vector<Eigen::MatrixXd>& segments,
                         const AutoregressiveOptions& options, AffineStateSpace* model,
                         AutoregressiveSummary* summary) {
  CHECK(model != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (segments.empty()) return Status::Error("autoregressive fit: no segments");
  const int m = static_cast<int>(segments[0].rows());
  const int p = options.order;
  int equations = 0;
  for (size_t s = 0; s < segments.size(); ++s) {
    if (segments[s].rows() != m) {
      return Status::Error("autoregressive fit: segment " + std::to_string(s) + " has " +
                           std::to_string(segments[s].rows()) + " channels, expected " +
                           std::to_string(m));
    }
    if (!segments[s].allFinite()) {
      return Status::Error("autoregressive fit: segment " + std::to_string(s) +
                           " has a non-finite sample");
    }
    equations += std::max(0, static_cast<int>(segments[s].cols()) - p);
  }
  const int regressors = m * p + (options.fit_constant ? 1 : 0);
  if (equations < regressors + 1) {
    return Status::Error("autoregressive fit: " + std::to_string(equations) +
                         " usable frames for " + std::to_string(regressors) +
                         " unknowns per channel; need more data or a lower order");
  }
  // Rows of Z': [y[t-1]' ... y[t-p]' 1]; rows of Y': y[t]'.
  const int ridge_rows = options.ridge > 0.0 ? m * p : 0;
  Eigen::MatrixXd Zt = Eigen::MatrixXd::Zero(equations + ridge_rows, regressors);
  Eigen::MatrixXd Yt = Eigen::MatrixXd::Zero(equations + ridge_rows, m);
  int row = 0;
  for (const Eigen::MatrixXd& segment : segments) {
    for (int t = p; t < segment.cols(); ++t, ++row) {
      for (int lag = 1; lag <= p; ++lag) {
        Zt.block(row, (lag - 1) * m, 1, m) = segment.col(t - lag).transpose();
      }
      if (options.fit_constant) Zt(row, m * p) = 1.0;
      Yt.row(row) = segment.col(t).transpose();
    }
  }
  if (ridge_rows > 0) {
    Zt.block(equations, 0, ridge_rows, m * p) =
        std::sqrt(options.ridge) * Eigen::MatrixXd::Identity(ridge_rows, m * p);
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Zt);
  if (qr.rank() < regressors) {
    return Status::Error("autoregressive fit: regressors are rank deficient (rank " +
                         std::to_string(qr.rank()) + " of " + std::to_string(regressors) +
                         "): constant or duplicated channels?");
  }
  const Eigen::MatrixXd theta_t = qr.solve(Yt);  // regressors x m
  const Eigen::MatrixXd theta = theta_t.transpose();  // [A_1 ... A_p c]
  AffineStateSpace result(m * p, m);
  result.C.leftCols(m) = Eigen::MatrixXd::Identity(m, m);
  result.A.topRows(m) = theta.leftCols(m * p);
  result.K.topRows(m) = theta.leftCols(m);
  if (p > 1) {
    result.A.block(m, 0, m * (p - 1), m * (p - 1)) =
        Eigen::MatrixXd::Identity(m * (p - 1), m * (p - 1));
    result.K.block(m, 0, m, m) = Eigen::MatrixXd::Identity(m, m);
  }
  if (options.fit_constant) result.b.head(m) = theta.col(m * p);
  const Eigen::MatrixXd residual =
      Yt.topRows(equations) - Zt.topRows(equations) * theta_t;
  result.R = residual.transpose() * residual / static_cast<double>(equations);
  result.R = 0.5 * (result.R + result.R.transpose());
  *model = std::move(result);
  if (summary != nullptr) {
    summary->equations = equations;
    summary->residual_rms = std::sqrt(residual.squaredNorm() / residual.size());
    summary->spectral_radius = model->SpectralRadius();
  }
  return Status::Ok();
}

Eigen::VectorXd AutoregressiveInitialState(const AffineStateSpace& model,
                                           const Eigen::MatrixXd& y, int order) {
  CHECK_GE(order, 1);
  CHECK_GE(y.cols(), 1);
  const Eigen::Index m = y.rows();
  CHECK_EQ(model.state_dim(), m * order);
  // yhat[0] = c + (A_1 + ... + A_p) y[0]; the shifted frames are all y[0].
  Eigen::VectorXd x(m * order);
  Eigen::VectorXd lagged(m * order);
  for (int lag = 0; lag < order; ++lag) lagged.segment(lag * m, m) = y.col(0);
  x.head(m) = model.A.topRows(m) * lagged + model.b.head(m);
  for (int lag = 1; lag < order; ++lag) x.segment(lag * m, m) = y.col(0);
  return x;
}

}  // namespace slds
