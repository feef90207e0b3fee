#include "slds/detection/peaks.h"

#include <algorithm>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace slds {
namespace {

// SelectMedian narrows large inputs by a sample; whatever the data, it must return
// Median's number exactly (the same order statistics and the same mean of two).
TEST(PeaksTest, SelectMedianEqualsMedianExactly) {
  std::mt19937_64 generator(31);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<std::vector<double>> cases;
  for (size_t n : {size_t{1}, size_t{2}, size_t{7}, size_t{32768}, size_t{32769},
                   size_t{100000}, size_t{100001}}) {
    std::vector<double> v(n);
    for (double& x : v) x = normal(generator);
    cases.push_back(v);
  }
  // Sorted and reversed: an evenly spaced sample is then exactly the quantiles.
  std::vector<double> sorted = cases.back();
  std::sort(sorted.begin(), sorted.end());
  cases.push_back(sorted);
  cases.push_back(std::vector<double>(sorted.rbegin(), sorted.rend()));
  // Many ties, a constant, and a periodic impulse train whose period divides the
  // sample spacing (the sample sees only the impulses: the bracket misses and it
  // must fall back).
  std::vector<double> ties(200000), constant(50000, 2.5), impulses(409600, 1.0);
  for (size_t k = 0; k < ties.size(); ++k) ties[k] = static_cast<double>(k % 3);
  for (size_t k = 0; k < impulses.size(); k += 100) impulses[k] = 1e6;
  for (size_t k = 1; k < impulses.size(); k += 2) impulses[k] = 0.5 + 1e-6 * (k % 7);
  cases.push_back(ties);
  cases.push_back(constant);
  cases.push_back(impulses);
  for (size_t c = 0; c < cases.size(); ++c) {
    std::vector<double> copy = cases[c];
    EXPECT_EQ(SelectMedian(&copy), Median(cases[c])) << "case " << c;
    // Reordered, not changed.
    std::vector<double> original = cases[c];
    std::sort(copy.begin(), copy.end());
    std::sort(original.begin(), original.end());
    EXPECT_TRUE(copy == original) << "case " << c;
  }
  std::vector<double> empty;
  EXPECT_EQ(SelectMedian(&empty), 0.0);
}

TEST(PeaksTest, RobustThresholdIsMedianPlusKMadOfNonzeroSamples) {
  // Nonzero samples 1 .. 9 (and zeros): median 5, MAD 2 (deviations 0,1,1,2,2,3,3,4,4).
  Eigen::VectorXd signal = Eigen::VectorXd::Zero(15);
  for (int k = 1; k <= 9; ++k) signal(2 + k) = k;
  EXPECT_EQ(RobustThreshold(signal, 3.0, 0.0), 5.0 + 3.0 * 2.0);
  EXPECT_EQ(RobustThreshold(signal, 3.0, 2.0), 18.0);  // 2 x the maximum 9
}

}  // namespace
}  // namespace slds
