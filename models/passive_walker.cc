#include "slds/models/passive_walker.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <glog/logging.h>
#include <unsupported/Eigen/MatrixFunctions>

#include "slds/base/option_checks.h"
#include "slds/base/random.h"
#include "slds/models/dormand_prince.h"

namespace slds {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Heel-strike event function g = phi - 2 theta and its time derivative.
double StrikeFunction(const Eigen::VectorXd& x) { return x[2] - 2.0 * x[0]; }
double StrikeRate(const Eigen::VectorXd& x) { return x[3] - 2.0 * x[1]; }

// A root of g(Interpolate(t)) in [a, b] with g(a) < 0 <= g(b) (Illinois false position
// with a bisection safeguard), to within tolerance in t.
double LocateRootOnDenseOutput(const DormandPrince& integrator, double a, double b,
                               double tolerance) {
  double ga = StrikeFunction(integrator.Interpolate(a));
  double gb = StrikeFunction(integrator.Interpolate(b));
  int side = 0;
  for (int iteration = 0; iteration < 200 && b - a > tolerance; ++iteration) {
    double c = (a * gb - b * ga) / (gb - ga);
    if (!(c > a && c < b) || iteration % 8 == 7) c = 0.5 * (a + b);
    const double gc = StrikeFunction(integrator.Interpolate(c));
    if (gc < 0.0) {
      a = c;
      ga = gc;
      if (side == -1) gb *= 0.5;
      side = -1;
    } else {
      b = c;
      gb = gc;
      if (side == 1) ga *= 0.5;
      side = 1;
    }
  }
  return b;
}

std::string FormatDouble(double value) {
  std::ostringstream text;
  text.precision(12);
  text << value;
  return text.str();
}

// Per-channel noise at the given SNR: sd_c^2 = var(clean_c) / 10^(snr_db / 10).
void AddNoise(double snr_db, std::mt19937_64* generator, PassiveWalkerData* data) {
  data->sequence.samples = data->clean_outputs;
  data->noise_stddev.setZero();
  if (!std::isfinite(snr_db)) return;
  for (int c = 0; c < 2; ++c) {
    const Eigen::VectorXd row = data->clean_outputs.row(c).transpose();
    const double mean = row.mean();
    const double variance = (row.array() - mean).square().mean();
    data->noise_stddev[c] = std::sqrt(variance / std::pow(10.0, snr_db / 10.0));
  }
  for (Eigen::Index k = 0; k < data->clean_outputs.cols(); ++k) {
    for (int c = 0; c < 2; ++c) {
      data->sequence.samples(c, k) += data->noise_stddev[c] * DrawStandardNormal(generator);
    }
  }
}

void FillSequenceFields(double sample_step, PassiveWalkerData* data) {
  data->sequence.channel_names = {"left_leg", "right_leg"};
  data->sequence.sample_rate_hz = 1.0 / sample_step;
  data->sequence.segment_starts.assign(1, 0);
  data->sequence.segment_starts.insert(data->sequence.segment_starts.end(),
                                       data->switches.begin(), data->switches.end());
  data->sequence.mode_labels.clear();
  for (size_t s = 0; s < data->sequence.segment_starts.size(); ++s) {
    data->sequence.mode_labels.push_back(static_cast<int>(s % 2));
  }
}

}  // namespace

Eigen::Vector4d WalkerDynamics(const Eigen::Vector4d& x, double slope) {
  const double s = std::sin(x[0] - slope);
  const double c = std::cos(x[0] - slope);
  return Eigen::Vector4d(x[1], s, x[3], s + std::sin(x[2]) * (x[1] * x[1] - c));
}

Eigen::Matrix4d WalkerJacobian(const Eigen::Vector4d& x, double slope) {
  const double s = std::sin(x[0] - slope);
  const double c = std::cos(x[0] - slope);
  Eigen::Matrix4d J = Eigen::Matrix4d::Zero();
  J(0, 1) = 1.0;
  J(1, 0) = c;
  J(2, 3) = 1.0;
  J(3, 0) = c + std::sin(x[2]) * s;
  J(3, 1) = 2.0 * x[1] * std::sin(x[2]);
  J(3, 2) = std::cos(x[2]) * (x[1] * x[1] - c);
  return J;
}

