#include "slds/estimation/switching_autoregressive.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "slds/base/random.h"
#include "slds/models/switching_predictor.h"

namespace slds {
namespace {

// Noise-free data from two VAR(2) modes with constants, switched every 19 / 13 frames.
struct VarCase {
  std::vector<Eigen::MatrixXd> coefficients;  // per mode, m x (2 m + 1) = [A1 A2 c]
  SwitchedSeries series;
  std::vector<int> switches, segment_modes;
};

VarCase MakeVarCase(int m, int T, int seed) {
  std::mt19937_64 generator(seed);
  VarCase result;
  for (int l = 0; l < 2; ++l) {
    Eigen::MatrixXd theta(m, 2 * m + 1);
    // y[t] = 2 r cos(w) y[t-1] - r^2 y[t-2] per channel (damped oscillation) plus coupling.
    const double r = l == 0 ? 0.97 : 0.9, w = l == 0 ? 0.15 : 0.3;
    theta.setZero();
    theta.block(0, 0, m, m) = 2 * r * std::cos(w) * Eigen::MatrixXd::Identity(m, m);
    theta.block(0, m, m, m) = -r * r * Eigen::MatrixXd::Identity(m, m);
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < 2 * m; ++j) theta(i, j) += 0.02 * DrawStandardNormal(&generator);
      theta(i, 2 * m) = l == 0 ? 0.3 : -0.2;
    }
    result.coefficients.push_back(theta);
  }
  Eigen::MatrixXd y(m, T);
  y.col(0).setOnes();
  y.col(1) = 1.1 * Eigen::VectorXd::Ones(m);
  std::vector<int> modes(T, 0);
  int mode = 0, start = 0;
  result.segment_modes.push_back(0);
  for (int t = 0; t < T; ++t) {
    if (t - start == (mode == 0 ? 19 : 13)) {
      mode = 1 - mode;
      start = t;
      result.switches.push_back(t);
      result.segment_modes.push_back(mode);
    }
    modes[t] = mode;
    if (t < 2) continue;
    Eigen::VectorXd z(2 * m + 1);
    z << y.col(t - 1), y.col(t - 2), 1.0;
    y.col(t) = result.coefficients[mode] * z;
  }
  result.series = {y, modes};
  return result;
}

TEST(SwitchingAutoregressive, FreeModesRecoverExactSwitchedData) {
  for (int m : {1, 3}) {
    const VarCase data = MakeVarCase(m, 400, 7 + m);
    SwitchingAutoregressiveOptions options;
    options.tie_weight = 0.0;
    SwitchingSystem system;
    SwitchingAutoregressiveSummary summary;
    ASSERT_TRUE(FitSwitchingAutoregressive({data.series}, 2, options, &system, &summary).ok());
    for (int l = 0; l < 2; ++l) {
      const AffineStateSpace& model = system.modes[l].model;
      EXPECT_LT((model.A.topLeftCorner(m, 2 * m) - data.coefficients[l].leftCols(2 * m)).norm(), 1e-8);
      EXPECT_LT((model.b.head(m) - data.coefficients[l].col(2 * m)).norm(), 1e-8);
      EXPECT_LT(summary.residual_rms[l], 1e-6);  // data of size ~10: rounding
    }
    EXPECT_NEAR(system.modes[0].length_mean, 19.0, 1e-12);
    EXPECT_NEAR(system.modes[1].length_mean, 13.0, 1e-12);
    EXPECT_NEAR(system.modes[0].length_stddev, 0.0, 1e-12);
    // The exact resets make every causal prediction with known switches exact.
    SwitchingPredictorOptions predictor;
    predictor.switch_latency = 0;
    predictor.predict_switches = false;
    std::vector<Eigen::MatrixXd> predictions;
    ASSERT_TRUE(PredictAheadSwitching(system, data.series.y, data.switches, data.segment_modes, {1, 5},
                                      predictor, &predictions).ok());
    for (int t = 3; t + 5 < 400; ++t) {
      // The first filter steps run from the bank mean; a segment's first frame is
      // predicted before its switch is known (latency 0 reports it at that frame).
      const bool first_of_segment =
          std::find(data.switches.begin(), data.switches.end(), t + 1) != data.switches.end();
      if (t >= 3 && !first_of_segment) {
        ASSERT_LT((predictions[0].col(t) - data.series.y.col(t + 1)).norm(), 1e-7) << "t = " << t;
      }
    }
  }
}

TEST(SwitchingAutoregressive, InfiniteTieGivesTheSharedVarInEveryMode) {
  const VarCase data = MakeVarCase(2, 300, 3);
  SwitchingAutoregressiveOptions options;
  options.tie_weight = std::numeric_limits<double>::infinity();
  SwitchingSystem system;
  ASSERT_TRUE(FitSwitchingAutoregressive({data.series}, 2, options, &system, nullptr).ok());
  EXPECT_LT((system.modes[0].model.A - system.modes[1].model.A).norm(), 1e-14);
  EXPECT_LT((system.modes[0].model.b - system.modes[1].model.b).norm(), 1e-14);
  // A moderate tie lies between the free and the shared fit.
  options.tie_weight = 1.0;
  SwitchingSystem tied;
  ASSERT_TRUE(FitSwitchingAutoregressive({data.series}, 2, options, &tied, nullptr).ok());
  options.tie_weight = 0.0;
  SwitchingSystem free_modes;
  ASSERT_TRUE(FitSwitchingAutoregressive({data.series}, 2, options, &free_modes, nullptr).ok());
  const double spread_tied = (tied.modes[0].model.A - tied.modes[1].model.A).norm();
  const double spread_free = (free_modes.modes[0].model.A - free_modes.modes[1].model.A).norm();
  EXPECT_GT(spread_tied, 1e-6);
  EXPECT_LT(spread_tied, spread_free);
}

TEST(SwitchingAutoregressive, BadInputIsAStatus) {
  VarCase data = MakeVarCase(2, 100, 1);
  SwitchingAutoregressiveOptions options;
  SwitchingSystem system;
  SwitchedSeries short_modes = data.series;
  short_modes.frame_modes.pop_back();
  EXPECT_FALSE(FitSwitchingAutoregressive({short_modes}, 2, options, &system, nullptr).ok());
  SwitchedSeries bad = data.series;
  bad.y(0, 5) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(FitSwitchingAutoregressive({bad}, 2, options, &system, nullptr).ok());
  options.tie_weight = -1.0;
  EXPECT_FALSE(FitSwitchingAutoregressive({data.series}, 2, options, &system, nullptr).ok());
  options.tie_weight = 0.0;
  SwitchedSeries constant = data.series;
  constant.y.row(1).setConstant(2.0);
  EXPECT_FALSE(FitSwitchingAutoregressive({constant}, 2, options, &system, nullptr).ok());
}

}  // namespace
}  // namespace slds
