// Online gait events: heel strikes and toe-offs (left/right) from a stream of hip and
// knee angles, each event at frame c reported at frame c + L or earlier, from the frames
// seen up to the report only; the walk/run decision is made and revised as frames come.
//
// Per frame t the detector receives a_t = (h_L, h_R, k_L, k_R) (the angles of
// gait_events.h) and keeps, with a delay of h = smoothing_width / 2 frames, the centred
// moving averages of h_X, k_X and s_X = h_X + k_X. The cues of gait_events.h are
// extrema, confirmed online at smoothed sample f once
//
//   x(f) is the extremum of x over [f - B, f + F],   B = round(0.5 min_extremum_spacing P)
//
// (the offline detector's window is [f - B, f + B]) and stands out of it by
// min_prominence of the range of the frames held; P is the stride, the median of the
// last intervals between one leg's hip extrema (initial_stride_seconds before one is
// measured). F is as long as the deadline allows: a cue with lag lambda (event c =
// f + lambda) is confirmed at frame f + F + h <= c + L, so F = L - h + min lambda over
// the cues in use (at least 1, at most B). Heel-strike cues of one side within
// fusion_window steps form a pending cluster; a cluster is reported (weighted median of
// its cues, the offline fusion) when every cue in use has joined it or at its deadline
// c + L, whichever comes first, and only at its deadline until the first support phase
// has decided the gait; every heel-strike cue is kept, and the estimate is formed when
// the cluster is reported, from the cues and lags of the gait then in force (so a run
// decided within the latency places its first strikes as a run); a strike within
// min_step_fraction steps of the last one reported is dropped. Toe-offs are reported
// when their cue is confirmed.
//
// The gait decision (GaitDecision of gait_events.h) is re-evaluated whenever a feature
// observation arrives: the support phase (the other hip's peak extension against the
// shank-forward minimum), knee flexion in stance, the knee and hip ranges over the last
// stride, and the step time, each the median of its last feature_window observations.
// Events use the lags of the gait in force when their cue is confirmed.
//
// Cost: O(1) amortized per frame (monotone deques for the windowed extrema, O(P) work
// once per step for the features).
//
//   slds::OnlineGaitOptions options;
//   options.latency = 10;
//   slds::OnlineGaitDetector detector;
//   SLDS_RETURN_IF_ERROR(detector.Reset(options));
//   std::vector<slds::OnlineGaitEvent> events;
//   for (int t = 0; t < T; ++t) SLDS_RETURN_IF_ERROR(detector.AddFrame(angles.col(t), &events));
//   detector.Finish(&events);  // events[k].event.frame, events[k].reported_at
#ifndef SLDS_DETECTION_ONLINE_GAIT_EVENTS_H_
#define SLDS_DETECTION_ONLINE_GAIT_EVENTS_H_

#include <array>
#include <deque>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/detection/gait_events.h"

namespace slds {

struct OnlineGaitOptions {
  int latency = 10;                     // L, frames (>= 1)
  double sample_rate_hz = 120.0;
  GaitEventOptions gait;                // smoothing, spacing, lags, decision
  double initial_stride_seconds = 1.0;  // P before a stride has been measured
  int stride_history = 5;               // P = median of this many last intervals
  int feature_window = 6;               // observations per feature (about 3 strides)
  bool IsValid(std::string* error) const;
};

struct OnlineGaitEvent {
  GaitEvent event;
  int reported_at = 0;        // frame at which it was reported (<= event.frame + L)
  Gait gait = Gait::kWalk;    // the decision in force when it was reported
};

// A revision of the gait decision.
struct OnlineGaitDecision {
  int frame = 0;
  Gait gait = Gait::kWalk;
  double margin = 0.0;
};

class OnlineGaitDetector {
 public:
  OnlineGaitDetector() = default;
  // Starts a new stream; fails on invalid options.
  Status Reset(const OnlineGaitOptions& options);
  // One frame (h_L, h_R, k_L, k_R); events reported at this frame are appended.
  // Fails on a non-finite angle (naming channel and frame) or before Reset.
  Status AddFrame(const Eigen::Ref<const Eigen::Vector4d>& angles,
                  std::vector<OnlineGaitEvent>* reported);
  // End of stream: extrema whose forward window the stream cut short are confirmed on
  // what there is, and pending heel-strike clusters are reported, at the last frame.
  void Finish(std::vector<OnlineGaitEvent>* reported);

