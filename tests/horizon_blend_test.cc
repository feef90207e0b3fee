#include "slds/gait/horizon_blend.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

namespace slds {
namespace {

// Truth y = 0.3 a + 0.7 b + noise orthogonal in expectation: the least-squares weight of a
// is 0.3, and the blend's held-out error is below both predictors'.
TEST(HorizonBlendTest, RecoversTheLeastSquaresWeightAndBeatsBoth) {
  std::mt19937_64 generator(2);
  std::normal_distribution<double> normal;
  const int m = 3, T = 4000, k = 10;
  Eigen::MatrixXd a(m, T), b(m, T), y = Eigen::MatrixXd::Zero(m, T);
  for (int t = 0; t < T; ++t) {
    for (int i = 0; i < m; ++i) {
      a(i, t) = normal(generator);
      b(i, t) = normal(generator);
    }
  }
  for (int t = 0; t + k < T; ++t) {
    for (int i = 0; i < m; ++i) y(i, t + k) = 0.3 * a(i, t) + 0.7 * b(i, t) + 0.1 * normal(generator);
  }
  a(0, 5) = std::nan("");  // skipped
  HorizonBlendFit fit;
  fit.Add(k, a, b, y, 0);
  fit.Add(40, a, a, y, 0);  // identical predictors: weight 1
  HorizonBlend blend;
  ASSERT_TRUE(fit.Fit(&blend).ok());
  ASSERT_EQ(blend.horizons, (std::vector<int>{10, 40}));
  EXPECT_NEAR(blend.weights[0], 0.3, 0.02);
  EXPECT_EQ(blend.weights[1], 1.0);
  double a_sse, b_sse, blend_sse;
  fit.Scores(k, &a_sse, &b_sse, &blend_sse);
  EXPECT_LT(blend_sse, b_sse);
  EXPECT_LT(blend_sse, a_sse);
  // The closed-form blended SSE equals the SSE of the combined predictions.
  const Eigen::MatrixXd combined = blend.Combine(k, a, b);
  double direct = 0.0;
  for (int t = 0; t + k < T; ++t) {
    if (t == 5) continue;
    direct += (combined.col(t) - y.col(t + k)).squaredNorm();
  }
  EXPECT_NEAR(direct, blend_sse, 1e-8 * direct);
  EXPECT_TRUE(std::isnan(combined(0, 5)));  // a not predicted there: a is kept
}

TEST(HorizonBlendTest, WeightsAreClippedAndInterpolated) {
  HorizonBlend blend;
  blend.horizons = {10, 40};
  blend.weights = {1.0, 0.4};
  EXPECT_EQ(blend.WeightAt(1), 1.0);
  EXPECT_NEAR(blend.WeightAt(20), 0.8, 1e-12);
  EXPECT_EQ(blend.WeightAt(120), 0.4);
  EXPECT_EQ(HorizonBlend().WeightAt(7), 1.0);
  // Truth beyond b on the far side from a: the weight clips at 0.
  Eigen::MatrixXd a = Eigen::MatrixXd::Constant(1, 20, 1.0), b = Eigen::MatrixXd::Zero(1, 20);
  Eigen::MatrixXd y = Eigen::MatrixXd::Constant(1, 20, -1.0);
  HorizonBlendFit fit;
  fit.Add(1, a, b, y, 0);
  HorizonBlend clipped;
  ASSERT_TRUE(fit.Fit(&clipped).ok());
  EXPECT_EQ(clipped.weights[0], 0.0);
}

TEST(HorizonBlendTest, JsonRoundTripAndRefusals) {
  HorizonBlend blend;
  blend.horizons = {1, 10, 120};
  blend.weights = {1.0, 0.9, 0.25};
  HorizonBlend back;
  ASSERT_TRUE(HorizonBlend::FromJson(blend.ToJson(), "blend", &back).ok());
  EXPECT_EQ(back.horizons, blend.horizons);
  EXPECT_EQ(back.weights, blend.weights);
  for (const char* bad : {R"({"horizons": [10, 1], "weights": [1, 1]})", R"({"horizons": [1], "weights": [1.5]})",
                          R"({"horizons": [1, 2], "weights": [1]})", R"([1, 2])"}) {
    const Status status = HorizonBlend::FromJson(nlohmann::json::parse(bad), "field blend", &back);
    EXPECT_FALSE(status.ok()) << bad;
    EXPECT_EQ(status.message().rfind("field blend", 0), 0u) << status.message();
  }
  EXPECT_FALSE(HorizonBlendFit().Fit(&back).ok());
}

}  // namespace
}  // namespace slds
