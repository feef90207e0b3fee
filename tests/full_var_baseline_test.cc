#include "slds/gait/full_var_baseline.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace slds {
namespace {

// A stable VAR(2) with a constant on m channels, driven by noise so that the regressors
// are rich; returns the clip.
Eigen::MatrixXd SimulateVar2(const Eigen::MatrixXd& A1, const Eigen::MatrixXd& A2, const Eigen::VectorXd& c,
                             int T, double noise, std::mt19937_64* generator) {
  std::normal_distribution<double> normal;
  const int m = static_cast<int>(c.size());
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(m, T);
  for (int t = 2; t < T; ++t) {
    y.col(t) = c + A1 * y.col(t - 1) + A2 * y.col(t - 2);
    for (int i = 0; i < m; ++i) y(i, t) += noise * normal(*generator);
  }
  return y;
}

TEST(FullVarBaselineTest, RecoversTheVarAndPredictsItExactly) {
  std::mt19937_64 generator(4);
  const int m = 4;
  const Eigen::MatrixXd A1 = 0.5 * Eigen::MatrixXd::Identity(m, m) + 0.1 * Eigen::MatrixXd::Random(m, m);
  const Eigen::MatrixXd A2 = -0.2 * Eigen::MatrixXd::Identity(m, m);
  const Eigen::VectorXd c = Eigen::VectorXd::LinSpaced(m, 1.0, 4.0);
  std::vector<Eigen::MatrixXd> clips = {SimulateVar2(A1, A2, c, 800, 1.0, &generator),
                                        SimulateVar2(A1, A2, c, 600, 1.0, &generator)};
  AffineStateSpace var;
  FullVarSummary summary;
  ASSERT_TRUE(FitFullVar(clips, FullVarOptions(), &var, &summary).ok());
  EXPECT_EQ(var.state_dim(), 2 * m);
  EXPECT_EQ(summary.equations, 798 + 598);
  EXPECT_GT(summary.ridge, 0.0);
  // 1400 equations, unit noise: coefficients to a few standard errors (~0.03).
  EXPECT_LT((var.A.topLeftCorner(m, m) - A1).cwiseAbs().maxCoeff(), 0.12);
  EXPECT_LT((var.A.block(0, m, m, m) - A2).cwiseAbs().maxCoeff(), 0.12);
  EXPECT_NEAR(summary.residual_rms, 1.0, 0.06);

  // Noise-free data of the fitted model are predicted exactly at every horizon from t >= 1.
  // (The simulation starts from y[0] = y[1] = 0; the predictor's a[-1] = a[0] matches.)
  const Eigen::MatrixXd y =
      SimulateVar2(var.A.topLeftCorner(m, m), var.A.block(0, m, m, m), var.b.head(m), 200, 0.0, &generator);
  const std::vector<int> horizons = {1, 10, 120};
  std::vector<Eigen::MatrixXd> predictions;
  ASSERT_TRUE(PredictAheadFullVar(var, 2, y, horizons, &predictions).ok());
  for (size_t h = 0; h < horizons.size(); ++h) {
    for (int t = 1; t + horizons[h] < 200; ++t) {
      EXPECT_LT((predictions[h].col(t) - y.col(t + horizons[h])).norm(), 1e-8) << "t=" << t;
    }
    EXPECT_TRUE(std::isnan(predictions[h](0, 199)));
  }
}

TEST(FullVarBaselineTest, ConstantChannelsStayWellPosedThroughTheRidge) {
  std::mt19937_64 generator(9);
  const int m = 3;
  Eigen::MatrixXd y = SimulateVar2(0.6 * Eigen::MatrixXd::Identity(m, m), -0.1 * Eigen::MatrixXd::Identity(m, m),
                                   Eigen::VectorXd::Ones(m), 300, 1.0, &generator);
  y.row(1).setConstant(7.0);  // a channel that never moves (e.g. a locked joint)
  AffineStateSpace var;
  FullVarSummary summary;
  ASSERT_TRUE(FitFullVar({y}, FullVarOptions(), &var, &summary).ok());
  std::vector<Eigen::MatrixXd> predictions;
  ASSERT_TRUE(PredictAheadFullVar(var, 2, y, {5}, &predictions).ok());
  for (int t = 2; t + 5 < 300; ++t) EXPECT_NEAR(predictions[0](1, t), 7.0, 1e-4);
}

TEST(FullVarBaselineTest, BadInputIsAStatus) {
  AffineStateSpace var;
  FullVarOptions options;
  EXPECT_FALSE(FitFullVar({}, options, &var, nullptr).ok());
  EXPECT_FALSE(FitFullVar({Eigen::MatrixXd::Random(3, 50), Eigen::MatrixXd::Random(2, 50)}, options, &var, nullptr).ok());
  Eigen::MatrixXd bad = Eigen::MatrixXd::Random(3, 50);
  bad(1, 7) = std::nan("");
  EXPECT_FALSE(FitFullVar({bad}, options, &var, nullptr).ok());
  options.relative_ridge = 0.0;
  EXPECT_FALSE(FitFullVar({Eigen::MatrixXd::Random(3, 50)}, options, &var, nullptr).ok());
  ASSERT_TRUE(FitFullVar({Eigen::MatrixXd::Random(3, 80)}, FullVarOptions(), &var, nullptr).ok());
  std::vector<Eigen::MatrixXd> predictions;
  EXPECT_FALSE(PredictAheadFullVar(var, 2, Eigen::MatrixXd::Random(2, 30), {1}, &predictions).ok());
  EXPECT_FALSE(PredictAheadFullVar(var, 3, Eigen::MatrixXd::Random(3, 30), {1}, &predictions).ok());
  EXPECT_FALSE(PredictAheadFullVar(var, 2, Eigen::MatrixXd::Random(3, 30), {0}, &predictions).ok());
}

}  // namespace
}  // namespace slds
