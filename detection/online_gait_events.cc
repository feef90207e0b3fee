#include "slds/detection/online_gait_events.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glog/logging.h>

#include "slds/base/option_checks.h"
#include "slds/detection/peaks.h"

namespace slds {
namespace {

// Smoothed channels in the ring: h_L, h_R, k_L, k_R, s_L, s_R.
constexpr int kHip = 0;
constexpr int kKnee = 2;
constexpr int kShank = 4;
// Detectors: hip min L/R, shank min L/R, hip max L/R.
constexpr int kHipMin = 0;
constexpr int kShankMin = 2;
constexpr int kHipMax = 4;

double MedianOf(const std::deque<double>& values) {
  return Median(std::vector<double>(values.begin(), values.end()));
}

}  // namespace

bool OnlineGaitOptions::IsValid(std::string* error) const {
  if (latency < 1) {
    return InvalidOption(error, "latency must be >= 1 frame, got " + std::to_string(latency));
  }
  if (!(sample_rate_hz > 0.0)) return InvalidOption(error, "sample rate must be positive");
  if (!(initial_stride_seconds >= gait.min_stride_seconds &&
        initial_stride_seconds <= gait.max_stride_seconds)) {
    return InvalidOption(error, "initial_stride_seconds must lie in the stride search range");
  }
  if (stride_history < 1 || feature_window < 1) {
    return InvalidOption(error, "stride_history and feature_window must be >= 1");
  }
  return gait.IsValid(error);
}

int OnlineGaitDetector::WarmUpFrames(const OnlineGaitOptions& options) {
  const int min_lag =
      std::max(2, static_cast<int>(options.gait.min_stride_seconds * options.sample_rate_hz));
  return static_cast<int>(1.5 * min_lag) +
         options.gait.AtRate(options.sample_rate_hz).smoothing_width;
}

Status OnlineGaitDetector::Reset(const OnlineGaitOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("online gait events: " + error);
  *this = OnlineGaitDetector();
  options_ = options;
  // Frame counts of the gait options are at their calibration rate: convert them.
  options_.gait = options.gait.AtRate(options.sample_rate_hz);
  half_ = options_.gait.smoothing_width / 2;
  const int needed = static_cast<int>(options.gait.max_stride_seconds * options.sample_rate_hz) +
                     options.latency + options_.gait.smoothing_width + 8;
  capacity_ = 64;
  while (capacity_ < needed) capacity_ *= 2;
  raw_.assign(capacity_, Eigen::Vector4d::Zero());
  smooth_.assign(capacity_, {});
  for (int d = 0; d < 6; ++d) extrema_[d].sign = d < kHipMax ? -1.0 : 1.0;
  last_extremum_.fill(-1);
  last_shank_min_.fill(-1000000);
  last_hip_max_.fill(-1000000);
  last_strike_side_.fill(-1000000);
  stride_ = options.initial_stride_seconds * options.sample_rate_hz;
  ready_ = true;
  Decide(0);
  return Status::Ok();
}

int OnlineGaitDetector::BackWindow() const {
  return std::max(1, static_cast<int>(
                         std::lround(0.5 * options_.gait.min_extremum_spacing * stride_)));
}

double OnlineGaitDetector::CueLag(int cue) const {
  const CueCalibration& c = options_.gait.calibration[static_cast<int>(gait_)][cue];
  return options_.gait.lag_unit == LagUnit::kFrames ? c.lag : c.lag * 0.5 * stride_;
}

double OnlineGaitDetector::CueWeight(int cue) const {
  const CueCalibration& c = options_.gait.calibration[static_cast<int>(gait_)][cue];
  const double spread =
      options_.gait.lag_unit == LagUnit::kFrames ? c.spread : c.spread * 0.5 * stride_;
  return 1.0 / std::max(1e-6, spread * spread);
}

int OnlineGaitDetector::UsedHeelStrikeCues() const {
  int used = 0;
  for (int cue = 0; cue < kNumGaitCues; ++cue) {
    if (cue != kCueToeOffHip && options_.gait.calibration[static_cast<int>(gait_)][cue].use) {
      ++used;
    }
  }
  return used;
}

// The forward window of a detector: confirmed at f + F + h, its event at f + lag is due
// at f + lag + L, so F = L - h + the smallest lag of the cues it feeds in either gait.
int OnlineGaitDetector::ForwardWindow(int detector) const {
  std::vector<int> cues;
  if (detector < kShankMin) cues = {kCueHipFlexion};
  else if (detector < kHipMax) cues = {kCueShankForward};
  else cues = {kCueToeOffHip, kCueContralateralHip};
  double min_lag = std::numeric_limits<double>::infinity();
  for (int gait = 0; gait < 2; ++gait) {
    for (int cue : cues) {
      const CueCalibration& c = options_.gait.calibration[gait][cue];
      if (!c.use && cue != kCueToeOffHip) continue;
      const double lag =
          options_.gait.lag_unit == LagUnit::kFrames ? c.lag : c.lag * 0.5 * stride_;
      min_lag = std::min(min_lag, lag);
    }
  }
  const int B = BackWindow();
  if (!std::isfinite(min_lag)) return B;
  const int F = options_.latency - half_ + static_cast<int>(std::floor(min_lag));
  return std::max(1, std::min(B, F));
}

bool OnlineGaitDetector::PushExtremum(Extremum* detector, int s, double value, int forward,
                                      int* confirmed) {
  const double v = detector->sign * value;
  auto& window = detector->window;
  // Strictly smaller values leave; equal ones stay, so the front is the first of a
  // plateau (as WindowMaxima).
  while (!window.empty() && window.back().second < v) window.pop_back();
  window.emplace_back(s, v);
  const int f = s - forward;
  const int edge = std::max(2, options_.gait.smoothing_width / 2 + 1);
  if (f < edge) return false;
  const int B = BackWindow();
  while (!window.empty() && window.front().first < f - B) window.pop_front();
  if (window.empty() || window.front().first != f || f <= detector->last) return false;
  detector->last = f;
  *confirmed = f;
  return true;
}

// Prominence (as offline): sign * (x(f) - x) over [f - B, s] reaches min_prominence of
// the range over the samples held (about a stride and more).
bool OnlineGaitDetector::Prominent(int which, double sign, int f, int s) const {
  const int B = BackWindow();
  const int oldest = std::max(0, s - capacity_ + 2 * half_ + 2 + options_.latency);
  double low = 1e300, high = -1e300, window_low = 1e300;
  for (int u = oldest; u <= s; ++u) {
    const double x = smooth_[u & (capacity_ - 1)][which];
    low = std::min(low, x);
    high = std::max(high, x);
    if (u >= f - B) window_low = std::min(window_low, sign * x);
  }
  const double x_f = sign * smooth_[f & (capacity_ - 1)][which];
  return x_f - window_low >= std::max(options_.gait.min_prominence * (high - low),
                                      options_.gait.min_swing_degrees);
}

double OnlineGaitDetector::Smoothed(int which, int side, int sample) const {
  return smooth_[sample & (capacity_ - 1)][which + side];
}

void OnlineGaitDetector::AddStrideInterval(int side, int kind, int sample) {
  const int k = 2 * kind + side;
  if (last_extremum_[k] >= 0) {
    const double d = sample - last_extremum_[k];
    const double rate = options_.sample_rate_hz;
    if (d >= options_.gait.min_stride_seconds * rate &&
        d <= options_.gait.max_stride_seconds * rate) {
      std::vector<int>& list = stride_intervals_[k];
      list.push_back(static_cast<int>(d));
      if (static_cast<int>(list.size()) > options_.stride_history) list.erase(list.begin());
      std::vector<double> all;
      for (const auto& l : stride_intervals_) all.insert(all.end(), l.begin(), l.end());
      stride_ = Median(all);
      AddObservation(kFeatureStepSeconds, 0.5 * stride_ / rate);
    }
  }
  last_extremum_[k] = sample;
}

void OnlineGaitDetector::AddObservation(int feature, double value) {
  std::deque<double>& list = observations_[feature];
  list.push_back(value);
  if (static_cast<int>(list.size()) > options_.feature_window) list.pop_front();
}

// One observation per heel strike (side, sample): a nearer pair replaces its value.
void OnlineGaitDetector::AddSupportPhase(int side, int sample, double value) {
  const long long key = 2LL * sample + side;
  for (auto& entry : support_) {
    if (entry.first == key) {
      entry.second = value;
      return;
    }
  }
  support_.emplace_back(key, value);
  if (static_cast<int>(support_.size()) > options_.feature_window) support_.pop_front();
}

void OnlineGaitDetector::Decide(int frame) {
  GaitFeatures features;
  features.values.fill(std::numeric_limits<double>::quiet_NaN());
  for (int f = 0; f < kNumGaitFeatures; ++f) {
    if (!observations_[f].empty()) features.values[f] = MedianOf(observations_[f]);
  }
  if (!support_.empty()) {
    std::vector<double> values;
    for (const auto& entry : support_) values.push_back(entry.second);
    features.values[kFeatureSupportPhase] = Median(values);
  }
  Gait gait = options_.gait.force_gait >= 0 ? static_cast<Gait>(options_.gait.force_gait)
                                            : DecideGait(features, options_.gait.decision, &margin_);
  if (decisions_.empty() || gait != gait_) decisions_.push_back({frame, gait, margin_});
  gait_ = gait;
}

void OnlineGaitDetector::OnCue(int side, int cue, int sample,
                               std::vector<OnlineGaitEvent>* reported) {
  const int now = frames_ - 1;
  const EventSide event_side = side == 0 ? EventSide::kLeft : EventSide::kRight;
  if (cue == kCueToeOffHip) {
    int frame = static_cast<int>(std::lround(sample + CueLag(cue)));
    frame = std::max(frame, now - options_.latency);
    reported->push_back({{frame, EventKind::kToeOff, event_side}, now, gait_});
    return;
  }
  // Every heel-strike cue joins a cluster, whichever gait is in force: the gait may be
  // revised before the cluster is reported, and the estimate is formed then, from the
  // cues that gait uses with its lags.
  const double estimate = sample + CueLag(cue);
  const double window = options_.gait.fusion_window * 0.5 * stride_;
  for (Cluster& cluster : clusters_) {
    if (cluster.side != side) continue;
    if (std::abs(estimate - ClusterCenter(cluster, false)) <= window) {
      cluster.cues.emplace_back(sample, 1.0);
      cluster.kinds.push_back(cue);
      return;
    }
  }
  // A late cue of a strike already reported.
  if (std::abs(estimate - last_strike_side_[side]) <= window) return;
  clusters_.push_back({side, {{static_cast<double>(sample), 1.0}}, {cue}});
}

// The weighted median of a cluster's cue estimates (sample + lag, weight 1 / spread^2)
// with the lags of the gait in force: over the cues that gait uses (used_only; NaN if
// none), or over all of them (to gather cues into clusters).
double OnlineGaitDetector::ClusterCenter(const Cluster& cluster, bool used_only) const {
  std::vector<std::pair<double, double>> estimates;
  for (size_t k = 0; k < cluster.cues.size(); ++k) {
    const int cue = cluster.kinds[k];
    if (used_only && !options_.gait.calibration[static_cast<int>(gait_)][cue].use) continue;
    estimates.emplace_back(cluster.cues[k].first + CueLag(cue), CueWeight(cue));
  }
  if (estimates.empty()) return std::numeric_limits<double>::quiet_NaN();
  return WeightedMedian(estimates);
}

void OnlineGaitDetector::EmitDue(int frame, bool flush, std::vector<OnlineGaitEvent>* reported) {
  const double step = 0.5 * stride_;
  const int used = UsedHeelStrikeCues();
  // Before the gait is decided from its defining feature (the first support phase), a
  // cluster waits for its deadline, so that a decision that arrives within the latency
  // still sets the lags and cues its strike is placed with.
  const bool decided = !support_.empty() || options_.gait.force_gait >= 0;
  struct Pending {
    double estimate;  // from the cues in use (NaN: none)
    double center;    // from all cues
    double weight;    // of the cues in use
    int count;        // cues in use
  };
  std::vector<Pending> pending;
  for (const Cluster& cluster : clusters_) {
    Pending p{ClusterCenter(cluster, true), ClusterCenter(cluster, false), 0.0, 0};
    for (int cue : cluster.kinds) {
      if (!options_.gait.calibration[static_cast<int>(gait_)][cue].use) continue;
      p.weight += CueWeight(cue);
      ++p.count;
    }
    pending.push_back(p);
  }
  std::vector<size_t> order(clusters_.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) {
              const double x = std::isfinite(pending[a].estimate) ? pending[a].estimate
                                                                   : pending[a].center;
              const double y = std::isfinite(pending[b].estimate) ? pending[b].estimate
                                                                   : pending[b].center;
              return x < y;
            });
  std::vector<bool> erase(clusters_.size(), false);
  for (size_t k : order) {
    const Cluster& cluster = clusters_[k];
    const Pending& p = pending[k];
    const bool usable = std::isfinite(p.estimate);
    const double estimate = usable ? p.estimate : p.center;
    const bool complete = usable && decided && p.count >= used;
    const bool due = frame >= estimate + options_.latency - 1e-9;
    if (!(flush || complete || due)) continue;
    erase[k] = true;
    if (!usable) continue;  // no cue the gait in force uses
    // A better supported pending cluster within the minimum step wins (offline pruning).
    bool beaten = false;
    for (size_t l = 0; l < clusters_.size(); ++l) {
      if (l == k || erase[l] || !std::isfinite(pending[l].estimate)) continue;
      if (std::abs(pending[l].estimate - estimate) < options_.gait.min_step_fraction * step &&
          pending[l].weight > p.weight) {
        beaten = true;
      }
    }
    // At the end of the stream a strike predicted past the last frame is not reported.
    if (beaten || (flush && estimate > frame)) continue;
    int event_frame = static_cast<int>(std::lround(estimate));
    event_frame = std::max(event_frame, frame - options_.latency);
    if (event_frame - last_strike_ >= options_.gait.min_step_fraction * step) {
      reported->push_back({{event_frame, EventKind::kHeelStrike,
                            cluster.side == 0 ? EventSide::kLeft : EventSide::kRight},
                           frame, gait_});
      last_strike_ = event_frame;
      last_strike_side_[cluster.side] = event_frame;
    }
  }
  std::vector<Cluster> kept;
  for (size_t k = 0; k < clusters_.size(); ++k) {
    if (!erase[k]) kept.push_back(std::move(clusters_[k]));
  }
  clusters_ = std::move(kept);
}

