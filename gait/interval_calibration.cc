#include "slds/gait/interval_calibration.h"

#include <algorithm>
#include <cmath>

#include <glog/logging.h>

namespace slds {

const std::vector<double>& IntervalLevels() {
  static const std::vector<double> levels = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6,
                                             0.7, 0.8, 0.9, 0.95, 0.99};
  return levels;
}

// Standard normal quantiles of (1 + level) / 2, tabulated to 10 digits.
const std::vector<double>& GaussianHalfWidths() {
  static const std::vector<double> z = {0.1256613469, 0.2533471031, 0.3853204664,
                                        0.5244005127, 0.6744897502, 0.8416212336,
                                        1.0364333895, 1.2815515655, 1.6448536270,
                                        1.9599639845, 2.5758293035};
  return z;
}

std::vector<double> IntervalCalibration::HalfWidths(int horizon) const {
  if (empty()) return GaussianHalfWidths();
  const size_t H = horizons.size();
  if (horizon <= horizons.front()) return half_widths.front();
  if (horizon >= horizons.back()) return half_widths.back();
  size_t j = 0;
  while (j + 1 < H && horizons[j + 1] < horizon) ++j;
  const double w = static_cast<double>(horizon - horizons[j]) / (horizons[j + 1] - horizons[j]);
  std::vector<double> q(half_widths[j].size());
  for (size_t l = 0; l < q.size(); ++l) q[l] = (1.0 - w) * half_widths[j][l] + w * half_widths[j + 1][l];
  return q;
}

bool IntervalCalibration::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = "interval_calibration: " + message;
    return false;
  };
  if (half_widths.size() != horizons.size() || terms.size() != horizons.size()) {
    return fail("needs one half_widths row and one terms count per horizon");
  }
  for (size_t h = 0; h < horizons.size(); ++h) {
    if (horizons[h] < 1 || (h > 0 && horizons[h] <= horizons[h - 1])) {
      return fail("horizons must be >= 1 and ascending");
    }
    if (half_widths[h].size() != IntervalLevels().size()) return fail("needs one half-width per level");
    for (size_t l = 0; l < half_widths[h].size(); ++l) {
      const double q = half_widths[h][l];
      if (!std::isfinite(q) || q < 0.0 || q > 1e6 || (l > 0 && q < half_widths[h][l - 1])) {
        return fail("half-widths must be finite, in [0, 1e6] and ascending in the level");
      }
    }
    if (!std::isfinite(terms[h]) || terms[h] < 0.0) return fail("terms must be finite and >= 0");
  }
  return true;
}

nlohmann::json IntervalCalibration::ToJson() const {
  return {{"version", kVersion}, {"predictor", predictor}, {"folds", folds},
          {"fold_count", fold_count}, {"horizons", horizons}, {"levels", IntervalLevels()},
          {"half_widths", half_widths}, {"terms", terms}};
}

Status IntervalCalibration::FromJson(const nlohmann::json& json, const std::string& what,
                                     IntervalCalibration* calibration) {
  CHECK(calibration != nullptr);
  IntervalCalibration result;
  try {
    if (!json.is_object()) return Status::Error(what + ": expected an object");
    const int version = json.at("version").get<int>();
    if (version != kVersion) {
      return Status::Error(what + ": version " + std::to_string(version) + " is not supported (1)");
    }
    result.predictor = json.at("predictor").get<std::string>();
    result.folds = json.value("folds", std::string());
    result.fold_count = json.value("fold_count", 0);
    result.horizons = json.at("horizons").get<std::vector<int>>();
    result.half_widths = json.at("half_widths").get<std::vector<std::vector<double>>>();
    result.terms = json.at("terms").get<std::vector<double>>();
    const std::vector<double> levels = json.at("levels").get<std::vector<double>>();
    if (levels.size() != IntervalLevels().size()) return Status::Error(what + ": levels differ from 0.1 .. 0.99");
    for (size_t l = 0; l < levels.size(); ++l) {
      if (std::abs(levels[l] - IntervalLevels()[l]) > 1e-9) return Status::Error(what + ": levels differ from 0.1 .. 0.99");
    }
  } catch (const nlohmann::json::exception& e) {
    return Status::Error(what + ": " + e.what());
  }
  std::string error;
  if (!result.IsValid(&error)) return Status::Error(what + ": " + error);
  *calibration = std::move(result);
  return Status::Ok();
}

Status FitIntervalCalibration(const std::vector<int>& horizons, std::vector<std::vector<double>> abs_z,
                              IntervalCalibration* calibration) {
  CHECK(calibration != nullptr);
  if (horizons.empty() || abs_z.size() != horizons.size()) {
    return Status::Error("interval calibration: need one sample list per horizon");
  }
  IntervalCalibration result;
  result.horizons = horizons;
  for (size_t h = 0; h < horizons.size(); ++h) {
    std::vector<double>& z = abs_z[h];
    z.erase(std::remove_if(z.begin(), z.end(), [](double v) { return !std::isfinite(v); }), z.end());
    if (z.empty()) {
      return Status::Error("interval calibration: no held-out term at horizon " + std::to_string(horizons[h]));
    }
    std::vector<double> q;
    for (double p : IntervalLevels()) {
      // The ceil(p n)-th smallest (1-based).
      const size_t rank = std::min(z.size(), static_cast<size_t>(std::ceil(p * z.size() - 1e-9)));
      auto nth = z.begin() + (rank == 0 ? 0 : rank - 1);
      std::nth_element(z.begin(), nth, z.end());
      q.push_back(std::abs(*nth));
    }
    for (size_t l = 1; l < q.size(); ++l) q[l] = std::max(q[l], q[l - 1]);
    result.half_widths.push_back(q);
    result.terms.push_back(static_cast<double>(z.size()));
  }
  std::string error;
  if (!result.IsValid(&error)) return Status::Error(error);
  *calibration = std::move(result);
  return Status::Ok();
}

}  // namespace slds
