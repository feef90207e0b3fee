#include "slds/estimation/switching_refinement.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "slds/estimation/invariants.h"
#include "slds/estimation/random_system.h"

namespace slds {
namespace {

// Two modes alternating, each segment from a fresh random initial state, small
// innovations noise.
struct TwoModeData {
  std::vector<AffineStateSpace> truth;
  std::vector<SwitchedRecord> records;
};

TwoModeData MakeTwoModeData(int n, int m, int records, int segments, uint64_t seed) {
  TwoModeData data;
  std::mt19937_64 generator(seed);
  RandomSystemOptions options;
  options.noise_variance = 1e-4;
  options.gain_scale = 0.2;
  for (int l = 0; l < 2; ++l) data.truth.push_back(RandomSeparatedSystem(n, m, options, &generator));
  std::uniform_int_distribution<int> length(35, 45);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int r = 0; r < records; ++r) {
    SwitchedRecord record;
    std::vector<Eigen::MatrixXd> pieces;
    int total = 0;
    for (int s = 0; s < segments; ++s) {
      const int T = length(generator);
      Eigen::VectorXd x0(n);
      for (int k = 0; k < n; ++k) x0(k) = normal(generator);
      pieces.push_back(SimulateWithInnovations(data.truth[s % 2], x0, T, &generator));
      if (s > 0) record.switches.push_back(total);
      total += T;
    }
    record.y.resize(m, total);
    int offset = 0;
    for (const Eigen::MatrixXd& piece : pieces) {
      record.y.middleCols(offset, piece.cols()) = piece;
      offset += static_cast<int>(piece.cols());
    }
    data.records.push_back(record);
  }
  return data;
}

SubspaceOptions StartOptions(int n) {
  SubspaceOptions options;
  options.order = n;
  options.block_rows = 3;
  return options;
}

TEST(SwitchingRefinementTest, JointRefinementRecoversBothModesEigenvalues) {
  const TwoModeData data = MakeTwoModeData(3, 2, 2, 8, 31);
  SwitchingSystem system;
  ASSERT_TRUE(InitializeSwitchingSystem(data.records, 2, StartOptions(3), &system).ok());
  SwitchingRefinementOptions options;
  SwitchingRefinementSummary summary;
  const Status status = RefineSwitchingSystem(data.records, options, &system, &summary);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_LE(summary.final_cost, summary.initial_cost);
  for (int l = 0; l < 2; ++l) {
    EXPECT_LT(MaxRelativeEigenvalueError(data.truth[l].A, system.modes[l].model.A), 0.01)
        << "mode " << l;
    EXPECT_EQ(system.modes[l].initial_states.size(), 8u);
    EXPECT_GE(system.modes[l].length_mean, 35.0);
    EXPECT_LE(system.modes[l].length_mean, 45.0);
  }
  std::string error;
  EXPECT_TRUE(system.IsValid(&error)) << error;
}

TEST(SwitchingRefinementTest, SwitchesOffByOneToThreeFramesReturnToTheTruth) {
  const TwoModeData data = MakeTwoModeData(3, 2, 1, 8, 47);
  std::vector<SwitchedRecord> perturbed = data.records;
  const std::vector<int> offsets = {1, -2, 3, -1, 2, -3, 1};
  for (size_t q = 0; q < perturbed[0].switches.size(); ++q) {
    perturbed[0].switches[q] += offsets[q % offsets.size()];
  }
  SwitchingSystem system;
  ASSERT_TRUE(InitializeSwitchingSystem(perturbed, 2, StartOptions(3), &system).ok());
  SwitchingRefinementOptions options;
  options.refine_switch_times = true;
  options.switch_window = 4;
  SwitchingRefinementSummary summary;
  const Status status = RefineSwitchingSystem(perturbed, options, &system, &summary);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(summary.switches[0], data.records[0].switches) << summary.BriefReport();
  EXPECT_LE(summary.final_cost, summary.initial_cost);
  EXPECT_GE(summary.switches_moved, 7);
}

TEST(SwitchingRefinementTest, RejectsBadRecords) {
  TwoModeData data = MakeTwoModeData(2, 1, 1, 4, 3);
  SwitchingSystem system;
  ASSERT_TRUE(InitializeSwitchingSystem(data.records, 2, StartOptions(2), &system).ok());
  SwitchingRefinementOptions options;
  SwitchingRefinementSummary summary;
  std::vector<SwitchedRecord> bad = data.records;
  bad[0].switches[1] = bad[0].switches[0];
  Status status = RefineSwitchingSystem(bad, options, &system, &summary);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("record 0: switch 1 at frame"), std::string::npos) << status;
  bad = data.records;
  bad[0].y(0, 5) = std::numeric_limits<double>::quiet_NaN();
  status = RefineSwitchingSystem(bad, options, &system, &summary);
  EXPECT_EQ(status.message(), "switching refinement: record 0: non-finite sample");
  status = InitializeSwitchingSystem(data.records, 0, StartOptions(2), &system);
  EXPECT_EQ(status.message(), "switching initialization: num_modes must be >= 1");
}

