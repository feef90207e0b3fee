#include "slds/estimation/switching_autoregressive.h"

#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/QR>
#include <glog/logging.h>


namespace slds {
namespace {

// Regressors [y[t-1]; ...; y[t-p]; 1] as rows of Z' and targets y[t]' as rows of Y'.
struct Equations {
  Eigen::MatrixXd Zt;  // N x (m p + 1)
  Eigen::MatrixXd Yt;  // N x m
};

Equations Collect(const std::vector<SwitchedSeries>& series, int order, int mode) {
  const int m = static_cast<int>(series[0].y.rows());
  int count = 0;
  for (const SwitchedSeries& s : series) {
    for (int t = order; t < s.y.cols(); ++t) count += (mode < 0 ? s.frame_modes[t] >= 0 : s.frame_modes[t] == mode);
  }
  Equations eq;
  eq.Zt.resize(count, m * order + 1);
  eq.Yt.resize(count, m);
  int row = 0;
  for (const SwitchedSeries& s : series) {
    for (int t = order; t < s.y.cols(); ++t) {
      if (mode < 0 ? s.frame_modes[t] < 0 : s.frame_modes[t] != mode) continue;
      for (int lag = 1; lag <= order; ++lag) {
        eq.Zt.block(row, (lag - 1) * m, 1, m) = s.y.col(t - lag).transpose();
      }
      eq.Zt(row, m * order) = 1.0;
      eq.Yt.row(row) = s.y.col(t).transpose();
      ++row;
    }
  }
  return eq;
}

// Solves min |Yt - Zt X|^2 + sum_j w_j |X(j,:) - prior(j,:)|^2 by QR; prior empty: plain.
Status SolveTied(const Equations& eq, const Eigen::MatrixXd& prior, double lambda,
                 Eigen::MatrixXd* theta_t) {
  const Eigen::Index d = eq.Zt.cols();
  const bool tied = prior.size() > 0 && lambda > 0.0;
  if (tied && std::isinf(lambda)) {
    *theta_t = prior;
    return Status::Ok();
  }
  Eigen::MatrixXd Zs = eq.Zt;
  Eigen::MatrixXd Ys = eq.Yt;
  if (tied) {
    const Eigen::VectorXd w = eq.Zt.colwise().squaredNorm().transpose();
    Zs.conservativeResize(eq.Zt.rows() + d, Eigen::NoChange);
    Ys.conservativeResize(eq.Yt.rows() + d, Eigen::NoChange);
    const Eigen::VectorXd root = (lambda * w).cwiseSqrt();
    Zs.bottomRows(d) = root.asDiagonal();
    Ys.bottomRows(d) = root.asDiagonal() * prior;
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Zs);
  if (qr.rank() < d) {
    return Status::Error("switching VAR: regressors are rank deficient (rank " +
                         std::to_string(qr.rank()) + " of " + std::to_string(d) +
                         "): constant or duplicated channels, or too few frames in a mode?");
  }
  *theta_t = qr.solve(Ys);
  return Status::Ok();
}

// The mode's state-space form (see the header) from Theta' ((m p + 1) x m).
AffineStateSpace ModeModel(const Eigen::MatrixXd& theta_t, int m, int order,
                           const Eigen::MatrixXd& R) {
  const int n = m * (order + 1);
  AffineStateSpace model(n, m);
  const Eigen::MatrixXd theta = theta_t.transpose();  // m x (m p + 1)
  model.A.topLeftCorner(m, m * order) = theta.leftCols(m * order);
  model.A.block(m, 0, m * order, m * order) = Eigen::MatrixXd::Identity(m * order, m * order);
  model.b.head(m) = theta.col(m * order);
  model.C.leftCols(m) = Eigen::MatrixXd::Identity(m, m);
  model.K.topRows(m) = theta.leftCols(m);
  model.K.block(m, 0, m, m) = Eigen::MatrixXd::Identity(m, m);
  model.R = R;
  return model;
}

}  // namespace

std::vector<int> FrameModesFromSegments(int frames, const std::vector<int>& switches,
                                        const std::vector<int>& segment_modes) {
  std::vector<int> modes(frames, -1);
  const int count = static_cast<int>(segment_modes.size());
  for (int s = 0; s < count; ++s) {
    const int begin = s == 0 ? 0 : switches[s - 1];
    const int end = s + 1 < count ? switches[s] : frames;
    for (int t = std::max(0, begin); t < std::min(end, frames); ++t) modes[t] = segment_modes[s];
  }
  return modes;
}

bool SwitchingAutoregressiveOptions::IsValid(std::string* error) const {
  if (order < 1) {
    if (error) *error = "order must be >= 1, got " + std::to_string(order);
    return false;
  }
  if (!(tie_weight >= 0.0)) {
    if (error) *error = "tie_weight must be >= 0 (infinity allowed)";
    return false;
  }
  return true;
}

std::string SwitchingAutoregressiveSummary::BriefReport() const {
  std::ostringstream out;
  out << "shared VAR one-step RMS " << shared_residual_rms << "; modes:";
  for (size_t l = 0; l < equations.size(); ++l) {
    out << " [" << l << ": " << equations[l] << " frames, RMS " << residual_rms[l] << "]";
  }
  return out.str();
}

Status FitSwitchingAutoregressive(const std::vector<SwitchedSeries>& series, int num_modes,
                                  const SwitchingAutoregressiveOptions& options,
                                  SwitchingSystem* system,
                                  SwitchingAutoregressiveSummary* summary) {
  CHECK(system != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("SwitchingAutoregressiveOptions: " + error);
  if (num_modes < 1) return Status::Error("switching VAR needs at least one mode");
  if (series.empty()) return Status::Error("switching VAR: no series");
  const int m = static_cast<int>(series[0].y.rows());
  const int p = options.order;
  for (size_t k = 0; k < series.size(); ++k) {
    const SwitchedSeries& s = series[k];
    if (s.y.rows() != m) return Status::Error("switching VAR: series " + std::to_string(k) + " has " + std::to_string(s.y.rows()) + " channels, expected " + std::to_string(m));
    if (static_cast<Eigen::Index>(s.frame_modes.size()) != s.y.cols()) {
      return Status::Error("switching VAR: series " + std::to_string(k) + " needs one mode per frame");
    }
    if (!s.y.allFinite()) return Status::Error("switching VAR: series " + std::to_string(k) + " has a non-finite sample");
    for (int mode : s.frame_modes) {
      if (mode < -1 || mode >= num_modes) return Status::Error("switching VAR: frame mode " + std::to_string(mode) + " out of range");
    }
  }
  const int d = m * p + 1;
  const Equations shared_eq = Collect(series, p, -1);
  if (shared_eq.Zt.rows() < d) {
    return Status::Error("switching VAR: " + std::to_string(shared_eq.Zt.rows()) + " frames for " + std::to_string(d) + " unknowns per channel");
  }
  Eigen::MatrixXd shared;
  SLDS_RETURN_IF_ERROR(SolveTied(shared_eq, Eigen::MatrixXd(), 0.0, &shared).WithContext("shared VAR"));

  SwitchingSystem result;
  result.modes.resize(num_modes);
  SwitchingAutoregressiveSummary info;
  info.shared_residual_rms = std::sqrt((shared_eq.Yt - shared_eq.Zt * shared).squaredNorm() / shared_eq.Yt.size());
  std::vector<Eigen::MatrixXd> thetas(num_modes);
  for (int l = 0; l < num_modes; ++l) {
    const Equations eq = Collect(series, p, l);
    // Free modes need d equations; tied ones are determined by the prior as well.
    if (eq.Zt.rows() < (options.tie_weight > 0.0 ? 1 : d)) {
      return Status::Error("switching VAR: mode " + std::to_string(l) + " has " + std::to_string(eq.Zt.rows()) + " frames, needs " + std::to_string(d));
    }
    SLDS_RETURN_IF_ERROR(SolveTied(eq, shared, options.tie_weight, &thetas[l]).WithContext("mode " + std::to_string(l)));
    const Eigen::MatrixXd residual = eq.Yt - eq.Zt * thetas[l];
    Eigen::MatrixXd R = residual.transpose() * residual / static_cast<double>(eq.Zt.rows());
    R = 0.5 * (R + R.transpose());
    result.modes[l].model = ModeModel(thetas[l], m, p, R);
    info.equations.push_back(static_cast<int>(eq.Zt.rows()));
    info.residual_rms.push_back(std::sqrt(residual.squaredNorm() / residual.size()));
  }
  // Exact contact resets into the next mode (see the header).
  const int n = m * (p + 1);
  for (int l = 0; l < num_modes; ++l) {
    const Eigen::MatrixXd next = thetas[(l + 1) % num_modes].transpose();  // m x d
    SwitchingMode& mode = result.modes[l];
    mode.reset_matrix = Eigen::MatrixXd::Zero(n, n);
    mode.reset_matrix.block(0, m, m, m * p) = next.leftCols(m * p);
    mode.reset_matrix.block(m, m, m * p, m * p) = Eigen::MatrixXd::Identity(m * p, m * p);
    mode.reset_offset = Eigen::VectorXd::Zero(n);
    mode.reset_offset.head(m) = next.col(m * p);
  }
  // Banks, mean states, and segment lengths.
  std::vector<std::vector<double>> lengths(num_modes);
  std::vector<Eigen::VectorXd> state_sums(num_modes, Eigen::VectorXd::Zero(n));
  std::vector<double> state_counts(num_modes, 0.0);
  for (const SwitchedSeries& s : series) {
    const int T = static_cast<int>(s.y.cols());
    auto state_at = [&](int t, int mode) {
      Eigen::VectorXd lags(m * p);
      for (int lag = 1; lag <= p; ++lag) lags.segment((lag - 1) * m, m) = s.y.col(t - lag);
      Eigen::VectorXd x(n);
      x.head(m) = thetas[mode].transpose().leftCols(m * p) * lags + thetas[mode].transpose().col(m * p);
      x.tail(m * p) = lags;
      return x;
    };
    int begin = 0;
    for (int t = 1; t <= T; ++t) {
      if (t < T && s.frame_modes[t] == s.frame_modes[begin]) continue;
      const int mode = s.frame_modes[begin];
      if (mode >= 0) {
        if (begin > 0 && t < T) lengths[mode].push_back(t - begin);
        if (begin >= p) result.modes[mode].initial_states.push_back(state_at(begin, mode));
      }
      begin = t;
    }
    for (int t = p; t < T; ++t) {
      const int mode = s.frame_modes[t];
      if (mode < 0) continue;
      state_sums[mode] += state_at(t, mode);
      state_counts[mode] += 1.0;
    }
  }
  for (int l = 0; l < num_modes; ++l) {
    SetLengthStatistics(lengths[l], &result.modes[l]);
    info.mean_states.push_back(state_counts[l] > 0 ? Eigen::VectorXd(state_sums[l] / state_counts[l])
                                                   : Eigen::VectorXd::Zero(n));
  }
  if (!result.IsValid(&error)) return Status::Error("switching VAR: " + error);
  *system = std::move(result);
  if (summary != nullptr) *summary = std::move(info);
  return Status::Ok();
}

Eigen::VectorXd SwitchingAutoregressiveInitialState(const SwitchingSystem& system, int mode,
                                                    const Eigen::MatrixXd& y, int order) {
  CHECK_GE(mode, 0);
  CHECK_LT(mode, system.num_modes());
  CHECK_GE(y.cols(), 1);
  const AffineStateSpace& model = system.modes[mode].model;
  const Eigen::Index m = y.rows();
  CHECK_EQ(model.state_dim(), m * (order + 1));
  Eigen::VectorXd x = Eigen::VectorXd::Zero(model.state_dim());
  for (int lag = 1; lag <= order; ++lag) x.segment(lag * m, m) = y.col(0);
  x.head(m) = model.A.topRows(m) * x + model.b.head(m);
  return x;
}

}  // namespace slds
