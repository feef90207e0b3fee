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

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// The parameter blocks of CreateSegmentResidual for model and x0.
std::vector<Eigen::VectorXd> BlocksOf(const AffineStateSpace& model, const Eigen::VectorXd& x0) {
  std::vector<Eigen::VectorXd> blocks = {
      Eigen::Map<const Eigen::VectorXd>(model.A.data(), model.A.size()), model.b,
      Eigen::Map<const Eigen::VectorXd>(model.C.data(), model.C.size()),
      Eigen::Map<const Eigen::VectorXd>(model.K.data(), model.K.size())};
  if (model.input_dim() > 0) {
    blocks.push_back(Eigen::Map<const Eigen::VectorXd>(model.B.data(), model.B.size()));
    blocks.push_back(Eigen::Map<const Eigen::VectorXd>(model.D.data(), model.D.size()));
  }
  blocks.push_back(x0);
  return blocks;
}

// Residuals and (row-major, per block) Jacobians of cost at blocks.
bool EvaluateWithJacobians(const ceres::CostFunction& cost, std::vector<Eigen::VectorXd>* blocks,
                           Eigen::VectorXd* residuals, std::vector<RowMajor>* jacobians) {
  std::vector<double*> parameters;
  for (Eigen::VectorXd& block : *blocks) parameters.push_back(block.data());
  residuals->resize(cost.num_residuals());
  jacobians->assign(blocks->size(), RowMajor());
  std::vector<double*> pointers;
  for (size_t k = 0; k < blocks->size(); ++k) {
    (*jacobians)[k].resize(cost.num_residuals(), (*blocks)[k].size());
    pointers.push_back((*jacobians)[k].data());
  }
  return cost.Evaluate(parameters.data(), residuals->data(), pointers.data());
}

// Largest difference between cost's Jacobian and central differences, relative to
// 1 + the largest numeric entry of each column.
double WorstNumericJacobianError(const ceres::CostFunction& cost,
                                 std::vector<Eigen::VectorXd> blocks) {
  Eigen::VectorXd residuals;
  std::vector<RowMajor> jacobians;
  EXPECT_TRUE(EvaluateWithJacobians(cost, &blocks, &residuals, &jacobians));
  std::vector<double*> parameters;
  for (Eigen::VectorXd& block : blocks) parameters.push_back(block.data());
  const int R = cost.num_residuals();
  const double h = 1e-6;
  double worst = 0.0;
  for (size_t k = 0; k < blocks.size(); ++k) {
    for (Eigen::Index c = 0; c < blocks[k].size(); ++c) {
      const double saved = blocks[k](c);
      Eigen::VectorXd plus(R), minus(R);
      blocks[k](c) = saved + h;
      EXPECT_TRUE(cost.Evaluate(parameters.data(), plus.data(), nullptr));
      blocks[k](c) = saved - h;
      EXPECT_TRUE(cost.Evaluate(parameters.data(), minus.data(), nullptr));
      blocks[k](c) = saved;
      const Eigen::VectorXd numeric = (plus - minus) / (2 * h);
      worst = std::max(worst, (numeric - jacobians[k].col(c)).cwiseAbs().maxCoeff() /
                                  (1.0 + numeric.cwiseAbs().maxCoeff()));
    }
  }
  return worst;
}

// A random system with p inputs and one T-frame segment of it.
struct RandomSegment {
  AffineStateSpace model;
  std::vector<Eigen::MatrixXd> y, u;
  std::vector<Eigen::VectorXd> x0;
  const Eigen::MatrixXd* inputs() const { return u.empty() || u[0].rows() == 0 ? nullptr : &u[0]; }
};

RandomSegment MakeRandomSegment(int n, int m, int p, int T, std::mt19937_64* generator) {
  RandomSegment segment;
  RandomSystemOptions system_options;
  system_options.input_dim = p;
  system_options.gain_scale = 0.3;
  segment.model = RandomSeparatedSystem(n, m, system_options, generator);
  segment.y = SimulateSegments(segment.model, 1, T, 1.0, true, generator, &segment.x0, &segment.u);
  return segment;
}