// A confirmed extremum of detector d at sample f: stride, features, cues.
void OnlineGaitDetector::OnExtremum(int d, int f, std::vector<OnlineGaitEvent>* reported) {
  const int width = 2 * half_ + 1;
  const int side = d % 2;
  if (d < kShankMin) {
    AddStrideInterval(side, 0, f);
    OnCue(side, kCueHipFlexion, f, reported);
  } else if (d < kHipMax) {
    last_shank_min_[side] = f;
    // Support phase against the other hip's last peak extension (earlier).
    const int g = last_hip_max_[1 - side];
    last_phase_distance_[side] = 1e18;
    if (f - g < 0.5 * stride_) {
      AddSupportPhase(side, f, (g - f) / stride_);
      last_phase_distance_[side] = f - g;
      Decide(frames_ - 1);
    }
    pending_yield_[side].push_back(f);
    OnCue(side, kCueShankForward, f, reported);
  } else {
    AddStrideInterval(side, 1, f);
    last_hip_max_[side] = f;
    // Pair with the other leg's last shank minimum when nearer than its own pair.
    const int other = 1 - side;
    const int h = last_shank_min_[other];
    if (f - h < 0.5 * stride_ && f - h < last_phase_distance_[other]) {
      AddSupportPhase(other, h, (f - h) / stride_);
      last_phase_distance_[other] = f - h;
      Decide(frames_ - 1);
    }
    // Ranges over the last stride.
    const int P = static_cast<int>(std::lround(stride_));
    if (f - P >= 0 && P < capacity_ - width - options_.latency) {
      double knee_low = 1e300, knee_high = -1e300, hip_low = 1e300, hip_high = -1e300;
      for (int u = f - P; u <= f; ++u) {
        knee_low = std::min(knee_low, Smoothed(kKnee, side, u));
        knee_high = std::max(knee_high, Smoothed(kKnee, side, u));
        hip_low = std::min(hip_low, Smoothed(kHip, side, u));
        hip_high = std::max(hip_high, Smoothed(kHip, side, u));
      }
      AddObservation(kFeatureKneeRange, knee_high - knee_low);
      AddObservation(kFeatureHipRange, hip_high - hip_low);
      Decide(frames_ - 1);
    }
    OnCue(side, kCueToeOffHip, f, reported);
    OnCue(other, kCueContralateralHip, f, reported);
  }
}

