// DormandPrince: an adaptive explicit Runge-Kutta 5(4) integrator for dx/dt = f(t, x)
// with dense output, the method of MATLAB's ode45 and of Hairer's DOPRI5.
//
// One step of size h from (t, x) evaluates seven stages k_1..k_7 (FSAL: k_7 = f at the
// new point is the next step's k_1) and forms the 5th-order solution
//   x_new = x + h sum_i b_i k_i
// and the embedded error estimate h sum_i e_i k_i (e = b - b_hat). The step is accepted
// when the scaled RMS error
//   err = sqrt(mean_j (e_j / (atol + rtol max(|x_j|, |x_new_j|)))^2)
// is at most 1; the next step size is h 0.9 err^(-1/5), clamped to [0.2 h, 5 h].
// Dense output (Shampine's 4th-order continuous extension) gives x(t) for any t inside
// the last accepted step at no extra evaluation, which is what event location (a root
// of g(x(t)) inside a step) needs.
//
// Shapes: x is a vector of any fixed size n; f writes dx/dt (size n).
//
//   slds::DormandPrince::Rhs rhs = [](double t, const Eigen::VectorXd& x,
//                                     Eigen::VectorXd* dxdt) { *dxdt = -x; };
//   slds::DormandPrince integrator(rhs, slds::DormandPrinceOptions());
//   integrator.Reset(0.0, Eigen::VectorXd::Ones(1));
//   while (integrator.t() < 1.0) CHECK(integrator.Step().ok());
//   Eigen::VectorXd x_half = integrator.Interpolate(0.5);  // valid inside the last step
#ifndef SLDS_MODELS_DORMAND_PRINCE_H_
#define SLDS_MODELS_DORMAND_PRINCE_H_

#include <functional>
#include <limits>
#include <string>

#include <Eigen/Core>

#include "slds/base/status.h"

namespace slds {

struct DormandPrinceOptions {
  double relative_tolerance = 1e-10;  // rtol > 0
  double absolute_tolerance = 1e-12;  // atol > 0
  double initial_step = 1e-3;         // first trial step, > 0
  double max_step = std::numeric_limits<double>::infinity();  // > 0
  double min_step = 1e-14;            // a step below this fails (stiff or singular)
  int max_rejections = 50;            // consecutive rejected trials before failing

  bool IsValid(std::string* error) const;
};

class DormandPrince {
 public:
  using Rhs = std::function<void(double t, const Eigen::VectorXd& x, Eigen::VectorXd* dxdt)>;

  // CHECKs that options are valid (programmer contract).
  DormandPrince(Rhs rhs, const DormandPrinceOptions& options);

  // Starts a new trajectory at (t, x); forgets the previous step.
  void Reset(double t, const Eigen::VectorXd& x);

  // Takes one accepted adaptive step (at most max_step, and not beyond t_stop if it is
  // finite). Fails if the step size falls below min_step or the state becomes
  // non-finite.
  Status Step(double t_stop = std::numeric_limits<double>::infinity());

  // One step of exactly size h from (t0, x0) without error control (for polishing an
  // event time inside an accepted step, where the local error is already controlled).
  Eigen::VectorXd FixedStep(double t0, const Eigen::VectorXd& x0, double h) const;

  // Current point (end of the last accepted step) and the start of that step.
  double t() const { return t_; }
  const Eigen::VectorXd& x() const { return x_; }
  double t_previous() const { return t_previous_; }
  const Eigen::VectorXd& x_previous() const { return x_previous_; }
  int accepted_steps() const { return accepted_steps_; }
  int rejected_steps() const { return rejected_steps_; }
  int evaluations() const { return evaluations_; }

  // Dense output: x(t) for t in [t_previous(), t()] (CHECKed up to a little rounding).
  Eigen::VectorXd Interpolate(double t) const;

 private:
  Rhs rhs_;
  DormandPrinceOptions options_;
  double t_ = 0.0, t_previous_ = 0.0, h_ = 0.0;
  Eigen::VectorXd x_, x_previous_, k1_;
  // Dense output coefficients of the last step (Hairer's rcont1..rcont5).
  Eigen::VectorXd r1_, r2_, r3_, r4_, r5_;
  int accepted_steps_ = 0, rejected_steps_ = 0;
  mutable int evaluations_ = 0;
};

}  // namespace slds

#endif  // SLDS_MODELS_DORMAND_PRINCE_H_