Eigen::Vector4d WalkerHeelStrike(const Eigen::Vector4d& x_minus) {
  const double c = std::cos(2.0 * x_minus[0]);
  return Eigen::Vector4d(-x_minus[0], c * x_minus[1], -2.0 * x_minus[0],
                         c * (1.0 - c) * x_minus[1]);
}

Eigen::Vector4d WalkerPostStrikeState(double theta, double theta_dot) {
  return Eigen::Vector4d(theta, theta_dot, 2.0 * theta,
                         (1.0 - std::cos(2.0 * theta)) * theta_dot);
}

Eigen::Matrix4d WalkerLegCoordinates() {
  Eigen::Matrix4d T;
  // z = (theta, theta - phi, theta', theta' - phi') from x = (theta, theta', phi, phi').
  T << 1, 0, 0, 0,
       1, 0, -1, 0,
       0, 1, 0, 0,
       0, 1, 0, -1;
  return T;
}

bool WalkerIntegrationOptions::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  if (!(relative_tolerance > 0.0 && relative_tolerance < 1e-3)) {
    return InvalidOption(error, "integration.relative_tolerance must be in (0, 1e-3), got " +
                                    FormatDouble(relative_tolerance));
  }
  if (!(absolute_tolerance > 0.0 && absolute_tolerance < 1e-3)) {
    return InvalidOption(error, "integration.absolute_tolerance must be in (0, 1e-3), got " +
                                    FormatDouble(absolute_tolerance));
  }
  if (!(max_step > 0.0 && max_step <= 1.0)) {
    return InvalidOption(error,
                         "integration.max_step must be in (0, 1], got " + FormatDouble(max_step));
  }
  if (!(max_step_time > 1.0 && std::isfinite(max_step_time))) {
    return InvalidOption(error, "integration.max_step_time must be a finite number > 1, got " +
                                    FormatDouble(max_step_time));
  }
  if (!(strike_time_tolerance > 0.0 && strike_time_tolerance <= 1e-9)) {
    return InvalidOption(error, "integration.strike_time_tolerance must be in (0, 1e-9], got " +
                                    FormatDouble(strike_time_tolerance));
  }
  return true;
}

