#include "slds/gait/prediction_metrics.h"

#include <cmath>

#include <gtest/gtest.h>

namespace slds {
namespace {

Eigen::MatrixXd Periodic(int channels, int frames, int period) {
  Eigen::MatrixXd y(channels, frames);
  for (int c = 0; c < channels; ++c)
    for (int t = 0; t < frames; ++t)
      y(c, t) = std::sin(2 * M_PI * t / period + c) + 0.3 * std::cos(4 * M_PI * t / period);
  return y;
}

TEST(PredictionMetricsTest, ZeroVelocityRepeatsTheLastFrame) {
  const Eigen::MatrixXd y = Periodic(2, 20, 7);
  const std::vector<Eigen::MatrixXd> p = ZeroVelocityPredictions(y, {3});
  EXPECT_EQ(p[0].col(5), y.col(5));
  EXPECT_TRUE(std::isnan(p[0](0, 17)));
}

TEST(PredictionMetricsTest, PreviousStrideIsExactOnAPeriodicSignal) {
  const int period = 50;
  const Eigen::MatrixXd y = Periodic(3, 400, period);
  const std::vector<int> horizons = {1, 20, 120};
  const std::vector<Eigen::MatrixXd> p = PreviousStridePredictions(y, y, horizons, 30, 90);
  PredictionErrors errors;
  for (size_t h = 0; h < horizons.size(); ++h) {
    // History suffices from t = 2 * period (window = period, lag = period).
    errors.Add("stride", horizons[h], p[h], y, 2 * period, {});
    EXPECT_LT(errors.Rms("stride", horizons[h], false), 1e-12) << horizons[h];
  }
  // Before enough history it falls back to the last frame.
  EXPECT_EQ(p[1].col(10), y.col(10));
}

TEST(PredictionMetricsTest, RmsCountsOnlyPredictedFramesAndNearWindows) {
  Eigen::MatrixXd truth = Eigen::MatrixXd::Zero(2, 10);
  Eigen::MatrixXd prediction = Eigen::MatrixXd::Constant(2, 10, NAN);
  prediction.col(2).setConstant(1.0);  // predicts frame 3, error 1 per channel
  prediction.col(5).setConstant(3.0);  // predicts frame 6, error 3 per channel
  const std::vector<bool> near = NearSwitchMask(10, {6}, 0);
  PredictionErrors errors;
  errors.Add("m", 1, prediction, truth, 0, near);
  EXPECT_DOUBLE_EQ(errors.Rms("m", 1, false), std::sqrt((2 * 1.0 + 2 * 9.0) / 4));
  EXPECT_DOUBLE_EQ(errors.Rms("m", 1, true), 3.0);
  EXPECT_TRUE(std::isnan(errors.Rms("other", 1, false)));
  PredictionErrors late;
  late.Add("m", 1, prediction, truth, 3, near);
  EXPECT_DOUBLE_EQ(late.Rms("m", 1, false), 3.0);
}

TEST(PredictionMetricsTest, MergedShardsEqualTheWhole) {
  const Eigen::MatrixXd a = Periodic(2, 60, 9), b = Periodic(2, 80, 13);
  const std::vector<int> horizons = {1, 5};
  PredictionErrors whole, first, second;
  for (size_t h = 0; h < horizons.size(); ++h) {
    const Eigen::MatrixXd pa = ZeroVelocityPredictions(a, horizons)[h];
    const Eigen::MatrixXd pb = ZeroVelocityPredictions(b, horizons)[h];
    whole.Add("zero", horizons[h], pa, a, 0, NearSwitchMask(60, {30}, 5));
    whole.Add("zero", horizons[h], pb, b, 0, NearSwitchMask(80, {40}, 5));
    first.Add("zero", horizons[h], pa, a, 0, NearSwitchMask(60, {30}, 5));
    second.Add("zero", horizons[h], pb, b, 0, NearSwitchMask(80, {40}, 5));
  }
  PredictionErrors merged;
  PredictionErrors first_again;
  ASSERT_TRUE(PredictionErrors::FromJson(first.ToJson(), &first_again).ok());
  merged.Merge(first_again);
  merged.Merge(second);
  for (int k : horizons) {
    EXPECT_DOUBLE_EQ(merged.Rms("zero", k, false), whole.Rms("zero", k, false));
    EXPECT_DOUBLE_EQ(merged.Rms("zero", k, true), whole.Rms("zero", k, true));
  }
  EXPECT_EQ(merged.Horizons(), horizons);
  EXPECT_EQ(merged.Predictors(), std::vector<std::string>{"zero"});
}

TEST(PredictionMetricsTest, FromJsonRejectsMalformedEntries) {
  PredictionErrors errors;
  EXPECT_FALSE(PredictionErrors::FromJson(nlohmann::json::object(), &errors).ok());
  const nlohmann::json missing = nlohmann::json::array({{{"predictor", "x"}}});
  const Status status = PredictionErrors::FromJson(missing, &errors);
  EXPECT_NE(status.message().find("entry without 'frames'"), std::string::npos);
}

}  // namespace
}  // namespace slds