// Autodiff Jacobian of the segment residual against central differences, over
// several (n, m, p).
TEST(PredictionErrorTest, AutodiffJacobianMatchesNumericDifferences) {
  struct Size {
    int n, m, p;
  };
  std::mt19937_64 generator(4);
  for (const Size size : {Size{2, 1, 0}, Size{3, 2, 1}, Size{4, 3, 0}}) {
    const RandomSegment segment = MakeRandomSegment(size.n, size.m, size.p, 12, &generator);
    std::unique_ptr<ceres::CostFunction> cost(
        CreateSegmentResidual(&segment.y[0], segment.inputs(), size.n));
    const std::vector<Eigen::VectorXd> blocks = BlocksOf(segment.model, segment.x0[0]);
    ASSERT_EQ(cost->parameter_block_sizes().size(), blocks.size());
    ASSERT_EQ(cost->num_residuals(), size.m * 12);
    EXPECT_LT(WorstNumericJacobianError(*cost, blocks), 1e-7)
        << "n = " << size.n << ", m = " << size.m << ", p = " << size.p;
  }
}

PredictionErrorOptions MultiStep(int horizon, int stride) {
  PredictionErrorOptions options;
  options.criterion = PredictionCriterion::kMultiStep;
  options.multi_step_horizon = horizon;
  options.multi_step_stride = stride;
  return options;
}

