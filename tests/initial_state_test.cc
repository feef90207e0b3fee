#include "slds/estimation/initial_state.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "slds/estimation/random_system.h"

namespace slds {
namespace {

// Noise-free record: the simulation x0 and the predictor x0 are both the true one (the
// predictor's innovations vanish), over several (n, m).
TEST(InitialStateTest, RecoversTheTrueInitialStateOfNoiseFreeData) {
  std::mt19937_64 generator(17);
  for (const auto& [n, m] : std::vector<std::pair<int, int>>{{2, 1}, {4, 2}, {6, 3}}) {
    SCOPED_TRACE("n = " + std::to_string(n) + ", m = " + std::to_string(m));
    const AffineStateSpace model = RandomSeparatedSystem(n, m, RandomSystemOptions(), &generator);
    const Eigen::VectorXd x0 = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
    const Eigen::MatrixXd y = Simulate(model, x0, 40);
    for (bool use_gain : {false, true}) {
      InitialStateResult result;
      ASSERT_TRUE(EstimateInitialState(model, y, Eigen::MatrixXd(), use_gain, &result).ok());
      EXPECT_EQ(result.rank, n);
      EXPECT_LT((result.x0 - x0).norm(), 1e-8 * x0.norm());
      EXPECT_LT(result.cost, 1e-16);
      EXPECT_NEAR(MeanFitPercent(y, result.outputs), 100.0, 1e-6);
    }
  }
}

TEST(InitialStateTest, FitPercentFollowsTheCompareConvention) {
  Eigen::MatrixXd y(1, 4), yhat(1, 4);
  y << 1.0, 2.0, 3.0, 4.0;   // |y - mean| = sqrt(5)
  yhat << 1.0, 2.0, 3.0, 5.0;  // |y - yhat| = 1
  EXPECT_NEAR(FitPercent(y, yhat)(0), 100.0 * (1.0 - 1.0 / std::sqrt(5.0)), 1e-12);
}

TEST(InitialStateTest, RejectsNonFiniteSamplesAndShapeMismatch) {
  std::mt19937_64 generator(2);
  const AffineStateSpace model = RandomSeparatedSystem(2, 1, RandomSystemOptions(), &generator);
  Eigen::MatrixXd y = Simulate(model, Eigen::Vector2d(1.0, 0.0), 20);
  InitialStateResult result;
  Eigen::MatrixXd bad = y;
  bad(0, 7) = std::numeric_limits<double>::quiet_NaN();
  Status status = EstimateInitialState(model, bad, Eigen::MatrixXd(), false, &result);
  EXPECT_EQ(status.message(), "initial state: record has a non-finite sample");
  status = EstimateInitialState(model, Eigen::MatrixXd::Zero(2, 20), Eigen::MatrixXd(), false,
                                &result);
  EXPECT_EQ(status.message(), "initial state: record has 2 output rows, the model has 1");
  status = EstimateInitialState(model, Eigen::MatrixXd::Zero(1, 0), Eigen::MatrixXd(), true,
                                &result);
  EXPECT_EQ(status.message(), "initial state: empty record");
}

}  // namespace
}  // namespace slds
