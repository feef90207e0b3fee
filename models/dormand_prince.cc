#include "slds/models/dormand_prince.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <glog/logging.h>

#include "slds/base/option_checks.h"

namespace slds {
namespace {

// Butcher tableau of Dormand and Prince (1980), the 5th-order weights in row 7.
constexpr double kC2 = 1.0 / 5.0, kC3 = 3.0 / 10.0, kC4 = 4.0 / 5.0, kC5 = 8.0 / 9.0;
constexpr double kA21 = 1.0 / 5.0;
constexpr double kA31 = 3.0 / 40.0, kA32 = 9.0 / 40.0;
constexpr double kA41 = 44.0 / 45.0, kA42 = -56.0 / 15.0, kA43 = 32.0 / 9.0;
constexpr double kA51 = 19372.0 / 6561.0, kA52 = -25360.0 / 2187.0,
                 kA53 = 64448.0 / 6561.0, kA54 = -212.0 / 729.0;
constexpr double kA61 = 9017.0 / 3168.0, kA62 = -355.0 / 33.0, kA63 = 46732.0 / 5247.0,
                 kA64 = 49.0 / 176.0, kA65 = -5103.0 / 18656.0;
constexpr double kA71 = 35.0 / 384.0, kA73 = 500.0 / 1113.0, kA74 = 125.0 / 192.0,
                 kA75 = -2187.0 / 6784.0, kA76 = 11.0 / 84.0;
// Error weights e = b - b_hat.
constexpr double kE1 = 71.0 / 57600.0, kE3 = -71.0 / 16695.0, kE4 = 71.0 / 1920.0,
                 kE5 = -17253.0 / 339200.0, kE6 = 22.0 / 525.0, kE7 = -1.0 / 40.0;
// Dense output weights (Shampine 1986, as in Hairer's dopri5).
constexpr double kD1 = -12715105075.0 / 11282082432.0, kD3 = 87487479700.0 / 32700410799.0,
                 kD4 = -10690763975.0 / 1880347072.0, kD5 = 701980252875.0 / 199316789632.0,
                 kD6 = -1453857185.0 / 822651844.0, kD7 = 69997945.0 / 29380423.0;

struct Stages {
  Eigen::VectorXd k2, k3, k4, k5, k6, k7, x_new;
};

// The six new stages of one step from (t, x) with k1 = f(t, x).
void ComputeStages(const DormandPrince::Rhs& rhs, double t, const Eigen::VectorXd& x,
                   const Eigen::VectorXd& k1, double h, Stages* s, int* evaluations) {
  rhs(t + kC2 * h, x + h * (kA21 * k1), &s->k2);
  rhs(t + kC3 * h, x + h * (kA31 * k1 + kA32 * s->k2), &s->k3);
  rhs(t + kC4 * h, x + h * (kA41 * k1 + kA42 * s->k2 + kA43 * s->k3), &s->k4);
  rhs(t + kC5 * h, x + h * (kA51 * k1 + kA52 * s->k2 + kA53 * s->k3 + kA54 * s->k4),
      &s->k5);
  rhs(t + h,
      x + h * (kA61 * k1 + kA62 * s->k2 + kA63 * s->k3 + kA64 * s->k4 + kA65 * s->k5),
      &s->k6);
  s->x_new = x + h * (kA71 * k1 + kA73 * s->k3 + kA74 * s->k4 + kA75 * s->k5 +
                      kA76 * s->k6);
  rhs(t + h, s->x_new, &s->k7);
  *evaluations += 6;
}

}  // namespace

bool DormandPrinceOptions::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  if (!(relative_tolerance > 0.0) || !std::isfinite(relative_tolerance)) {
    return InvalidOption(error, "relative_tolerance must be a finite number > 0");
  }
  if (!(absolute_tolerance > 0.0) || !std::isfinite(absolute_tolerance)) {
    return InvalidOption(error, "absolute_tolerance must be a finite number > 0");
  }
  if (!(initial_step > 0.0) || !std::isfinite(initial_step)) {
    return InvalidOption(error, "initial_step must be a finite number > 0");
  }
  if (!(max_step > 0.0)) return InvalidOption(error, "max_step must be > 0");
  if (!(min_step > 0.0) || !(min_step < max_step)) {
    return InvalidOption(error, "min_step must be > 0 and below max_step");
  }
  if (max_rejections < 1) return InvalidOption(error, "max_rejections must be >= 1");
  return true;
}

