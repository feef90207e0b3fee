// A synthetic gait for the detector tests: hip h = -30 sin(w t) (flexion negative), knee
// k = 30 + 30 cos(w t + 0.3) peaking in swing, the right leg half a stride later, so the
// shank h + k is most forward (minimum) once per stride. Rows h_L, h_R, k_L, k_R.
#ifndef SLDS_TESTS_TESTING_SYNTHETIC_GAIT_H_
#define SLDS_TESTS_TESTING_SYNTHETIC_GAIT_H_

#include <cmath>

#include <Eigen/Core>

namespace slds {
namespace testing {

inline Eigen::MatrixXd SyntheticGaitAngles(int T, double stride) {
  Eigen::MatrixXd angles(4, T);
  const double w = 2.0 * M_PI / stride;
  for (int t = 0; t < T; ++t) {
    for (int side = 0; side < 2; ++side) {
      const double phase = w * t + side * M_PI;
      angles(side, t) = -30.0 * std::sin(phase);
      angles(2 + side, t) = 30.0 + 30.0 * std::cos(phase + 0.3);
    }
  }
  return angles;
}

}  // namespace testing
}  // namespace slds

#endif  // SLDS_TESTS_TESTING_SYNTHETIC_GAIT_H_
