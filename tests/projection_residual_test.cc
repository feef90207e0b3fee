#include "slds/detection/projection_residual.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "slds/detection/peaks.h"
#include "slds/detection/switch_detector.h"
#include "slds/models/affine_state_space.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

// Random switching data: `segments` segments cycling through `modes` random stable
// affine systems, each segment from its own random initial state.
Eigen::MatrixXd SwitchingData(int n, int m, int modes, int segments, uint64_t seed,
                              std::vector<int>* switches) {
  std::mt19937_64 generator(seed);
  std::vector<AffineStateSpace> systems;
  for (int l = 0; l < modes; ++l) {
    systems.push_back(testing::RandomStableSystem(n, m, &generator));
  }
  std::uniform_int_distribution<int> length(40, 70);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Eigen::MatrixXd> pieces;
  int total = 0;
  switches->clear();
  for (int s = 0; s < segments; ++s) {
    const int L = length(generator);
    Eigen::VectorXd x0(n);
    for (int k = 0; k < n; ++k) x0(k) = normal(generator);
    if (s > 0) switches->push_back(total);
    pieces.push_back(Simulate(systems[s % modes], x0, L));
    total += L;
  }
  Eigen::MatrixXd y(m, total);
  int at = 0;
  for (const Eigen::MatrixXd& piece : pieces) {
    y.middleCols(at, piece.cols()) = piece;
    at += piece.cols();
  }
  return y;
}

TEST(ProjectionResidualTest, BlockHankelOfTooShortDataIsAnError) {
  const Eigen::MatrixXd y = Eigen::MatrixXd::Ones(2, 5);
  Eigen::MatrixXd Y_p, Y_f, W_p;
  const Status status = BuildBlockHankel(y, 3, &Y_p, &Y_f, &W_p);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(), "block Hankel: 5 samples, fewer than 2 i = 6");
  EXPECT_FALSE(BuildBlockHankel(y, 0, &Y_p, &Y_f, &W_p).ok());
}

TEST(ProjectionResidualTest, BlockHankelShapesAndEntries) {
  Eigen::MatrixXd y(2, 8);
  for (int t = 0; t < 8; ++t) y.col(t) << t, 10 * t;
  Eigen::MatrixXd Y_p, Y_f, W_p;
  ASSERT_TRUE(BuildBlockHankel(y, 2, &Y_p, &Y_f, &W_p).ok());
  ASSERT_EQ(Y_p.rows(), 4);
  ASSERT_EQ(Y_p.cols(), 5);  // j = T - 2i + 1
  EXPECT_EQ(Y_p(2, 3), 4.0);    // block row 1, column 3: y_4 first channel
  EXPECT_EQ(Y_f(1, 0), 20.0);   // block row 0 of Y_f: y_2, second channel
  EXPECT_EQ(Y_f(3, 4), 70.0);   // y_{2i-1+4} = y_7
  EXPECT_EQ(W_p.rows(), 5);
  EXPECT_EQ(W_p.row(4).sum(), 5.0);
}

