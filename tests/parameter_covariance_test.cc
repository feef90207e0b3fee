#include "slds/estimation/parameter_covariance.h"

#include <algorithm>
#include <complex>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/LU>
#include <Eigen/QR>
#include <gtest/gtest.h>

#include "slds/estimation/prediction_error.h"
#include "slds/estimation/random_system.h"
#include "slds/estimation/subspace_identification.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

struct Identified {
  std::vector<AffineStateSpace> models;
  std::vector<Eigen::VectorXd> x0;
};

// Subspace identification, then prediction-error refinement to convergence.
Status Identify(const std::vector<PemSegment>& segments, int n, Identified* out) {
  std::vector<Eigen::MatrixXd> y;
  for (const PemSegment& s : segments) y.push_back(s.y);
  SubspaceOptions subspace;
  subspace.order = n;
  subspace.block_rows = n + 2;
  SubspaceResult start;
  SLDS_RETURN_IF_ERROR(IdentifySubspace(y, {}, subspace, &start));
  out->models = {start.model};
  out->x0 = start.initial_states;
  PredictionErrorOptions pem;
  pem.max_iterations = 100;
  PredictionErrorSummary summary;
  return RefinePredictionError(segments, pem, &out->models, &out->x0, &summary);
}

std::vector<PemSegment> Simulate(const AffineStateSpace& truth, int segments, int frames,
                                 std::mt19937_64* generator) {
  std::vector<PemSegment> out;
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int s = 0; s < segments; ++s) {
    Eigen::VectorXd x0(truth.state_dim());
    for (int i = 0; i < x0.size(); ++i) x0(i) = normal(*generator);
    out.push_back({SimulateWithInnovations(truth, x0, frames, generator), Eigen::MatrixXd(), 0});
  }
  return out;
}

// The invariants' covariance must not depend on the state basis of the estimate.
TEST(ParameterCovarianceTest, InvariantUnderSimilarityOfTheEstimate) {
  std::mt19937_64 generator(3);
  const AffineStateSpace truth = testing::RandomStableSystem(3, 2, &generator);
  const std::vector<PemSegment> segments = Simulate(truth, 4, 150, &generator);
  Identified estimate;
  ASSERT_TRUE(Identify(segments, 3, &estimate).ok());
  const InvariantFunction f = StandardInvariants(estimate.models, 4, true);
  InvariantCovariance a;
  ASSERT_TRUE(EstimateInvariantCovariance(segments, estimate.models, estimate.x0, f, {}, &a).ok());
  EXPECT_EQ(a.gauge_dimension, 3 * 3 + 1);

  Eigen::MatrixXd random(3, 3);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int i = 0; i < 9; ++i) random(i) = normal(generator);
  const Eigen::MatrixXd T = random + 3.0 * Eigen::MatrixXd::Identity(3, 3);
  const Eigen::MatrixXd Ti = T.inverse();
  std::vector<AffineStateSpace> transformed = estimate.models;
  transformed[0].A = T * estimate.models[0].A * Ti;
  transformed[0].b = T * estimate.models[0].b;
  transformed[0].C = estimate.models[0].C * Ti;
  transformed[0].K = T * estimate.models[0].K;
  std::vector<Eigen::VectorXd> x0;
  for (const Eigen::VectorXd& x : estimate.x0) x0.push_back(T * x);
  InvariantCovariance b;
  ASSERT_TRUE(EstimateInvariantCovariance(segments, transformed, x0, f, {}, &b).ok());
  for (int i = 0; i < a.sd.size(); ++i) {
    EXPECT_NEAR(b.values(i), a.values(i), 1e-8 * (1.0 + std::abs(a.values(i)))) << a.names[i];
    EXPECT_NEAR(b.sd(i), a.sd(i), 1e-4 * a.sd.maxCoeff()) << a.names[i];
  }
}

