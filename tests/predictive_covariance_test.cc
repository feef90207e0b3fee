#include "slds/models/predictive_covariance.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "slds/estimation/random_system.h"
#include "slds/models/switching_predictor.h"

namespace slds {
namespace {

AffineStateSpace TestModel(int n, int m, uint64_t seed) {
  std::mt19937_64 generator(seed);
  RandomSystemOptions options;
  options.max_modulus = 0.9;
  options.gain_scale = 0.4;
  options.noise_variance = 0.04;
  return RandomSeparatedSystem(n, m, options, &generator);
}

// Sigma_1 = R; Sigma_k from the closed form sum_{i<k-1} C A^i K R K' A^i' C' + R; and
// Monte Carlo: the k-step errors of the predictor on data the model generates.
TEST(PredictiveCovarianceTest, LinearMatchesClosedFormAndMonteCarlo) {
  const AffineStateSpace model = TestModel(3, 2, 5);
  const std::vector<int> horizons = {1, 2, 5, 12};
  const std::vector<Eigen::MatrixXd> sigma = LinearPredictiveCovariances(model, horizons);
  EXPECT_LT((sigma[0] - model.R).norm(), 1e-14);
  for (size_t h = 0; h < horizons.size(); ++h) {
    Eigen::MatrixXd expected = model.R;
    Eigen::MatrixXd Ai = Eigen::MatrixXd::Identity(3, 3);
    for (int i = 0; i + 1 < horizons[h]; ++i) {
      expected += model.C * Ai * model.K * model.R * model.K.transpose() * Ai.transpose() *
                  model.C.transpose();
      Ai = model.A * Ai;
    }
    EXPECT_LT((sigma[h] - expected).norm(), 1e-12 * expected.norm()) << "k = " << horizons[h];
  }
  std::mt19937_64 generator(9);
  const int T = 40000;
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(3);
  const Eigen::MatrixXd y = SimulateWithInnovations(model, x0, T, &generator);
  const std::vector<Eigen::MatrixXd> predictions = PredictAheadLinear(model, y, x0, horizons);
  for (size_t h = 0; h < horizons.size(); ++h) {
    Eigen::MatrixXd empirical = Eigen::MatrixXd::Zero(2, 2);
    int count = 0;
    for (int t = 0; t + horizons[h] < T; ++t) {
      const Eigen::VectorXd e = y.col(t + horizons[h]) - predictions[h].col(t);
      empirical += e * e.transpose();
      ++count;
    }
    empirical /= count;
    // Standard error of a variance from N samples ~ sqrt(2 / N) relative (N = 40000:
    // 0.7 %; the errors are correlated over k frames, so allow 5 %).
    for (int i = 0; i < 2; ++i) {
      EXPECT_NEAR(empirical(i, i) / sigma[h](i, i), 1.0, 0.05) << "k = " << horizons[h];
    }
  }
}

SwitchingSystem TwoModes(double length_stddev) {
  SwitchingSystem system;
  system.modes.resize(2);
  for (int l = 0; l < 2; ++l) {
    SwitchingMode& mode = system.modes[l];
    mode.model = TestModel(3, 2, 20 + l);
    mode.length_mean = 30.0 + 5 * l;
    mode.length_stddev = length_stddev;
    mode.initial_states = {Eigen::VectorXd::Zero(3), Eigen::VectorXd::Ones(3)};
    mode.reset_matrix = 0.5 * Eigen::MatrixXd::Identity(3, 3);
    mode.reset_offset = Eigen::VectorXd::Constant(3, 0.2);
  }
  return system;
}

// The mean is PredictAheadSwitching's point forecast; with a known segment length the
// covariance is the Kalman recursion through the contact map.
TEST(PredictiveCovarianceTest, SwitchingMeanIsThePointForecastAndCovarianceCrossesContacts) {
  const SwitchingSystem system = TwoModes(0.0);
  std::mt19937_64 generator(4);
  Eigen::MatrixXd y(2, 200);
  for (int i = 0; i < y.size(); ++i) y(i) = 0.3 * std::sin(0.1 * i);
  const std::vector<int> switches = {30, 65, 95};
  const std::vector<int> horizons = {1, 8, 40};
  SwitchingMomentOptions options;
  options.predictor.switch_latency = 5;
  PredictiveMoments moments;
  ASSERT_TRUE(PredictSwitchingMoments(system, y, switches, {}, horizons, options, &moments).ok());
  std::vector<Eigen::MatrixXd> point;
  ASSERT_TRUE(PredictAheadSwitching(system, y, switches, {}, horizons, options.predictor, &point).ok());
  for (size_t h = 0; h < horizons.size(); ++h) {
    for (int t = 0; t + horizons[h] < 200; ++t) {
      EXPECT_LT((moments.mean[h].col(t) - point[h].col(t)).norm(), 1e-12);
    }
  }
  // t = 100 (segment 3 of mode 1 from frame 95, known at 100): the next contact comes
  // at 95 + 35 = 130, i.e. step 30 of the 40-step prediction.
  const int t = 100;
  const AffineStateSpace& a = system.modes[1].model;
  const AffineStateSpace& b = system.modes[0].model;
  EXPECT_LT((moments.covariance[0][t] - a.R).norm(), 1e-12);
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(3, 3);
  for (int step = 1; step < 40; ++step) {
    if (step == 30) P = system.modes[1].reset_matrix * P * system.modes[1].reset_matrix.transpose();
    const AffineStateSpace& model = step < 30 ? a : b;
    P = model.A * P * model.A.transpose() + model.K * model.R * model.K.transpose();
  }
  const Eigen::MatrixXd expected = b.C * P * b.C.transpose() + b.R;
  EXPECT_LT((moments.covariance[2][t] - expected).norm(), 1e-12 * expected.norm());
}

// An uncertain contact time widens the intervals only where a contact may fall.
TEST(PredictiveCovarianceTest, LengthUncertaintyAddsTheMixtureSpread) {
  Eigen::MatrixXd y(2, 200);
  for (int i = 0; i < y.size(); ++i) y(i) = 0.3 * std::sin(0.1 * i);
  const std::vector<int> switches = {30, 65, 95};
  SwitchingMomentOptions options;
  options.predictor.switch_latency = 5;
  PredictiveMoments known, uncertain;
  ASSERT_TRUE(PredictSwitchingMoments(TwoModes(0.0), y, switches, {}, {1, 40}, options, &known).ok());
  ASSERT_TRUE(PredictSwitchingMoments(TwoModes(4.0), y, switches, {}, {1, 40}, options, &uncertain).ok());
  // One step ahead at t = 100 no contact can come (it is 30 +- 12 frames away).
  EXPECT_LT((known.covariance[0][100] - uncertain.covariance[0][100]).norm(), 1e-12);
  // 40 steps ahead the contact falls inside the horizon: the trace grows.
  EXPECT_GT(uncertain.covariance[1][100].trace(), known.covariance[1][100].trace());
  options.length_nodes = 2;
  EXPECT_FALSE(PredictSwitchingMoments(TwoModes(4.0), y, switches, {}, {1}, options, &known).ok());
}

}  // namespace
}  // namespace slds
