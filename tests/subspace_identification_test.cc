#include "slds/estimation/subspace_identification.h"

#include <random>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "slds/estimation/initial_state.h"
#include "slds/estimation/invariants.h"
#include "slds/estimation/random_system.h"
#include "slds/models/sequence_io.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

struct Size {
  int n, m, p;
};

// Noise-free data: eigenvalues, the gauge-invariant steady output, Markov parameters
// of the inputs (and of b when n <= m, where the constant shift gauge is trivial) and
// every segment's outputs are recovered to 1e-6.
TEST(SubspaceIdentificationTest, ExactOnNoiseFreeRandomSystems) {
  const std::vector<Size> sizes = {{2, 1, 0}, {3, 2, 0}, {4, 4, 0}, {6, 3, 0},
                                   {5, 2, 1}, {8, 4, 0}, {3, 1, 2}};
  std::mt19937_64 generator(11);
  for (const Size& size : sizes) {
    SCOPED_TRACE("n = " + std::to_string(size.n) + ", m = " + std::to_string(size.m) +
                 ", p = " + std::to_string(size.p));
    RandomSystemOptions system_options;
    system_options.input_dim = size.p;
    const AffineStateSpace truth =
        RandomSeparatedSystem(size.n, size.m, system_options, &generator);
    std::vector<Eigen::VectorXd> x0;
    std::vector<Eigen::MatrixXd> inputs;
    const std::vector<Eigen::MatrixXd> y =
        SimulateSegments(truth, 12, 50, 1.0, false, &generator, &x0, &inputs);
    SubspaceOptions options;
    options.estimate_kalman_gain = false;
    options.block_rows = (size.n + size.m - 1) / size.m + 2;
    for (SubspaceWeighting weighting : {SubspaceWeighting::kN4sid, SubspaceWeighting::kMoesp}) {
      options.weighting = weighting;
      SubspaceResult result;
      const Status status =
          IdentifySubspace(y, size.p > 0 ? inputs : std::vector<Eigen::MatrixXd>(), options,
                           &result);
      ASSERT_TRUE(status.ok()) << status;
      ASSERT_EQ(result.model.state_dim(), size.n) << result.summary.BriefReport();
      EXPECT_LT(MaxRelativeEigenvalueError(truth.A, result.model.A), 1e-6);
      EXPECT_LT(RelativeError(SteadyOutput(truth), SteadyOutput(result.model)), 1e-6);
      if (size.n <= size.m) {
        EXPECT_LT(RelativeError(MarkovParameters(truth.A, truth.C, truth.b, 10),
                                MarkovParameters(result.model.A, result.model.C,
                                                 result.model.b, 10)),
                  1e-6);
        EXPECT_EQ(result.summary.b_gauge_dimension, 0);
      } else {
        EXPECT_EQ(result.summary.b_gauge_dimension, size.n - size.m);
      }
      if (size.p > 0) {
        EXPECT_LT(RelativeError(MarkovParameters(truth.A, truth.C, truth.B, 10),
                                MarkovParameters(result.model.A, result.model.C,
                                                 result.model.B, 10)),
                  1e-6);
        EXPECT_LT(RelativeError(truth.D, result.model.D), 1e-6);
      }
      for (size_t s = 0; s < y.size(); ++s) {
        const Eigen::MatrixXd yhat =
            Simulate(result.model, result.initial_states[s], 50,
                     size.p > 0 ? inputs[s] : Eigen::MatrixXd());
        EXPECT_LT(RelativeError(y[s], yhat), 1e-6);
      }
    }
  }
}

TEST(SubspaceIdentificationTest, OrderRuleFindsTheLargestLogarithmicGap) {
  EXPECT_EQ(OrderFromSingularValues({69.8841, 14.9963, 3.6675, 1.9677, 0.3000, 0.2078,
                                     0.1651},
                                    6, 1e-10),
            4);
  EXPECT_EQ(OrderFromSingularValues({5.0, 4.0, 3.0, 1e-14, 1e-15}, 4, 1e-10), 3);
  // Limited by max_order: the largest gap among the first two candidates.
  EXPECT_EQ(OrderFromSingularValues({5.0, 4.0, 3.0, 1e-14, 1e-15}, 2, 1e-10), 2);
  EXPECT_EQ(OrderFromSingularValues({8.0, 4.0, 3.0, 1e-14, 1e-15}, 2, 1e-10), 1);
}

