// Throughput (frames per second) of the online gait-event detector
// (detection/online_gait_events.h) against the offline one (DetectGaitEvents), over
// T = 1e3 .. 1e6 frames of a synthetic gait, latency L = 5, 10, 20.
//
//   build/bin/online_detection_benchmark --benchmark_counters_tabular=true
//
// The gait: hip -30 sin, knee 30 + 30 cos (the right leg half a stride later) with a
// stride that drifts between 100 and 140 frames, plus 0.2 degree noise, so the
// extremum windows, the stride estimate and the decision all work as on real clips.
// items_per_second is frames per second; the complexity fit is expected O(N).
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Core>

#include "slds/detection/gait_events.h"
#include "slds/detection/online_gait_events.h"

namespace {

Eigen::MatrixXd GaitAngles(int T) {
  Eigen::MatrixXd angles(4, T);
  std::mt19937_64 generator(7);
  std::normal_distribution<double> noise(0.0, 0.2);
  double phase = 0.0;
  for (int t = 0; t < T; ++t) {
    const double stride = 120.0 + 20.0 * std::sin(2.0 * M_PI * t / 5000.0);
    phase += 2.0 * M_PI / stride;
    for (int side = 0; side < 2; ++side) {
      const double p = phase + side * M_PI;
      angles(side, t) = -30.0 * std::sin(p) + noise(generator);
      angles(2 + side, t) = 30.0 + 30.0 * std::cos(p + 0.3) + noise(generator);
    }
  }
  return angles;
}

void BM_Online(benchmark::State& state, int latency) {
  const int T = static_cast<int>(state.range(0));
  const Eigen::MatrixXd angles = GaitAngles(T);
  slds::OnlineGaitOptions options;
  options.latency = latency;
  slds::OnlineGaitDetector detector;
  std::vector<slds::OnlineGaitEvent> events;
  events.reserve(T / 10);
  for (auto _ : state) {
    events.clear();
    if (!detector.Reset(options).ok()) state.SkipWithError("reset failed");
    for (int t = 0; t < T; ++t) {
      const slds::Status status = detector.AddFrame(angles.col(t), &events);
      if (!status.ok()) state.SkipWithError(status.message().c_str());
    }
    detector.Finish(&events);
    benchmark::DoNotOptimize(events.data());
  }
  state.counters["events"] = static_cast<double>(events.size());
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(T));
  state.SetComplexityN(T);
}

void BM_Offline(benchmark::State& state) {
  const int T = static_cast<int>(state.range(0));
  const Eigen::MatrixXd angles = GaitAngles(T);
  slds::GaitEventOptions options;
  slds::GaitEvents events;
  for (auto _ : state) {
    const slds::Status status =
        slds::DetectGaitEvents(angles, 120.0, slds::GaitMethod::kRobust, options, &events);
    if (!status.ok()) state.SkipWithError(status.message().c_str());
    benchmark::DoNotOptimize(events.events.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(T));
  state.SetComplexityN(T);
}

void RegisterAll() {
  for (int latency : {5, 10, 20}) {
    benchmark::RegisterBenchmark(("Online/L:" + std::to_string(latency)).c_str(), BM_Online,
                                 latency)
        ->RangeMultiplier(10)
        ->Range(1000, 1000000)
        ->Unit(benchmark::kMillisecond)
        ->Complexity(benchmark::oN);
  }
  // The offline cadence reads the autocorrelation over the whole clip (O(T x max lag)).
  benchmark::RegisterBenchmark("Offline", BM_Offline)
      ->RangeMultiplier(10)
      ->Range(1000, 100000)
      ->Unit(benchmark::kMillisecond)
      ->Complexity(benchmark::oN);
}

// The families are registered before main runs, as BENCHMARK() would.
[[maybe_unused]] const bool kRegistered = (RegisterAll(), true);

}  // namespace

BENCHMARK_MAIN();