Status WalkerStepMap(const Eigen::Vector4d& x_plus, double slope,
                     const WalkerIntegrationOptions& options, WalkerStep* step,
                     const std::vector<double>& sample_times, Eigen::MatrixXd* samples,
                     int* num_sampled) {
  CHECK(step != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (!x_plus.allFinite() || !std::isfinite(slope)) {
    return Status::Error("walker step: the start state or the slope is not finite");
  }
  DormandPrinceOptions ode;
  ode.relative_tolerance = options.relative_tolerance;
  ode.absolute_tolerance = options.absolute_tolerance;
  ode.max_step = options.max_step;
  ode.initial_step = 1e-2;
  DormandPrince integrator(
      [slope](double, const Eigen::VectorXd& x, Eigen::VectorXd* dxdt) {
        *dxdt = WalkerDynamics(Eigen::Vector4d(x), slope);
      },
      ode);
  integrator.Reset(0.0, x_plus);
  if (samples != nullptr) samples->resize(4, static_cast<Eigen::Index>(sample_times.size()));
  size_t next_sample = 0;
  auto emit_samples_before = [&](double t_end) {
    if (samples == nullptr) return;
    while (next_sample < sample_times.size() && sample_times[next_sample] < t_end) {
      const double t = std::max(sample_times[next_sample], integrator.t_previous());
      samples->col(static_cast<Eigen::Index>(next_sample)) = integrator.Interpolate(t);
      ++next_sample;
    }
  };
  double g_previous = StrikeFunction(integrator.x());
  while (true) {
    SLDS_RETURN_IF_ERROR(integrator.Step().WithContext("walker step"));
    const Eigen::VectorXd& x = integrator.x();
    if (std::abs(x[0]) > 0.5 * kPi || integrator.t() > options.max_step_time) {
      std::ostringstream message;
      message << "the walker fell (no heel strike within t = " << integrator.t()
              << ", theta = " << x[0] << ") on slope " << slope;
      return Status::Error(message.str());
    }
    const double g = StrikeFunction(x);
    if (g_previous < 0.0 && g >= 0.0) {
      double tau = LocateRootOnDenseOutput(integrator, integrator.t_previous(),
                                           integrator.t(), 1e-15);
      Eigen::VectorXd x_tau = integrator.Interpolate(tau);
      if (x_tau[0] < 0.0) {
        // Polish tau by Newton on g with true integrator steps from the step's start:
        // the dense output is 4th order, the step itself 5th.
        const double t0 = integrator.t_previous();
        for (int iteration = 0; iteration < 8; ++iteration) {
          x_tau = integrator.FixedStep(t0, integrator.x_previous(), tau - t0);
          const double rate = StrikeRate(x_tau);
          if (!(std::abs(rate) > 1e-12)) break;
          const double correction = -StrikeFunction(x_tau) / rate;
          tau += correction;
          if (std::abs(correction) < options.strike_time_tolerance) {
            x_tau = integrator.FixedStep(t0, integrator.x_previous(), tau - t0);
            break;
          }
        }
        emit_samples_before(tau);
        step->start = x_plus;
        step->end_minus = Eigen::Vector4d(x_tau);
        step->end_plus = WalkerHeelStrike(step->end_minus);
        step->duration = tau;
        step->strike_residual = std::abs(StrikeFunction(x_tau));
        step->ode_steps = integrator.accepted_steps();
        if (num_sampled != nullptr) *num_sampled = static_cast<int>(next_sample);
        return Status::Ok();
      }
      // theta >= 0: the scuffing crossing mid-swing, not a heel strike.
    }
    emit_samples_before(integrator.t());
    g_previous = g;
  }
}

Status WalkerReducedStepMap(const Eigen::Vector2d& reduced, double slope,
                            const WalkerIntegrationOptions& options, Eigen::Vector2d* next,
                            double* step_time) {
  CHECK(next != nullptr);
  WalkerStep step;
  SLDS_RETURN_IF_ERROR(
      WalkerStepMap(WalkerPostStrikeState(reduced[0], reduced[1]), slope, options, &step));
  *next = Eigen::Vector2d(step.end_plus[0], step.end_plus[1]);
  if (step_time != nullptr) *step_time = step.duration;
  return Status::Ok();
}

Status WalkerStepMapJacobian(const Eigen::Vector2d& reduced, double slope,
                             const WalkerIntegrationOptions& options, double h,
                             Eigen::Matrix2d* jacobian) {
  CHECK(jacobian != nullptr);
  CHECK_GT(h, 0.0);
  for (int j = 0; j < 2; ++j) {
    Eigen::Vector2d plus = reduced, minus = reduced, next_plus, next_minus;
    plus[j] += h;
    minus[j] -= h;
    SLDS_RETURN_IF_ERROR(WalkerReducedStepMap(plus, slope, options, &next_plus));
    SLDS_RETURN_IF_ERROR(WalkerReducedStepMap(minus, slope, options, &next_minus));
    jacobian->col(j) = (next_plus - next_minus) / (2.0 * h);
  }
  return Status::Ok();
}

Status FindWalkerFixedPoint(double slope, const WalkerIntegrationOptions& options,
                            WalkerFixedPoint* fixed_point) {
  CHECK(fixed_point != nullptr);
  if (!(slope > 0.0 && slope < 0.02)) {
    return Status::Error("walker fixed point: slope must be in (0, 0.02), got " +
                         FormatDouble(slope));
  }
  // Small-slope asymptote of the period-one gait (Garcia et al. 1998), scaled to the
  // values at 0.009 and 0.010.
  const double theta0 = 0.962 * std::cbrt(slope);
  Eigen::Vector2d r(theta0, -0.9976 * theta0);
  Eigen::Vector2d next;
  SLDS_RETURN_IF_ERROR(WalkerReducedStepMap(r, slope, options, &next)
                           .WithContext("walker fixed point"));
  Eigen::Vector2d F = next - r;
  int iteration = 0;
  for (; iteration < 30 && F.norm() > 1e-13; ++iteration) {
    Eigen::Matrix2d J;
    SLDS_RETURN_IF_ERROR(WalkerStepMapJacobian(r, slope, options, 1e-6, &J)
                             .WithContext("walker fixed point"));
    const Eigen::Vector2d delta = (J - Eigen::Matrix2d::Identity()).partialPivLu().solve(-F);
    // Damped Newton: halve the step until |P(r) - r| decreases.
    double scale = 1.0;
    bool improved = false;
    for (int halving = 0; halving < 20; ++halving, scale *= 0.5) {
      const Eigen::Vector2d trial = r + scale * delta;
      if (!WalkerReducedStepMap(trial, slope, options, &next).ok()) continue;
      if ((next - trial).norm() < F.norm() || F.norm() < 1e-11) {
        r = trial;
        F = next - trial;
        improved = true;
        break;
      }
    }
    if (!improved) break;
  }
  if (!(F.norm() < 1e-10)) {
    return Status::Error("walker fixed point: Newton did not converge on slope " +
                         FormatDouble(slope) + " (|P(r) - r| = " + FormatDouble(F.norm()) +
                         ")");
  }
  WalkerStep step;
  SLDS_RETURN_IF_ERROR(WalkerStepMap(WalkerPostStrikeState(r[0], r[1]), slope, options,
                                     &step));
  fixed_point->state = step.start;
  fixed_point->step_time = step.duration;
  fixed_point->residual = F.norm();
  fixed_point->iterations = iteration;
  SLDS_RETURN_IF_ERROR(
      WalkerStepMapJacobian(r, slope, options, 1e-6, &fixed_point->jacobian));
  fixed_point->eigenvalues = Eigen::EigenSolver<Eigen::Matrix2d>(fixed_point->jacobian)
                                 .eigenvalues();
  return Status::Ok();
}

bool PassiveWalkerOptions::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  if (!(slope >= 0.001 && slope <= 0.015)) {
    return InvalidOption(
        error,
        "slope must be in [0.001, 0.015] radians (period doubling starts near 0.0151), got " +
            FormatDouble(slope));
  }
  if (steps < 1 || steps > 100000) {
    return InvalidOption(error, "steps must be in [1, 100000], got " + std::to_string(steps));
  }
  if (!(sample_step > 0.0 && sample_step <= 1.0)) {
    *error = "sample_step must be in (0, 1] (units of sqrt(l/g); a step lasts about 3.9), "
             "got " + FormatDouble(sample_step);
    return false;
  }
  if (!(slope_jitter >= 0.0 && slope_jitter <= 0.005)) {
    return InvalidOption(
        error, "slope_jitter must be in [0, 0.005] radians, got " + FormatDouble(slope_jitter));
  }
  if (std::isnan(snr_db) || snr_db == -std::numeric_limits<double>::infinity()) {
    return InvalidOption(
        error, "snr_db must be a number in dB or inf (no noise), got " + FormatDouble(snr_db));
  }
  if (!(operating_point_phase >= 0.0 && operating_point_phase <= 1.0)) {
    return InvalidOption(error, "operating_point_phase must be in [0, 1], got " +
                                    FormatDouble(operating_point_phase));
  }
  return integration.IsValid(error);
}

