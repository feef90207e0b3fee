// Detection throughput (frames per second) of the projection residual, the paper's
// detector and the robust detector on non-gait data, over T = 1e3 .. 1e6 frames,
// m = 4 and 8 channels, i = 3 .. 8 block rows.
//
//   build/bin/detection_benchmark --benchmark_counters_tabular=true
//   build/bin/detection_benchmark --benchmark_filter='Residual/m:4/i:3'
//
// Each (m, i) is one benchmark family over T with a fitted complexity (BigO, expected
// O(N): pass 1 streams the rows of H = [1, W_p', Y_f'] through a TSQR, pass 2 forms the
// residual columns; both are O(T (i m)^2)). items_per_second is frames per second.
// The data are a 2-mode switching affine system with noise (the cost does not depend
// on the values: Householder QR and the residual pass do the same arithmetic on any
// finite data).
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <Eigen/Core>

#include "slds/detection/projection_residual.h"
#include "slds/detection/switch_detector.h"
#include "slds/models/sequence.h"
#include "../tests/testing/switching_benchmark_data.h"

namespace {

// m x T outputs: two modes switching every 97 frames, plus noise (shared with
// tests/switch_detector_test.cc, which checks the robust detector's switches on it).
Eigen::MatrixXd SwitchingData(int m, int T) { return slds::testing::SwitchingBenchmarkData(m, T); }

void BM_ProjectionResidual(benchmark::State& state, int m, int i) {
  const int T = static_cast<int>(state.range(0));
  const Eigen::MatrixXd y = SwitchingData(m, T);
  slds::ProjectionResidualOptions options;
  options.block_rows = i;
  slds::ProjectionResidual residual;
  for (auto _ : state) {
    const slds::Status status = slds::ComputeProjectionResidual(y, options, &residual);
    if (!status.ok()) state.SkipWithError(status.message().c_str());
    benchmark::DoNotOptimize(residual.column_norms.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(T));
  state.SetComplexityN(T);
}

void BM_Detect(benchmark::State& state, slds::DetectionMethod method, int m, int i) {
  const int T = static_cast<int>(state.range(0));
  slds::Sequence sequence;
  sequence.samples = SwitchingData(m, T);
  for (int c = 0; c < m; ++c) sequence.channel_names.push_back("y" + std::to_string(c));
  slds::SwitchDetectorOptions options;
  options.method = method;
  options.residual.block_rows = i;
  slds::SwitchDetection detection;
  for (auto _ : state) {
    const slds::Status status = slds::DetectSwitches(sequence, options, &detection);
    if (!status.ok()) state.SkipWithError(status.message().c_str());
    benchmark::DoNotOptimize(detection.switches.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(T));
  state.SetComplexityN(T);
  // Robust: refits of M_hat, and how many were downdated from the plain fit (the rest
  // re-factor their kept rows).
  state.counters["refits"] = detection.refits;
  state.counters["downdated"] = detection.refits_downdated;
}

// T = 1e3 .. 1e6 frames by factors of 10, in milliseconds, with the O(T) fit.
void OverFrames(benchmark::internal::Benchmark* family) {
  family->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMillisecond)->Complexity(benchmark::oN);
}

void RegisterAll() {
  for (int m : {4, 8}) {
    for (int i = 3; i <= 8; ++i) {
      const std::string suffix = "/m:" + std::to_string(m) + "/i:" + std::to_string(i);
      OverFrames(benchmark::RegisterBenchmark(("Residual" + suffix).c_str(), BM_ProjectionResidual, m, i));
    }
  }
  for (int m : {4, 8}) {
    const std::string suffix = "/m:" + std::to_string(m) + "/i:3";
    OverFrames(benchmark::RegisterBenchmark(("DetectPaper" + suffix).c_str(), BM_Detect,
                                            slds::DetectionMethod::kPaper, m, 3));
    OverFrames(benchmark::RegisterBenchmark(("DetectRobust" + suffix).c_str(), BM_Detect,
                                            slds::DetectionMethod::kRobust, m, 3));
  }
}

// The families are registered before main runs, as BENCHMARK() would.
[[maybe_unused]] const bool kRegistered = (RegisterAll(), true);

}  // namespace

BENCHMARK_MAIN();
