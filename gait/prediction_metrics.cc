#include "slds/gait/prediction_metrics.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>

#include <glog/logging.h>

namespace slds {
namespace {

constexpr int kMinimumPeriodWindow = 30;

std::vector<Eigen::MatrixXd> NanPredictions(const Eigen::MatrixXd& y, size_t count) {
  return std::vector<Eigen::MatrixXd>(
      count, Eigen::MatrixXd::Constant(y.rows(), y.cols(),
                                       std::numeric_limits<double>::quiet_NaN()));
}

// The lag in [min_period, max_period] whose copy best matches the recent past.
int EstimatePeriod(const Eigen::MatrixXd& features, int t, int min_period, int max_period) {
  int best_period = -1;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int period = min_period; period <= max_period; ++period) {
    const int window = std::max(period, kMinimumPeriodWindow);
    const int begin = t - window + 1;
    if (begin - period < 0) break;
    const double cost =
        (features.middleCols(begin, window) - features.middleCols(begin - period, window))
            .squaredNorm() /
        window;
    if (cost < best_cost) {
      best_cost = cost;
      best_period = period;
    }
  }
  return best_period;
}

}  // namespace

std::vector<Eigen::MatrixXd> ZeroVelocityPredictions(const Eigen::MatrixXd& y,
                                                     const std::vector<int>& horizons) {
  std::vector<Eigen::MatrixXd> predictions = NanPredictions(y, horizons.size());
  const int T = static_cast<int>(y.cols());
  for (size_t h = 0; h < horizons.size(); ++h) {
    for (int t = 0; t + horizons[h] < T; ++t) predictions[h].col(t) = y.col(t);
  }
  return predictions;
}

std::vector<Eigen::MatrixXd> PreviousStridePredictions(const Eigen::MatrixXd& y,
                                                       const Eigen::MatrixXd& period_features,
                                                       const std::vector<int>& horizons,
                                                       int min_period, int max_period) {
  CHECK_EQ(y.cols(), period_features.cols());
  CHECK_GE(min_period, 1);
  CHECK_GE(max_period, min_period);
  std::vector<Eigen::MatrixXd> predictions = NanPredictions(y, horizons.size());
  const int T = static_cast<int>(y.cols());
  for (int t = 0; t + 1 < T; ++t) {
    const int period = EstimatePeriod(period_features, t, min_period, max_period);
    for (size_t h = 0; h < horizons.size(); ++h) {
      const int target = t + horizons[h];
      if (target >= T) continue;
      int source = t;
      if (period > 0) {
        const int copies = (horizons[h] + period - 1) / period;  // ceil(k / P)
        source = target - copies * period;
      }
      predictions[h].col(t) = y.col(source);
    }
  }
  return predictions;
}

std::vector<bool> NearSwitchMask(int frames, const std::vector<int>& switches, int radius) {
  std::vector<bool> mask(frames, false);
  for (int s : switches) {
    for (int t = std::max(0, s - radius); t <= std::min(frames - 1, s + radius); ++t) {
      mask[t] = true;
    }
  }
  return mask;
}

void PredictionErrors::Add(const std::string& predictor, int horizon,
                           const Eigen::MatrixXd& prediction, const Eigen::MatrixXd& truth,
                           int first_frame, const std::vector<bool>& near) {
  CHECK_EQ(prediction.rows(), truth.rows());
  CHECK_EQ(prediction.cols(), truth.cols());
  Sums& sums = sums_[{predictor, horizon}];
  const int T = static_cast<int>(truth.cols());
  for (int t = std::max(0, first_frame); t + horizon < T; ++t) {
    if (std::isnan(prediction(0, t))) continue;
    const double squared = (prediction.col(t) - truth.col(t + horizon)).squaredNorm();
    sums.squared_error += squared;
    sums.count += truth.rows();
    if (!near.empty() && near[t + horizon]) {
      sums.near_squared_error += squared;
      sums.near_count += truth.rows();
    }
  }
}

double PredictionErrors::Rms(const std::string& predictor, int horizon,
                             bool near_switches) const {
  const auto it = sums_.find({predictor, horizon});
  if (it == sums_.end()) return std::numeric_limits<double>::quiet_NaN();
  const Sums& sums = it->second;
  const double count = near_switches ? sums.near_count : sums.count;
  if (count == 0) return std::numeric_limits<double>::quiet_NaN();
  return std::sqrt((near_switches ? sums.near_squared_error : sums.squared_error) / count);
}

void PredictionErrors::Merge(const PredictionErrors& other) {
  for (const auto& [key, sums] : other.sums_) {
    Sums& mine = sums_[key];
    mine.squared_error += sums.squared_error;
    mine.count += sums.count;
    mine.near_squared_error += sums.near_squared_error;
    mine.near_count += sums.near_count;
  }
}

