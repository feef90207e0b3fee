#include "slds/models/cycle_stability.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "slds/base/numerics.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

// Two modes with random dynamics (one unstable on its own) and random reset maps.
SwitchingSystem RandomCycle(int n, int m, int seed, double scale) {
  std::mt19937_64 generator(seed);
  SwitchingSystem system;
  system.modes.resize(2);
  const double means[2] = {11.0, 7.0};
  for (int l = 0; l < 2; ++l) {
    SwitchingMode& mode = system.modes[l];
    mode.model = testing::RandomStableSystem(n, m, &generator, 0.5, 0.97);
    mode.model.A *= scale;
    mode.length_mean = means[l];
    mode.length_stddev = 1.4;
    mode.reset_matrix = Eigen::MatrixXd::Identity(n, n) + 0.4 * Eigen::MatrixXd::Random(n, n);
    mode.reset_offset = Eigen::VectorXd::Random(n);
  }
  return system;
}

Eigen::MatrixXd Power(const Eigen::MatrixXd& A, int k) {
  Eigen::MatrixXd result = Eigen::MatrixXd::Identity(A.rows(), A.cols());
  for (int j = 0; j < k; ++j) result = A * result;
  return result;
}

TEST(CycleStability, CycleRadiusIsTheProductOfRunsAndResets) {
  for (int n : {2, 5}) {
    const SwitchingSystem system = RandomCycle(n, 1, 3 + n, 1.05);
    CycleStability stability;
    ASSERT_TRUE(AnalyzeCycleStability(system, &stability).ok());
    const Eigen::MatrixXd M = system.modes[1].reset_matrix * Power(system.modes[1].model.A, 7) *
                              system.modes[0].reset_matrix * Power(system.modes[0].model.A, 11);
    EXPECT_NEAR(stability.cycle_radius, SpectralRadius(M), 1e-10 * (1 + SpectralRadius(M)));
    EXPECT_EQ(stability.cycle_frames, 18);
    EXPECT_GE(stability.worst_cycle_radius, stability.cycle_radius);
    ASSERT_EQ(stability.mode_radius.size(), 2u);
    EXPECT_NEAR(stability.mode_radius[0], system.modes[0].model.SpectralRadius(), 1e-12);
  }
}

TEST(CycleStability, ModeWithoutResetMapRestartsSoTheCycleIsZero) {
  SwitchingSystem system = RandomCycle(3, 2, 5, 1.2);
  system.modes[0].reset_matrix.resize(0, 0);
  system.modes[0].reset_offset.resize(0);
  CycleStability stability;
  ASSERT_TRUE(AnalyzeCycleStability(system, &stability).ok());
  EXPECT_EQ(stability.worst_cycle_radius, 0.0);
}

TEST(CycleStability, ContractionReachesTheBoundExactlyAndKeepsTheMeanPrediction) {
  for (int n : {3, 6}) {
    SwitchingSystem system = RandomCycle(n, 2, 11 + n, 1.3);
    CycleStability before;
    ASSERT_TRUE(AnalyzeCycleStability(system, &before).ok());
    ASSERT_GT(before.worst_cycle_radius, 0.95) << "the case must start unstable";
    const SwitchingSystem original = system;
    std::vector<Eigen::VectorXd> means = {Eigen::VectorXd::Random(n), Eigen::VectorXd::Random(n)};
    double gamma = 0.0;
    ASSERT_TRUE(ContractSwitchingSystem(means, 0.95, &system, &gamma).ok());
    EXPECT_LT(gamma, 1.0);
    CycleStability after;
    ASSERT_TRUE(AnalyzeCycleStability(system, &after).ok());
    // rho scales by gamma^N exactly, and the binding combination lands on the bound.
    EXPECT_NEAR(after.worst_cycle_radius, 0.95, 1e-8);
    EXPECT_NEAR(after.cycle_radius, before.cycle_radius * std::pow(gamma, before.cycle_frames),
                1e-9 * before.cycle_radius);
    for (int l = 0; l < 2; ++l) {
      const AffineStateSpace& a = original.modes[l].model;
      const AffineStateSpace& b = system.modes[l].model;
      EXPECT_LT((a.A * means[l] + a.b - b.A * means[l] - b.b).norm(), 1e-12);
    }
    // Already stable: untouched.
    const SwitchingSystem stable = system;
    ASSERT_TRUE(ContractSwitchingSystem(means, 0.99, &system, &gamma).ok());
    EXPECT_EQ(gamma, 1.0);
    EXPECT_EQ((system.modes[0].model.A - stable.modes[0].model.A).norm(), 0.0);
  }
}

TEST(CycleStability, LinearContractionOverACycle) {
  std::mt19937_64 generator(2);
  AffineStateSpace model = testing::RandomStableSystem(4, 2, &generator, 0.5, 0.9);
  model.A *= 1.01 / model.SpectralRadius();
  const Eigen::VectorXd mean = Eigen::VectorXd::Random(4);
  const Eigen::VectorXd before = model.A * mean + model.b;
  double gamma = 0.0;
  ASSERT_TRUE(ContractLinearModel(mean, 0.95, 60, &model, &gamma).ok());
  EXPECT_NEAR(LinearCycleRadius(model, 60), 0.95, 1e-9);
  EXPECT_LT((model.A * mean + model.b - before).norm(), 1e-12);
}

TEST(CycleStability, BadArgumentsAreStatuses) {
  SwitchingSystem system = RandomCycle(3, 1, 1, 1.0);
  double gamma = 0.0;
  EXPECT_FALSE(ContractSwitchingSystem({Eigen::VectorXd::Zero(3)}, 0.95, &system, &gamma).ok());
  EXPECT_FALSE(ContractSwitchingSystem({Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)}, 1.5,
                                       &system, &gamma).ok());
  AffineStateSpace model(3, 1);
  EXPECT_FALSE(ContractLinearModel(Eigen::VectorXd::Zero(2), 0.9, 10, &model, &gamma).ok());
}

}  // namespace
}  // namespace slds