TEST(ProjectionResidualTest, MatchesExplicitProjectionOnRandomData) {
  std::mt19937_64 generator(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd y(3, 120);
  for (int t = 0; t < y.cols(); ++t) {
    for (int c = 0; c < 3; ++c) y(c, t) = normal(generator) + 5.0;
  }
  for (int chunk : {1, 7, 256}) {
    ProjectionResidualOptions options;
    options.block_rows = 3;
    options.chunk_columns = chunk;
    ProjectionResidual residual;
    ASSERT_TRUE(ComputeProjectionResidual(y, options, &residual).ok());
    Eigen::MatrixXd Y_p, Y_f, W_p;
    ASSERT_TRUE(BuildBlockHankel(y, 3, &Y_p, &Y_f, &W_p).ok());
    // Reference: Y_f minus its orthogonal projection on the row space of W_p (QR).
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(W_p.transpose());
    const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(W_p.cols(), W_p.rows());
    const Eigen::MatrixXd E = Y_f - (Y_f * Q) * Q.transpose();
    const Eigen::VectorXd norms = E.colwise().norm().transpose();
    EXPECT_LT((residual.column_norms - norms).norm(), 1e-10 * norms.norm()) << chunk;
    EXPECT_LT((residual.M_hat * W_p - (Y_f - E)).norm(), 1e-9 * Y_f.norm());
    EXPECT_EQ(residual.wp_rank, 10);
    EXPECT_EQ(residual.signal(3), residual.column_norms(0));  // aligned at t + i
    EXPECT_EQ(residual.signal(0), 0.0);
  }
}

// Reference for the streaming computation: the explicit Hankel matrices and a QR
// least-squares solve (complete orthogonal decomposition of W_p', the minimum-norm
// solution when W_p is rank deficient) of M_hat' on the columns not excluded; with
// rank > 0 the prediction Y_f Q Q' is truncated to its best rank-r approximation.
Eigen::VectorXd ReferenceColumnNorms(const Eigen::MatrixXd& y, int i, int rank,
                                     const std::vector<bool>& excluded) {
  Eigen::MatrixXd Y_p, Y_f, W_p;
  EXPECT_TRUE(BuildBlockHankel(y, i, &Y_p, &Y_f, &W_p).ok());
  std::vector<int> kept;
  for (int t = 0; t < W_p.cols(); ++t) {
    if (excluded.empty() || !excluded[t]) kept.push_back(t);
  }
  Eigen::MatrixXd W_kept(W_p.rows(), kept.size()), Y_kept(Y_f.rows(), kept.size());
  for (size_t c = 0; c < kept.size(); ++c) {
    W_kept.col(c) = W_p.col(kept[c]);
    Y_kept.col(c) = Y_f.col(kept[c]);
  }
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod;
  cod.setThreshold(1e-10);
  cod.compute(W_kept.transpose());
  Eigen::MatrixXd M_hat = cod.solve(Y_kept.transpose()).transpose();
  if (rank > 0) {
    // M_hat W_kept = U S V' (V in W_p's row space): keep r terms, M_hat = U_r S_r V_r' W^+.
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(M_hat * W_kept, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Eigen::MatrixXd truncated = svd.matrixU().leftCols(rank) *
                                      svd.singularValues().head(rank).asDiagonal() *
                                      svd.matrixV().leftCols(rank).transpose();
    M_hat = cod.solve(truncated.transpose()).transpose();
  }
  return (Y_f - M_hat * W_p).colwise().norm().transpose();
}

// The streaming TSQR (blocks of any size, zero-padded short blocks, the in-place second
// pass and its general-product path for many outputs) equals the reference to 1e-10
// relative, on random data whose lengths are not multiples of the block sizes,
// including rank-deficient W_p (a constant and a duplicated channel), left-out
// columns and the rank constraint.
TEST(ProjectionResidualTest, StreamingMatchesExplicitLeastSquaresReference) {
  std::mt19937_64 generator(21);
  std::normal_distribution<double> normal(0.0, 1.0);
  struct Case { int m, i, T, rank; bool exclude; const char* what; };
  const std::vector<Case> cases = {
      {4, 3, 1001, 0, false, "m 4, i 3"},         {4, 3, 1037, 0, true, "excluded columns"},
      {4, 3, 999, 5, false, "rank 5"},            {3, 2, 613, 0, false, "q = 6, padded"},
      {8, 5, 707, 0, false, "q = 40, general"},   {1, 1, 31, 0, false, "m 1, i 1"},
      {5, 3, 1003, 0, false, "constant channel"}, {5, 3, 1003, 0, true, "duplicated channel"}};
  for (const Case& c : cases) {
    Eigen::MatrixXd y(c.m, c.T);
    for (int t = 0; t < c.T; ++t) {
      for (int ch = 0; ch < c.m; ++ch) y(ch, t) = normal(generator) + 3.0 * ch;
    }
    const bool deficient = std::string(c.what).find("channel") != std::string::npos;
    if (std::string(c.what) == "constant channel") y.row(4).setConstant(2.5);
    if (std::string(c.what) == "duplicated channel") y.row(4) = y.row(1);
    std::vector<bool> excluded;
    const int j = c.T - 2 * c.i + 1;
    if (c.exclude) {
      excluded.assign(j, false);
      for (int t = 0; t < j; ++t) excluded[t] = (t % 97) < 13;
    }
    const Eigen::VectorXd reference = ReferenceColumnNorms(y, c.i, c.rank, excluded);
    for (int chunk : {1, 6, 64, 256}) {
      ProjectionResidualOptions options;
      options.block_rows = c.i;
      options.rank = c.rank;
      options.chunk_columns = chunk;
      options.excluded_columns = excluded;
      ProjectionResidual residual;
      ASSERT_TRUE(ComputeProjectionResidual(y, options, &residual).ok()) << c.what;
      ASSERT_EQ(residual.column_norms.size(), j);
      EXPECT_LT((residual.column_norms - reference).norm(), 1e-10 * reference.norm())
          << c.what << ", chunk " << chunk;
      EXPECT_EQ(residual.wp_rank, deficient ? c.i * c.m + 1 - c.i : c.i * c.m + 1) << c.what;
    }
  }
}

// A refit through the cache re-factors only the segments whose excluded columns
// changed and must give the uncached result bit for bit, whatever it reuses.
TEST(ProjectionResidualTest, CachedRefitEqualsUncachedRefitExactly) {
  std::mt19937_64 generator(23);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd y(4, 20011);  // about five segments of 16 blocks of 256 rows
  for (int t = 0; t < y.cols(); ++t) {
    for (int c = 0; c < 4; ++c) y(c, t) = normal(generator);
  }
  ProjectionResidualOptions options;
  options.block_rows = 3;
  options.max_downdate_share = 0.0;  // segment reuse only (the downdate: next test)
  const int j = static_cast<int>(y.cols()) - 5;
  ProjectionResidualCache cache;
  ProjectionResidual plain, cached, uncached;
  ASSERT_TRUE(ComputeProjectionResidual(y, options, &plain, &cache).ok());
  std::vector<std::vector<bool>> masks;
  std::vector<bool> mask(j, false);
  for (int t = 0; t < j; ++t) mask[t] = (t % 97) < 9;
  masks.push_back(mask);
  mask[5000] = !mask[5000];  // one segment changes
  masks.push_back(mask);
  masks.push_back(mask);     // none changes
  masks.push_back(std::vector<bool>());  // back to the plain fit
  for (size_t k = 0; k < masks.size(); ++k) {
    options.excluded_columns = masks[k];
    ASSERT_TRUE(ComputeProjectionResidual(y, options, &cached, &cache).ok());
    ASSERT_TRUE(ComputeProjectionResidual(y, options, &uncached).ok());
    EXPECT_TRUE(cached.column_norms == uncached.column_norms) << "mask " << k;
    EXPECT_TRUE(cached.M_hat == uncached.M_hat) << "mask " << k;
  }
  EXPECT_TRUE(cached.column_norms == plain.column_norms);
  // Other samples of the same size: the cache does not apply (its address differs).
  const Eigen::MatrixXd other = y.reverse();
  ASSERT_TRUE(ComputeProjectionResidual(other, options, &cached, &cache).ok());
  ASSERT_TRUE(ComputeProjectionResidual(other, options, &uncached).ok());
  EXPECT_TRUE(cached.column_norms == uncached.column_norms);
  // Rows of a taller matrix are not contiguous columns: copied, so never cached, even
  // when successive copies land at one address.
  Eigen::MatrixXd taller(5, y.cols());
  taller << other, Eigen::RowVectorXd::Zero(y.cols());
  ASSERT_TRUE(ComputeProjectionResidual(taller.topRows(4), options, &cached, &cache).ok());
  taller.topRows(4) = y;
  ASSERT_TRUE(ComputeProjectionResidual(taller.topRows(4), options, &cached, &cache).ok());
  ASSERT_TRUE(ComputeProjectionResidual(y, options, &uncached).ok());
  EXPECT_TRUE(cached.column_norms == uncached.column_norms);
}

// A refit updated from the cache's last fit (rows it now keeps folded in, rows it now
// excludes taken out by the whitened downdate) solves the same least-squares problem
// as re-factoring the kept rows: M_hat and every column norm agree to rounding, on
// noisy switching data, with a rank constraint, and on exact switching data. Rows that
// hold most of a
// direction of W_p (share above max_downdate_share) are re-factored instead,
// bit-identical to no cache.
TEST(ProjectionResidualTest, UpdatedRefitMatchesRefactoredRefit) {
  struct Case {
    const char* what;
    Eigen::MatrixXd y;
    int rank;
  };
  std::vector<Case> cases;
  std::vector<int> switches;
  Eigen::MatrixXd noisy = SwitchingData(4, 4, 2, 60, 31, &switches);
  std::mt19937_64 generator(5);
  std::normal_distribution<double> normal(0.0, 1e-3);
  for (int t = 0; t < noisy.cols(); ++t) {
    for (int c = 0; c < noisy.rows(); ++c) noisy(c, t) += normal(generator);
  }
  cases.push_back({"noisy", noisy, 0});
  cases.push_back({"noisy rank 6", noisy, 6});
  // 2 modes of 6 states and the constant fill the 13 rows of W_p (full rank, exact).
  cases.push_back({"exact", SwitchingData(6, 4, 2, 60, 32, &switches), 0});
  for (const Case& c : cases) {
    ProjectionResidualOptions options;
    options.block_rows = 3;
    options.rank = c.rank;
    const int j = static_cast<int>(c.y.cols()) - 5;
    ProjectionResidualCache cache;
    ProjectionResidual plain, updated, refactored;
    ASSERT_TRUE(ComputeProjectionResidual(c.y, options, &plain, &cache).ok()) << c.what;
    // The columns around the largest tenth of the residual, as the robust refit does.
    std::vector<double> sorted(plain.column_norms.data(), plain.column_norms.data() + j);
    std::nth_element(sorted.begin(), sorted.begin() + 9 * j / 10, sorted.end());
    const double level = sorted[9 * j / 10];
    std::vector<bool> mask(j, false);
    for (int t = 0; t < j; ++t) {
      if (plain.column_norms(t) <= level) continue;
      for (int u = std::max(0, t - 4); u <= std::min(j - 1, t + 4); ++u) mask[u] = true;
    }
    // Three refits: the mask, one column fewer excluded and another more, a run of 12
    // columns moved around a switch (exclusions both added and removed).
    std::vector<std::vector<bool>> masks = {mask};
    mask[j / 2] = !mask[j / 2];
    mask[j / 3] = !mask[j / 3];
    masks.push_back(mask);
    const int s = switches[switches.size() / 2] - 8;
    for (int u = s - 6; u < s + 6; ++u) mask[u] = !mask[u];
    masks.push_back(mask);
    int before = 0;
    for (size_t k = 0; k < masks.size(); ++k) {
      options.excluded_columns = masks[k];
      ASSERT_TRUE(ComputeProjectionResidual(c.y, options, &updated, &cache).ok()) << c.what;
      ASSERT_TRUE(ComputeProjectionResidual(c.y, options, &refactored).ok()) << c.what;
      // After the first refit, the changes are a few columns: always an update.
      if (k > 0) EXPECT_EQ(cache.downdates, before + 1) << c.what << ", refit " << k;
      before = cache.downdates;
      const double scale = refactored.M_hat.norm();
      EXPECT_LT((updated.M_hat - refactored.M_hat).norm(), 1e-9 * scale)
          << c.what << ", refit " << k;
      const double peak = refactored.column_norms.maxCoeff();
      EXPECT_LT((updated.column_norms - refactored.column_norms).lpNorm<Eigen::Infinity>(),
                1e-10 * peak)
          << c.what << ", refit " << k;
      EXPECT_EQ(updated.wp_rank, refactored.wp_rank) << c.what;
    }
  }
  // Most of the rows excluded: they hold more than half of W_p, above a bound of 0.5,
  // so the kept rows are re-factored (bit-identical to no cache).
  ProjectionResidualOptions options;
  options.block_rows = 3;
  options.max_downdate_share = 0.5;
  ProjectionResidualCache cache;
  ProjectionResidual plain, cached, uncached;
  ASSERT_TRUE(ComputeProjectionResidual(noisy, options, &plain, &cache).ok());
  const int j = static_cast<int>(noisy.cols()) - 5;
  options.excluded_columns.assign(j, true);
  for (int t = 0; t < j; t += 5) options.excluded_columns[t] = false;
  ASSERT_TRUE(ComputeProjectionResidual(noisy, options, &cached, &cache).ok());
  ASSERT_TRUE(ComputeProjectionResidual(noisy, options, &uncached).ok());
  EXPECT_EQ(cache.downdates, 0);
  EXPECT_GT(cache.last_share, 0.5);
  EXPECT_TRUE(cached.column_norms == uncached.column_norms);
  EXPECT_TRUE(cached.M_hat == uncached.M_hat);
  // max_downdate_share must lie in [0, 1).
  for (double bad : {-0.1, 1.0, std::nan("")}) {
    options.max_downdate_share = bad;
    const Status status = ComputeProjectionResidual(noisy, options, &cached, &cache);
    EXPECT_FALSE(status.ok());
    EXPECT_NE(status.message().find("max_downdate_share"), std::string::npos) << status.message();
  }
}

TEST(ProjectionResidualTest, RankConstraintIsBestApproximationOfTheProjection) {
  std::mt19937_64 generator(4);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd y(2, 200);
  for (int t = 0; t < y.cols(); ++t) y.col(t) << normal(generator), normal(generator);
  ProjectionResidualOptions options;
  options.block_rows = 3;
  options.rank = 2;
  ProjectionResidual residual;
  ASSERT_TRUE(ComputeProjectionResidual(y, options, &residual).ok());
  Eigen::MatrixXd Y_p, Y_f, W_p;
  ASSERT_TRUE(BuildBlockHankel(y, 3, &Y_p, &Y_f, &W_p).ok());
  const Eigen::MatrixXd prediction = residual.M_hat * W_p;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(prediction);
  EXPECT_LT(svd.singularValues()(2), 1e-9 * svd.singularValues()(0));
  // |E_hat|^2 = |E_full|^2 + sum of the dropped squared singular values.
  ProjectionResidualOptions full = options;
  full.rank = 0;
  ProjectionResidual unconstrained;
  ASSERT_TRUE(ComputeProjectionResidual(y, full, &unconstrained).ok());
  double dropped = 0.0;
  for (size_t k = 2; k < unconstrained.rank_singular_values.size(); ++k) {
    dropped += unconstrained.rank_singular_values[k] * unconstrained.rank_singular_values[k];
  }
  EXPECT_NEAR(residual.column_norms.squaredNorm(),
              unconstrained.column_norms.squaredNorm() + dropped,
              1e-8 * residual.column_norms.squaredNorm());
}

// Known answer: on exact 2- and 3-mode affine switching data with i m >= the combined
// order, the robust residual path finds every switch at its exact sample, and the
// first-pass residual (the paper's) has its impulse support starting at tau - 2i + 1.
TEST(ProjectionResidualTest, ExactSwitchesOnRandomTwoAndThreeModeSystems) {
  struct Case { int n, m, modes; };
  const std::vector<Case> cases = {{2, 1, 2}, {3, 2, 2}, {2, 2, 3}, {4, 2, 3}, {3, 3, 2},
                                   {2, 3, 3}};
  for (size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    std::vector<int> truth;
    const Eigen::MatrixXd y = SwitchingData(c.n, c.m, c.modes, 8, 100 + k, &truth);
    Sequence sequence;
    sequence.samples = y;
    for (int ch = 0; ch < c.m; ++ch) sequence.channel_names.push_back("y" + std::to_string(ch));
    SwitchDetectorOptions options;
    options.residual.block_rows = (c.modes * c.n + 1 + c.m - 1) / c.m + 1;
    SwitchDetection detection;
    ASSERT_TRUE(DetectSwitches(sequence, options, &detection).ok());
    EXPECT_EQ(detection.switches, truth) << "n " << c.n << " m " << c.m << " modes " << c.modes;
  }
}

TEST(ProjectionResidualTest, PaperPeakIsIColumnsBeforeAnIsolatedSwitch) {
  // One switch between two first-order systems observed directly (y = x): the impulse
  // column tau - i holds Gamma_i S, the largest, so the paper's peak is exact.
  Eigen::MatrixXd y(1, 120);
  for (int t = 0; t < 60; ++t) y(0, t) = 2.0 * std::pow(0.9, t) + 1.0;
  for (int t = 60; t < 120; ++t) y(0, t) = -3.0 * std::pow(0.7, t - 60) + 0.5;
  for (int i : {3, 4, 5}) {
    ProjectionResidualOptions options;
    options.block_rows = i;
    ProjectionResidual residual;
    ASSERT_TRUE(ComputeProjectionResidual(y, options, &residual).ok());
    Eigen::Index column;
    residual.column_norms.maxCoeff(&column);
    EXPECT_EQ(column, 60 - i) << "i = " << i;
    Eigen::Index sample;
    residual.signal.maxCoeff(&sample);
    EXPECT_EQ(sample, 60);
  }
}

TEST(ProjectionResidualTest, NoiseRobustnessWithFixedSeed) {
  std::vector<int> truth;
  Eigen::MatrixXd y = SwitchingData(2, 2, 2, 10, 7, &truth);
  std::mt19937_64 generator(11);
  std::normal_distribution<double> normal(0.0, 1e-3);
  for (int t = 0; t < y.cols(); ++t) {
    for (int c = 0; c < y.rows(); ++c) y(c, t) += normal(generator);
  }
  Sequence sequence;
  sequence.samples = y;
  sequence.channel_names = {"a", "b"};
  SwitchDetectorOptions options;
  options.residual.block_rows = 4;
  SwitchDetection detection;
  ASSERT_TRUE(DetectSwitches(sequence, options, &detection).ok());
  ASSERT_EQ(detection.switches.size(), truth.size());
  for (size_t s = 0; s < truth.size(); ++s) {
    EXPECT_LE(std::abs(detection.switches[s] - truth[s]), 2) << s;
  }
}

TEST(ProjectionResidualTest, TooShortSeriesIsAnError) {
  const Eigen::MatrixXd y = Eigen::MatrixXd::Random(2, 12);
  ProjectionResidualOptions options;
  options.block_rows = 3;
  ProjectionResidual residual;
  const Status status = ComputeProjectionResidual(y, options, &residual);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(),
            "projection residual: series has 12 frames; i = 3 block rows of 2 channels need "
            "at least 16 (2i - 1 + i m + 1 + 4)");
  EXPECT_EQ(MinimumFramesForBlockRows(2, 3), 16);
  EXPECT_TRUE(ComputeProjectionResidual(Eigen::MatrixXd::Random(2, 16), options, &residual).ok());
}

TEST(ProjectionResidualTest, BlockRowsBelowOneIsAnError) {
  ProjectionResidualOptions options;
  options.block_rows = 0;
  ProjectionResidual residual;
  const Status status = ComputeProjectionResidual(Eigen::MatrixXd::Random(2, 50), options, &residual);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(), "projection residual: block_rows (i) must be >= 1, got 0");
}

