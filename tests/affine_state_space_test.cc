#include "slds/models/affine_state_space.h"

#include <random>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "tests/testing/test_util.h"

namespace slds {
namespace {

TEST(AffineStateSpaceTest, SimulateMatchesHandComputedRecursion) {
  AffineStateSpace model(2, 1);
  model.A << 0.5, 1.0, 0.0, 0.5;
  model.b << 1.0, 2.0;
  model.C << 1.0, -1.0;
  const Eigen::MatrixXd y = Simulate(model, Eigen::Vector2d(0.0, 0.0), 3);
  // x1 = b = (1, 2); x2 = A x1 + b = (0.5 + 2 + 1, 1 + 2) = (3.5, 3).
  EXPECT_DOUBLE_EQ(y(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(y(0, 1), -1.0);
  EXPECT_DOUBLE_EQ(y(0, 2), 0.5);
}

TEST(AffineStateSpaceTest, ExogenousInputEntersThroughBAndD) {
  AffineStateSpace model(1, 1, 1);
  model.A << 0.5;
  model.B << 2.0;
  model.C << 1.0;
  model.D << 3.0;
  Eigen::MatrixXd u(1, 2);
  u << 1.0, 0.0;
  const Eigen::MatrixXd y = Simulate(model, Eigen::VectorXd::Zero(1), 2, u);
  EXPECT_DOUBLE_EQ(y(0, 0), 3.0);  // D u0
  EXPECT_DOUBLE_EQ(y(0, 1), 2.0);  // C (B u0)
}

TEST(AffineStateSpaceTest, SeededSimulationIsReproducible) {
  std::mt19937_64 generator(7);
  const AffineStateSpace model = testing::RandomStableSystem(4, 2, &generator);
  std::mt19937_64 first(42), second(42);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Ones(4);
  EXPECT_EQ(SimulateWithInnovations(model, x0, 50, &first),
            SimulateWithInnovations(model, x0, 50, &second));
}

TEST(AffineStateSpaceTest, PredictorRecoversInnovationsExactly) {
  // With the true K and x0, the predictor's innovations are the simulated e.
  for (int n : {2, 5}) {
    for (int m : {1, 3}) {
      std::mt19937_64 generator(n * 10 + m);
      const AffineStateSpace model = testing::RandomStableSystem(n, m, &generator);
      Eigen::MatrixXd e;
      const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(n, 0.3);
      const Eigen::MatrixXd y = SimulateWithInnovations(model, x0, 200, &generator,
                                                        Eigen::MatrixXd(), &e);
      const Prediction prediction = Predict(model, y, x0);
      EXPECT_LT((prediction.innovations - e).cwiseAbs().maxCoeff(), 1e-10);
    }
  }
}

TEST(AffineStateSpaceTest, OneStepAheadEqualsPredictorOutputs) {
  std::mt19937_64 generator(3);
  const AffineStateSpace model = testing::RandomStableSystem(3, 2, &generator);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Zero(3);
  const Eigen::MatrixXd y = SimulateWithInnovations(model, x0, 40, &generator);
  const Eigen::MatrixXd ahead = PredictAhead(model, y, x0, 1);
  const Prediction prediction = Predict(model, y, x0);
  ASSERT_EQ(ahead.cols(), 39);
  EXPECT_LT((ahead - prediction.outputs.rightCols(39)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(AffineStateSpaceTest, KStepAheadOfNoiseFreeDataIsExact) {
  std::mt19937_64 generator(5);
  const AffineStateSpace model = testing::RandomStableSystem(4, 2, &generator);
  const Eigen::VectorXd x0 = Eigen::VectorXd::Constant(4, 1.0);
  const Eigen::MatrixXd y = Simulate(model, x0, 60);
  const Eigen::MatrixXd ahead = PredictAhead(model, y, x0, 10);
  EXPECT_LT((ahead - y.rightCols(50)).cwiseAbs().maxCoeff(), 1e-10);
}

// The Riccati solution on random stable systems and random PSD noise covariances.
TEST(AffineStateSpaceTest, RiccatiSolutionSatisfiesTheEquation) {
  for (int n : {1, 3, 6, 12}) {
    for (int m : {1, 2, 8}) {
      std::mt19937_64 generator(100 * n + m);
      const AffineStateSpace model = testing::RandomStableSystem(n, m, &generator, 0.2, 0.99);
      std::normal_distribution<double> normal;
      Eigen::MatrixXd W(n + m, n + m + 2);
      for (int r = 0; r < W.rows(); ++r)
        for (int c = 0; c < W.cols(); ++c) W(r, c) = normal(generator);
      const Eigen::MatrixXd covariance = W * W.transpose() / W.cols();
      const Eigen::MatrixXd Q = covariance.topLeftCorner(n, n);
      const Eigen::MatrixXd S = covariance.topRightCorner(n, m);
      const Eigen::MatrixXd Rv = covariance.bottomRightCorner(m, m);
      RiccatiSolution solution;
      const Status status = SolveKalmanRiccati(model.A, model.C, Q, Rv, S, &solution);
      ASSERT_TRUE(status.ok()) << status.message();
      const Eigen::MatrixXd& P = solution.P;
      const Eigen::MatrixXd G = model.A * P * model.C.transpose() + S;
      const Eigen::MatrixXd Re = model.C * P * model.C.transpose() + Rv;
      const Eigen::MatrixXd residual =
          model.A * P * model.A.transpose() + Q - G * Re.inverse() * G.transpose() - P;
      EXPECT_LT(residual.norm(), 1e-10 * std::max(1.0, P.norm())) << "n=" << n << " m=" << m;
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(P);
      EXPECT_GT(eigen.eigenvalues().minCoeff(), -1e-10);
      Eigen::EigenSolver<Eigen::MatrixXd> closed(model.A - solution.K * model.C);
      EXPECT_LT(closed.eigenvalues().cwiseAbs().maxCoeff(), 1.0);
    }
  }
}

// Innovations of the steady-state Kalman predictor on data from the state-space model
// with process and measurement noise are white: sample autocorrelation at lags 1..5
// inside 3 / sqrt(T).
TEST(AffineStateSpaceTest, KalmanPredictorInnovationsAreWhite) {
  const int n = 4, m = 2, T = 20000;
  std::mt19937_64 generator(11);
  const AffineStateSpace base = testing::RandomStableSystem(n, m, &generator, 0.6, 0.95);
  const Eigen::MatrixXd Q = 0.05 * Eigen::MatrixXd::Identity(n, n);
  const Eigen::MatrixXd Rv = 0.1 * Eigen::MatrixXd::Identity(m, m);
  RiccatiSolution solution;
  ASSERT_TRUE(SolveKalmanRiccati(base.A, base.C, Q, Rv, Eigen::MatrixXd::Zero(n, m),
                                 &solution).ok());
  std::normal_distribution<double> normal;
  Eigen::MatrixXd y(m, T);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < T; ++k) {
    Eigen::VectorXd v(m), w(n);
    for (int i = 0; i < m; ++i) v(i) = std::sqrt(0.1) * normal(generator);
    for (int i = 0; i < n; ++i) w(i) = std::sqrt(0.05) * normal(generator);
    y.col(k) = base.C * x + v;
    x = base.A * x + base.b + w;
  }
  AffineStateSpace model = base;
  model.K = solution.K;
  model.R = solution.Re;
  const Prediction prediction = Predict(model, y, Eigen::VectorXd::Zero(n));
  const Eigen::MatrixXd e = prediction.innovations.rightCols(T - 100);
  for (int channel = 0; channel < m; ++channel) {
    const Eigen::VectorXd series = e.row(channel).transpose().array() - e.row(channel).mean();
    const double variance = series.squaredNorm();
    for (int lag = 1; lag <= 5; ++lag) {
      const double r = series.head(series.size() - lag).dot(series.tail(series.size() - lag)) /
                       variance;
      EXPECT_LT(std::abs(r), 3.0 / std::sqrt(static_cast<double>(series.size())))
          << "channel " << channel << " lag " << lag;
    }
    // The innovation variance matches Re.
    EXPECT_NEAR(variance / series.size(), solution.Re(channel, channel),
                0.05 * solution.Re(channel, channel));
  }
}

TEST(AffineStateSpaceTest, RiccatiRejectsIndefiniteMeasurementNoise) {
  RiccatiSolution solution;
  const Status status = SolveKalmanRiccati(Eigen::MatrixXd::Identity(2, 2) * 0.5,
                                           Eigen::MatrixXd::Ones(1, 2),
                                           Eigen::MatrixXd::Identity(2, 2),
                                           -Eigen::MatrixXd::Identity(1, 1),
                                           Eigen::MatrixXd::Zero(2, 1), &solution);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("not positive definite"), std::string::npos);
}

TEST(AffineStateSpaceTest, RiccatiRejectsUndetectablePair) {
  // An unstable mode that C cannot see: no stabilizing predictor exists.
  Eigen::MatrixXd A(2, 2);
  A << 1.5, 0.0, 0.0, 0.5;
  Eigen::MatrixXd C(1, 2);
  C << 0.0, 1.0;
  RiccatiSolution solution;
  const Status status = SolveKalmanRiccati(A, C, Eigen::MatrixXd::Identity(2, 2),
                                           Eigen::MatrixXd::Identity(1, 1),
                                           Eigen::MatrixXd::Zero(2, 1), &solution);
  EXPECT_FALSE(status.ok());
}

TEST(AffineStateSpaceTest, RiccatiRejectsShapeMismatch) {
  RiccatiSolution solution;
  const Status status = SolveKalmanRiccati(Eigen::MatrixXd::Identity(2, 2),
                                           Eigen::MatrixXd::Ones(1, 3),
                                           Eigen::MatrixXd::Identity(2, 2),
                                           Eigen::MatrixXd::Identity(1, 1),
                                           Eigen::MatrixXd::Zero(2, 1), &solution);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("inconsistent shapes"), std::string::npos);
}

struct InvalidCase {
  const char* expected_text;
  void (*corrupt)(AffineStateSpace*);
};

TEST(AffineStateSpaceTest, ValidationNamesTheBadField) {
  const InvalidCase cases[] = {
      {"field A is 2 x 3", [](AffineStateSpace* m) { m->A = Eigen::MatrixXd::Zero(2, 3); }},
      {"field b is 3 x 1", [](AffineStateSpace* m) { m->b = Eigen::VectorXd::Zero(3); }},
      {"field C is 1 x 3", [](AffineStateSpace* m) { m->C = Eigen::MatrixXd::Zero(1, 3); }},
      {"field K is 2 x 2", [](AffineStateSpace* m) { m->K = Eigen::MatrixXd::Zero(2, 2); }},
      {"field R is 2 x 2", [](AffineStateSpace* m) { m->R = Eigen::MatrixXd::Identity(2, 2); }},
      {"field A has a non-finite", [](AffineStateSpace* m) { m->A(0, 0) = NAN; }},
      {"field b has a non-finite",
       [](AffineStateSpace* m) { m->b(1) = std::numeric_limits<double>::infinity(); }},
      {"R is not symmetric",
       [](AffineStateSpace* m) {
         m->R = Eigen::MatrixXd::Identity(2, 2);
         m->C = Eigen::MatrixXd::Zero(2, 2);
         m->K = Eigen::MatrixXd::Zero(2, 2);
         m->D = Eigen::MatrixXd::Zero(2, 0);
         m->R(0, 1) = 0.5;
       }},
      {"R is not positive semidefinite", [](AffineStateSpace* m) { m->R(0, 0) = -1.0; }},
      {"field D is 1 x 0, expected 1 x 1",
       [](AffineStateSpace* m) { m->B = Eigen::MatrixXd::Zero(2, 1); }},
      {"field A is empty", [](AffineStateSpace* m) { *m = AffineStateSpace(); }},
  };
  for (const InvalidCase& test_case : cases) {
    AffineStateSpace model(2, 1);
    std::string error;
    ASSERT_TRUE(model.IsValid(&error)) << error;
    test_case.corrupt(&model);
    EXPECT_FALSE(model.IsValid(&error)) << test_case.expected_text;
    EXPECT_NE(error.find(test_case.expected_text), std::string::npos)
        << "message was: " << error;
  }
}

TEST(AffineStateSpaceTest, PrintsItself) {
  AffineStateSpace model(2, 1);
  model.A << 0.5, 0.0, 0.0, 0.25;
  const std::string text = model.ToString();
  EXPECT_NE(text.find("n = 2, m = 1"), std::string::npos);
  EXPECT_NE(text.find("spectral radius 0.5"), std::string::npos);
}

}  // namespace
}  // namespace slds
