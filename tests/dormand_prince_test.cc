#include "slds/models/dormand_prince.h"

#include <cmath>

#include <gtest/gtest.h>

namespace slds {
namespace {

// x'' = -x as a first-order system; exact solution (cos t, -sin t) from (1, 0).
DormandPrince::Rhs Oscillator() {
  return [](double, const Eigen::VectorXd& x, Eigen::VectorXd* dxdt) {
    dxdt->resize(2);
    (*dxdt)[0] = x[1];
    (*dxdt)[1] = -x[0];
  };
}

TEST(DormandPrinceTest, ReachesStopTimeWithRequestedAccuracy) {
  for (double tolerance : {1e-6, 1e-9, 1e-12}) {
    DormandPrinceOptions options;
    options.relative_tolerance = tolerance;
    options.absolute_tolerance = tolerance;
    DormandPrince integrator(Oscillator(), options);
    integrator.Reset(0.0, Eigen::Vector2d(1.0, 0.0));
    while (integrator.t() < 10.0) ASSERT_TRUE(integrator.Step(10.0).ok());
    EXPECT_EQ(integrator.t(), 10.0);
    // Global error grows about linearly with the number of steps: allow 100 x tol.
    EXPECT_NEAR(integrator.x()[0], std::cos(10.0), 100 * tolerance);
    EXPECT_NEAR(integrator.x()[1], -std::sin(10.0), 100 * tolerance);
  }
}

TEST(DormandPrinceTest, DenseOutputIsAccurateInsideEveryStep) {
  DormandPrinceOptions options;
  options.relative_tolerance = 1e-10;
  options.absolute_tolerance = 1e-12;
  DormandPrince integrator(Oscillator(), options);
  integrator.Reset(0.0, Eigen::Vector2d(1.0, 0.0));
  double worst = 0.0;
  while (integrator.t() < 6.0) {
    ASSERT_TRUE(integrator.Step().ok());
    for (double fraction : {0.1, 0.37, 0.5, 0.81}) {
      const double t = integrator.t_previous() +
                       fraction * (integrator.t() - integrator.t_previous());
      worst = std::max(worst, std::abs(integrator.Interpolate(t)[0] - std::cos(t)));
    }
  }
  EXPECT_LT(worst, 1e-8);
  EXPECT_GT(integrator.accepted_steps(), 5);
}

TEST(DormandPrinceTest, FixedStepIsFifthOrder) {
  // Halving h divides the one-step error by about 2^6 = 64 (local error O(h^6)).
  DormandPrince integrator(Oscillator(), DormandPrinceOptions());
  const Eigen::Vector2d x0(1.0, 0.0);
  const double e1 = std::abs(integrator.FixedStep(0.0, x0, 0.4)[0] - std::cos(0.4));
  const double e2 = std::abs(integrator.FixedStep(0.0, x0, 0.2)[0] - std::cos(0.2));
  EXPECT_GT(e1 / e2, 40.0);
  EXPECT_LT(e1 / e2, 90.0);
}

TEST(DormandPrinceTest, InvalidOptionsHaveMessages) {
  std::string error;
  DormandPrinceOptions options;
  EXPECT_TRUE(options.IsValid(&error));
  options.relative_tolerance = 0.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error, "relative_tolerance must be a finite number > 0");
  options = DormandPrinceOptions();
  options.absolute_tolerance = NAN;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error, "absolute_tolerance must be a finite number > 0");
  options = DormandPrinceOptions();
  options.initial_step = -1.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error, "initial_step must be a finite number > 0");
  options = DormandPrinceOptions();
  options.max_step = 0.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error, "max_step must be > 0");
  options = DormandPrinceOptions();
  options.min_step = 2.0;
  options.max_step = 1.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error, "min_step must be > 0 and below max_step");
  options = DormandPrinceOptions();
  options.max_rejections = 0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error, "max_rejections must be >= 1");
}

TEST(DormandPrinceTest, BlowUpFailsWithMessage) {
  // x' = x^2 from x = 1 blows up at t = 1.
  DormandPrince integrator(
      [](double, const Eigen::VectorXd& x, Eigen::VectorXd* dxdt) { *dxdt = x.cwiseAbs2(); },
      DormandPrinceOptions());
  integrator.Reset(0.0, Eigen::VectorXd::Ones(1));
  Status status;
  for (int i = 0; i < 100000 && status.ok(); ++i) status = integrator.Step(2.0);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("ODE step"), std::string::npos) << status.message();
  EXPECT_LT(integrator.t(), 1.0);
}

}  // namespace
}  // namespace slds
