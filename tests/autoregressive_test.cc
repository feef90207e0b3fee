#include "slds/estimation/autoregressive.h"

#include <random>

#include <gtest/gtest.h>

#include "slds/base/random.h"

namespace slds {
namespace {

// Simulates y[t] = c + A1 y[t-1] + A2 y[t-2] + e[t] in several segments.
std::vector<Eigen::MatrixXd> SimulateVar(const Eigen::MatrixXd& A1, const Eigen::MatrixXd& A2,
                                         const Eigen::VectorXd& c, double noise, int segments,
                                         int length, std::mt19937_64* generator) {
  const int m = static_cast<int>(c.size());
  std::vector<Eigen::MatrixXd> result;
  for (int s = 0; s < segments; ++s) {
    Eigen::MatrixXd y(m, length);
    y.col(0) = Eigen::VectorXd::Random(m);
    y.col(1) = Eigen::VectorXd::Random(m);
    for (int t = 2; t < length; ++t) {
      y.col(t) = c + A1 * y.col(t - 1) + A2 * y.col(t - 2);
      for (int i = 0; i < m; ++i) y(i, t) += noise * DrawStandardNormal(generator);
    }
    result.push_back(y);
  }
  return result;
}

void MakeCoefficients(int m, Eigen::MatrixXd* A1, Eigen::MatrixXd* A2, Eigen::VectorXd* c) {
  *A1 = 0.5 * Eigen::MatrixXd::Identity(m, m) + 0.1 * Eigen::MatrixXd::Random(m, m);
  *A2 = -0.2 * Eigen::MatrixXd::Identity(m, m) + 0.05 * Eigen::MatrixXd::Random(m, m);
  *c = Eigen::VectorXd::Random(m);
}

TEST(AutoregressiveTest, RecoversCoefficientsFromNoiseFreeSegments) {
  for (int m : {1, 3, 8}) {
    std::mt19937_64 generator(m);
    Eigen::MatrixXd A1, A2;
    Eigen::VectorXd c;
    MakeCoefficients(m, &A1, &A2, &c);
    const std::vector<Eigen::MatrixXd> data = SimulateVar(A1, A2, c, 0.0, 6, 40, &generator);
    AffineStateSpace model;
    AutoregressiveSummary summary;
    ASSERT_TRUE(FitAutoregressive(data, AutoregressiveOptions(), &model, &summary).ok());
    EXPECT_LT((model.A.block(0, 0, m, m) - A1).norm(), 1e-8);
    EXPECT_LT((model.A.block(0, m, m, m) - A2).norm(), 1e-8);
    EXPECT_LT((model.b.head(m) - c).norm(), 1e-8);
    EXPECT_EQ(summary.equations, 6 * 38);
    EXPECT_LT(summary.residual_rms, 1e-8);
    // The predictor is the VAR's: predictor matrix nilpotent.
    EXPECT_LT(model.PredictorSpectralRadius(), 1e-6);
  }
}

TEST(AutoregressiveTest, PredictorInnovationsAreTheNoiseAfterTheFirstFrames) {
  const int m = 2;
  std::mt19937_64 generator(4);
  Eigen::MatrixXd A1, A2;
  Eigen::VectorXd c;
  MakeCoefficients(m, &A1, &A2, &c);
  const std::vector<Eigen::MatrixXd> data = SimulateVar(A1, A2, c, 0.0, 3, 30, &generator);
  AffineStateSpace model;
  ASSERT_TRUE(FitAutoregressive(data, AutoregressiveOptions(), &model, nullptr).ok());
  const Prediction prediction =
      Predict(model, data[1], AutoregressiveInitialState(model, data[1], 2));
  EXPECT_LT(prediction.innovations.rightCols(28).cwiseAbs().maxCoeff(), 1e-8);
  // Frame 0 is predicted as c + (A1 + A2) y[0].
  EXPECT_LT((prediction.outputs.col(0) - (c + (A1 + A2) * data[1].col(0))).norm(), 1e-8);
}

TEST(AutoregressiveTest, NoisyEstimatesConverge) {
  const int m = 2;
  std::mt19937_64 generator(5);
  Eigen::MatrixXd A1, A2;
  Eigen::VectorXd c;
  MakeCoefficients(m, &A1, &A2, &c);
  double previous = 1e9;
  for (int segments : {10, 1000}) {
    const std::vector<Eigen::MatrixXd> data =
        SimulateVar(A1, A2, c, 0.1, segments, 60, &generator);
    AffineStateSpace model;
    AutoregressiveSummary summary;
    ASSERT_TRUE(FitAutoregressive(data, AutoregressiveOptions(), &model, &summary).ok());
    const double error = (model.A.topRows(m).leftCols(2 * m) -
                          (Eigen::MatrixXd(m, 2 * m) << A1, A2).finished())
                             .norm();
    EXPECT_LT(error, previous);
    previous = error;
    EXPECT_NEAR(summary.residual_rms, 0.1, segments > 100 ? 0.005 : 0.03);
  }
  EXPECT_LT(previous, 0.02);
}

TEST(AutoregressiveTest, BadInputIsReported) {
  AffineStateSpace model;
  AutoregressiveOptions options;
  EXPECT_NE(FitAutoregressive({}, options, &model, nullptr).message().find("no segments"),
            std::string::npos);
  Status status = FitAutoregressive({Eigen::MatrixXd::Random(3, 5)}, options, &model, nullptr);
  EXPECT_NE(status.message().find("3 usable frames for 7 unknowns"), std::string::npos)
      << status.message();
  status = FitAutoregressive({Eigen::MatrixXd::Random(2, 50), Eigen::MatrixXd::Random(3, 50)},
                             options, &model, nullptr);
  EXPECT_NE(status.message().find("segment 1 has 3 channels, expected 2"), std::string::npos);
  Eigen::MatrixXd duplicated = Eigen::MatrixXd::Random(2, 50);
  duplicated.row(1) = duplicated.row(0);
  status = FitAutoregressive({duplicated}, options, &model, nullptr);
  EXPECT_NE(status.message().find("rank deficient"), std::string::npos);
  Eigen::MatrixXd bad = Eigen::MatrixXd::Random(2, 50);
  bad(1, 7) = NAN;
  status = FitAutoregressive({bad}, options, &model, nullptr);
  EXPECT_NE(status.message().find("non-finite"), std::string::npos);
  options.order = 0;
  status = FitAutoregressive({Eigen::MatrixXd::Random(2, 50)}, options, &model, nullptr);
  EXPECT_NE(status.message().find("order must be >= 1"), std::string::npos);
}

}  // namespace
}  // namespace slds
