#include "slds/estimation/pca.h"

#include <random>

#include <Eigen/LU>
#include <Eigen/QR>

#include <gtest/gtest.h>

namespace slds {
namespace {

// Data with a known covariance W diag(lambda) W' + mean: PCA recovers the variances,
// the subspace (up to sign) and reconstructs exactly with all components.
TEST(PcaTest, RecoversKnownComponentsAndReconstructs) {
  std::mt19937_64 generator(2);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int d = 5, N = 4000;
  Eigen::MatrixXd random(d, d);
  for (int r = 0; r < d; ++r)
    for (int c = 0; c < d; ++c) random(r, c) = normal(generator);
  const Eigen::MatrixXd W = Eigen::HouseholderQR<Eigen::MatrixXd>(random).householderQ();
  Eigen::VectorXd sd(d);
  sd << 5.0, 3.0, 1.0, 0.5, 0.1;
  Eigen::VectorXd mean(d);
  mean << 1, 2, 3, 4, 5;
  Eigen::MatrixXd z(d, N);
  for (int r = 0; r < d; ++r)
    for (int c = 0; c < N; ++c) z(r, c) = sd(r) * normal(generator);
  const Eigen::MatrixXd x = (W * z).colwise() + mean;
  // Two sequences stacked give the same result as one.
  Pca pca;
  PcaOptions options;
  ASSERT_TRUE(FitPca({x.leftCols(1500), x.rightCols(N - 1500)}, options, &pca).ok());
  EXPECT_EQ(pca.components(), d);
  EXPECT_LT((pca.mean - x.rowwise().mean()).norm(), 1e-12);
  for (int j = 0; j < d; ++j) {
    EXPECT_NEAR(pca.explained_variance(j), sd(j) * sd(j), 0.1 * sd(j) * sd(j));
  }
  EXPECT_NEAR(pca.explained_variance_ratio.sum(), 1.0, 1e-12);
  EXPECT_LT((pca.Reconstruct(pca.Project(x)) - x).norm() / x.norm(), 1e-12);
  // The first two components span the first two columns of W.
  options.components = 2;
  ASSERT_TRUE(FitPca({x}, options, &pca).ok());
  const Eigen::MatrixXd overlap = pca.basis.transpose() * W.leftCols(2);
  EXPECT_NEAR(std::abs(overlap.determinant()), 1.0, 0.01);
  EXPECT_NEAR((pca.basis.transpose() * pca.basis - Eigen::Matrix2d::Identity()).norm(), 0.0,
              1e-12);
  // Variance target picks the smallest k.
  options.components = 0;
  options.min_explained_variance = 0.95;
  ASSERT_TRUE(FitPca({x}, options, &pca).ok());
  EXPECT_EQ(pca.components(), 2);  // (25 + 9) / 35.26 = 0.964
}

TEST(PcaTest, RejectsBadInput) {
  Pca pca;
  PcaOptions options;
  EXPECT_EQ(FitPca({}, options, &pca).message(), "PCA: no sequences");
  Eigen::MatrixXd x = Eigen::MatrixXd::Random(3, 10);
  x(1, 4) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(FitPca({Eigen::MatrixXd::Random(3, 5), x}, options, &pca).message(),
            "PCA: sequence 1 frame 4: non-finite sample");
  EXPECT_EQ(FitPca({Eigen::MatrixXd::Random(3, 5), Eigen::MatrixXd::Random(2, 5)}, options,
                   &pca).message(),
            "PCA: sequence 1 has 2 rows, expected 3");
  options.components = 4;
  EXPECT_EQ(FitPca({Eigen::MatrixXd::Random(3, 5)}, options, &pca).message(),
            "PCA: 4 components requested, the data have 3 (min of 3 dimensions and 5 frames)");
}

}  // namespace
}  // namespace slds