Status OnlineGaitDetector::AddFrame(const Eigen::Ref<const Eigen::Vector4d>& angles,
                                    std::vector<OnlineGaitEvent>* reported) {
  CHECK(reported != nullptr);
  if (!ready_) return Status::Error("online gait events: Reset() was not called");
  for (int c = 0; c < 4; ++c) {
    if (!std::isfinite(angles(c))) {
      return Status::Error("online gait events: angle channel " + std::to_string(c) +
                           " at frame " + std::to_string(frames_) + " is not a finite number");
    }
  }
  const int t = frames_++;
  const int width = 2 * half_ + 1;
  raw_[t & (capacity_ - 1)] = angles;
  raw_sum_ += angles;
  if (t - width >= 0) raw_sum_ -= raw_[(t - width) & (capacity_ - 1)];
  const int s = t - half_;  // the sample whose centred average is now complete
  if (s >= 0) {
    const Eigen::Vector4d mean = raw_sum_ / std::min(t + 1, width);
    std::array<double, 6>& row = smooth_[s & (capacity_ - 1)];
    for (int c = 0; c < 4; ++c) row[c] = mean(c);
    row[kShank] = mean(0) + mean(2);
    row[kShank + 1] = mean(1) + mean(3);
    // Stance knee flexion of the heel strikes whose stance window is now complete.
    const int stance = std::max(1, static_cast<int>(std::lround(0.25 * stride_)));
    for (int side = 0; side < 2; ++side) {
      std::vector<int>& pending = pending_yield_[side];
      for (size_t k = 0; k < pending.size();) {
        const int f = pending[k];
        if (s < f + stance) {
          ++k;
          continue;
        }
        double peak = -std::numeric_limits<double>::infinity();
        for (int u = f; u <= f + stance && u <= s; ++u) peak = std::max(peak, Smoothed(kKnee, side, u));
        AddObservation(kFeatureStanceKneeFlexion, peak - Smoothed(kKnee, side, f));
        pending.erase(pending.begin() + k);
        Decide(t);
      }
    }
    const int rows[6] = {kHip, kHip + 1, kShank, kShank + 1, kHip, kHip + 1};
    for (int d = 0; d < 6; ++d) {
      int f = 0;
      if (PushExtremum(&extrema_[d], s, row[rows[d]], ForwardWindow(d), &f) &&
          Prominent(rows[d], extrema_[d].sign, f, s)) {
        OnExtremum(d, f, reported);
      }
    }
  }
  EmitDue(t, false, reported);
  return Status::Ok();
}