TEST(SubspaceIdentificationTest, AutomaticOrderOnNoiseFreeData) {
  std::mt19937_64 generator(5);
  const AffineStateSpace truth = RandomSeparatedSystem(5, 3, RandomSystemOptions(), &generator);
  std::vector<Eigen::VectorXd> x0;
  const std::vector<Eigen::MatrixXd> y = SimulateSegments(truth, 10, 40, 1.0, false,
                                                          &generator, &x0);
  SubspaceOptions options;
  options.block_rows = 4;
  options.estimate_kalman_gain = false;
  SubspaceResult result;
  ASSERT_TRUE(IdentifySubspace(y, {}, options, &result).ok());
  EXPECT_EQ(result.summary.order, 5);
  EXPECT_EQ(result.summary.singular_values.size(), 12u);
}

// With innovations noise the Riccati step gives a stable predictor whose Markov
// parameters C A^k K approach the truth; CVA also works then.
TEST(SubspaceIdentificationTest, KalmanGainFromInnovationsData) {
  std::mt19937_64 generator(21);
  RandomSystemOptions system_options;
  system_options.gain_scale = 0.3;
  const AffineStateSpace truth = RandomSeparatedSystem(4, 2, system_options, &generator);
  std::vector<Eigen::VectorXd> x0;
  const std::vector<Eigen::MatrixXd> y =
      SimulateSegments(truth, 200, 100, 1.0, true, &generator, &x0);
  for (SubspaceWeighting weighting :
       {SubspaceWeighting::kN4sid, SubspaceWeighting::kMoesp, SubspaceWeighting::kCva}) {
    SCOPED_TRACE(SubspaceWeightingName(weighting));
    SubspaceOptions options;
    options.block_rows = 5;
    options.order = 4;
    options.weighting = weighting;
    SubspaceResult result;
    const Status status = IdentifySubspace(y, {}, options, &result);
    ASSERT_TRUE(status.ok()) << status;
    EXPECT_LT(result.model.PredictorSpectralRadius(), 1.0);
    EXPECT_LT(MaxRelativeEigenvalueError(truth.A, result.model.A), 0.05);
    EXPECT_LT(RelativeError(MarkovParameters(truth.A, truth.C, truth.K, 10),
                            MarkovParameters(result.model.A, result.model.C, result.model.K,
                                             10)),
              0.2);
    EXPECT_NEAR(result.model.R(0, 0), truth.R(0, 0), 0.2 * truth.R(0, 0));
  }
}

TEST(SubspaceIdentificationTest, EnforcedStabilityGivesAStableA) {
  // An unstable system identified with enforcement comes out stable.
  AffineStateSpace truth(2, 1);
  truth.A << 1.05, 0.2, 0.0, 0.9;  // eigenvalues 1.05, 0.9
  truth.C << 1.0, 0.5;
  truth.b << 0.1, 0.0;
  std::vector<Eigen::MatrixXd> y;
  for (int s = 0; s < 5; ++s) y.push_back(Simulate(truth, Eigen::Vector2d(s, 1.0 - s), 30));
  SubspaceOptions options;
  options.order = 2;
  options.block_rows = 3;
  options.estimate_kalman_gain = false;
  SubspaceResult plain, enforced;
  ASSERT_TRUE(IdentifySubspace(y, {}, options, &plain).ok());
  EXPECT_GT(plain.summary.spectral_radius, 1.0);
  options.enforce_stability = true;
  ASSERT_TRUE(IdentifySubspace(y, {}, options, &enforced).ok());
  EXPECT_TRUE(enforced.summary.stability_enforced);
  EXPECT_LT(enforced.summary.spectral_radius, 1.0);
}