  int frames() const { return frames_; }
  Gait gait() const { return gait_; }
  double gait_margin() const { return margin_; }
  double stride_frames() const { return stride_; }
  const std::vector<OnlineGaitDecision>& decisions() const { return decisions_; }
  // Frames needed before the first event can be reported: 1.5 of the shortest strides
  // plus the smoothing (as DetectGaitEvents requires).
  static int WarmUpFrames(const OnlineGaitOptions& options);

 private:
  // Sliding-window extremum (maximum of sign * x) with a confirmation delay.
  struct Extremum {
    double sign = 1.0;
    std::deque<std::pair<int, double>> window;  // (sample, sign * x), decreasing values
    int last = -1000000;
  };
  struct Cluster {
    int side = 0;
    std::vector<std::pair<double, double>> cues;  // (cue sample, unused)
    std::vector<int> kinds;                       // the cue of each
  };
  // Returns true and the sample when an extremum is confirmed at sample s.
  bool PushExtremum(Extremum* detector, int s, double value, int forward, int* confirmed);
  void OnCue(int side, int cue, int sample, std::vector<OnlineGaitEvent>* reported);
  void OnExtremum(int detector, int sample, std::vector<OnlineGaitEvent>* reported);
  bool Prominent(int which, double sign, int f, int s) const;
  void EmitDue(int frame, bool flush, std::vector<OnlineGaitEvent>* reported);
  double ClusterCenter(const Cluster& cluster, bool used_only) const;
  void AddStrideInterval(int side, int kind, int sample);
  void AddObservation(int feature, double value);
  void AddSupportPhase(int side, int sample, double value);
  void Decide(int frame);
  double Smoothed(int which, int side, int sample) const;
  int BackWindow() const;
  int ForwardWindow(int detector) const;
  double CueLag(int cue) const;
  double CueWeight(int cue) const;
  int UsedHeelStrikeCues() const;

  OnlineGaitOptions options_;
  bool ready_ = false;
  int frames_ = 0;
  int half_ = 2;
  int capacity_ = 0;                           // ring buffer length (power of two)
  std::vector<Eigen::Vector4d> raw_;           // ring buffer of raw frames
  std::vector<std::array<double, 6>> smooth_;  // ring: h_L, h_R, k_L, k_R, s_L, s_R
  Eigen::Vector4d raw_sum_ = Eigen::Vector4d::Zero();
  // Detectors: 0/1 hip min L/R, 2/3 shank min L/R, 4/5 hip max L/R.
  std::array<Extremum, 6> extrema_;
  std::array<std::vector<int>, 4> stride_intervals_;  // hip min / max per side
  std::array<int, 4> last_extremum_{};
  double stride_ = 0.0;
  std::array<std::deque<double>, kNumGaitFeatures> observations_;
  std::deque<std::pair<long long, double>> support_;  // (2 sample + side, phase)
  std::array<int, 2> last_shank_min_{};        // per side, sample
  std::array<int, 2> last_hip_max_{};          // per side, sample
  std::array<double, 2> last_phase_distance_{};  // |g - f| of the pair recorded for it
  std::vector<int> pending_yield_[2];          // shank minima awaiting the stance window
  std::vector<Cluster> clusters_;
  std::array<int, 2> last_strike_side_{};      // last reported strike per side
  int last_strike_ = -1000000;                 // any side
  Gait gait_ = Gait::kWalk;
  double margin_ = 0.0;
  std::vector<OnlineGaitDecision> decisions_;
};

}  // namespace slds

#endif  // SLDS_DETECTION_ONLINE_GAIT_EVENTS_H_
