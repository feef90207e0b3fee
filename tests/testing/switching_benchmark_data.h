// The data of benchmarks/detection_benchmark.cc, shared with the tests that check the
// detector gives the same switches on it: m x T outputs of two modes (rotations of
// different frequencies mixed into m channels), switching every 97 frames, plus noise
// of 1e-3. Draws from std::rand (Eigen's Random), so successive calls differ.
#ifndef SLDS_TESTS_TESTING_SWITCHING_BENCHMARK_DATA_H_
#define SLDS_TESTS_TESTING_SWITCHING_BENCHMARK_DATA_H_

#include <cmath>

#include <Eigen/Core>

namespace slds {
namespace testing {

inline Eigen::MatrixXd SwitchingBenchmarkData(int m, int T) {
  Eigen::MatrixXd mix = Eigen::MatrixXd::Random(m, 4);
  Eigen::MatrixXd y(m, T);
  Eigen::Vector4d x(1.0, 0.0, 0.5, -0.3);
  const double c0 = std::cos(0.1), s0 = std::sin(0.1), c1 = std::cos(0.23), s1 = std::sin(0.23);
  for (int t = 0; t < T; ++t) {
    const bool mode = (t / 97) % 2 == 1;
    const double c = mode ? c1 : c0, s = mode ? s1 : s0;
    const Eigen::Vector4d next(c * x(0) - s * x(1), s * x(0) + c * x(1),
                               0.99 * x(2) + (mode ? 0.05 : -0.05), 0.98 * x(3));
    x = next;
    y.col(t) = mix * x;
  }
  y += 1e-3 * Eigen::MatrixXd::Random(m, T);
  return y;
}

}  // namespace testing
}  // namespace slds

#endif  // SLDS_TESTS_TESTING_SWITCHING_BENCHMARK_DATA_H_