// ---- Bad input: a status with a clear message, never an abort.

std::vector<Eigen::MatrixXd> SmallData(int segments, int frames, bool noise) {
  std::mt19937_64 generator(3);
  const AffineStateSpace truth = RandomSeparatedSystem(2, 1, RandomSystemOptions(), &generator);
  std::vector<Eigen::VectorXd> x0;
  return SimulateSegments(truth, segments, frames, 1.0, noise, &generator, &x0);
}

TEST(SubspaceIdentificationTest, RejectsSegmentShorterThanTwiceBlockRows) {
  std::vector<Eigen::MatrixXd> y = SmallData(4, 30, true);
  y[2] = y[2].leftCols(7).eval();
  SubspaceOptions options;
  options.block_rows = 4;
  SubspaceResult result;
  const Status status = IdentifySubspace(y, {}, options, &result);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(),
            "segment 2 has 7 frames, fewer than 2 i = 8 (block rows i = 4)");
}

TEST(SubspaceIdentificationTest, RejectsOrderAboveBlockRowsTimesOutputs) {
  SubspaceOptions options;
  options.block_rows = 3;
  options.order = 4;
  SubspaceResult result;
  const Status status = IdentifySubspace(SmallData(4, 30, true), {}, options, &result);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(),
            "order 4 is above block rows times outputs (i m = 3 x 1 = 3)");
  options.order = 3;
  const Status shift = IdentifySubspace(SmallData(4, 30, true), {}, options, &result);
  ASSERT_FALSE(shift.ok());
  EXPECT_NE(shift.message().find("shift invariance"), std::string::npos) << shift;
}

TEST(SubspaceIdentificationTest, RejectsNonFiniteSamples) {
  std::vector<Eigen::MatrixXd> y = SmallData(3, 30, true);
  y[1](0, 17) = std::numeric_limits<double>::quiet_NaN();
  SubspaceResult result;
  const Status status = IdentifySubspace(y, {}, SubspaceOptions(), &result);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(), "segment 1 frame 17: non-finite sample");
}

TEST(SubspaceIdentificationTest, RejectsSingularResidualCovariance) {
  SubspaceOptions options;
  options.order = 2;
  options.block_rows = 3;
  SubspaceResult result;
  const Status status = IdentifySubspace(SmallData(5, 30, false), {}, options, &result);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("residual output covariance is singular"),
            std::string::npos)
      << status;
  EXPECT_NE(status.message().find("estimate_kalman_gain = false"), std::string::npos);
}

TEST(SubspaceIdentificationTest, RejectsTooFewHankelColumnsAndEmptyInput) {
  SubspaceOptions options;
  options.block_rows = 6;
  SubspaceResult result;
  Status status = IdentifySubspace(SmallData(1, 14, true), {}, options, &result);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(),
            "too little data: the Hankel matrices have 3 columns for 13 rows (block rows "
            "6); add segments or reduce block rows");
  status = IdentifySubspace({}, {}, options, &result);
  EXPECT_EQ(status.message(), "subspace identification: no segments");
  options.block_rows = 1;
  status = IdentifySubspace(SmallData(1, 14, true), {}, options, &result);
  EXPECT_EQ(status.message(), "subspace options: block_rows must be 0 (automatic) or >= 2");
}

TEST(SubspaceIdentificationTest, RejectsRankDeficientDataForTheRequestedOrder) {
  SubspaceOptions options;
  options.order = 3;  // the data come from a second-order system
  options.block_rows = 4;
  options.estimate_kalman_gain = false;
  SubspaceResult result;
  const Status status = IdentifySubspace(SmallData(5, 30, false), {}, options, &result);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("rank deficient"), std::string::npos) << status;
}