DormandPrince::DormandPrince(Rhs rhs, const DormandPrinceOptions& options)
    : rhs_(std::move(rhs)), options_(options) {
  std::string error;
  CHECK(options_.IsValid(&error)) << error;
  CHECK(rhs_) << "DormandPrince needs a right-hand side";
}

void DormandPrince::Reset(double t, const Eigen::VectorXd& x) {
  t_ = t_previous_ = t;
  x_ = x_previous_ = x;
  rhs_(t_, x_, &k1_);
  ++evaluations_;
  h_ = std::min(options_.initial_step, options_.max_step);
  r1_ = r2_ = r3_ = r4_ = r5_ = Eigen::VectorXd::Zero(x.size());
  r1_ = x_;
}

Status DormandPrince::Step(double t_stop) {
  CHECK(x_.size() > 0) << "call Reset before Step";
  Stages s;
  int rejections = 0;
  while (true) {
    double h = std::min(h_, options_.max_step);
    bool lands_on_stop = false;
    if (std::isfinite(t_stop) && t_ + h >= t_stop) {
      h = t_stop - t_;
      lands_on_stop = true;
    }
    if (!(h >= options_.min_step)) {
      std::ostringstream message;
      message << "ODE step size fell to " << h << " at t = " << t_
              << " (below min_step " << options_.min_step << ")";
      return Status::Error(message.str());
    }
    ComputeStages(rhs_, t_, x_, k1_, h, &s, &evaluations_);
    const Eigen::VectorXd error_estimate =
        h * (kE1 * k1_ + kE3 * s.k3 + kE4 * s.k4 + kE5 * s.k5 + kE6 * s.k6 + kE7 * s.k7);
    double sum = 0.0;
    for (Eigen::Index j = 0; j < x_.size(); ++j) {
      const double scale = options_.absolute_tolerance +
                           options_.relative_tolerance *
                               std::max(std::abs(x_[j]), std::abs(s.x_new[j]));
      sum += (error_estimate[j] / scale) * (error_estimate[j] / scale);
    }
    const double err = std::sqrt(sum / static_cast<double>(x_.size()));
    if (!std::isfinite(err) || !s.x_new.allFinite()) {
      if (++rejections > options_.max_rejections) {
        return Status::Error("ODE state became non-finite at t = " + std::to_string(t_));
      }
      h_ = 0.2 * h;
      ++rejected_steps_;
      continue;
    }
    const double factor = std::clamp(0.9 * std::pow(std::max(err, 1e-30), -0.2), 0.2, 5.0);
    if (err > 1.0) {
      if (++rejections > options_.max_rejections) {
        return Status::Error("ODE step rejected " + std::to_string(rejections) +
                             " times in a row at t = " + std::to_string(t_));
      }
      h_ = h * std::min(factor, 1.0);
      ++rejected_steps_;
      continue;
    }
    // Accepted: keep the dense output of [t, t + h].
    r1_ = x_;
    r2_ = s.x_new - x_;
    r3_ = h * k1_ - r2_;
    r4_ = r2_ - h * s.k7 - r3_;
    r5_ = h * (kD1 * k1_ + kD3 * s.k3 + kD4 * s.k4 + kD5 * s.k5 + kD6 * s.k6 + kD7 * s.k7);
    t_previous_ = t_;
    x_previous_ = x_;
    t_ = lands_on_stop ? t_stop : t_ + h;
    x_ = s.x_new;
    k1_ = s.k7;
    // After a step shortened to land on t_stop, keep the step size it wanted.
    h_ = lands_on_stop ? std::max(h_, h) : h * (rejections > 0 ? std::min(factor, 1.0) : factor);
    ++accepted_steps_;
    return Status::Ok();
  }
}

Eigen::VectorXd DormandPrince::FixedStep(double t0, const Eigen::VectorXd& x0, double h) const {
  Eigen::VectorXd k1;
  rhs_(t0, x0, &k1);
  ++evaluations_;
  Stages s;
  ComputeStages(rhs_, t0, x0, k1, h, &s, &evaluations_);
  return s.x_new;
}

Eigen::VectorXd DormandPrince::Interpolate(double t) const {
  const double h = t_ - t_previous_;
  if (h <= 0.0) return x_;
  const double slack = 1e-9 * std::max(1.0, h);
  CHECK(t >= t_previous_ - slack && t <= t_ + slack)
      << "Interpolate(" << t << ") outside the last step [" << t_previous_ << ", " << t_
      << "]";
  const double theta = (t - t_previous_) / h;
  const double theta1 = 1.0 - theta;
  return r1_ + theta * (r2_ + theta1 * (r3_ + theta * (r4_ + theta1 * r5_)));
}

}  // namespace slds
