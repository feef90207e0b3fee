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

}  // namespace
}  // namespace slds