// Bad input of the issue: segments shorter than 2 i, an order above i m and an unstable
// start predictor give a status naming the problem, never an abort.
TEST(SwitchingRefinementTest, RejectsShortSegmentsHighOrderAndUnstableStart) {
  TwoModeData data = MakeTwoModeData(2, 1, 1, 4, 5);
  SubspaceOptions options = StartOptions(2);
  options.block_rows = 30;  // 2 i = 60 frames > every segment (35-45)
  SwitchingSystem system;
  Status status = InitializeSwitchingSystem(data.records, 2, options, &system);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("switching initialization: mode 0 has no segment of at "
                                  "least 2 i = 60 frames"),
            std::string::npos)
      << status;
  options = StartOptions(2);
  options.order = 4;  // i m = 3
  status = InitializeSwitchingSystem(data.records, 2, options, &system);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("order 4 is above block rows times outputs (i m = 3 x 1 = 3)"),
            std::string::npos)
      << status;
  ASSERT_TRUE(InitializeSwitchingSystem(data.records, 2, StartOptions(2), &system).ok());
  system.modes[1].model.A = 1.1 * Eigen::Matrix2d::Identity();
  system.modes[1].model.K.setZero();
  SwitchingRefinementSummary summary;
  status = RefineSwitchingSystem(data.records, SwitchingRefinementOptions(), &system, &summary);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("mode 1: the initial predictor is unstable (spectral radius "
                                  "of A - K C = 1.1 >= 1)"),
            std::string::npos)
      << status;
}

// The joint problem under the multi-step criterion: the continuous step lowers its own
// criterion, and H = 1 reproduces the one-step joint refinement.
TEST(SwitchingRefinementTest, MultiStepCriterion) {
  const TwoModeData data = MakeTwoModeData(3, 2, 1, 6, 13);
  SwitchingSystem start;
  ASSERT_TRUE(InitializeSwitchingSystem(data.records, 2, StartOptions(3), &start).ok());
  SwitchingRefinementOptions options;
  options.pem.criterion = PredictionCriterion::kMultiStep;
  options.pem.multi_step_horizon = 4;
  options.pem.multi_step_stride = 2;
  SwitchingSystem multi = start;
  SwitchingRefinementSummary summary;
  ASSERT_TRUE(RefineSwitchingSystem(data.records, options, &multi, &summary).ok());
  ASSERT_EQ(summary.continuous_steps.size(), 1u);
  EXPECT_LT(summary.continuous_steps[0].final_cost, summary.continuous_steps[0].initial_cost);
  options.pem.multi_step_horizon = 1;
  options.pem.multi_step_stride = 1;
  SwitchingSystem h1 = start, one = start;
  SwitchingRefinementSummary h1_summary, one_summary;
  ASSERT_TRUE(RefineSwitchingSystem(data.records, options, &h1, &h1_summary).ok());
  ASSERT_TRUE(
      RefineSwitchingSystem(data.records, SwitchingRefinementOptions(), &one, &one_summary).ok());
  EXPECT_NEAR(h1_summary.final_cost, one_summary.final_cost, 1e-9 * one_summary.final_cost);
}

