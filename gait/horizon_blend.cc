#include "slds/gait/horizon_blend.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glog/logging.h>

namespace slds {

double HorizonBlend::WeightAt(int k) const {
  if (horizons.empty()) return 1.0;
  if (k <= horizons.front()) return weights.front();
  if (k >= horizons.back()) return weights.back();
  const size_t j = std::upper_bound(horizons.begin(), horizons.end(), k) - horizons.begin();
  const double s = static_cast<double>(k - horizons[j - 1]) / (horizons[j] - horizons[j - 1]);
  return (1.0 - s) * weights[j - 1] + s * weights[j];
}

Eigen::MatrixXd HorizonBlend::Combine(int k, const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) const {
  CHECK_EQ(a.rows(), b.rows());
  CHECK_EQ(a.cols(), b.cols());
  const double w = WeightAt(k);
  Eigen::MatrixXd out = a;
  for (Eigen::Index t = 0; t < a.cols(); ++t) {
    if (std::isnan(a(0, t)) || std::isnan(b(0, t))) continue;
    out.col(t) = w * a.col(t) + (1.0 - w) * b.col(t);
  }
  return out;
}

nlohmann::json HorizonBlend::ToJson() const {
  return {{"horizons", horizons}, {"weights", weights}};
}

Status HorizonBlend::FromJson(const nlohmann::json& json, const std::string& context, HorizonBlend* blend) {
  CHECK(blend != nullptr);
  auto fail = [&](const std::string& message) { return Status::Error(context + ": " + message); };
  if (!json.is_object() || !json.contains("horizons") || !json.contains("weights") ||
      !json["horizons"].is_array() || !json["weights"].is_array()) {
    return fail("expected {\"horizons\": [...], \"weights\": [...]}");
  }
  HorizonBlend result;
  for (const nlohmann::json& k : json["horizons"]) {
    if (!k.is_number_integer() || k.get<int>() < 1) return fail("horizons must be integers >= 1");
    if (!result.horizons.empty() && k.get<int>() <= result.horizons.back()) return fail("horizons must increase");
    result.horizons.push_back(k.get<int>());
  }
  for (const nlohmann::json& w : json["weights"]) {
    if (!w.is_number() || !(w.get<double>() >= 0.0 && w.get<double>() <= 1.0)) {
      return fail("weights must be numbers in [0, 1]");
    }
    result.weights.push_back(w.get<double>());
  }
  if (result.weights.size() != result.horizons.size()) return fail("one weight per horizon");
  *blend = std::move(result);
  return Status::Ok();
}

void HorizonBlendFit::Add(int horizon, const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                          const Eigen::MatrixXd& truth, int first_frame) {
  CHECK_GE(horizon, 1);
  CHECK_EQ(a.rows(), truth.rows());
  CHECK_EQ(b.rows(), truth.rows());
  CHECK_EQ(a.cols(), truth.cols());
  CHECK_EQ(b.cols(), truth.cols());
  Sums& sums = sums_[horizon];
  for (Eigen::Index t = std::max(0, first_frame); t + horizon < truth.cols(); ++t) {
    if (std::isnan(a(0, t)) || std::isnan(b(0, t))) continue;
    const Eigen::VectorXd d = a.col(t) - b.col(t);
    const Eigen::VectorXd e = truth.col(t + horizon) - b.col(t);
    sums.cross += e.dot(d);
    sums.gap += d.squaredNorm();
    sums.b_sse += e.squaredNorm();
    sums.a_sse += (truth.col(t + horizon) - a.col(t)).squaredNorm();
  }
}

Status HorizonBlendFit::Fit(HorizonBlend* blend) const {
  CHECK(blend != nullptr);
  if (sums_.empty()) return Status::Error("horizon blend: no held-out predictions to fit");
  HorizonBlend result;
  for (const auto& [k, sums] : sums_) {
    result.horizons.push_back(k);
    result.weights.push_back(sums.gap > 0.0 ? std::clamp(sums.cross / sums.gap, 0.0, 1.0) : 1.0);
  }
  *blend = std::move(result);
  return Status::Ok();
}

void HorizonBlendFit::Scores(int horizon, double* a_sse, double* b_sse, double* blend_sse) const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto it = sums_.find(horizon);
  if (it == sums_.end()) {
    *a_sse = *b_sse = *blend_sse = nan;
    return;
  }
  const Sums& s = it->second;
  const double w = s.gap > 0.0 ? std::clamp(s.cross / s.gap, 0.0, 1.0) : 1.0;
  *a_sse = s.a_sse;
  *b_sse = s.b_sse;
  // |e - w d|^2 = |e|^2 - 2 w <e, d> + w^2 |d|^2.
  *blend_sse = s.b_sse - 2.0 * w * s.cross + w * w * s.gap;
}

}  // namespace slds
