#include "slds/gait/contact_clock.h"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/testing/switching_case.h"

namespace slds {
namespace {

// Two modes with exact reset maps and training mean lengths 23 and 17; noise-free data
// from the same system whose steps are 28 and 20 frames (a person with a slower cadence:
// the pooled ratio (28 + 20) / (23 + 17) = 1.2 gives round(1.2 * 23) = 28 and
// round(1.2 * 17) = 20 exactly).
using Case = testing::SwitchingCase;

Case MakeCase(int n, int m, int segments, int seed) {
  return testing::MakeSwitchingCase(n, m, segments, seed, {23, 17}, {28, 20}, 2.0);
}

// Largest error of the predictions at start frames t >= from.
double MaxError(const std::vector<Eigen::MatrixXd>& predictions, const std::vector<int>& horizons,
                const Eigen::MatrixXd& y, int from) {
  double worst = 0.0;
  const int T = static_cast<int>(y.cols());
  for (size_t h = 0; h < horizons.size(); ++h) {
    for (int t = from; t + horizons[h] < T; ++t) {
      worst = std::max(worst, (predictions[h].col(t) - y.col(t + horizons[h])).cwiseAbs().maxCoeff());
    }
    EXPECT_TRUE(std::isnan(predictions[h](0, T - 1)));
  }
  return worst;
}

const std::vector<int> kHorizons = {1, 5, 40, 100};

TEST(ContactClockTest, OracleIsExactOnNoiseFreeData) {
  for (int n : {2, 4}) {
    const Case data = MakeCase(n, 2, 12, 3 + n);
    ContactClockOptions options;
    options.source = ContactClockSource::kOracle;
    std::vector<Eigen::MatrixXd> predictions;
    ASSERT_TRUE(PredictAheadContactClock(data.system, data.y, data.switches, {}, kHorizons, options,
                                         &predictions).ok());
    EXPECT_LT(MaxError(predictions, kHorizons, data.y, 0), 1e-9) << "n=" << n;
  }
}

TEST(ContactClockTest, ClipStepsRecoverTheCadenceTheTrainingMeanMisses) {
  const Case data = MakeCase(3, 2, 12, 11);
  for (int latency : {0, 10}) {
    ContactClockOptions options;
    options.switch_latency = latency;
    options.recent_steps = 2;   // one step of each mode
    options.prior_steps = 0.0;  // the clip's own ratio once it has a step
    options.spread_scale = 0.0; // one schedule
    std::vector<Eigen::MatrixXd> clip, mean;
    ASSERT_TRUE(PredictAheadContactClock(data.system, data.y, data.switches, {}, kHorizons, options,
                                         &clip).ok());
    options.source = ContactClockSource::kTrainingMean;
    ASSERT_TRUE(PredictAheadContactClock(data.system, data.y, data.switches, {}, kHorizons, options,
                                         &mean).ok());
    // Once segments 1 and 2 are complete and known (third switch + latency), the clip's
    // schedule is the true one and every prediction is exact; the training mean's is not.
    const int from = data.switches[2] + latency;
    EXPECT_LT(MaxError(clip, kHorizons, data.y, from), 1e-9) << "latency=" << latency;
    EXPECT_GT(MaxError(mean, kHorizons, data.y, from), 1e-3) << "latency=" << latency;
  }
}

TEST(ContactClockTest, ExpectationAveragesTheBranches) {
  // With spread the prediction is a convex combination of schedules: k = 1 from a frame
  // whose next contact cannot be within one step is the same for every branch; and the
  // prediction differs from the single-point one where the branches disagree.
  const Case data = MakeCase(3, 2, 10, 5);
  ContactClockOptions options;
  options.switch_latency = 0;
  options.spread_scale = 2.0;
  options.quadrature_points = 7;
  std::vector<Eigen::MatrixXd> spread, point;
  ASSERT_TRUE(PredictAheadContactClock(data.system, data.y, data.switches, {}, {1, 40}, options,
                                       &spread).ok());
  options.quadrature_points = 1;
  ASSERT_TRUE(PredictAheadContactClock(data.system, data.y, data.switches, {}, {1, 40}, options,
                                       &point).ok());
  const int t = data.switches[3] + 1;  // just after a known contact: no branch switches at t + 1
  EXPECT_LT((spread[0].col(t) - point[0].col(t)).norm(), 1e-12);
  double differs = 0.0;
  for (int s = data.switches[3]; s < data.switches[4]; ++s) differs += (spread[1].col(s) - point[1].col(s)).norm();
  EXPECT_GT(differs, 1e-6);
  ContactClockSummary summary;
  options.quadrature_points = 7;
  ASSERT_TRUE(PredictAheadContactClock(data.system, data.y, data.switches, {}, {1}, options, &spread,
                                       &summary).ok());
  EXPECT_GT(summary.mean_branches, 1.5);
  EXPECT_LE(summary.mean_branches, 7.0);
}

TEST(ContactClockTest, BadInputIsAStatus) {
  const Case data = MakeCase(2, 2, 4, 1);
  std::vector<Eigen::MatrixXd> predictions;
  ContactClockOptions options;
  EXPECT_FALSE(PredictAheadContactClock(data.system, data.y.topRows(1), data.switches, {}, {1}, options,
                                        &predictions).ok());
  EXPECT_FALSE(PredictAheadContactClock(data.system, data.y, {5, 3}, {}, {1}, options, &predictions).ok());
  EXPECT_FALSE(PredictAheadContactClock(data.system, data.y, data.switches, {0}, {1}, options,
                                        &predictions).ok());
  EXPECT_FALSE(PredictAheadContactClock(data.system, data.y, data.switches, {}, {0}, options, &predictions).ok());
  options.quadrature_points = 0;
  EXPECT_FALSE(PredictAheadContactClock(data.system, data.y, data.switches, {}, {1}, options, &predictions).ok());
  ContactClockSource source;
  EXPECT_TRUE(ParseContactClockSource("oracle", &source));
  EXPECT_EQ(source, ContactClockSource::kOracle);
  EXPECT_FALSE(ParseContactClockSource("sundial", &source));
}

}  // namespace
}  // namespace slds
