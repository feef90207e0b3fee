// The held-out PCA residual variance of gait/predictive_intervals.h: its definition
// (a PCA of the other clips, or of the other folds, residuals on the held-out ones) and
// the exact zero of data that lie in a q-dimensional affine subspace.
#include "slds/gait/predictive_intervals.h"

#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "slds/estimation/pca.h"

namespace slds {
namespace {

// clips of d x frames: a q-dimensional affine subspace plus noise of the given size.
std::vector<Eigen::MatrixXd> RandomClips(int clips, int d, int q, double noise, uint64_t seed) {
  std::mt19937_64 generator(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto random = [&](int rows, int cols) {
    Eigen::MatrixXd m(rows, cols);
    for (Eigen::Index k = 0; k < m.size(); ++k) m(k) = normal(generator);
    return m;
  };
  const Eigen::MatrixXd basis = random(d, q);
  const Eigen::VectorXd offset = random(d, 1);
  std::vector<Eigen::MatrixXd> result;
  for (int c = 0; c < clips; ++c) {
    const int frames = 40 + 7 * c;
    Eigen::MatrixXd clip = basis * random(q, frames) + noise * random(d, frames);
    clip.colwise() += offset;
    result.push_back(clip);
  }
  return result;
}

// The definition, fold f = the clips c with c mod folds = f.
Eigen::VectorXd ByDefinition(const std::vector<Eigen::MatrixXd>& clips, int q, int folds) {
  PcaOptions options;
  options.components = q;
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(clips[0].rows());
  double frames = 0.0;
  for (int f = 0; f < folds; ++f) {
    std::vector<Eigen::MatrixXd> others;
    for (size_t o = 0; o < clips.size(); ++o) {
      if (static_cast<int>(o) % folds != f) others.push_back(clips[o]);
    }
    Pca pca;
    EXPECT_TRUE(FitPca(others, options, &pca).ok());
    for (size_t c = f; c < clips.size(); c += folds) {
      sum += (clips[c] - pca.Reconstruct(pca.Project(clips[c]))).array().square().rowwise().sum().matrix();
      frames += static_cast<double>(clips[c].cols());
    }
  }
  return sum / frames;
}

TEST(PcaResidualVariance, LeaveOneClipOutUpToMaxFoldsThenFolds) {
  for (const int clips : {5, 10, 23}) {
    const std::vector<Eigen::MatrixXd> data = RandomClips(clips, 9, 3, 0.2, 7 + clips);
    Eigen::VectorXd variance;
    ASSERT_TRUE(LeaveOneClipOutPcaResidualVariance(data, 3, &variance).ok());
    const Eigen::VectorXd expected = ByDefinition(data, 3, std::min(clips, 10));
    EXPECT_LT((variance - expected).norm(), 1e-12 * expected.norm()) << clips << " clips";
    // The noise lives in d - q = 6 of 9 directions: about 0.2^2 per angle outside the PCA.
    EXPECT_NEAR(variance.mean(), 0.04 * 6.0 / 9.0, 0.015) << clips << " clips";
    Eigen::VectorXd three_folds;
    ASSERT_TRUE(LeaveOneClipOutPcaResidualVariance(data, 3, &three_folds, 3).ok());
    EXPECT_LT((three_folds - ByDefinition(data, 3, 3)).norm(), 1e-12 * expected.norm());
  }
}

TEST(PcaResidualVariance, ZeroForDataInTheSubspace) {
  for (const int clips : {1, 4, 15}) {
    Eigen::VectorXd variance;
    ASSERT_TRUE(LeaveOneClipOutPcaResidualVariance(RandomClips(clips, 8, 2, 0.0, 3), 2, &variance).ok());
    EXPECT_LT(variance.maxCoeff(), 1e-20) << clips << " clips";
  }
}

TEST(PcaResidualVariance, BadInputIsAStatus) {
  Eigen::VectorXd variance;
  EXPECT_FALSE(LeaveOneClipOutPcaResidualVariance({}, 2, &variance).ok());
  const Status status = LeaveOneClipOutPcaResidualVariance(RandomClips(3, 4, 2, 0.1, 1), 2, &variance, 1);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("max_folds"), std::string::npos) << status.message();
}

}  // namespace
}  // namespace slds
