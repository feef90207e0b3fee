#include "slds/base/numerics.h"

#include <cmath>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "slds/detection/peaks.h"

namespace slds {
namespace {

TEST(NumericsTest, SpectralRadiusOfARotationTimesAScale) {
  // 0.9 (cos t, -sin t; sin t, cos t) has eigenvalues 0.9 e^{+-it}: radius 0.9 exactly.
  const double t = 0.3;
  Eigen::MatrixXd A(2, 2);
  A << std::cos(t), -std::sin(t), std::sin(t), std::cos(t);
  EXPECT_NEAR(SpectralRadius(0.9 * A), 0.9, 1e-14);
  // A triangular matrix: its diagonal, largest modulus -1.2.
  Eigen::MatrixXd T(3, 3);
  T << 0.5, 3.0, 1.0, 0.0, -1.2, 2.0, 0.0, 0.0, 0.1;
  EXPECT_NEAR(SpectralRadius(T), 1.2, 1e-12);
  EXPECT_EQ(SpectralRadius(Eigen::MatrixXd(0, 0)), 0.0);
}

TEST(NumericsTest, MedianOddEvenEmpty) {
  EXPECT_EQ(Median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_EQ(Median({4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_EQ(Median({}), 0.0);
}

TEST(NumericsTest, UpperMedianIsAnObservedValue) {
  EXPECT_EQ(UpperMedian({3.0, 1.0, 2.0}), 2.0);       // odd: the median
  EXPECT_EQ(UpperMedian({4.0, 1.0, 3.0, 2.0}), 3.0);  // even: the upper middle value
  EXPECT_EQ(UpperMedian({7.0}), 7.0);
  EXPECT_EQ(UpperMedian({}), 0.0);
}

TEST(NumericsTest, MeanAndSampleStddev) {
  double mean = -1.0, stddev = -1.0;
  MeanAndStddev({66.0, 68.0, 70.0}, &mean, &stddev);
  EXPECT_DOUBLE_EQ(mean, 68.0);
  EXPECT_DOUBLE_EQ(stddev, 2.0);  // sqrt((4 + 0 + 4) / 2)
  MeanAndStddev({5.0}, &mean, &stddev);
  EXPECT_EQ(mean, 5.0);
  EXPECT_EQ(stddev, 0.0);
  MeanAndStddev({}, &mean, &stddev);
  EXPECT_EQ(mean, 0.0);
  EXPECT_EQ(stddev, 0.0);
}

TEST(NumericsTest, PeakPickingReportsBadOptionsAsAStatus) {
  Eigen::VectorXd signal(7);
  signal << 0, 1, 0, 0, 3, 0, 0;
  std::vector<int> peaks = {42};
  PeakOptions options;
  options.window = 4;  // must be odd
  const Status status = FindWindowPeaks(signal, options, &peaks);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(),
            "peak options: window must be an odd number of frames >= 1, got 4");
  EXPECT_EQ(peaks, std::vector<int>({42}));
  options.window = 3;
  options.threshold = 0.5;
  ASSERT_TRUE(FindWindowPeaks(signal, options, &peaks).ok());
  EXPECT_EQ(peaks, std::vector<int>({1, 4}));
}

}  // namespace
}  // namespace slds
