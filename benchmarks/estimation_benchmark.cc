// Speed of the estimators (issue 4 targets, one core):
//   - subspace identification of S segments of 80 frames, m = 8 outputs, n = 12 states
//     (random stable system with innovations noise, K and R by Riccati): 200 x 80 frames
//     in under 50 ms, cost linear in the number of frames;
//   - one Ceres iteration (max_iterations = 1) of the joint two-mode prediction-error
//     problem (modes alternating over S segments of 80 frames, both modes' A, b, C, K
//     and every x0 free, DENSE_SCHUR), S = 10..100, with each Jacobian method
//     (autodiff, analytic, analytic compressed), one-step and 10-step criteria.
// Each benchmark reports items (segments) and frames per second; the complexity fit
// (N = frames) shows how the cost grows.
//
//   build/bin/estimation_benchmark --benchmark_filter=Subspace
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <glog/logging.h>

#include "slds/estimation/prediction_error.h"
#include "slds/estimation/random_system.h"
#include "slds/estimation/subspace_identification.h"

namespace slds {
namespace {

constexpr int kStates = 12;
constexpr int kOutputs = 8;
constexpr int kFrames = 80;

struct Data {
  std::vector<AffineStateSpace> truth;  // two modes
  std::vector<Eigen::MatrixXd> segments[2];
};

// 1000 segments of each mode, generated once.
const Data& SharedData() {
  static const Data* data = [] {
    auto* d = new Data;
    std::mt19937_64 generator(2024);
    RandomSystemOptions options;
    options.gain_scale = 0.2;
    for (int l = 0; l < 2; ++l) {
      d->truth.push_back(RandomSeparatedSystem(kStates, kOutputs, options, &generator));
      std::vector<Eigen::VectorXd> x0;
      d->segments[l] =
          SimulateSegments(d->truth[l], 1000, kFrames, 1.0, true, &generator, &x0);
    }
    return d;
  }();
  return *data;
}

void SetRates(benchmark::State& state, int segments) {
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * segments);
  state.counters["frames_per_second"] = benchmark::Counter(
      static_cast<double>(segments) * kFrames, benchmark::Counter::kIsIterationInvariantRate);
  state.SetComplexityN(static_cast<int64_t>(segments) * kFrames);
}

void BM_SubspaceIdentification(benchmark::State& state) {
  const int S = static_cast<int>(state.range(0));
  const Data& data = SharedData();
  const std::vector<Eigen::MatrixXd> segments(data.segments[0].begin(),
                                              data.segments[0].begin() + S);
  SubspaceOptions options;
  options.order = kStates;  // block rows automatic: i = 3, (i - 1) m = 16 >= 12
  for (auto _ : state) {
    SubspaceResult result;
    const Status status = IdentifySubspace(segments, {}, options, &result);
    if (!status.ok()) {
      state.SkipWithError(status.message().c_str());
      break;
    }
    benchmark::DoNotOptimize(result.model.A.data());
  }
  SetRates(state, S);
}
BENCHMARK(BM_SubspaceIdentification)
    ->Arg(10)
    ->Arg(20)
    ->Arg(50)
    ->Arg(100)
    ->Arg(200)
    ->Arg(500)
    ->Arg(1000)
    ->Unit(benchmark::kMillisecond)
    ->Complexity(benchmark::oN);

// The start of the joint problem: each mode identified from its own segments.
// state.range(1): 0 autodiff, 1 analytic, 2 analytic compressed (JacobianMethod);
// state.range(2): 1 one-step, else the multi-step horizon H (stride H).
void BM_JointRefinementOneIteration(benchmark::State& state) {
  const int S = static_cast<int>(state.range(0));
  const JacobianMethod jacobian = static_cast<JacobianMethod>(state.range(1));
  const int horizon = static_cast<int>(state.range(2));
  const Data& data = SharedData();
  std::vector<PemSegment> segments;
  std::vector<Eigen::MatrixXd> per_mode[2];
  for (int s = 0; s < S; ++s) {
    const int mode = s % 2;
    const Eigen::MatrixXd& y = data.segments[mode][s / 2];
    segments.push_back({y, Eigen::MatrixXd(), mode});
    per_mode[mode].push_back(y);
  }
  std::vector<AffineStateSpace> start;
  SubspaceOptions subspace;
  subspace.order = kStates;
  for (int l = 0; l < 2; ++l) {
    SubspaceResult result;
    const Status status = IdentifySubspace(per_mode[l], {}, subspace, &result);
    if (!status.ok()) {
      state.SkipWithError(status.message().c_str());
      return;
    }
    start.push_back(result.model);
  }
  PredictionErrorOptions options;
  options.max_iterations = 1;
  options.jacobian = jacobian;
  if (horizon > 1) {
    options.criterion = PredictionCriterion::kMultiStep;
    options.multi_step_horizon = horizon;
    options.multi_step_stride = horizon;
  }
  for (auto _ : state) {
    std::vector<AffineStateSpace> models = start;
    std::vector<Eigen::VectorXd> x0;
    PredictionErrorSummary summary;
    const Status status = RefinePredictionError(segments, options, &models, &x0, &summary);
    if (!status.ok()) {
      state.SkipWithError(status.message().c_str());
      break;
    }
    benchmark::DoNotOptimize(models[0].A.data());
  }
  SetRates(state, S);
}
BENCHMARK(BM_JointRefinementOneIteration)
    ->ArgNames({"segments", "jacobian", "horizon"})
    ->ArgsProduct({{10, 20, 50, 100}, {0, 1, 2}, {1}})
    ->ArgsProduct({{20}, {0, 1, 2}, {10}})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace slds

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
