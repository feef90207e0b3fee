#include "slds/gait/paired_bootstrap.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "slds/base/random.h"
#include "slds/gait/predictive_intervals.h"

namespace slds {
namespace {

// Units whose squared errors differ by a known amount: the interval contains the true
// difference and has the width the sampling spread predicts.
TEST(PairedBootstrapTest, IntervalCoversTheDifferenceAndIsReproducible) {
  std::mt19937_64 generator(2);
  std::vector<PairedUnit> units;
  for (int c = 0; c < 40; ++c) {
    const double scale = 1.0 + DrawUniform(&generator);  // clips differ in difficulty
    units.push_back({100.0 * scale * 1.21, 100.0 * scale, 100.0, ""});  // RMS ratio 1.1
  }
  BootstrapInterval ci;
  ASSERT_TRUE(PairedBootstrapRmsDifference(units, {}, &ci).ok());
  EXPECT_GT(ci.estimate, 0.0);
  EXPECT_LE(ci.lo, ci.estimate);
  EXPECT_GE(ci.hi, ci.estimate);
  EXPECT_TRUE(ci.Significant());
  BootstrapInterval again;
  ASSERT_TRUE(PairedBootstrapRmsDifference(units, {}, &again).ok());
  EXPECT_EQ(again.lo, ci.lo);
  EXPECT_EQ(again.hi, ci.hi);
  // Every unit has RMS ratio 1.1, so D = (1.1 - 1) sqrt(mean scale) = 0.1 sqrt(1.5) up
  // to the 40 draws' mean scale (sd 0.05 around 1.5); every replicate is positive.
  EXPECT_NEAR(ci.estimate, 0.1 * std::sqrt(1.5), 0.01);
  EXPECT_GT(ci.lo, 0.1 * std::sqrt(1.0));
  EXPECT_LT(ci.hi, 0.1 * std::sqrt(2.0));
}

TEST(PairedBootstrapTest, NoDifferenceIsNotSignificant) {
  std::mt19937_64 generator(3);
  std::vector<PairedUnit> units;
  for (int c = 0; c < 30; ++c) {
    const double a = 50.0 + 20.0 * DrawStandardNormal(&generator);
    const double b = 50.0 + 20.0 * DrawStandardNormal(&generator);
    units.push_back({std::abs(a), std::abs(b), 10.0, c < 15 ? "s1" : "s2"});
  }
  BootstrapInterval ci;
  ASSERT_TRUE(PairedBootstrapRmsDifference(units, {}, &ci).ok());
  EXPECT_EQ(ci.groups, 2);
  EXPECT_LT(ci.lo, 0.0);
  EXPECT_GT(ci.hi, 0.0);
  EXPECT_FALSE(ci.Significant());
  EXPECT_FALSE(PairedBootstrapRmsDifference({}, {}, &ci).ok());
  EXPECT_FALSE(PairedBootstrapRmsDifference({{1.0, 1.0, 0.0, ""}}, {}, &ci).ok());
}

// Gaussian truths around the prediction with the stated sd: the counted coverage
// matches the nominal level.
TEST(IntervalScoresTest, CoverageOfCalibratedGaussianMatchesNominal) {
  std::mt19937_64 generator(5);
  const int channels = 4, T = 5000;
  Eigen::MatrixXd prediction = Eigen::MatrixXd::Zero(channels, T);
  Eigen::MatrixXd sd = Eigen::MatrixXd::Constant(channels, T, 2.0);
  Eigen::MatrixXd truth(channels, T);
  for (int i = 0; i < truth.size(); ++i) truth(i) = 2.0 * DrawStandardNormal(&generator);
  IntervalScores scores;
  scores.Add("m", 1, prediction, sd, truth, 0);
  // Binomial standard error with N = 4 x 4999 terms: at most 0.0036.
  for (double level : IntervalScores::Levels()) {
    EXPECT_NEAR(scores.Coverage("m", 1, level), level, 0.015) << level;
  }
  // E log N(x; 0, s^2) = -log s - 1/2 log(2 pi) - 1/2.
  EXPECT_NEAR(scores.MeanLogLikelihood("m", 1), -std::log(2.0) - 0.5 * std::log(2 * M_PI) - 0.5, 0.02);
}

}  // namespace
}  // namespace slds