PredictionErrors PredictionErrors::Renamed(
    const std::function<std::string(const std::string&)>& rename) const {
  PredictionErrors renamed;
  for (const auto& [key, sums] : sums_) {
    Sums& target = renamed.sums_[{rename(key.first), key.second}];
    target.squared_error += sums.squared_error;
    target.count += sums.count;
    target.near_squared_error += sums.near_squared_error;
    target.near_count += sums.near_count;
  }
  return renamed;
}

const PredictionErrors::Sums* PredictionErrors::Find(const std::string& predictor,
                                                     int horizon) const {
  const auto it = sums_.find({predictor, horizon});
  return it == sums_.end() ? nullptr : &it->second;
}

nlohmann::json PredictionErrors::ToJson() const {
  nlohmann::json entries = nlohmann::json::array();
  for (const auto& [key, sums] : sums_) {
    entries.push_back({{"predictor", key.first},
                       {"frames", key.second},
                       {"squared_error", sums.squared_error},
                       {"count", sums.count},
                       {"near_squared_error", sums.near_squared_error},
                       {"near_count", sums.near_count}});
  }
  return entries;
}

Status PredictionErrors::FromJson(const nlohmann::json& json, PredictionErrors* errors) {
  CHECK(errors != nullptr);
  if (!json.is_array()) return Status::Error("prediction errors: expected an array");
  PredictionErrors result;
  for (const nlohmann::json& entry : json) {
    for (const char* key : {"predictor", "frames", "squared_error", "count",
                            "near_squared_error", "near_count"}) {
      if (!entry.contains(key)) {
        return Status::Error(std::string("prediction errors: entry without '") + key + "'");
      }
    }
    if (!entry["predictor"].is_string() || !entry["frames"].is_number_integer() ||
        entry["frames"].get<int64_t>() < 0 || entry["frames"].get<int64_t>() > 10000000) {
      return Status::Error("prediction errors: bad predictor or frames field");
    }
    Sums& sums = result.sums_[{entry["predictor"].get<std::string>(), entry["frames"].get<int>()}];
    for (const char* key : {"squared_error", "count", "near_squared_error", "near_count"}) {
      if (!entry[key].is_number()) {
        return Status::Error(std::string("prediction errors: '") + key + "' is not a number");
      }
    }
    // Sums of squares and counts are finite and non-negative, counts whole numbers, and
    // the near-switch part of a count no larger than the count.
    for (const char* key : {"squared_error", "count", "near_squared_error", "near_count"}) {
      const double value = entry[key].get<double>();
      const bool is_count = std::strstr(key, "count") != nullptr;
      if (!std::isfinite(value) || value < 0.0 || value > 1e300 ||
          (is_count && value != std::floor(value))) {
        return Status::Error(std::string("prediction errors: '") + key + "' of " +
                             entry["predictor"].get<std::string>() + " k=" +
                             std::to_string(entry["frames"].get<int64_t>()) +
                             " must be a finite number >= 0" +
                             (is_count ? " (a whole count)" : ""));
      }
    }
    if (entry["near_count"].get<double>() > entry["count"].get<double>() ||
        (entry["count"].get<double>() == 0.0 && entry["squared_error"].get<double>() > 0.0)) {
      return Status::Error("prediction errors: inconsistent counts of " +
                           entry["predictor"].get<std::string>() + " k=" +
                           std::to_string(entry["frames"].get<int64_t>()));
    }
    sums.squared_error += entry["squared_error"].get<double>();
    sums.count += entry["count"].get<double>();
    sums.near_squared_error += entry["near_squared_error"].get<double>();
    sums.near_count += entry["near_count"].get<double>();
  }
  *errors = std::move(result);
  return Status::Ok();
}

std::vector<std::string> PredictionErrors::Predictors() const {
  std::set<std::string> names;
  for (const auto& entry : sums_) names.insert(entry.first.first);
  return std::vector<std::string>(names.begin(), names.end());
}

std::vector<int> PredictionErrors::Horizons() const {
  std::set<int> horizons;
  for (const auto& entry : sums_) horizons.insert(entry.first.second);
  return std::vector<int>(horizons.begin(), horizons.end());
}

nlohmann::json HorizonTable(const PredictionErrors& errors, bool near_switches) {
  nlohmann::json table = nlohmann::json::array();
  for (int k : errors.Horizons()) {
    nlohmann::json row = {{"frames", k}};
    for (const std::string& predictor : errors.Predictors()) {
      const double rms = errors.Rms(predictor, k, near_switches);
      if (!std::isnan(rms)) row[predictor] = rms;
    }
    table.push_back(std::move(row));
  }
  return table;
}

}  // namespace slds
