// gait/interval_calibration.h: the quantile of |z| per level as an order statistic, the
// Gaussian and Laplace limits, the interpolation between horizons and the checks.
#include "slds/gait/interval_calibration.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace slds {
namespace {

TEST(IntervalCalibration, HalfWidthIsTheCeilOrderStatistic) {
  std::vector<double> z;
  for (int i = 10; i >= 1; --i) z.push_back(static_cast<double>(i));  // 1 .. 10, shuffled order
  IntervalCalibration calibration;
  ASSERT_TRUE(FitIntervalCalibration({5}, {z}, &calibration).ok());
  const std::vector<double>& q = calibration.half_widths[0];
  // ceil(p n): 10 % -> 1st, 50 % -> 5th, 95 % -> 10th (9.5 rounded up), 99 % -> 10th.
  EXPECT_EQ(q[0], 1.0);
  EXPECT_EQ(q[4], 5.0);
  EXPECT_EQ(q[8], 9.0);
  EXPECT_EQ(q[9], 10.0);
  EXPECT_EQ(q[10], 10.0);
  EXPECT_EQ(calibration.terms[0], 10.0);
}

TEST(IntervalCalibration, GaussianAndLaplaceSamplesGiveTheirQuantiles) {
  std::mt19937_64 generator(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::exponential_distribution<double> exponential(1.0);  // |Laplace(0, 1)|
  std::vector<double> gaussian, laplace;
  for (int i = 0; i < 200000; ++i) {
    gaussian.push_back(std::abs(normal(generator)));
    laplace.push_back(exponential(generator));
  }
  IntervalCalibration calibration;
  ASSERT_TRUE(FitIntervalCalibration({1, 2}, {gaussian, laplace}, &calibration).ok());
  const std::vector<double>& levels = IntervalLevels();
  for (size_t l = 0; l < levels.size(); ++l) {
    EXPECT_NEAR(calibration.half_widths[0][l], GaussianHalfWidths()[l], 0.02) << levels[l];
    // |Laplace| quantile: -ln(1 - p); heavier than the Gaussian at 95 % (3.00 vs 1.96).
    EXPECT_NEAR(calibration.half_widths[1][l], -std::log(1.0 - levels[l]), 0.03 * (1 + levels[l] * 3)) << levels[l];
  }
}

TEST(IntervalCalibration, InterpolatesLinearlyInTheHorizonAndHoldsTheEnds) {
  IntervalCalibration calibration;
  const std::vector<double> a(IntervalLevels().size(), 1.0), b(IntervalLevels().size(), 2.0);
  ASSERT_TRUE(FitIntervalCalibration({10, 20}, {{1.0}, {2.0}}, &calibration).ok());
  EXPECT_EQ(calibration.half_widths[0], a);
  EXPECT_EQ(calibration.half_widths[1], b);
  EXPECT_DOUBLE_EQ(calibration.HalfWidths(14)[4], 1.4);
  EXPECT_DOUBLE_EQ(calibration.HalfWidths(1)[4], 1.0);
  EXPECT_DOUBLE_EQ(calibration.HalfWidths(120)[9], 2.0);
  EXPECT_EQ(IntervalCalibration().HalfWidths(7), GaussianHalfWidths());
}

TEST(IntervalCalibration, JsonRoundTripsAndBadInputIsRefused) {
  IntervalCalibration calibration;
  ASSERT_TRUE(FitIntervalCalibration({1, 10, 40}, {{0.5, 1.0}, {1.0, 3.0}, {2.0, 9.0}}, &calibration).ok());
  IntervalCalibration back;
  ASSERT_TRUE(IntervalCalibration::FromJson(calibration.ToJson(), "x", &back).ok());
  EXPECT_EQ(back.half_widths, calibration.half_widths);
  EXPECT_EQ(back.horizons, calibration.horizons);
  nlohmann::json json = calibration.ToJson();
  json["version"] = 2;
  EXPECT_NE(IntervalCalibration::FromJson(json, "field x", &back).message().find("version 2"), std::string::npos);
  json = calibration.ToJson();
  json["horizons"] = {10, 1, 40};
  EXPECT_FALSE(IntervalCalibration::FromJson(json, "x", &back).ok());
  EXPECT_FALSE(FitIntervalCalibration({1}, {{}}, &back).ok());
  EXPECT_FALSE(FitIntervalCalibration({1, 2}, {{1.0}}, &back).ok());
}

}  // namespace
}  // namespace slds
