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

namespace {

// m x T outputs: two modes (rotations of different frequencies mixed into m channels),
// switching every 97 frames, plus small noise.
Eigen::MatrixXd SwitchingData(int m, int T) {
  Eigen::MatrixXd mix = Eigen::MatrixXd::Random(m, 4);
  Eigen::MatrixXd y(m, T);
  Eigen::Vector4d x(1.0, 0.0, 0.5, -0.3);
  const double c0 = std::cos(0.1), s0 = std::sin(0.1), c1 = std::cos(0.23), s1 = std::sin(0.23);
  for (int t = 0; t < T; ++t) {
    const bool mode = (t / 97) % 2 == 1;
    const double c = mode ? c1 : c0, s = mode ? s1 : s0;
    const Eigen::Vector4d next(c * x(0) - s * x(1), s * x(0) + c * x(1),
                               0.99 * x(2) + (mode ? 0.05 : -0.05), 0.98 * x(3));
    x = next;
    y.col(t) = mix * x;
  }
  y += 1e-3 * Eigen::MatrixXd::Random(m, T);
  return y;
}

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
}

void RegisterAll() {
  for (int m : {4, 8}) {
    for (int i = 3; i <= 8; ++i) {
      const std::string suffix = "/m:" + std::to_string(m) + "/i:" + std::to_string(i);
      benchmark::RegisterBenchmark(("Residual" + suffix).c_str(), BM_ProjectionResidual, m, i)
          ->RangeMultiplier(10)
          ->Range(1000, 1000000)
          ->Unit(benchmark::kMillisecond)
          ->Complexity(benchmark::oN);
    }
  }
  for (int m : {4, 8}) {
    const std::string suffix = "/m:" + std::to_string(m) + "/i:3";
    benchmark::RegisterBenchmark(("DetectPaper" + suffix).c_str(), BM_Detect,
                                 slds::DetectionMethod::kPaper, m, 3)
        ->RangeMultiplier(10)
        ->Range(1000, 1000000)
        ->Unit(benchmark::kMillisecond)
        ->Complexity(benchmark::oN);
    benchmark::RegisterBenchmark(("DetectRobust" + suffix).c_str(), BM_Detect,
                                 slds::DetectionMethod::kRobust, m, 3)
        ->RangeMultiplier(10)
        ->Range(1000, 1000000)
        ->Unit(benchmark::kMillisecond)
        ->Complexity(benchmark::oN);
  }
}

}  // namespace

int main(int argc, char** argv) {
  RegisterAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