TEST(ProjectionResidualTest, RankAboveWpRowsIsAnError) {
  ProjectionResidualOptions options;
  options.rank = 8;
  ProjectionResidual residual;
  const Status status = ComputeProjectionResidual(Eigen::MatrixXd::Random(2, 50), options, &residual);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(), "projection residual: rank 8 exceeds the i m + 1 = 7 rows of W_p");
}

TEST(ProjectionResidualTest, NonFiniteSamplesAreAnError) {
  Eigen::MatrixXd y = Eigen::MatrixXd::Random(2, 50);
  y(1, 17) = std::numeric_limits<double>::quiet_NaN();
  ProjectionResidual residual;
  Status status = ComputeProjectionResidual(y, ProjectionResidualOptions(), &residual);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(), "projection residual: sample of channel 1 at frame 17 is not a "
                              "finite number (NaN or Inf)");
  y(1, 17) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(ComputeProjectionResidual(y, ProjectionResidualOptions(), &residual).ok());
}

// Documented fallback: constant or duplicated channels make W_p rank deficient; the
// projection uses W_p's numerical row space, and the result equals that of the data
// without the redundant channel (whose residual rows are zero / duplicated).
TEST(ProjectionResidualTest, RankDeficientWpFallsBackToNumericalRowSpace) {
  std::vector<int> truth;
  const Eigen::MatrixXd y = SwitchingData(2, 2, 2, 6, 5, &truth);
  ProjectionResidualOptions options;
  options.block_rows = 4;
  ProjectionResidual base;
  ASSERT_TRUE(ComputeProjectionResidual(y, options, &base).ok());
  // Constant third channel: W_p loses i rows of rank (they are multiples of the ones row).
  Eigen::MatrixXd with_constant(3, y.cols());
  with_constant << y, Eigen::RowVectorXd::Constant(y.cols(), 4.0);
  ProjectionResidual constant;
  ASSERT_TRUE(ComputeProjectionResidual(with_constant, options, &constant).ok());
  EXPECT_EQ(constant.wp_rows, 13);
  EXPECT_EQ(constant.wp_rank, 9);
  EXPECT_LT((constant.column_norms - base.column_norms).norm(), 1e-8 * base.column_norms.norm());
  // Duplicated channel: every residual row appears twice, so norms scale by sqrt(2)
  // where the duplicated channel's rows carry the residual.
  Eigen::MatrixXd duplicated(3, y.cols());
  duplicated << y, y.row(0);
  ProjectionResidual dup;
  ASSERT_TRUE(ComputeProjectionResidual(duplicated, options, &dup).ok());
  EXPECT_EQ(dup.wp_rank, 9);
  EXPECT_TRUE(dup.column_norms.allFinite());
  EXPECT_GE(dup.column_norms.minCoeff(), 0.0);
  // All constant: nothing to explain, E_hat = 0.
  ProjectionResidual flat;
  ASSERT_TRUE(ComputeProjectionResidual(Eigen::MatrixXd::Constant(2, 60, 3.0), options, &flat).ok());
  EXPECT_EQ(flat.wp_rank, 1);
  EXPECT_LT(flat.column_norms.maxCoeff(), 1e-12);
}

TEST(ProjectionResidualTest, SuggestBlockRowsFromSingularValues) {
  std::mt19937_64 generator(9);
  // One mode, n = 4, m = 2: order with the constant state 5 -> i = 3.
  const AffineStateSpace model = testing::RandomStableSystem(4, 2, &generator, 0.9, 0.98);
  Eigen::VectorXd x0 = Eigen::VectorXd::Ones(4);
  const Eigen::MatrixXd y = Simulate(model, x0, 300);
  BlockRowsSuggestion suggestion;
  ASSERT_TRUE(SuggestBlockRows(y, 8, 1e-8, &suggestion).ok());
  EXPECT_EQ(suggestion.order_estimate, 5);
  EXPECT_EQ(suggestion.block_rows, 3);
  const Status bad = SuggestBlockRows(y.leftCols(10), 8, 1e-8, &suggestion);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.message(), "suggest block rows: series has 10 frames; a depth-8 Hankel matrix "
                           "of 2 channels needs at least 28");
}

}  // namespace
}  // namespace slds