void OnlineGaitDetector::Finish(std::vector<OnlineGaitEvent>* reported) {
  CHECK(reported != nullptr);
  if (!ready_ || frames_ == 0) return;
  // No more frames: the forward windows end with the stream (as the offline window ends
  // with the clip). A deque entry is larger than every later sample, so it is an
  // extremum when no earlier entry lies within B before it; the last edge samples
  // (one-sided smoothing) do not count, as offline.
  const int last = frames_ - 1 - half_;
  const int edge = std::max(2, options_.gait.smoothing_width / 2 + 1);
  std::vector<std::pair<int, int>> found;  // (sample, detector)
  for (int d = 0; d < 6; ++d) {
    const auto& window = extrema_[d].window;
    const int B = BackWindow();
    for (size_t k = 0; k < window.size(); ++k) {
      const int f = window[k].first;
      if (f <= extrema_[d].last || f < edge || f > last + 1 - edge) continue;
      if (k > 0 && window[k - 1].first >= f - B) continue;
      found.emplace_back(f, d);
    }
  }
  std::sort(found.begin(), found.end());
  const int rows[6] = {kHip, kHip + 1, kShank, kShank + 1, kHip, kHip + 1};
  for (const auto& [f, d] : found) {
    extrema_[d].last = f;
    if (Prominent(rows[d], extrema_[d].sign, f, last)) OnExtremum(d, f, reported);
  }
  EmitDue(frames_ - 1, true, reported);
}

}  // namespace slds