// The multi-step residuals are the open-loop errors of PredictAhead (an independent
// implementation in models/), their autodiff Jacobian matches numeric differences, and
// H = 1 with stride 1 is the one-step residual vector exactly.
TEST(PredictionErrorTest, MultiStepResidualsMatchPredictAheadAndNumericDerivatives) {
  struct Case {
    int n, m, p, horizon, stride;
  };
  std::mt19937_64 generator(8);
  for (const Case c : {Case{2, 1, 0, 3, 1}, Case{3, 2, 1, 4, 3}, Case{4, 3, 0, 5, 5}}) {
    const int T = 13;
    const RandomSegment segment = MakeRandomSegment(c.n, c.m, c.p, T, &generator);
    const AffineStateSpace& model = segment.model;
    const std::vector<Eigen::MatrixXd>& y = segment.y;
    const std::vector<Eigen::VectorXd>& x0 = segment.x0;
    const Eigen::MatrixXd* u = segment.inputs();
    std::unique_ptr<ceres::CostFunction> cost(
        CreateSegmentResidual(&y[0], u, c.n, MultiStep(c.horizon, c.stride)));
    ASSERT_EQ(cost->num_residuals(), c.m * MultiStepResiduals(T, c.horizon, c.stride));
    std::vector<Eigen::VectorXd> blocks = BlocksOf(model, x0[0]);
    Eigen::VectorXd r;
    std::vector<RowMajor> jacobians;
    ASSERT_TRUE(EvaluateWithJacobians(*cost, &blocks, &r, &jacobians));
    // r_{t,k} = y[t+k-1] - (k-step prediction from data before t); PredictAhead's column
    // t - 1 with k steps is that prediction for t >= 1.
    const Eigen::MatrixXd no_input;
    int offset = 0;
    double worst = 0.0;
    for (int t = 0; t < T; t += c.stride) {
      for (int k = 1; k <= c.horizon && t + k - 1 < T; ++k, offset += c.m) {
        if (t == 0) continue;
        const Eigen::MatrixXd ahead = PredictAhead(model, y[0], x0[0], k, u ? *u : no_input);
        const Eigen::VectorXd expected = y[0].col(t + k - 1) - ahead.col(t - 1);
        worst = std::max(worst, (r.segment(offset, c.m) - expected).cwiseAbs().maxCoeff());
      }
    }
    EXPECT_EQ(offset, r.size());
    EXPECT_LT(worst, 1e-12);
    EXPECT_LT(WorstNumericJacobianError(*cost, blocks), 1e-7)
        << "n = " << c.n << ", m = " << c.m << ", H = " << c.horizon;
    // H = 1: the one-step residuals, bit for bit.
    std::unique_ptr<ceres::CostFunction> one_step(CreateSegmentResidual(&y[0], u, c.n));
    std::unique_ptr<ceres::CostFunction> h1(CreateSegmentResidual(&y[0], u, c.n, MultiStep(1, 1)));
    Eigen::VectorXd r1, rh;
    std::vector<RowMajor> j1, jh;
    ASSERT_TRUE(EvaluateWithJacobians(*one_step, &blocks, &r1, &j1));
    ASSERT_TRUE(EvaluateWithJacobians(*h1, &blocks, &rh, &jh));
    EXPECT_EQ(r1, rh);
    for (size_t k = 0; k < j1.size(); ++k) EXPECT_EQ(j1[k], jh[k]);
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

// The segment blocks run on num_threads threads, Ceres on one (ParallelSegmentEvaluation):
// every thread count gives the same bits, for each Jacobian method, with a block held
// constant too.
TEST(PredictionErrorTest, ThreadCountsGiveBitIdenticalRefinements) {
  const NoisyProblem problem = MakeProblem(3, 2, 12, 50, 9);
  for (JacobianMethod method : {JacobianMethod::kAutodiff, JacobianMethod::kAnalytic,
                                JacobianMethod::kAnalyticCompressed}) {
    for (bool hold_C : {false, true}) {
      std::vector<AffineStateSpace> reference;
      std::vector<Eigen::VectorXd> reference_x0;
      double reference_cost = 0.0;
      for (int threads : {1, 2, 3, 2}) {
        PredictionErrorOptions options;
        options.jacobian = method;
        options.hold_C = hold_C;
        options.max_iterations = 5;
        options.num_threads = threads;
        std::vector<AffineStateSpace> models = {problem.start.model};
        std::vector<Eigen::VectorXd> x0 = problem.start.initial_states;
        PredictionErrorSummary summary;
        ASSERT_TRUE(RefinePredictionError(problem.segments, options, &models, &x0, &summary).ok());
        ASSERT_LT(summary.final_cost, summary.initial_cost);
        if (reference.empty()) {
          reference = models;
          reference_x0 = x0;
          reference_cost = summary.final_cost;
          continue;
        }
        const std::string where = "threads " + std::to_string(threads) + ", hold_C " +
                                  std::to_string(hold_C) + ", method " +
                                  std::to_string(static_cast<int>(method));
        EXPECT_EQ(summary.final_cost, reference_cost) << where;
        EXPECT_TRUE(models[0].A == reference[0].A && models[0].b == reference[0].b &&
                    models[0].C == reference[0].C && models[0].K == reference[0].K &&
                    models[0].R == reference[0].R) << where;
        for (size_t s = 0; s < x0.size(); ++s) EXPECT_TRUE(x0[s] == reference_x0[s]) << where;
      }
    }
  }
}

// Refines problem's start under options; the cost must go down.
void RefineFromStart(const NoisyProblem& problem, const PredictionErrorOptions& options,
                     std::vector<AffineStateSpace>* models, PredictionErrorSummary* summary) {
  *models = {problem.start.model};
  std::vector<Eigen::VectorXd> x0 = problem.start.initial_states;
  ASSERT_TRUE(RefinePredictionError(problem.segments, options, models, &x0, summary).ok());
  ASSERT_LT(summary->final_cost, summary->initial_cost);
}

// Schur elimination and the whole normal equations are the same Gauss-Newton system:
// the same steps to rounding, so the same refined costs; kAutomatic takes the whole
// system for a few long segments and Schur elimination for many short ones.
TEST(PredictionErrorTest, LinearSolversTakeTheSameSteps) {
  struct Case {
    int segments, frames;
    const char* automatic;
  };
  for (const Case& c : {Case{2, 400, "dense_normal_cholesky"}, Case{40, 30, "dense_schur"}}) {
    const NoisyProblem problem = MakeProblem(4, 2, c.segments, c.frames, 3);
    std::vector<double> costs;
    std::vector<Eigen::MatrixXd> transfer;
    for (LinearSolverChoice solver : {LinearSolverChoice::kDenseSchur, LinearSolverChoice::kDenseNormalCholesky,
                                      LinearSolverChoice::kAutomatic}) {
      PredictionErrorOptions options;
      options.linear_solver = solver;
      options.max_iterations = 6;
      std::vector<AffineStateSpace> models;
      PredictionErrorSummary summary;
      ASSERT_NO_FATAL_FAILURE(RefineFromStart(problem, options, &models, &summary));
      if (solver == LinearSolverChoice::kAutomatic) EXPECT_EQ(summary.linear_solver, c.automatic);
      costs.push_back(summary.final_cost);
      transfer.push_back(MarkovParameters(models[0].A, models[0].C, models[0].K, 6));
    }
    for (size_t k = 1; k < costs.size(); ++k) {
      EXPECT_NEAR(costs[k], costs[0], 1e-9 * costs[0]) << c.segments << " segments, solver " << k;
      EXPECT_LT((transfer[k] - transfer[0]).norm(), 1e-6 * transfer[0].norm()) << c.segments << " segments";
    }
  }
}

// Compressing long segments (their Gram matrix in square-root form) changes no step:
// the same costs after the same iterations, with every block free and with C held
// (Ceres then asks for no Jacobian of C, so the compressed block has zero rows).
TEST(PredictionErrorTest, GramCompressionTakesTheSameSteps) {
  const NoisyProblem problem = MakeProblem(3, 2, 3, 300, 4);
  for (JacobianMethod method : {JacobianMethod::kAutodiff, JacobianMethod::kAnalytic}) {
    for (bool hold_C : {false, true}) {
      std::vector<double> costs;
      std::vector<int> iterations;
      for (bool compress : {false, true}) {
        PredictionErrorOptions options;
        options.jacobian = method;
        options.hold_C = hold_C;
        options.compress_long_segments = compress;
        options.max_iterations = 8;
        std::vector<AffineStateSpace> models;
        PredictionErrorSummary summary;
        ASSERT_NO_FATAL_FAILURE(RefineFromStart(problem, options, &models, &summary));
        costs.push_back(summary.final_cost);
        iterations.push_back(summary.successful_steps);
      }
      EXPECT_NEAR(costs[1], costs[0], 1e-9 * costs[0]) << "hold_C " << hold_C;
      EXPECT_EQ(iterations[1], iterations[0]) << "hold_C " << hold_C;
    }
  }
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

// The analytic (forward-sensitivity) Jacobian equals autodiff to 1e-8 relative and the
// residuals bit for bit, one-step and multi-step, with and without inputs, also when
// Ceres asks only some blocks (constant C, as with a shared C).
TEST(PredictionErrorTest, AnalyticJacobianMatchesAutodiffAndNumericDifferences) {
  struct Case {
    int n, m, p, horizon, stride;
  };
  std::mt19937_64 generator(12);
  for (const Case c : {Case{2, 1, 0, 1, 1}, Case{3, 2, 1, 1, 1}, Case{5, 3, 0, 1, 1},
                       Case{3, 2, 0, 4, 2}, Case{4, 2, 2, 3, 1}, Case{6, 4, 0, 6, 6}}) {
    const int T = 25;
    const RandomSegment segment = MakeRandomSegment(c.n, c.m, c.p, T, &generator);
    const AffineStateSpace& model = segment.model;
    const std::vector<Eigen::MatrixXd>& y = segment.y;
    const std::vector<Eigen::VectorXd>& x0 = segment.x0;
    const Eigen::MatrixXd* u = segment.inputs();
    PredictionErrorOptions options = MultiStep(c.horizon, c.stride);
    std::unique_ptr<ceres::CostFunction> autodiff(CreateSegmentResidual(&y[0], u, c.n, options));
    options.jacobian = JacobianMethod::kAnalytic;
    std::unique_ptr<ceres::CostFunction> analytic(CreateSegmentResidual(&y[0], u, c.n, options));
    ASSERT_EQ(autodiff->num_residuals(), analytic->num_residuals());
    ASSERT_EQ(autodiff->parameter_block_sizes(), analytic->parameter_block_sizes());
    std::vector<Eigen::VectorXd> blocks = BlocksOf(model, x0[0]);
    Eigen::VectorXd r_auto, r_analytic;
    std::vector<RowMajor> j_auto, j_analytic;
    ASSERT_TRUE(EvaluateWithJacobians(*autodiff, &blocks, &r_auto, &j_auto));
    ASSERT_TRUE(EvaluateWithJacobians(*analytic, &blocks, &r_analytic, &j_analytic));
    EXPECT_LT((r_auto - r_analytic).cwiseAbs().maxCoeff(), 1e-13 * (1 + r_auto.cwiseAbs().maxCoeff()));
    double worst = 0.0;
    for (size_t k = 0; k < j_auto.size(); ++k) {
      const double scale = std::max(1.0, j_auto[k].cwiseAbs().maxCoeff());
      worst = std::max(worst, (j_auto[k] - j_analytic[k]).cwiseAbs().maxCoeff() / scale);
    }
    EXPECT_LT(worst, 1e-8) << "n = " << c.n << ", m = " << c.m << ", p = " << c.p
                           << ", H = " << c.horizon;
    EXPECT_LT(WorstNumericJacobianError(*analytic, blocks), 1e-7);
    // Only some blocks asked (C constant): the others are unchanged.
    std::vector<double*> parameters, pointers;
    for (Eigen::VectorXd& block : blocks) parameters.push_back(block.data());
    std::vector<RowMajor> partial(blocks.size());
    for (size_t k = 0; k < blocks.size(); ++k) {
      partial[k] = RowMajor::Zero(analytic->num_residuals(), blocks[k].size());
      pointers.push_back(k == 2 ? nullptr : partial[k].data());
    }
    Eigen::VectorXd r(analytic->num_residuals());
    ASSERT_TRUE(analytic->Evaluate(parameters.data(), r.data(), pointers.data()));
    for (size_t k = 0; k < blocks.size(); ++k) {
      if (k == 2) continue;
      EXPECT_LT((partial[k] - j_analytic[k]).cwiseAbs().maxCoeff(),
                1e-12 * std::max(1.0, j_analytic[k].cwiseAbs().maxCoeff()));
    }
  }
}

// The compressed blocks (the QR of kAnalyticCompressed, the Gram form of
// compress_long_segments over autodiff and analytic Jacobians) are square-root
// information of the uncompressed analytic one: R' R = J' J, R' z = J' r and the same
// cost, so Ceres takes the same steps.
TEST(PredictionErrorTest, CompressedBlockHasTheSameNormalEquationsAndCost) {
  std::mt19937_64 generator(14);
  for (const int horizon : {1, 3}) {
   for (const JacobianMethod method : {JacobianMethod::kAnalyticCompressed, JacobianMethod::kAnalytic,
                                       JacobianMethod::kAutodiff}) {
    const RandomSegment segment = MakeRandomSegment(3, 2, 0, 300, &generator);
    PredictionErrorOptions options = MultiStep(horizon, 2);
    options.jacobian = JacobianMethod::kAnalytic;
    options.compress_long_segments = false;
    std::unique_ptr<ceres::CostFunction> analytic(
        CreateSegmentResidual(&segment.y[0], nullptr, 3, options));
    ASSERT_EQ(analytic->num_residuals(), 2 * MultiStepResiduals(300, horizon, 2));
    options.jacobian = method;
    options.compress_long_segments = true;
    std::unique_ptr<ceres::CostFunction> compressed(
        CreateSegmentResidual(&segment.y[0], nullptr, 3, options));
    ASSERT_EQ(compressed->num_residuals(), 9 + 3 + 6 + 6 + 3 + 1);
    std::vector<Eigen::VectorXd> blocks = BlocksOf(segment.model, segment.x0[0]);
    Eigen::VectorXd r, z;
    std::vector<RowMajor> J, R;
    ASSERT_TRUE(EvaluateWithJacobians(*analytic, &blocks, &r, &J));
    ASSERT_TRUE(EvaluateWithJacobians(*compressed, &blocks, &z, &R));
    EXPECT_NEAR(z.squaredNorm(), r.squaredNorm(), 1e-12 * r.squaredNorm());
    // Rounding relative to the whole augmented Gram matrix [J r]' [J r] (the scale of
    // the factorization's and of Ceres's own sums).
    double gram_norm = r.squaredNorm();
    for (const RowMajor& a : J) gram_norm += (a.transpose() * a).squaredNorm() + (a.transpose() * r).squaredNorm();
    gram_norm = std::sqrt(gram_norm);
    for (size_t a = 0; a < J.size(); ++a) {
      const Eigen::VectorXd g = J[a].transpose() * r;
      EXPECT_LT((R[a].transpose() * z - g).norm(), 1e-12 * gram_norm) << static_cast<int>(method);
      for (size_t b = 0; b < J.size(); ++b) {
        const Eigen::MatrixXd G = J[a].transpose() * J[b];
        EXPECT_LT((R[a].transpose() * R[b] - G).norm(), 1e-12 * gram_norm) << static_cast<int>(method);
      }
    }
    // Without Jacobians only the cost matters.
    std::vector<double*> parameters;
    for (Eigen::VectorXd& block : blocks) parameters.push_back(block.data());
    Eigen::VectorXd cost_only(compressed->num_residuals());
    ASSERT_TRUE(compressed->Evaluate(parameters.data(), cost_only.data(), nullptr));
    EXPECT_NEAR(cost_only.squaredNorm(), r.squaredNorm(), 1e-12 * r.squaredNorm());
   }
  }
}

TEST(PredictionErrorTest, MultiStepHorizonOneIsOneStepPem) {
  const NoisyProblem problem = MakeProblem(3, 2, 8, 50, 21);
  std::vector<AffineStateSpace> one_models = {problem.start.model}, multi_models = one_models;
  std::vector<Eigen::VectorXd> one_x0, multi_x0;
  PredictionErrorOptions options;
  options.max_iterations = 5;
  PredictionErrorOptions multi = MultiStep(1, 1);
  multi.max_iterations = 5;
  PredictionErrorSummary one_summary, multi_summary;
  ASSERT_TRUE(RefinePredictionError(problem.segments, options, &one_models, &one_x0, &one_summary).ok());
  ASSERT_TRUE(
      RefinePredictionError(problem.segments, multi, &multi_models, &multi_x0, &multi_summary).ok());
  // The residual vectors are equal bit for bit (above); two Ceres runs of the same
  // problem already differ in the last bits (Eigen's vectorized paths depend on the
  // alignment of Ceres's buffers), so the solutions are compared to rounding.
  EXPECT_NEAR(one_summary.final_cost, multi_summary.final_cost, 1e-12 * one_summary.final_cost);
  EXPECT_LT((one_models[0].A - multi_models[0].A).norm(), 1e-12);
  EXPECT_LT((one_models[0].K - multi_models[0].K).norm(), 1e-12);
}

// Refining under the multi-step criterion lowers it below what one-step PEM reaches on
// the same data (each optimizes its own criterion from the same start), and the summary's
// costs are the criterion evaluated at the models and initial states returned.
TEST(PredictionErrorTest, MultiStepRefinementLowersItsCriterion) {
  const NoisyProblem problem = MakeProblem(3, 2, 10, 60, 23);
  PredictionErrorOptions multi = MultiStep(5, 2);
  multi.max_iterations = 100;
  PredictionErrorOptions one;
  one.max_iterations = 100;
  std::vector<AffineStateSpace> multi_models = {problem.start.model}, one_models = multi_models;
  std::vector<Eigen::VectorXd> multi_x0, one_x0;
  PredictionErrorSummary multi_summary, one_summary;
  ASSERT_TRUE(
      RefinePredictionError(problem.segments, multi, &multi_models, &multi_x0, &multi_summary).ok());
  ASSERT_TRUE(RefinePredictionError(problem.segments, one, &one_models, &one_x0, &one_summary).ok());
  EXPECT_LT(multi_summary.final_cost, multi_summary.initial_cost);
  double check = 0.0, one_on_multi = 0.0;
  ASSERT_TRUE(CriterionCost(problem.segments, multi_models, multi_x0, multi, &check).ok());
  EXPECT_NEAR(check, multi_summary.final_cost, 1e-12 * check);
  ASSERT_TRUE(CriterionCost(problem.segments, one_models, one_x0, multi, &one_on_multi).ok());
  EXPECT_LE(multi_summary.final_cost, one_on_multi * (1 + 1e-9));
  PredictionErrorOptions bad = multi;
  bad.multi_step_horizon = 0;
  std::string error;
  EXPECT_FALSE(bad.IsValid(&error));
  EXPECT_EQ(error, "multi_step_horizon and multi_step_stride must be >= 1");
}

}  // namespace
}  // namespace slds
