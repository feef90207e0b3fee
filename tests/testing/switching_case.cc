#include "tests/testing/switching_case.h"

#include <random>

#include <gtest/gtest.h>

#include "tests/testing/test_util.h"

namespace slds {
namespace testing {

SwitchingCase MakeSwitchingCase(int n, int m, int segments, int seed, std::array<int, 2> mean_lengths,
                                std::array<int, 2> true_lengths, double stddev) {
  std::mt19937_64 generator(seed);
  SwitchingCase result;
  result.system.modes.resize(2);
  for (int l = 0; l < 2; ++l) {
    SwitchingMode& mode = result.system.modes[l];
    mode.model = RandomStableSystem(n, m, &generator, 0.5, 0.97);
    mode.length_mean = mean_lengths[l];
    mode.length_stddev = stddev;
    mode.reset_matrix = 0.3 * Eigen::MatrixXd::Random(n, n);
    mode.reset_offset = Eigen::VectorXd::Random(n);
  }
  const Eigen::VectorXd first_x0 = Eigen::VectorXd::Random(n);
  result.system.modes[0].initial_states = {first_x0};
  result.system.modes[1].initial_states = {Eigen::VectorXd::Zero(n)};
  std::vector<ScheduledSegment> schedule;
  Eigen::VectorXd x0 = first_x0;
  for (int s = 0; s < segments; ++s) {
    const int mode = s % 2;
    schedule.push_back({mode, true_lengths[mode], x0});
    const AffineStateSpace& model = result.system.modes[mode].model;
    Eigen::MatrixXd states;
    Simulate(model, x0, true_lengths[mode], Eigen::MatrixXd(), &states);
    const Eigen::VectorXd x_end = model.A * states.rightCols(1) + model.b;
    x0 = result.system.modes[mode].reset_matrix * x_end + result.system.modes[mode].reset_offset;
  }
  SwitchingTrajectory trajectory;
  EXPECT_TRUE(SimulateSchedule(result.system, schedule, &trajectory).ok());
  result.y = trajectory.outputs;
  result.switches = trajectory.Switches();
  return result;
}

}  // namespace testing
}  // namespace slds
