#include "slds/detection/peaks.h"

#include <algorithm>
#include <cmath>

#include <glog/logging.h>

namespace slds {

bool PeakOptions::IsValid(std::string* error) const {
  if (window < 1 || window % 2 == 0) {
    *error = "window must be an odd number of frames >= 1, got " + std::to_string(window);
    return false;
  }
  if (!std::isfinite(threshold)) {
    *error = "threshold must be a finite number";
    return false;
  }
  return true;
}

std::vector<int> WindowMaxima(const Eigen::Ref<const Eigen::VectorXd>& x, int half_width) {
  CHECK_GE(half_width, 0);
  const int T = static_cast<int>(x.size());
  std::vector<int> peaks;
  for (int s = 0; s < T; ++s) {
    bool is_peak = true;
    for (int u = std::max(0, s - half_width); u <= std::min(T - 1, s + half_width); ++u) {
      // Earlier samples must be strictly lower, later ones not higher: a plateau
      // yields its first sample only.
      if ((u < s && x(u) >= x(s)) || (u > s && x(u) > x(s))) {
        is_peak = false;
        break;
      }
    }
    if (is_peak) peaks.push_back(s);
  }
  return peaks;
}

Status FindWindowPeaks(const Eigen::Ref<const Eigen::VectorXd>& signal,
                       const PeakOptions& options, std::vector<int>* peaks) {
  CHECK(peaks != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("peak options: " + error);
  peaks->clear();
  for (int s : WindowMaxima(signal, options.window / 2)) {
    if (signal(s) > options.threshold) peaks->push_back(s);
  }
  return Status::Ok();
}

double RobustThreshold(const Eigen::Ref<const Eigen::VectorXd>& signal, double k,
                       double relative_floor) {
  std::vector<double> values;
  for (Eigen::Index s = 0; s < signal.size(); ++s) {
    if (signal(s) != 0.0) values.push_back(signal(s));
  }
  if (values.empty()) {
    values.assign(signal.data(), signal.data() + signal.size());
  }
  if (values.empty()) return 0.0;
  const double median = Median(values);
  std::vector<double> deviations(values.size());
  for (size_t s = 0; s < values.size(); ++s) deviations[s] = std::abs(values[s] - median);
  const double mad = Median(deviations);
  const double maximum = *std::max_element(values.begin(), values.end());
  return std::max(median + k * mad, relative_floor * maximum);
}

Eigen::VectorXd MovingAverage(const Eigen::Ref<const Eigen::VectorXd>& x, int width) {
  CHECK_GE(width, 1);
  const int T = static_cast<int>(x.size());
  const int half = width / 2;
  Eigen::VectorXd prefix(T + 1);
  prefix(0) = 0.0;
  for (int t = 0; t < T; ++t) prefix(t + 1) = prefix(t) + x(t);
  Eigen::VectorXd y(T);
  for (int t = 0; t < T; ++t) {
    const int a = std::max(0, t - half);
    const int b = std::min(T, t + half + 1);
    y(t) = (prefix(b) - prefix(a)) / (b - a);
  }
  return y;
}

double WeightedMedian(std::vector<std::pair<double, double>> values) {
  CHECK(!values.empty());
  std::sort(values.begin(), values.end());
  double total = 0.0;
  for (const auto& v : values) total += v.second;
  double running = 0.0;
  for (size_t k = 0; k < values.size(); ++k) {
    running += values[k].second;
    if (running >= 0.5 * total - 1e-12) {
      // Exactly half: average with the next value (an even split).
      if (std::abs(running - 0.5 * total) < 1e-12 && k + 1 < values.size()) {
        return 0.5 * (values[k].first + values[k + 1].first);
      }
      return values[k].first;
    }
  }
  return values.back().first;
}

}  // namespace slds
