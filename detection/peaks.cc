#include "slds/detection/peaks.h"

#include <algorithm>
#include <cmath>

#include <glog/logging.h>

#include "slds/base/option_checks.h"

namespace slds {

bool PeakOptions::IsValid(std::string* error) const {
  if (window < 1 || window % 2 == 0) {
    return InvalidOption(
        error, "window must be an odd number of frames >= 1, got " + std::to_string(window));
  }
  if (!std::isfinite(threshold)) return InvalidOption(error, "threshold must be a finite number");
  return true;
}

std::vector<int> WindowMaxima(const Eigen::Ref<const Eigen::VectorXd>& x, int half_width) {
  CHECK_GE(half_width, 0);
  const int T = static_cast<int>(x.size());
  std::vector<int> peaks;
  for (int s = 0; s < T; ++s) {
    // Most samples fail against a neighbour: test those first (the same condition).
    if (half_width > 0 && ((s > 0 && x(s - 1) >= x(s)) || (s + 1 < T && x(s + 1) > x(s)))) {
      continue;
    }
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

double SelectMedian(std::vector<double>* values) {
  CHECK(values != nullptr);
  std::vector<double>& v = *values;
  const size_t n = v.size();
  constexpr size_t kSample = 4096;
  if (n < 8 * kSample) return Median(v);
  // The ranks wanted: middle, and middle - 1 when n is even.
  const size_t middle = n / 2;
  const size_t lowest_rank = n % 2 == 0 ? middle - 1 : middle;
  std::vector<double> sample(kSample);
  for (size_t k = 0; k < kSample; ++k) sample[k] = v[k * (n / kSample)];
  std::sort(sample.begin(), sample.end());
  // +-128 sample ranks around the middle: about 6 % of the values, far more than the
  // sampling error (about 32 sample ranks) of an evenly spaced sample.
  const double low = sample[kSample / 2 - 128];
  const double high = sample[kSample / 2 + 128];
  // Without branches (about half the values fall on either side, unpredictably): every
  // value is written at the end of `inside`, which advances only past those in the
  // bracket. More than n / 8 inside is an unlucky bracket.
  std::vector<double> inside(n / 8 + 1);
  const size_t capacity = n / 8;
  size_t below = 0, count = 0;
  for (size_t k = 0; k < n && count < capacity; ++k) {
    const double x = v[k];
    below += x < low;
    inside[count] = x;
    count += (x >= low) & (x <= high);
  }
  inside.resize(count);
  // Both wanted ranks must fall inside the bracket.
  if (count >= capacity || below > lowest_rank || below + count <= middle) return Median(v);
  const size_t at = middle - below;
  std::nth_element(inside.begin(), inside.begin() + at, inside.end());
  double median = inside[at];
  if (n % 2 == 0) {
    // Rank middle - 1: the largest of the bracket's values before `at` (at >= 1 by the
    // check above).
    median = 0.5 * (median + *std::max_element(inside.begin(), inside.begin() + at));
  }
  return median;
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
  const double maximum = *std::max_element(values.begin(), values.end());
  const double median = SelectMedian(&values);
  for (double& v : values) v = std::abs(v - median);  // the deviations, in place
  const double mad = SelectMedian(&values);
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
