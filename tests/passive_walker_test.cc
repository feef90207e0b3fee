#include "slds/models/passive_walker.h"

#include <cmath>
#include <limits>
#include <functional>
#include <random>

#include <glog/logging.h>
#include <gtest/gtest.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "slds/models/dormand_prince.h"
#include "slds/models/switching_system.h"

namespace slds {
namespace {

// docs/design.md, "Measured facts" (Garcia et al. 1998).
constexpr double kTheta0009 = 0.200310900544;
constexpr double kThetaDot0009 = -0.199832473005;
constexpr double kPhiDot0009 = -0.015822999948;
constexpr double kTheta0010 = 0.207347739625;
constexpr double kThetaDot0010 = -0.206130845239;

const WalkerFixedPoint& FixedPoint0009() {
  static const WalkerFixedPoint* fixed_point = [] {
    auto* result = new WalkerFixedPoint;
    CHECK(FindWalkerFixedPoint(0.009, WalkerIntegrationOptions(), result).ok());
    return result;
  }();
  return *fixed_point;
}

TEST(PassiveWalkerTest, FixedPointAtSlope0009MatchesGarcia) {
  const WalkerFixedPoint& fixed_point = FixedPoint0009();
  EXPECT_NEAR(fixed_point.state[0], kTheta0009, 1e-11);
  EXPECT_NEAR(fixed_point.state[1], kThetaDot0009, 1e-11);
  EXPECT_NEAR(fixed_point.state[2], 2.0 * kTheta0009, 1e-11);
  EXPECT_NEAR(fixed_point.state[3], kPhiDot0009, 1e-11);
  EXPECT_NEAR(fixed_point.step_time, 3.88246, 1e-4);
  // The next step returns to it.
  WalkerStep step;
  ASSERT_TRUE(WalkerStepMap(fixed_point.state, 0.009, WalkerIntegrationOptions(), &step).ok());
  EXPECT_LT((step.end_plus - fixed_point.state).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_NEAR(step.duration, 3.88246, 1e-4);
}

TEST(PassiveWalkerTest, StepMapEigenvaluesMatchGarcia) {
  const WalkerFixedPoint& fixed_point = FixedPoint0009();
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(std::abs(fixed_point.eigenvalues[i]), 0.589, 1e-2);
    EXPECT_NEAR(fixed_point.eigenvalues[i].real(), -0.190, 1e-3);
    EXPECT_NEAR(std::abs(fixed_point.eigenvalues[i].imag()), 0.558, 1e-3);
  }
  // The map is smooth: the central difference converges as h^2 (its entries are about
  // 6, so h = 1e-5 is within about 3e-6 of h = 1e-6).
  Eigen::Matrix2d coarse;
  const Eigen::Vector2d r(fixed_point.state[0], fixed_point.state[1]);
  ASSERT_TRUE(WalkerStepMapJacobian(r, 0.009, WalkerIntegrationOptions(), 1e-5, &coarse).ok());
  EXPECT_LT((coarse - fixed_point.jacobian).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_GT((coarse - fixed_point.jacobian).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(PassiveWalkerTest, FixedPointAtSlope0010MatchesGarcia) {
  WalkerFixedPoint fixed_point;
  ASSERT_TRUE(FindWalkerFixedPoint(0.010, WalkerIntegrationOptions(), &fixed_point).ok());
  EXPECT_NEAR(fixed_point.state[0], kTheta0010, 1e-11);
  EXPECT_NEAR(fixed_point.state[1], kThetaDot0010, 1e-11);
  EXPECT_LT(fixed_point.residual, 1e-10);
}

TEST(PassiveWalkerTest, StrikeLocatedToBetterThan1e9InTime) {
  const WalkerFixedPoint& fixed_point = FixedPoint0009();
  WalkerStep step;
  ASSERT_TRUE(WalkerStepMap(fixed_point.state, 0.009, WalkerIntegrationOptions(), &step).ok());
  // Independent check: integrate to the found time with a much finer tolerance and
  // evaluate g = phi - 2 theta there; |g| / |g'| bounds the time error.
  DormandPrinceOptions fine;
  fine.relative_tolerance = 1e-14;
  fine.absolute_tolerance = 1e-16;
  fine.max_step = 0.02;
  DormandPrince integrator(
      [](double, const Eigen::VectorXd& x, Eigen::VectorXd* dxdt) {
        *dxdt = WalkerDynamics(Eigen::Vector4d(x), 0.009);
      },
      fine);
  integrator.Reset(0.0, fixed_point.state);
  while (integrator.t() < step.duration) ASSERT_TRUE(integrator.Step(step.duration).ok());
  const Eigen::VectorXd& x = integrator.x();
  const double g = x[2] - 2.0 * x[0];
  const double rate = x[3] - 2.0 * x[1];
  EXPECT_GT(rate, 0.0);  // an upward crossing
  EXPECT_LT(x[0], 0.0);  // with theta < 0
  EXPECT_LT(std::abs(g / rate), 1e-9);
  // And the strike time agrees with a much finer-tolerance walker integration.
  WalkerIntegrationOptions tight;
  tight.relative_tolerance = 1e-13;
  tight.absolute_tolerance = 1e-15;
  tight.max_step = 0.05;
  WalkerStep fine_step;
  ASSERT_TRUE(WalkerStepMap(fixed_point.state, 0.009, tight, &fine_step).ok());
  EXPECT_LT(std::abs(fine_step.duration - step.duration), 1e-9);
  EXPECT_LT(step.strike_residual, 1e-12);
  // A loose tolerance still places the strike well inside 1e-6: the root is found on
  // the dense output and polished, not taken at an integration step.
  WalkerIntegrationOptions loose;
  loose.relative_tolerance = 1e-6;
  loose.absolute_tolerance = 1e-8;
  WalkerStep loose_step;
  ASSERT_TRUE(WalkerStepMap(fixed_point.state, 0.009, loose, &loose_step).ok());
  EXPECT_LT(std::abs(loose_step.duration - step.duration), 1e-5);
  EXPECT_LT(loose_step.strike_residual, 1e-12);
}

TEST(PassiveWalkerTest, AnalyticJacobianMatchesCentralDifferences) {
  std::mt19937_64 generator(5);
  std::uniform_real_distribution<double> uniform(-0.5, 0.5);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Vector4d x(uniform(generator), uniform(generator), uniform(generator),
                            uniform(generator));
    const double slope = 0.01 * (trial + 1);
    Eigen::Matrix4d numeric;
    for (int j = 0; j < 4; ++j) {
      Eigen::Vector4d plus = x, minus = x;
      plus[j] += 1e-6;
      minus[j] -= 1e-6;
      numeric.col(j) = (WalkerDynamics(plus, slope) - WalkerDynamics(minus, slope)) / 2e-6;
    }
    EXPECT_LT((numeric - WalkerJacobian(x, slope)).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(PassiveWalkerTest, HeelStrikeMapSwapsLegsAndLandsOnTheStrikeSurface) {
  const Eigen::Vector4d x_minus(-0.2, -0.21, -0.4, 0.3);
  const Eigen::Vector4d x_plus = WalkerHeelStrike(x_minus);
  EXPECT_DOUBLE_EQ(x_plus[0], 0.2);
  EXPECT_DOUBLE_EQ(x_plus[2], 0.4);
  EXPECT_DOUBLE_EQ(x_plus[1], std::cos(-0.4) * -0.21);
  EXPECT_DOUBLE_EQ(x_plus[3], std::cos(-0.4) * (1.0 - std::cos(-0.4)) * -0.21);
  const Eigen::Vector4d reduced = WalkerPostStrikeState(x_plus[0], x_plus[1]);
  EXPECT_LT((reduced - x_plus).cwiseAbs().maxCoeff(), 1e-15);
  // Leg angles are continuous: the old swing leg (theta - phi) becomes the stance leg.
  EXPECT_NEAR(x_plus[0], x_minus[0] - x_minus[2], 1e-15);
  EXPECT_NEAR(x_plus[0] - x_plus[2], x_minus[0], 1e-15);
}

TEST(PassiveWalkerTest, TwelveStepsGiveElevenSwitchesAtTheFirstSampleOfEachStance) {
  PassiveWalkerOptions options;
  PassiveWalkerData data;
  PassiveWalkerSummary summary;
  ASSERT_TRUE(SimulatePassiveWalker(options, &data, &summary).ok());
  ASSERT_EQ(data.switches.size(), 11u);
  ASSERT_EQ(data.strike_times.size(), 12u);
  const int T = data.sequence.num_frames();
  EXPECT_EQ(summary.frames, T);
  EXPECT_EQ(T, static_cast<int>(std::ceil(data.strike_times.back() / 0.1)));
  EXPECT_TRUE(data.sequence.Validate().ok());
  for (size_t s = 0; s < data.switches.size(); ++s) {
    const int k = data.switches[s];
    const double tau = data.strike_times[s];
    EXPECT_GE(data.times[k], tau);
    EXPECT_LT(data.times[k - 1], tau);
    // On the period-one gait every step lasts T*.
    EXPECT_NEAR(tau, (s + 1) * summary.fixed_point.step_time, 1e-8);
    EXPECT_EQ(k, static_cast<int>(std::ceil(tau / 0.1)));
    EXPECT_EQ(data.sequence.segment_starts[s + 1], k);
    EXPECT_EQ(data.sequence.mode_labels[s + 1], static_cast<int>((s + 1) % 2));
  }
  // First sample: left leg stance at theta*, right leg at theta* - phi* = -theta*.
  EXPECT_NEAR(data.sequence.samples(0, 0), kTheta0009, 1e-11);
  EXPECT_NEAR(data.sequence.samples(1, 0), -kTheta0009, 1e-11);
  EXPECT_EQ(data.sequence.channel_names[0], "left_leg");
  EXPECT_EQ(data.sequence.channel_names[1], "right_leg");
  // Leg angles are continuous across strikes: no jump larger than a normal sample step.
  double largest_step = 0.0;
  for (int k = 1; k < T; ++k) {
    largest_step = std::max(largest_step, (data.sequence.samples.col(k) -
                                           data.sequence.samples.col(k - 1)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(largest_step, 0.05);
  // Stance coordinates: the stance leg is the left leg in even segments.
  const int k = data.switches[0];  // first sample of the right stance
  EXPECT_DOUBLE_EQ(data.sequence.samples(1, k), data.states(0, k));
  EXPECT_DOUBLE_EQ(data.sequence.samples(0, k), data.states(1, k));
}

TEST(PassiveWalkerTest, LinearizedWalkerIsExactlyASwitchingAffineSystem) {
  PassiveWalkerOptions options;
  options.steps = 8;
  options.slope_jitter = 0.0003;
  options.seed = 11;
  PassiveWalkerData nonlinear, linear;
  ASSERT_TRUE(SimulatePassiveWalker(options, &nonlinear).ok());
  PassiveWalkerSummary summary;
  ASSERT_TRUE(SimulateLinearizedWalker(options, &linear, &summary).ok());
  EXPECT_TRUE(summary.linearized);
  EXPECT_EQ(linear.switches, nonlinear.switches);
  ASSERT_EQ(linear.linear_modes.size(), 2u);

  SwitchingSystem system;
  system.modes.resize(2);
  for (int l = 0; l < 2; ++l) system.modes[l].model = linear.linear_modes[l];
  std::string error;
  ASSERT_TRUE(system.IsValid(&error)) << error;
  std::vector<ScheduledSegment> schedule;
  const std::vector<int>& starts = linear.sequence.segment_starts;
  for (size_t s = 0; s < starts.size(); ++s) {
    ScheduledSegment segment;
    segment.mode = static_cast<int>(s % 2);
    const int end = s + 1 < starts.size() ? starts[s + 1] : linear.sequence.num_frames();
    segment.length = end - starts[s];
    // Initial states come from the nonlinear gait at each segment's first sample.
    segment.x0 = nonlinear.states.col(starts[s]);
    schedule.push_back(segment);
  }
  SwitchingTrajectory trajectory;
  ASSERT_TRUE(SimulateSchedule(system, schedule, &trajectory).ok());
  EXPECT_LT((trajectory.outputs - linear.sequence.samples).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(trajectory.Switches(), linear.switches);
  // And the linear data stay near the nonlinear walk (paper Figure 1: "remarkably
  // good"); the measured worst deviation is in docs/walker.md.
  EXPECT_LT((linear.sequence.samples - nonlinear.sequence.samples).cwiseAbs().maxCoeff(),
            0.05);
}

TEST(PassiveWalkerTest, LinearizationIsTheExactDiscretizationOfTheAffineOde) {
  const Eigen::Vector4d z0(0.01, 0.02, -0.05, 0.3);
  const double slope = 0.009, Ts = 0.1;
  std::vector<AffineStateSpace> modes;
  ASSERT_TRUE(LinearizeWalker(z0, slope, Ts, &modes).ok());
  const Eigen::Matrix4d T = WalkerLegCoordinates();
  const Eigen::Matrix4d T_inverse = T.inverse();
  const Eigen::Matrix4d J0 = T * WalkerJacobian(T_inverse * z0, slope) * T_inverse;
  const Eigen::Vector4d f0 = T * WalkerDynamics(T_inverse * z0, slope);
  // Paper eq. 2 with the explicit inverse (J0 is invertible at this point).
  const Eigen::Matrix4d A = (J0 * Ts).exp();
  const Eigen::Vector4d b =
      (A - Eigen::Matrix4d::Identity()) * J0.inverse() * f0 - A * z0 + z0;
  EXPECT_LT((modes[0].A - A).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_LT((modes[0].b - b).cwiseAbs().maxCoeff(), 1e-13);
  EXPECT_EQ(modes[1].A, modes[0].A);
  // One step of the affine recursion equals integrating dz/dt = f0 + J0 (z - z0).
  DormandPrinceOptions fine;
  fine.relative_tolerance = 1e-13;
  fine.absolute_tolerance = 1e-15;
  DormandPrince integrator(
      [&](double, const Eigen::VectorXd& z, Eigen::VectorXd* dzdt) {
        *dzdt = f0 + J0 * (z - Eigen::VectorXd(z0));
      },
      fine);
  const Eigen::Vector4d z(0.2, -0.2, -0.2, 0.1);
  integrator.Reset(0.0, z);
  while (integrator.t() < Ts) ASSERT_TRUE(integrator.Step(Ts).ok());
  EXPECT_LT((integrator.x() - (modes[0].A * z + modes[0].b)).cwiseAbs().maxCoeff(), 1e-12);
  // Outputs: mode 0 reads (stance, swing), mode 1 (swing, stance).
  EXPECT_EQ(modes[0].C * z, Eigen::Vector2d(0.2, -0.2));
  EXPECT_EQ(modes[1].C * z, Eigen::Vector2d(-0.2, 0.2));
}

TEST(PassiveWalkerTest, SingularJacobianNeedsNoInverse) {
  // With theta = slope + pi / 2 the gravity terms vanish and J0 is singular.
  const double slope = 0.009;
  const Eigen::Matrix4d T = WalkerLegCoordinates();
  const Eigen::Vector4d x0(slope + 1.5707963267948966, 0.0, 0.0, 0.0);
  std::vector<AffineStateSpace> modes;
  ASSERT_TRUE(LinearizeWalker(T * x0, slope, 0.1, &modes).ok());
  EXPECT_TRUE(modes[0].A.allFinite());
  EXPECT_TRUE(modes[0].b.allFinite());
}

TEST(PassiveWalkerTest, NoiseHasThePowerOfTheRequestedSnr) {
  PassiveWalkerOptions options;
  options.steps = 100;
  options.snr_db = 20.0;
  options.seed = 3;
  PassiveWalkerData data;
  ASSERT_TRUE(SimulatePassiveWalker(options, &data).ok());
  const Eigen::MatrixXd noise = data.sequence.samples - data.clean_outputs;
  const double T = static_cast<double>(noise.cols());
  for (int c = 0; c < 2; ++c) {
    const Eigen::ArrayXd clean = data.clean_outputs.row(c).transpose().array();
    const double signal_power = (clean - clean.mean()).square().mean();
    const double noise_power = noise.row(c).array().square().mean();
    // The sample variance of T normals has relative sd sqrt(2 / T): allow 4 of them.
    EXPECT_NEAR(noise_power / signal_power, 0.01, 0.01 * 4.0 * std::sqrt(2.0 / T));
    EXPECT_NEAR(data.noise_stddev[c] * data.noise_stddev[c] / signal_power, 0.01, 1e-12);
    EXPECT_LT(std::abs(noise.row(c).mean()), 4.0 * data.noise_stddev[c] / std::sqrt(T));
  }
  // Lag-1 autocorrelation of white noise is within 4 / sqrt(T) of zero.
  const Eigen::VectorXd e = noise.row(0).transpose();
  const double lag1 = e.head(e.size() - 1).dot(e.tail(e.size() - 1)) / e.squaredNorm();
  EXPECT_LT(std::abs(lag1), 4.0 / std::sqrt(T));
}

TEST(PassiveWalkerTest, SameSeedSameOutputOtherSeedOtherOutput) {
  PassiveWalkerOptions options;
  options.steps = 20;
  options.snr_db = 30.0;
  options.slope_jitter = 0.0004;
  options.seed = 9;
  PassiveWalkerData first, second, other;
  ASSERT_TRUE(SimulatePassiveWalker(options, &first).ok());
  ASSERT_TRUE(SimulatePassiveWalker(options, &second).ok());
  EXPECT_EQ(first.sequence.samples, second.sequence.samples);
  EXPECT_EQ(first.switches, second.switches);
  EXPECT_EQ(first.step_slopes, second.step_slopes);
  options.seed = 10;
  ASSERT_TRUE(SimulatePassiveWalker(options, &other).ok());
  EXPECT_NE(first.step_slopes, other.step_slopes);
  // Linearized: also reproducible, with the same noise stream.
  options.seed = 9;
  PassiveWalkerData linear_first, linear_second;
  ASSERT_TRUE(SimulateLinearizedWalker(options, &linear_first).ok());
  ASSERT_TRUE(SimulateLinearizedWalker(options, &linear_second).ok());
  EXPECT_EQ(linear_first.sequence.samples, linear_second.sequence.samples);
}

TEST(PassiveWalkerTest, SlopeJitterDrawsPerStepSlopesWithTheRequestedSpread) {
  PassiveWalkerOptions options;
  options.steps = 300;
  options.slope_jitter = 0.0005;
  options.sample_step = 0.5;
  PassiveWalkerData data;
  ASSERT_TRUE(SimulatePassiveWalker(options, &data).ok());
  const Eigen::Map<const Eigen::ArrayXd> slopes(data.step_slopes.data(), 300);
  const double mean = slopes.mean();
  const double sd = std::sqrt((slopes - mean).square().sum() / 299.0);
  EXPECT_NEAR(mean, 0.009, 4.0 * 0.0005 / std::sqrt(300.0));
  EXPECT_NEAR(sd, 0.0005, 4.0 * 0.0005 / std::sqrt(600.0));
  // Step times vary with the slope but the walk goes on.
  EXPECT_EQ(data.switches.size(), 299u);
}

TEST(PassiveWalkerTest, FallingWalkerFailsNamingTheStep) {
  PassiveWalkerOptions options;
  options.steps = 300;
  options.slope_jitter = 0.003;
  options.seed = 1;
  PassiveWalkerData data;
  const Status status = SimulatePassiveWalker(options, &data);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("passive walker step "), std::string::npos)
      << status.message();
  EXPECT_NE(status.message().find("the walker fell"), std::string::npos) << status.message();
}

TEST(PassiveWalkerTest, FixedPointOutsideTheWalkingRangeFails) {
  WalkerFixedPoint fixed_point;
  Status status = FindWalkerFixedPoint(0.05, WalkerIntegrationOptions(), &fixed_point);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(), "walker fixed point: slope must be in (0, 0.02), got 0.05");
  std::vector<AffineStateSpace> modes;
  status = LinearizeWalker(Eigen::Vector4d::Constant(NAN), 0.009, 0.1, &modes);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("must be finite"), std::string::npos);
  WalkerStep step;
  status = WalkerStepMap(Eigen::Vector4d::Constant(NAN), 0.009, WalkerIntegrationOptions(),
                         &step);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(), "walker step: the start state or the slope is not finite");
}

struct BadOption {
  std::function<void(PassiveWalkerOptions*)> change;
  std::string message;
};

TEST(PassiveWalkerTest, EveryInvalidOptionHasAMessage) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const std::vector<BadOption> cases = {
      {[](PassiveWalkerOptions* o) { o->slope = 0.0; },
       "slope must be in [0.001, 0.015] radians (period doubling starts near 0.0151), got 0"},
      {[](PassiveWalkerOptions* o) { o->slope = -0.01; }, "slope must be in [0.001, 0.015]"},
      {[](PassiveWalkerOptions* o) { o->slope = 0.02; }, "slope must be in [0.001, 0.015]"},
      {[=](PassiveWalkerOptions* o) { o->slope = nan; }, "got nan"},
      {[](PassiveWalkerOptions* o) { o->steps = 0; }, "steps must be in [1, 100000], got 0"},
      {[](PassiveWalkerOptions* o) { o->steps = 100001; }, "steps must be in [1, 100000]"},
      {[](PassiveWalkerOptions* o) { o->sample_step = 0.0; }, "sample_step must be in (0, 1]"},
      {[](PassiveWalkerOptions* o) { o->sample_step = -0.1; }, "sample_step must be in (0, 1]"},
      {[=](PassiveWalkerOptions* o) { o->sample_step = nan; }, "sample_step must be in (0, 1]"},
      {[](PassiveWalkerOptions* o) { o->sample_step = 2.0; }, "sample_step must be in (0, 1]"},
      {[](PassiveWalkerOptions* o) { o->slope_jitter = -1e-4; },
       "slope_jitter must be in [0, 0.005] radians, got -0.0001"},
      {[=](PassiveWalkerOptions* o) { o->slope_jitter = nan; }, "slope_jitter must be in"},
      {[=](PassiveWalkerOptions* o) { o->snr_db = nan; },
       "snr_db must be a number in dB or inf (no noise), got nan"},
      {[=](PassiveWalkerOptions* o) { o->snr_db = -inf; }, "snr_db must be a number"},
      {[](PassiveWalkerOptions* o) { o->operating_point_phase = 1.5; },
       "operating_point_phase must be in [0, 1], got 1.5"},
      {[](PassiveWalkerOptions* o) { o->integration.relative_tolerance = 0.0; },
       "integration.relative_tolerance must be in (0, 1e-3), got 0"},
      {[](PassiveWalkerOptions* o) { o->integration.absolute_tolerance = 1.0; },
       "integration.absolute_tolerance must be in (0, 1e-3), got 1"},
      {[](PassiveWalkerOptions* o) { o->integration.max_step = 0.0; },
       "integration.max_step must be in (0, 1], got 0"},
      {[=](PassiveWalkerOptions* o) { o->integration.max_step_time = inf; },
       "integration.max_step_time must be a finite number > 1, got inf"},
      {[](PassiveWalkerOptions* o) { o->integration.strike_time_tolerance = 1e-3; },
       "integration.strike_time_tolerance must be in (0, 1e-9], got 0.001"},
  };
  for (const BadOption& bad : cases) {
    PassiveWalkerOptions options;
    bad.change(&options);
    std::string error;
    EXPECT_FALSE(options.IsValid(&error)) << bad.message;
    EXPECT_NE(error.find(bad.message), std::string::npos) << error;
    // The simulators return the same message as a Status.
    PassiveWalkerData data;
    const Status status = SimulatePassiveWalker(options, &data);
    ASSERT_FALSE(status.ok());
    EXPECT_EQ(status.message(), "passive walker: " + error);
    const Status linear = SimulateLinearizedWalker(options, &data);
    ASSERT_FALSE(linear.ok());
    EXPECT_NE(linear.message().find(error), std::string::npos) << linear.message();
  }
  // Infinity is the documented "no noise".
  PassiveWalkerOptions options;
  std::string error;
  options.snr_db = inf;
  EXPECT_TRUE(options.IsValid(&error));
}

}  // namespace
}  // namespace slds