TEST(SubspaceIdentificationTest, RejectsNonFiniteInputs) {
  std::vector<Eigen::MatrixXd> y = SmallData(3, 30, true);
  std::vector<Eigen::MatrixXd> u(3, Eigen::MatrixXd::Ones(1, 30));
  u[2](0, 4) = std::numeric_limits<double>::infinity();
  SubspaceResult result;
  const Status status = IdentifySubspace(y, u, SubspaceOptions(), &result);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(), "segment 2 frame 4: non-finite sample");
}

// CVA weights by the inverse square root of the future-output covariance, which is
// singular for noise-free data: a status, not a division by zero.
TEST(SubspaceIdentificationTest, CvaRejectsASingularOutputCovariance) {
  SubspaceOptions options;
  options.order = 2;
  options.block_rows = 3;
  options.weighting = SubspaceWeighting::kCva;
  options.estimate_kalman_gain = false;
  SubspaceResult result;
  const Status status = IdentifySubspace(SmallData(5, 30, false), {}, options, &result);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(),
            "CVA weighting: the future outputs are rank deficient (noise-free data?); use the "
            "N4SID or MOESP weighting");
}

// ---- DaISy dryer (the protocol of docs/design.md, "Measured facts").

struct DryerData {
  Eigen::MatrixXd u_est, y_est, u_val, y_val;
};

bool LoadDryer(DryerData* data) {
  const std::string dir = testing::SharedSysidDir();
  if (dir.empty()) return false;
  Eigen::MatrixXd table;
  const Status status = ReadNumericMatrix(dir + "/dryer.dat", &table);
  EXPECT_TRUE(status.ok()) << status;
  const double u_mean = table.col(0).head(600).mean();
  const double y_mean = table.col(1).head(600).mean();
  data->u_est = (table.col(0).head(600).array() - u_mean).matrix().transpose();
  data->y_est = (table.col(1).head(600).array() - y_mean).matrix().transpose();
  data->u_val = (table.col(0).segment(600, 400).array() - u_mean).matrix().transpose();
  data->y_val = (table.col(1).segment(600, 400).array() - y_mean).matrix().transpose();
  return true;
}

void ValidationFits(const AffineStateSpace& model, const DryerData& data,
                    double* simulation, double* one_step) {
  InitialStateResult sim, pred;
  ASSERT_TRUE(EstimateInitialState(model, data.y_val, data.u_val, false, &sim).ok());
  ASSERT_TRUE(EstimateInitialState(model, data.y_val, data.u_val, true, &pred).ok());
  *simulation = MeanFitPercent(data.y_val, sim.outputs);
  *one_step = MeanFitPercent(data.y_val, pred.outputs);
}

TEST(SubspaceIdentificationTest, DryerFitsMatchSlicot) {
  DryerData data;
  const bool loaded = LoadDryer(&data);
  SLDS_SKIP_IF_EMPTY(std::string(loaded ? "x" : ""), "DaISy dryer.dat");
  SubspaceOptions options;
  options.order = 4;
  options.block_rows = 15;
  options.affine = false;
  SubspaceResult result;
  ASSERT_TRUE(IdentifySubspace({data.y_est}, {data.u_est}, options, &result).ok());
  double simulation = 0.0, one_step = 0.0;
  ValidationFits(result.model, data, &simulation, &one_step);
  EXPECT_GE(simulation, 86.0);
  EXPECT_GE(one_step, 94.9);
  // Independent 40-sample segments identified together: within 1 point.
  std::vector<Eigen::MatrixXd> ys, us;
  for (int start = 0; start + 40 <= 600; start += 40) {
    ys.push_back(data.y_est.middleCols(start, 40));
    us.push_back(data.u_est.middleCols(start, 40));
  }
  options.block_rows = 5;
  SubspaceResult segmented;
  ASSERT_TRUE(IdentifySubspace(ys, us, options, &segmented).ok());
  double segmented_simulation = 0.0, segmented_one_step = 0.0;
  ValidationFits(segmented.model, data, &segmented_simulation, &segmented_one_step);
  EXPECT_NEAR(segmented_simulation, simulation, 1.0);
}

}  // namespace
}  // namespace slds