std::string PassiveWalkerSummary::BriefReport() const {
  std::ostringstream report;
  report.precision(10);
  report << (linearized ? "Linearized passive walker" : "Passive walker") << ": " << frames
         << " frames, " << switches << " switches, mean step time " << mean_step_time
         << "; fixed point theta* = " << fixed_point.state[0]
         << ", theta'* = " << fixed_point.state[1] << ", step time "
         << fixed_point.step_time << ", |eig| = " << std::abs(fixed_point.eigenvalues[0])
         << "; max strike residual " << max_strike_residual << ", " << ode_steps
         << " ODE steps";
  return report.str();
}

Status SimulatePassiveWalker(const PassiveWalkerOptions& options, PassiveWalkerData* data,
                             PassiveWalkerSummary* summary) {
  CHECK(data != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("passive walker: " + error);
  PassiveWalkerSummary local_summary;
  SLDS_RETURN_IF_ERROR(
      FindWalkerFixedPoint(options.slope, options.integration, &local_summary.fixed_point));

  std::mt19937_64 generator(options.seed);
  *data = PassiveWalkerData();
  data->step_slopes.resize(options.steps);
  for (int s = 0; s < options.steps; ++s) {
    data->step_slopes[s] = options.slope;
    if (options.slope_jitter > 0.0) {
      data->step_slopes[s] += options.slope_jitter * DrawStandardNormal(&generator);
    }
  }

  const Eigen::Matrix4d T = WalkerLegCoordinates();
  const double dt = options.sample_step;
  std::vector<Eigen::Vector4d> z_columns;
  std::vector<double> times;
  Eigen::Vector4d x = local_summary.fixed_point.state;
  double step_start_time = 0.0;
  long long next_k = 0;
  for (int s = 0; s < options.steps; ++s) {
    // Local times of the samples that could fall in this step.
    std::vector<double> sample_times;
    for (long long k = next_k; k * dt - step_start_time < options.integration.max_step_time;
         ++k) {
      sample_times.push_back(std::max(0.0, k * dt - step_start_time));
    }
    WalkerStep step;
    Eigen::MatrixXd samples;
    int num_sampled = 0;
    const Status status = WalkerStepMap(x, data->step_slopes[s], options.integration, &step,
                                        sample_times, &samples, &num_sampled);
    if (!status.ok()) {
      return status.WithContext("passive walker step " + std::to_string(s + 1) + " of " +
                                std::to_string(options.steps) + " (seed " +
                                std::to_string(options.seed) + ")");
    }
    for (int j = 0; j < num_sampled; ++j) {
      z_columns.push_back(T * Eigen::Vector4d(samples.col(j)));
      times.push_back((next_k + j) * dt);
    }
    next_k += num_sampled;
    step_start_time += step.duration;
    data->strike_times.push_back(step_start_time);
    if (s + 1 < options.steps) data->switches.push_back(static_cast<int>(next_k));
    local_summary.max_strike_residual =
        std::max(local_summary.max_strike_residual, step.strike_residual);
    local_summary.ode_steps += step.ode_steps;
    x = step.end_plus;
  }
  const int frames = static_cast<int>(z_columns.size());
  if (frames < 1) return Status::Error("passive walker: the walk produced no samples");
  data->states.resize(4, frames);
  data->times.resize(frames);
  data->clean_outputs.resize(2, frames);
  size_t segment = 0;
  for (int k = 0; k < frames; ++k) {
    while (segment < data->switches.size() && k >= data->switches[segment]) ++segment;
    data->states.col(k) = z_columns[k];
    data->times[k] = times[k];
    // Even segments: the left leg is the stance leg.
    const bool left_stance = segment % 2 == 0;
    data->clean_outputs(0, k) = left_stance ? z_columns[k][0] : z_columns[k][1];
    data->clean_outputs(1, k) = left_stance ? z_columns[k][1] : z_columns[k][0];
  }
  FillSequenceFields(dt, data);
  AddNoise(options.snr_db, &generator, data);

  local_summary.frames = frames;
  local_summary.switches = static_cast<int>(data->switches.size());
  local_summary.mean_step_time = step_start_time / options.steps;
  if (summary != nullptr) *summary = local_summary;
  return Status::Ok();
}

Status LinearizeWalker(const Eigen::Vector4d& z0, double slope, double sample_step,
                       std::vector<AffineStateSpace>* modes) {
  CHECK(modes != nullptr);
  if (!z0.allFinite() || !std::isfinite(slope) || !(sample_step > 0.0) ||
      !std::isfinite(sample_step)) {
    return Status::Error("linearized walker: the operating point, slope and sample step "
                         "must be finite (sample step > 0)");
  }
  const Eigen::Matrix4d T = WalkerLegCoordinates();
  const Eigen::Matrix4d T_inverse = T.inverse();
  const Eigen::Vector4d x0 = T_inverse * z0;
  const Eigen::Matrix4d J0 = T * WalkerJacobian(x0, slope) * T_inverse;
  const Eigen::Vector4d f0 = T * WalkerDynamics(x0, slope);
  // expm([[J0, f0], [0, 0]] Ts) = [[A, G], [0, 1]] with G = (A - I) J0^-1 f0 whenever
  // J0 is invertible, and well defined when it is not.
  Eigen::MatrixXd augmented = Eigen::MatrixXd::Zero(5, 5);
  augmented.topLeftCorner(4, 4) = J0 * sample_step;
  augmented.topRightCorner(4, 1) = f0 * sample_step;
  const Eigen::MatrixXd exponential = augmented.exp();
  const Eigen::Matrix4d A = exponential.topLeftCorner(4, 4);
  const Eigen::Vector4d G = exponential.topRightCorner(4, 1);
  modes->assign(2, AffineStateSpace(4, 2));
  for (int l = 0; l < 2; ++l) {
    AffineStateSpace& mode = (*modes)[l];
    mode.A = A;
    mode.b = G - A * z0 + z0;
    mode.C.setZero();
    // Mode 0: (left, right) = (stance, swing); mode 1: (swing, stance).
    mode.C(0, l == 0 ? 0 : 1) = 1.0;
    mode.C(1, l == 0 ? 1 : 0) = 1.0;
  }
  return Status::Ok();
}

Status SimulateLinearizedWalker(const PassiveWalkerOptions& options,
                                PassiveWalkerData* data, PassiveWalkerSummary* summary) {
  CHECK(data != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("linearized walker: " + error);
  PassiveWalkerOptions nonlinear = options;
  nonlinear.snr_db = std::numeric_limits<double>::infinity();
  PassiveWalkerSummary local_summary;
  SLDS_RETURN_IF_ERROR(SimulatePassiveWalker(nonlinear, data, &local_summary)
                           .WithContext("linearized walker"));
  // Operating point: the period-one gait at the given phase of its step.
  const WalkerFixedPoint& fixed_point = local_summary.fixed_point;
  WalkerStep step;
  Eigen::MatrixXd samples;
  int num_sampled = 0;
  const double t0 = options.operating_point_phase * fixed_point.step_time;
  SLDS_RETURN_IF_ERROR(WalkerStepMap(fixed_point.state, options.slope, options.integration,
                                     &step, {t0}, &samples, &num_sampled));
  const Eigen::Vector4d x0 =
      num_sampled == 1 ? Eigen::Vector4d(samples.col(0)) : step.end_minus;
  data->operating_point = WalkerLegCoordinates() * x0;
  SLDS_RETURN_IF_ERROR(LinearizeWalker(data->operating_point, options.slope,
                                       options.sample_step, &data->linear_modes));

  const std::vector<int>& starts = data->sequence.segment_starts;
  const int frames = static_cast<int>(data->states.cols());
  for (size_t s = 0; s < starts.size(); ++s) {
    const int begin = starts[s];
    const int end = s + 1 < starts.size() ? starts[s + 1] : frames;
    const AffineStateSpace& mode = data->linear_modes[s % 2];
    Eigen::Vector4d z = data->states.col(begin);
    for (int k = begin; k < end; ++k) {
      data->states.col(k) = z;
      data->clean_outputs.col(k) = mode.C * z;
      z = mode.A * z + mode.b;
    }
  }
  // The same generator stream as the nonlinear walk: slope draws first, then noise.
  std::mt19937_64 generator(options.seed);
  if (options.slope_jitter > 0.0) {
    for (int s = 0; s < options.steps; ++s) DrawStandardNormal(&generator);
  }
  AddNoise(options.snr_db, &generator, data);
  local_summary.linearized = true;
  if (summary != nullptr) *summary = local_summary;
  return Status::Ok();
}

}  // namespace slds
