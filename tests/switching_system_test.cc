#include "slds/models/switching_system.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "tests/testing/test_util.h"

namespace slds {
namespace {

SwitchingSystem TwoModeSystem(double mean0, double sd0, double mean1, double sd1) {
  std::mt19937_64 generator(17);
  SwitchingSystem system;
  system.modes.resize(2);
  system.modes[0].model = testing::RandomStableSystem(3, 2, &generator);
  system.modes[1].model = testing::RandomStableSystem(4, 2, &generator);
  for (int i = 0; i < 3; ++i) {
    system.modes[0].initial_states.push_back(Eigen::VectorXd::Constant(3, i + 1.0));
    system.modes[1].initial_states.push_back(Eigen::VectorXd::Constant(4, -i - 1.0));
  }
  system.modes[0].length_mean = mean0;
  system.modes[0].length_stddev = sd0;
  system.modes[1].length_mean = mean1;
  system.modes[1].length_stddev = sd1;
  return system;
}

TEST(SwitchingSystemTest, ScheduleRunsEachModeFromItsInitialState) {
  const SwitchingSystem system = TwoModeSystem(10, 1, 12, 1);
  std::vector<ScheduledSegment> schedule = {
      {0, 5, Eigen::VectorXd::Ones(3)}, {1, 7, Eigen::VectorXd::Ones(4)},
      {0, 3, Eigen::VectorXd::Zero(3)}};
  SwitchingTrajectory trajectory;
  ASSERT_TRUE(SimulateSchedule(system, schedule, &trajectory).ok());
  ASSERT_EQ(trajectory.outputs.cols(), 15);
  EXPECT_EQ(trajectory.Switches(), (std::vector<int>{5, 12}));
  EXPECT_EQ(trajectory.modes, (std::vector<int>{0, 1, 0}));
  const Eigen::MatrixXd second = Simulate(system.modes[1].model, Eigen::VectorXd::Ones(4), 7);
  EXPECT_EQ(trajectory.outputs.middleCols(5, 7), second);
}

TEST(SwitchingSystemTest, ScheduleRejectsBadSegments) {
  const SwitchingSystem system = TwoModeSystem(10, 1, 12, 1);
  SwitchingTrajectory trajectory;
  Status status = SimulateSchedule(system, {{2, 5, Eigen::VectorXd::Ones(3)}}, &trajectory);
  EXPECT_NE(status.message().find("segment 0: mode 2 does not exist"), std::string::npos)
      << status.message();
  status = SimulateSchedule(system, {{0, 0, Eigen::VectorXd::Ones(3)}}, &trajectory);
  EXPECT_NE(status.message().find("length must be >= 1"), std::string::npos);
  status = SimulateSchedule(system, {{1, 4, Eigen::VectorXd::Ones(3)}}, &trajectory);
  EXPECT_NE(status.message().find("initial state has size 3, expected 4"), std::string::npos);
}

TEST(SwitchingSystemTest, SameSeedSameOutputDifferentSeedDifferentOutput) {
  const SwitchingSystem system = TwoModeSystem(20, 4, 25, 3);
  SynthesisOptions options;
  options.frames = 500;
  options.seed = 99;
  options.add_innovations = true;
  SwitchingTrajectory first, second, third;
  ASSERT_TRUE(Synthesize(system, options, &first).ok());
  ASSERT_TRUE(Synthesize(system, options, &second).ok());
  EXPECT_EQ(first.outputs, second.outputs);  // bit-identical
  EXPECT_EQ(first.segment_starts, second.segment_starts);
  options.seed = 100;
  ASSERT_TRUE(Synthesize(system, options, &third).ok());
  EXPECT_NE(first.segment_starts, third.segment_starts);
}

TEST(SwitchingSystemTest, SegmentLengthsFollowTheConfiguredStatistics) {
  const double mean0 = 60.0, sd0 = 5.0, mean1 = 40.0, sd1 = 3.0;
  const SwitchingSystem system = TwoModeSystem(mean0, sd0, mean1, sd1);
  SynthesisOptions options;
  options.frames = 200000;
  options.seed = 5;
  SwitchingTrajectory trajectory;
  ASSERT_TRUE(Synthesize(system, options, &trajectory).ok());
  std::vector<double> lengths[2];
  const int segments = static_cast<int>(trajectory.segment_starts.size());
  for (int s = 0; s + 1 < segments; ++s) {  // the last segment is cut at the end
    lengths[trajectory.modes[s]].push_back(trajectory.segment_starts[s + 1] -
                                           trajectory.segment_starts[s]);
    EXPECT_EQ(trajectory.modes[s], s % 2);  // cyclic order
  }
  const double means[2] = {mean0, mean1}, sds[2] = {sd0, sd1};
  for (int l = 0; l < 2; ++l) {
    const int count = static_cast<int>(lengths[l].size());
    ASSERT_GT(count, 1000);
    double sum = 0, sum_sq = 0;
    for (double length : lengths[l]) sum += length;
    const double mean = sum / count;
    for (double length : lengths[l]) sum_sq += (length - mean) * (length - mean);
    const double sd = std::sqrt(sum_sq / (count - 1));
    // Rounding to whole frames adds variance 1/12.
    const double expected_sd = std::sqrt(sds[l] * sds[l] + 1.0 / 12.0);
    EXPECT_NEAR(mean, means[l], 4.0 * expected_sd / std::sqrt(count)) << "mode " << l;
    EXPECT_NEAR(sd, expected_sd, 4.0 * expected_sd / std::sqrt(2.0 * count)) << "mode " << l;
  }
  EXPECT_EQ(trajectory.outputs.cols(), options.frames);
}

TEST(SwitchingSystemTest, SynthesisUsesBankStatesAndDeterministicModes) {
  const SwitchingSystem system = TwoModeSystem(8, 0, 6, 0);
  SynthesisOptions options;
  options.frames = 30;
  SwitchingTrajectory trajectory;
  ASSERT_TRUE(Synthesize(system, options, &trajectory).ok());
  EXPECT_EQ(trajectory.segment_starts, (std::vector<int>{0, 8, 14, 22, 28}));
  for (size_t s = 0; s < trajectory.segment_starts.size(); ++s) {
    const int mode = trajectory.modes[s];
    const int start = trajectory.segment_starts[s];
    const int end = s + 1 < trajectory.segment_starts.size() ? trajectory.segment_starts[s + 1]
                                                             : 30;
    const Eigen::VectorXd& x0 =
        system.modes[mode].initial_states[trajectory.initial_state_indices[s]];
    EXPECT_EQ(trajectory.outputs.middleCols(start, end - start),
              Simulate(system.modes[mode].model, x0, end - start));
  }
}

TEST(SwitchingSystemTest, ValidationNamesTheProblem) {
  SwitchingSystem system;
  std::string error;
  EXPECT_FALSE(system.IsValid(&error));
  EXPECT_NE(error.find("no modes"), std::string::npos);
  system = TwoModeSystem(10, 1, 10, 1);
  system.modes[1].initial_states[2] = Eigen::VectorXd::Ones(2);
  EXPECT_FALSE(system.IsValid(&error));
  EXPECT_NE(error.find("mode 1: initial state 2 has size 2, expected 4"), std::string::npos)
      << error;
  system = TwoModeSystem(10, 1, 10, 1);
  system.modes[0].length_stddev = -1;
  EXPECT_FALSE(system.IsValid(&error));
  EXPECT_NE(error.find("mode 0: segment length"), std::string::npos);
  system = TwoModeSystem(10, 1, 10, 1);
  system.modes[1].model = AffineStateSpace(4, 3);
  EXPECT_FALSE(system.IsValid(&error));
  EXPECT_NE(error.find("mode 1: has 3 outputs, mode 0 has 2"), std::string::npos);
  system = TwoModeSystem(10, 1, 10, 1);
  system.modes[0].model.A(0, 0) = NAN;
  EXPECT_FALSE(system.IsValid(&error));
  EXPECT_NE(error.find("mode 0: model field A has a non-finite"), std::string::npos);
}

TEST(SwitchingSystemTest, SynthesisRejectsEmptyBanksAndBadOptions) {
  SwitchingSystem system = TwoModeSystem(10, 1, 10, 1);
  system.modes[1].initial_states.clear();
  SwitchingTrajectory trajectory;
  Status status = Synthesize(system, SynthesisOptions(), &trajectory);
  EXPECT_NE(status.message().find("mode 1 has an empty initial-state bank"), std::string::npos);
  system = TwoModeSystem(0, 1, 10, 1);
  status = Synthesize(system, SynthesisOptions(), &trajectory);
  EXPECT_NE(status.message().find("mode 0 has no positive mean"), std::string::npos);
  system = TwoModeSystem(10, 1, 10, 1);
  SynthesisOptions options;
  options.frames = 0;
  status = Synthesize(system, options, &trajectory);
  EXPECT_NE(status.message().find("frames must be >= 1"), std::string::npos);
  options = SynthesisOptions();
  options.first_mode = 2;
  status = Synthesize(system, options, &trajectory);
  EXPECT_NE(status.message().find("first_mode 2 does not exist"), std::string::npos);
  options = SynthesisOptions();
  options.min_segment_length = 0;
  status = Synthesize(system, options, &trajectory);
  EXPECT_NE(status.message().find("min_segment_length must be >= 1"), std::string::npos);
}

TEST(SwitchingSystemTest, PrintsItself) {
  const std::string text = TwoModeSystem(10, 1, 12, 2).ToString();
  EXPECT_NE(text.find("2 modes, m = 2"), std::string::npos);
  EXPECT_NE(text.find("segment length 12 +- 2 frames"), std::string::npos);
}

}  // namespace
}  // namespace slds
