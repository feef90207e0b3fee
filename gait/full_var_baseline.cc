#include "slds/gait/full_var_baseline.h"

#include <cmath>

#include <glog/logging.h>

#include "slds/estimation/autoregressive.h"
#include "slds/models/switching_predictor.h"

namespace slds {

bool FullVarOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (order < 1) return fail("full VAR order must be >= 1, got " + std::to_string(order));
  if (!(relative_ridge > 0.0) || !std::isfinite(relative_ridge)) {
    return fail("full VAR relative_ridge must be finite and > 0");
  }
  return true;
}

Status FitFullVar(const std::vector<Eigen::MatrixXd>& angles, const FullVarOptions& options,
                  AffineStateSpace* model, FullVarSummary* summary) {
  CHECK(model != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (angles.empty()) return Status::Error("full VAR: no clips");
  const int m = static_cast<int>(angles[0].rows());
  const int p = options.order;
  // Mean diagonal of Z Z' over the lag columns: each lagged frame a[t - lag] enters one
  // row of Z' for every lag, so the trace is sum over lags and equations of |a[t - lag]|^2.
  double trace = 0.0;
  for (size_t c = 0; c < angles.size(); ++c) {
    if (angles[c].rows() != m) {
      return Status::Error("full VAR: clip " + std::to_string(c) + " has " + std::to_string(angles[c].rows()) +
                           " channels, expected " + std::to_string(m));
    }
    if (!angles[c].allFinite()) return Status::Error("full VAR: clip " + std::to_string(c) + " has a non-finite angle");
    for (int t = p; t < angles[c].cols(); ++t) {
      for (int lag = 1; lag <= p; ++lag) trace += angles[c].col(t - lag).squaredNorm();
    }
  }
  AutoregressiveOptions ar;
  ar.order = p;
  ar.fit_constant = true;
  ar.ridge = options.relative_ridge * std::max(trace / (m * p), 1e-300);
  AutoregressiveSummary fitted;
  SLDS_RETURN_IF_ERROR(FitAutoregressive(angles, ar, model, &fitted).WithContext("full VAR"));
  if (summary != nullptr) {
    summary->equations = fitted.equations;
    summary->ridge = ar.ridge;
    summary->residual_rms = fitted.residual_rms;
    summary->spectral_radius = fitted.spectral_radius;
  }
  return Status::Ok();
}

Status PredictAheadFullVar(const AffineStateSpace& model, int order, const Eigen::MatrixXd& angles,
                           const std::vector<int>& horizons, std::vector<Eigen::MatrixXd>* predictions) {
  CHECK(predictions != nullptr);
  if (order < 1 || model.state_dim() != order * model.output_dim()) {
    return Status::Error("full VAR: a model of state dimension " + std::to_string(model.state_dim()) +
                         " is not a VAR(" + std::to_string(order) + ") of " +
                         std::to_string(model.output_dim()) + " channels");
  }
  if (angles.rows() != model.output_dim()) {
    return Status::Error("full VAR: data have " + std::to_string(angles.rows()) + " channels, the model " +
                         std::to_string(model.output_dim()));
  }
  if (!angles.allFinite()) return Status::Error("full VAR: data have a non-finite angle");
  for (int k : horizons) {
    if (k < 1) return Status::Error("horizons must be >= 1, got " + std::to_string(k));
  }
  *predictions = PredictAheadLinear(model, angles, AutoregressiveInitialState(model, angles, order), horizons);
  return Status::Ok();
}

}  // namespace slds