// Against a parametric bootstrap (simulate from the estimate, identify again; replicates
// where the re-identification ended in another local minimum left out): the
// linearized standard deviations agree within 20 % in the median invariant and within
// 30 % in every one (100 replicates: the bootstrap's own sampling error of a standard
// deviation is 1 / sqrt(2 * 99) = 7 %, so 20 % is 3 sampling sds for one invariant;
// the worst of 20-40 invariants needs more room).
TEST(ParameterCovarianceTest, AgreesWithParametricBootstrapOnRandomSystems) {
  struct Case { int n, m, seed; };
  for (const Case& c : {Case{2, 1, 11}, Case{3, 2, 12}, Case{4, 2, 13}, Case{4, 3, 14}}) {
    std::mt19937_64 generator(c.seed);
    // Innovations that excite the dynamics (K entries of order 0.5, not 0.1) and
    // eigenvalue moduli 0.1 apart: the linearization holds when the data determine
    // the parameters well and no two eigenvalues trade places between replicates.
    RandomSystemOptions system_options;
    system_options.max_modulus = 0.9;
    system_options.min_separation = 0.1;
    system_options.gain_scale = 0.5;
    const AffineStateSpace truth = RandomSeparatedSystem(c.n, c.m, system_options, &generator);
    const std::vector<PemSegment> segments = Simulate(truth, 6, 300, &generator);
    Identified estimate;
    ASSERT_TRUE(Identify(segments, c.n, &estimate).ok());
    const InvariantFunction f = StandardInvariants(estimate.models, 3, false);
    InvariantCovariance linearized;
    ASSERT_TRUE(EstimateInvariantCovariance(segments, estimate.models, estimate.x0, f, {},
                                            &linearized).ok());
    BootstrapOptions options;
    options.replicates = 100;
    options.seed = c.seed;
    BootstrapResult bootstrap;
    const IdentifyFunction identify = [&](const std::vector<PemSegment>& s,
                                          std::vector<AffineStateSpace>* models) {
      Identified again;
      SLDS_RETURN_IF_ERROR(Identify(s, c.n, &again));
      *models = again.models;
      return Status::Ok();
    };
    ASSERT_TRUE(ParametricBootstrap(segments, estimate.models, estimate.x0, f, identify, options,
                                    &bootstrap).ok());
    EXPECT_LE(bootstrap.failed + bootstrap.outliers, 10);
    // Linearization holds for an eigenvalue whose sd is small against its distance to
    // the nearest other eigenvalue (for a complex pair: to its conjugate, 2 |im|);
    // beyond that, replicates' eigenvalues trade places or a pair turns real.
    double worst = 0.0;
    int compared = 0;
    std::vector<double> deviations;
    for (int i = 0; i < linearized.sd.size(); ++i) {
      if (bootstrap.sd(i) < 1e-9) continue;  // the imaginary part of a real eigenvalue
      if (i < 3 * c.n) {
        const int e = i / 3;
        std::complex<double> value(linearized.values(3 * e), linearized.values(3 * e + 1));
        double gap = std::numeric_limits<double>::infinity();
        for (int j = 0; j < c.n; ++j) {
          const std::complex<double> other(linearized.values(3 * j), linearized.values(3 * j + 1));
          if (j != e) gap = std::min(gap, std::abs(value - other));
        }
        if (linearized.sd(3 * e + 2) > 0.25 * gap) continue;
      }
      ++compared;
      const double ratio = linearized.sd(i) / bootstrap.inlier_sd(i);
      worst = std::max(worst, std::abs(ratio - 1.0));
      deviations.push_back(std::abs(ratio - 1.0));
      EXPECT_NEAR(ratio, 1.0, 0.3) << "n = " << c.n << " m = " << c.m << " " << linearized.names[i]
                                   << ": linearized " << linearized.sd(i) << ", bootstrap "
                                   << bootstrap.inlier_sd(i) << " (all replicates " << bootstrap.sd(i) << ")";
    }
    EXPECT_GE(compared, c.n * c.m * 3);  // at least every Markov parameter
    std::nth_element(deviations.begin(), deviations.begin() + deviations.size() / 2, deviations.end());
    EXPECT_LT(deviations[deviations.size() / 2], 0.2);
    std::cout << "n = " << c.n << ", m = " << c.m << ": " << linearized.sd.size()
              << " invariants, worst |sd ratio - 1| = " << worst
              << " over " << compared << " compared; " << bootstrap.outliers
              << " outlying and " << bootstrap.failed << " failed replicates\n";
  }
}

TEST(ParameterCovarianceTest, RejectsBadInput) {
  AffineStateSpace model(2, 1);
  model.A << 0.5, 0.1, 0.0, 0.4;
  model.C << 1.0, 0.0;
  const InvariantFunction f = StandardInvariants({model}, 2);
  InvariantCovariance result;
  const std::vector<PemSegment> segments = {{Eigen::MatrixXd::Ones(1, 20), Eigen::MatrixXd(), 0}};
  EXPECT_FALSE(EstimateInvariantCovariance(segments, {model}, {}, f, {}, &result).ok());
  std::vector<AffineStateSpace> singular = {model};
  singular[0].R.setZero();
  const Status status =
      EstimateInvariantCovariance(segments, singular, {Eigen::VectorXd::Zero(2)}, f, {}, &result);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("R is not positive definite"), std::string::npos);
}

}  // namespace
}  // namespace slds