// The tie prior's two limits: lambda = 0 is the free-mode refinement exactly, a huge
// lambda pins A, b, K of every mode to the shared model; in between, the penalized
// optimum trades data cost for distance (for exact minimizers the data cost cannot fall
// and the distance cannot grow as lambda grows).
TEST(SwitchingRefinementTest, TiePriorLimits) {
  const TwoModeData data = MakeTwoModeData(3, 2, 2, 8, 31);
  SwitchingSystem start;
  ASSERT_TRUE(InitializeSwitchingSystem(data.records, 2, StartOptions(3), &start).ok());
  // Shared model: mode 0's start (its coordinates; mode 1 starts elsewhere).
  const AffineStateSpace shared = start.modes[0].model;
  auto refine = [&](double lambda, SwitchingSystem* system, SwitchingRefinementSummary* summary) {
    *system = start;
    SwitchingRefinementOptions options;
    options.pem.max_iterations = 200;
    options.tie_weight = lambda;
    options.shared_model = shared;
    const Status status = RefineSwitchingSystem(data.records, options, system, summary);
    ASSERT_TRUE(status.ok()) << status;
  };
  auto distance = [&](const SwitchingSystem& system) {
    double d = 0.0;
    for (const SwitchingMode& mode : system.modes) {
      d += (mode.model.A - shared.A).squaredNorm() + (mode.model.b - shared.b).squaredNorm() +
           (mode.model.K - shared.K).squaredNorm();
    }
    return std::sqrt(d);
  };
  SwitchingSystem free_modes, zero, mid, pinned;
  SwitchingRefinementSummary free_summary, zero_summary, mid_summary, pinned_summary;
  {
    free_modes = start;
    SwitchingRefinementOptions options;
    options.pem.max_iterations = 200;
    ASSERT_TRUE(RefineSwitchingSystem(data.records, options, &free_modes, &free_summary).ok());
  }
  refine(0.0, &zero, &zero_summary);
  refine(1e-2, &mid, &mid_summary);
  refine(1e8, &pinned, &pinned_summary);
  // lambda = 0 adds no block: the free refinement (to rounding, Ceres runs differ in
  // the last bits).
  EXPECT_NEAR(zero_summary.final_cost, free_summary.final_cost, 1e-9 * free_summary.final_cost);
  for (int l = 0; l < 2; ++l) {
    EXPECT_LT((zero.modes[l].model.A - free_modes.modes[l].model.A).norm(), 1e-6);
  }
  // With a huge lambda the problem is stiff and Ceres stops on its function tolerance
  // before the limit (measured: distance 0.235 from 2.32 free, mode 1 starting in other
  // coordinates); the pin must at least remove most of the distance.
  EXPECT_LT(distance(pinned), 0.2 * distance(zero))
      << "zero " << distance(zero) << " mid " << distance(mid) << ", pinned refinement: "
      << pinned_summary.BriefReport();
  EXPECT_LE(distance(mid), distance(zero) * (1 + 1e-6));
  EXPECT_GE(distance(mid), distance(pinned));
  EXPECT_GE(mid_summary.final_cost, zero_summary.final_cost * (1 - 1e-6));
  EXPECT_LE(mid_summary.final_cost, pinned_summary.final_cost * (1 + 1e-6));
  // A shared model of other dimensions is a clear error.
  SwitchingSystem system = start;
  SwitchingRefinementOptions options;
  options.tie_weight = 1.0;
  SwitchingRefinementSummary summary;
  const Status status = RefineSwitchingSystem(data.records, options, &system, &summary);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("tie_model (n = 0, m = 0) does not match mode 0 (n = 3, m = 2)"),
            std::string::npos)
      << status;
}

}  // namespace
}  // namespace slds
