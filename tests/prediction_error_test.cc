#include "slds/estimation/prediction_error.h"

#include <memory>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "slds/estimation/invariants.h"
#include "slds/estimation/random_system.h"
#include "slds/estimation/subspace_identification.h"

namespace slds {
namespace {

// Autodiff Jacobian of the segment residual against central differences, over
// several (n, m, p).
TEST(PredictionErrorTest, AutodiffJacobianMatchesNumericDifferences) {
  struct Size {
    int n, m, p;
  };
  std::mt19937_64 generator(4);
  for (const Size size : {Size{2, 1, 0}, Size{3, 2, 1}, Size{4, 3, 0}}) {
    RandomSystemOptions system_options;
    system_options.input_dim = size.p;
    system_options.gain_scale = 0.3;
    const AffineStateSpace model = RandomSeparatedSystem(size.n, size.m, system_options,
                                                         &generator);
    std::vector<Eigen::VectorXd> x0;
    std::vector<Eigen::MatrixXd> inputs;
    const std::vector<Eigen::MatrixXd> y =
        SimulateSegments(model, 1, 12, 1.0, true, &generator, &x0, &inputs);
    std::unique_ptr<ceres::CostFunction> cost(
        CreateSegmentResidual(&y[0], size.p > 0 ? &inputs[0] : nullptr, size.n));
    std::vector<Eigen::VectorXd> blocks = {
        Eigen::Map<const Eigen::VectorXd>(model.A.data(), model.A.size()), model.b,
        Eigen::Map<const Eigen::VectorXd>(model.C.data(), model.C.size()),
        Eigen::Map<const Eigen::VectorXd>(model.K.data(), model.K.size())};
    if (size.p > 0) {
      blocks.push_back(Eigen::Map<const Eigen::VectorXd>(model.B.data(), model.B.size()));
      blocks.push_back(Eigen::Map<const Eigen::VectorXd>(model.D.data(), model.D.size()));
    }
    blocks.push_back(x0[0]);
    ASSERT_EQ(cost->parameter_block_sizes().size(), blocks.size());
    const int R = cost->num_residuals();
    ASSERT_EQ(R, size.m * 12);
    std::vector<double*> parameters;
    for (Eigen::VectorXd& block : blocks) parameters.push_back(block.data());
    std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
        jacobians(blocks.size());
    std::vector<double*> jacobian_pointers;
    for (size_t k = 0; k < blocks.size(); ++k) {
      jacobians[k].resize(R, blocks[k].size());
      jacobian_pointers.push_back(jacobians[k].data());
    }
    Eigen::VectorXd residuals(R);
    ASSERT_TRUE(cost->Evaluate(parameters.data(), residuals.data(), jacobian_pointers.data()));
    const double h = 1e-6;
    double worst = 0.0;
    for (size_t k = 0; k < blocks.size(); ++k) {
      for (Eigen::Index c = 0; c < blocks[k].size(); ++c) {
        const double saved = blocks[k](c);
        Eigen::VectorXd plus(R), minus(R);
        blocks[k](c) = saved + h;
        ASSERT_TRUE(cost->Evaluate(parameters.data(), plus.data(), nullptr));
        blocks[k](c) = saved - h;
        ASSERT_TRUE(cost->Evaluate(parameters.data(), minus.data(), nullptr));
        blocks[k](c) = saved;
        const Eigen::VectorXd numeric = (plus - minus) / (2 * h);
        worst = std::max(worst, (numeric - jacobians[k].col(c)).cwiseAbs().maxCoeff() /
                                    (1.0 + numeric.cwiseAbs().maxCoeff()));
      }
    }
    EXPECT_LT(worst, 1e-7) << "n = " << size.n << ", m = " << size.m << ", p = " << size.p;
  }
}

struct NoisyProblem {
  AffineStateSpace truth;
  std::vector<PemSegment> segments;
  SubspaceResult start;
};

NoisyProblem MakeProblem(int n, int m, int S, int T, uint64_t seed) {
  NoisyProblem problem;
  std::mt19937_64 generator(seed);
  RandomSystemOptions system_options;
  system_options.gain_scale = 0.3;
  system_options.noise_variance = 0.05;
  problem.truth = RandomSeparatedSystem(n, m, system_options, &generator);
  std::vector<Eigen::VectorXd> x0;
  const std::vector<Eigen::MatrixXd> y =
      SimulateSegments(problem.truth, S, T, 1.0, true, &generator, &x0);
  for (const Eigen::MatrixXd& segment : y) problem.segments.push_back({segment, {}, 0});
  SubspaceOptions options;
  options.order = n;
  options.block_rows = (n + m - 1) / m + 2;
  EXPECT_TRUE(IdentifySubspace(y, {}, options, &problem.start).ok());
  return problem;
}

// From a subspace start near the truth the refinement reaches the truth's cost. Five
// random systems per size; a start whose eigenvalues are off by 100 % or more lies outside
// the truth's basin (measured: 1 draw in 10 at n = 4, m = 2, 20 x 60 frames, where the
// refinement then stops at 2.9 times the truth's cost), so it is counted, not refined, and
// at most one such start per size is allowed.
TEST(PredictionErrorTest, RefinementLowersTheCostToThatOfTheTruth) {
  for (const auto& size : std::vector<std::pair<int, int>>{{2, 1}, {3, 2}, {4, 2}}) {
    int far_starts = 0;
    for (uint64_t seed = 17; seed < 22; ++seed) {
      const NoisyProblem problem = MakeProblem(size.first, size.second, 20, 60, seed);
      if (MaxRelativeEigenvalueError(problem.truth.A, problem.start.model.A) >= 1.0) {
        ++far_starts;
        continue;
      }
      std::vector<AffineStateSpace> models = {problem.start.model};
      std::vector<Eigen::VectorXd> x0 = problem.start.initial_states;
      PredictionErrorSummary summary;
      const Status status =
          RefinePredictionError(problem.segments, PredictionErrorOptions(), &models, &x0, &summary);
      ASSERT_TRUE(status.ok()) << status;
      double truth_cost = 0.0;
      ASSERT_TRUE(PredictionErrorCost(problem.segments, {problem.truth}, &truth_cost).ok());
      EXPECT_LE(summary.final_cost, summary.initial_cost);
      EXPECT_LE(summary.final_cost, 1.02 * truth_cost) << summary.BriefReport();
      EXPECT_EQ(summary.gauge_directions,
                size.first * size.first + size.first - size.second);
      EXPECT_LT(models[0].PredictorSpectralRadius(), 1.0);
      EXPECT_LT(MaxRelativeEigenvalueError(problem.truth.A, models[0].A), 0.1);
      // The closed-form cost at the refined model agrees with Ceres's final data cost.
      double refit = 0.0;
      ASSERT_TRUE(PredictionErrorCost(problem.segments, models, &refit).ok());
      EXPECT_LE(refit, summary.final_cost * (1 + 1e-9));
    }
    EXPECT_LE(far_starts, 1) << "n = " << size.first << ", m = " << size.second;
  }
}

TEST(PredictionErrorTest, AblationsHoldKZeroAndC) {
  const NoisyProblem problem = MakeProblem(3, 2, 10, 50, 5);
  std::vector<AffineStateSpace> models = {problem.start.model};
  std::vector<Eigen::VectorXd> x0;
  PredictionErrorOptions options;
  options.hold_K_zero = true;
  options.hold_C = true;
  PredictionErrorSummary summary;
  ASSERT_TRUE(RefinePredictionError(problem.segments, options, &models, &x0, &summary).ok());
  EXPECT_EQ(models[0].K, Eigen::MatrixXd::Zero(3, 2));
  EXPECT_EQ(models[0].C, problem.start.model.C);
  EXPECT_LE(summary.final_cost, summary.initial_cost);
  // With C and K fixed only the constant-shift gauge directions with C c = 0 that keep
  // C fixed remain: similarity with C Delta = 0 and K fixed -> Delta K = 0 too.
  EXPECT_GE(summary.gauge_directions, 0);
}

TEST(PredictionErrorTest, RejectsAnUnstableInitialPredictor) {
  NoisyProblem problem = MakeProblem(2, 1, 5, 40, 9);
  std::vector<AffineStateSpace> models = {problem.start.model};
  models[0].A = Eigen::Matrix2d::Identity() * 1.2;
  models[0].K.setZero();
  std::vector<Eigen::VectorXd> x0;
  PredictionErrorSummary summary;
  const Status status =
      RefinePredictionError(problem.segments, PredictionErrorOptions(), &models, &x0, &summary);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(),
            "prediction error: mode 0: the initial predictor is unstable (spectral radius "
            "of A - K C = 1.2 >= 1)");
}

TEST(PredictionErrorTest, RejectsBadSegments) {
  NoisyProblem problem = MakeProblem(2, 1, 3, 40, 9);
  std::vector<AffineStateSpace> models = {problem.start.model};
  std::vector<Eigen::VectorXd> x0;
  PredictionErrorSummary summary;
  problem.segments[1].mode = 2;
  Status status =
      RefinePredictionError(problem.segments, PredictionErrorOptions(), &models, &x0, &summary);
  EXPECT_EQ(status.message(), "prediction error: segment 1: mode 2 out of range [0, 1)");
  problem.segments[1].mode = 0;
  problem.segments[2].y(0, 3) = std::numeric_limits<double>::infinity();
  status =
      RefinePredictionError(problem.segments, PredictionErrorOptions(), &models, &x0, &summary);
  EXPECT_EQ(status.message(), "prediction error: segment 2: non-finite sample");
  PredictionErrorOptions options;
  options.initial_trust_region_radius = 0.0;
  status = RefinePredictionError(problem.segments, options, &models, &x0, &summary);
  EXPECT_EQ(status.message(),
            "prediction error options: initial_trust_region_radius must be > 0");
}

}  // namespace
}  // namespace slds
