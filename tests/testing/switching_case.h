// Noise-free data of a two-mode switching system with exact contact reset maps, for the
// switching predictors' tests: mode l has training mean length mean_lengths[l] (spread
// stddev) and the data's segments last true_lengths[l] frames, alternating from mode 0.
#ifndef SLDS_TESTS_TESTING_SWITCHING_CASE_H_
#define SLDS_TESTS_TESTING_SWITCHING_CASE_H_

#include <array>
#include <vector>

#include <Eigen/Core>

#include "slds/models/switching_system.h"

namespace slds {
namespace testing {

struct SwitchingCase {
  SwitchingSystem system;
  Eigen::MatrixXd y;
  std::vector<int> switches;
};

SwitchingCase MakeSwitchingCase(int n, int m, int segments, int seed, std::array<int, 2> mean_lengths,
                                std::array<int, 2> true_lengths, double stddev);

}  // namespace testing
}  // namespace slds

#endif  // SLDS_TESTS_TESTING_SWITCHING_CASE_H_
