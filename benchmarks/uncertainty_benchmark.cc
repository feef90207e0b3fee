// Cost of the uncertainty (docs/uncertainty.md) against what it is added to:
//   the switching and linear k-step point forecasts of a clip vs the same plus their
//   predictive covariances (Kalman recursion, 5-node contact-time mixture), and
//   the PCA of the training clips vs the leave-one-clip-out PCA floor variance.
// Sizes of the gait model: 2 modes, n = 12, q = 8 components of 56 angles, clips of
// 400 frames, horizons 1, 10, 20, 40, 48, 120.
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "slds/base/random.h"
#include "slds/estimation/pca.h"
#include "slds/estimation/random_system.h"
#include "slds/gait/predictive_intervals.h"
#include "slds/models/predictive_covariance.h"
#include "slds/models/switching_predictor.h"

namespace slds {
namespace {

const std::vector<int> kHorizons = {1, 10, 20, 40, 48, 120};

struct Fixture {
  SwitchingSystem system;
  Eigen::MatrixXd y;
  std::vector<int> switches;
  Fixture() {
    std::mt19937_64 generator(1);
    RandomSystemOptions options;
    options.gain_scale = 0.2;
    system.modes.resize(2);
    for (int l = 0; l < 2; ++l) {
      SwitchingMode& mode = system.modes[l];
      mode.model = RandomSeparatedSystem(12, 8, options, &generator);
      mode.length_mean = 67.5;
      mode.length_stddev = 2.3;
      mode.initial_states = {Eigen::VectorXd::Zero(12), Eigen::VectorXd::Ones(12)};
      mode.reset_matrix = Eigen::MatrixXd::Identity(12, 12);
      mode.reset_offset = Eigen::VectorXd::Zero(12);
    }
    y = SimulateWithInnovations(system.modes[0].model, Eigen::VectorXd::Zero(12), 400, &generator);
    for (int s = 67; s < 400; s += 67) switches.push_back(s);
  }
};

void BM_PointForecasts(benchmark::State& state) {
  const Fixture f;
  for (auto _ : state) {
    std::vector<Eigen::MatrixXd> switching;
    benchmark::DoNotOptimize(PredictAheadSwitching(f.system, f.y, f.switches, {}, kHorizons,
                                                   SwitchingPredictorOptions(), &switching));
    benchmark::DoNotOptimize(PredictAheadLinear(f.system.modes[0].model, f.y,
                                                Eigen::VectorXd::Zero(12), kHorizons));
  }
}
BENCHMARK(BM_PointForecasts)->Unit(benchmark::kMillisecond);

void BM_PredictiveCovariances(benchmark::State& state) {
  const Fixture f;
  SwitchingMomentOptions options;
  options.length_nodes = static_cast<int>(state.range(0));
  const Eigen::MatrixXd U = Eigen::MatrixXd::Identity(56, 8);
  for (auto _ : state) {
    PredictiveMoments moments;
    benchmark::DoNotOptimize(PredictSwitchingMoments(f.system, f.y, f.switches, {}, kHorizons,
                                                     options, &moments));
    benchmark::DoNotOptimize(LinearPredictiveCovariances(f.system.modes[0].model, kHorizons));
    // The map to angle variances, as gait/predictive_intervals.cc does per prediction.
    double sum = 0.0;
    for (const auto& per_t : moments.covariance) {
      for (const Eigen::MatrixXd& M : per_t) {
        if (M.size() > 0) sum += (U * M).cwiseProduct(U).sum();
      }
    }
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_PredictiveCovariances)->Arg(1)->Arg(3)->Arg(5)->Unit(benchmark::kMillisecond);

std::vector<Eigen::MatrixXd> Clips() {
  std::mt19937_64 generator(2);
  std::vector<Eigen::MatrixXd> clips(10, Eigen::MatrixXd(56, 400));
  for (Eigen::MatrixXd& clip : clips) {
    for (int i = 0; i < clip.size(); ++i) clip(i) = DrawStandardNormal(&generator);
  }
  return clips;
}

void BM_Pca(benchmark::State& state) {
  const std::vector<Eigen::MatrixXd> clips = Clips();
  PcaOptions options;
  options.components = 8;
  for (auto _ : state) {
    Pca pca;
    benchmark::DoNotOptimize(FitPca(clips, options, &pca));
  }
}
BENCHMARK(BM_Pca)->Unit(benchmark::kMillisecond);

void BM_LeaveOneClipOutPcaFloor(benchmark::State& state) {
  const std::vector<Eigen::MatrixXd> clips = Clips();
  for (auto _ : state) {
    Eigen::VectorXd variance;
    benchmark::DoNotOptimize(LeaveOneClipOutPcaResidualVariance(clips, 8, &variance));
  }
}
BENCHMARK(BM_LeaveOneClipOutPcaFloor)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace slds

BENCHMARK_MAIN();
