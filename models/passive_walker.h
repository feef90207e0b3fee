// The passive walker: Garcia, Chatterjee, Ruina and Coleman's simplest walking model
// (J. Biomech. Eng. 120, 1998), the paper's section 2 example of a hybrid system whose
// switches are ground contacts, and its linearized, discretized version (paper eq. 2),
// whose data are exactly a 2-mode switching affine system.
//
// Two rigid massless legs hinged at a hip point mass, infinitesimal feet, on a slope
// gamma; time in units of sqrt(l / g). State x = (theta, theta', phi, phi'): theta is
// the stance leg's angle from the slope normal, phi the angle between the legs.
//   theta'' = sin(theta - gamma)
//   phi''   = sin(theta - gamma) + sin(phi) (theta'^2 - cos(theta - gamma))
// Heel strike when g = phi - 2 theta crosses zero upward with theta < 0 (the crossing
// near phi = 0 mid-swing, where the swing foot scuffs, is ignored). The legs swap
// roles and the velocities jump:
//   theta+ = -theta-, theta'+ = cos(2 theta-) theta'-, phi+ = -2 theta-,
//   phi'+ = cos(2 theta-) (1 - cos(2 theta-)) theta'-.
// The step map P takes the state just after one strike to the state just after the
// next; on the strike surface the state is fixed by (theta, theta') (phi = 2 theta,
// phi' = (1 - cos 2 theta) theta'), so P is a map of R^2. At gamma = 0.009 it has a
// stable fixed point theta* = 0.2003109, theta'* = -0.1998325, step time 3.88246,
// eigenvalues -0.190 +- 0.558i (docs/design.md, "Measured facts").
//
// Outputs are the absolute angles of the two legs from the slope normal, in left/right
// coordinates (channels "left_leg", "right_leg"): the stance leg is at theta, the swing
// leg at theta - phi; the left leg is the stance leg in even steps (mode 0), the right
// leg in odd steps (mode 1). Both angles are continuous at strikes; their rates jump.
// Sample k is taken at time k * sample_step from the start of the walk; the switch
// index of a strike at time tau is the first k with k * sample_step >= tau.
//
// Linearization (paper eq. 2) in leg coordinates z = (stance, swing, stance',
// swing') = (theta, theta - phi, theta', theta' - phi'), around an operating point z0:
//   A = expm(J0 Ts),  b = (expm(J0 Ts) - I) J0^-1 f(z0) - A z0 + z0,
// with J0 = df/dz(z0); b comes from the augmented exponential
//   expm([[J0, f(z0)], [0, 0]] Ts) = [[A, G], [0, 1]],  b = G - A z0 + z0,
// which needs no inverse of J0. Both modes share A and b; mode l's output matrix C_l
// picks (left, right) from z: C_0 = [I2 0] (left = stance), C_1 = [P 0] with P the 2 x 2
// swap. Shapes: z in R^4, y in R^2.
//
//   slds::PassiveWalkerOptions options;          // slope 0.009, 12 steps, dt 0.1
//   slds::PassiveWalkerData walk;
//   slds::PassiveWalkerSummary summary;
//   slds::Status status = slds::SimulatePassiveWalker(options, &walk, &summary);
//   // walk.sequence.samples: 2 x T (left_leg, right_leg); walk.switches: 11 indices.
//   status = slds::SimulateLinearizedWalker(options, &walk, &summary);  // exact SLDS data
#ifndef SLDS_MODELS_PASSIVE_WALKER_H_
#define SLDS_MODELS_PASSIVE_WALKER_H_

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/models/affine_state_space.h"
#include "slds/models/sequence.h"

namespace slds {

// ---------------------------------------------------------------------------------
// The continuous model, in the stance coordinates x = (theta, theta', phi, phi').

// dx/dt = f(x) on slope gamma.
Eigen::Vector4d WalkerDynamics(const Eigen::Vector4d& x, double slope);
// df/dx, analytic.
Eigen::Matrix4d WalkerJacobian(const Eigen::Vector4d& x, double slope);
// The heel-strike map x- -> x+.
Eigen::Vector4d WalkerHeelStrike(const Eigen::Vector4d& x_minus);
// The post-strike state with the given (theta, theta'): phi = 2 theta,
// phi' = (1 - cos 2 theta) theta'.
Eigen::Vector4d WalkerPostStrikeState(double theta, double theta_dot);
// z = T x (leg coordinates (stance, swing, stance', swing')) and its inverse.
Eigen::Matrix4d WalkerLegCoordinates();

// Integration settings shared by everything that integrates the walker.
struct WalkerIntegrationOptions {
  double relative_tolerance = 1e-11;  // Dormand-Prince 5(4), > 0
  double absolute_tolerance = 1e-13;  // > 0
  double max_step = 0.25;             // time units; keeps the scuffing crossing resolved
  double max_step_time = 20.0;        // no strike within this time: the walker fell
  double strike_time_tolerance = 1e-13;  // Newton polish of the strike time stops here

  bool IsValid(std::string* error) const;
};

// One step from a post-strike state to the next strike.
struct WalkerStep {
  Eigen::Vector4d start = Eigen::Vector4d::Zero();       // x+ of the previous strike
  Eigen::Vector4d end_minus = Eigen::Vector4d::Zero();   // x just before the strike
  Eigen::Vector4d end_plus = Eigen::Vector4d::Zero();    // after the strike map
  double duration = 0.0;                                 // strike time
  double strike_residual = 0.0;                          // |phi - 2 theta| at the strike
  int ode_steps = 0;
};

// Integrates from x_plus (slope gamma) to the next heel strike. sample_times (local,
// ascending, optional) are filled into *samples (4 x count) for the ones before the
// strike; *num_sampled says how many. Fails if the walker falls (no strike within
// max_step_time, or |theta| > pi / 2).
Status WalkerStepMap(const Eigen::Vector4d& x_plus, double slope,
                     const WalkerIntegrationOptions& options, WalkerStep* step,
                     const std::vector<double>& sample_times = std::vector<double>(),
                     Eigen::MatrixXd* samples = nullptr, int* num_sampled = nullptr);

// The reduced step map (theta, theta') -> (theta, theta') after one step, and its
// Jacobian by central differences of step size h.
Status WalkerReducedStepMap(const Eigen::Vector2d& reduced, double slope,
                            const WalkerIntegrationOptions& options, Eigen::Vector2d* next,
                            double* step_time = nullptr);
Status WalkerStepMapJacobian(const Eigen::Vector2d& reduced, double slope,
                             const WalkerIntegrationOptions& options, double h,
                             Eigen::Matrix2d* jacobian);

// The period-one gait: damped Newton on P(r) - r = 0 from the starting guess
// theta = 0.962 gamma^(1/3), theta' = -0.9976 theta (Garcia's small-slope asymptote
// theta ~ gamma^(1/3), scaled to the fixed points at gamma = 0.009 and 0.010); converges
// for slopes 0.001-0.015.
struct WalkerFixedPoint {
  Eigen::Vector4d state = Eigen::Vector4d::Zero();  // post-strike x*
  double step_time = 0.0;
  Eigen::Matrix2d jacobian = Eigen::Matrix2d::Zero();  // of the reduced step map
  Eigen::Vector2cd eigenvalues = Eigen::Vector2cd::Zero();
  double residual = 0.0;  // |P(r*) - r*|
  int iterations = 0;
};
Status FindWalkerFixedPoint(double slope, const WalkerIntegrationOptions& options,
                            WalkerFixedPoint* fixed_point);

// ---------------------------------------------------------------------------------
// Simulated walks.

struct PassiveWalkerOptions {
  double slope = 0.009;        // gamma (radians), in [0.001, 0.015]; period doubling ~0.0151
  int steps = 12;              // stance phases, >= 1 (steps - 1 switches)
  double sample_step = 0.1;    // Ts in units of sqrt(l / g), in (0, 1]
  double slope_jitter = 0.0;   // sd of a per-step slope perturbation, >= 0
  double snr_db = std::numeric_limits<double>::infinity();  // output noise; inf = none
  uint64_t seed = 1;           // draws of slope jitter and noise
  // Linearized walker only: the operating point is the period-one gait's state at this
  // fraction of its step time (0.5: mid-stance), in [0, 1].
  double operating_point_phase = 0.5;
  WalkerIntegrationOptions integration;

  bool IsValid(std::string* error) const;
};

struct PassiveWalkerData {
  // 2 x T leg angles ("left_leg", "right_leg"), noisy if snr_db is finite;
  // sample_rate_hz = 1 / sample_step; segment_starts = {0, switches...};
  // mode_labels[s] = s mod 2 (0: left stance).
  Sequence sequence;
  Eigen::MatrixXd clean_outputs;  // 2 x T, without noise
  Eigen::MatrixXd states;         // 4 x T, leg coordinates z (stance, swing, rates)
  Eigen::VectorXd times;          // T sample times
  std::vector<int> switches;      // first sample of each new stance (steps - 1 entries)
  std::vector<double> strike_times;  // global time of every strike (steps entries)
  std::vector<double> step_slopes;   // slope of each step
  Eigen::Vector2d noise_stddev = Eigen::Vector2d::Zero();  // per channel
  // Filled by SimulateLinearizedWalker: the two modes (z coordinates).
  std::vector<AffineStateSpace> linear_modes;
  Eigen::Vector4d operating_point = Eigen::Vector4d::Zero();  // z0
};

struct PassiveWalkerSummary {
  WalkerFixedPoint fixed_point;
  int frames = 0;
  int switches = 0;
  double mean_step_time = 0.0;
  double max_strike_residual = 0.0;  // max |phi - 2 theta| at located strikes
  int ode_steps = 0;
  bool linearized = false;

  std::string BriefReport() const;
};

// The nonlinear walker from the period-one fixed point at options.slope.
Status SimulatePassiveWalker(const PassiveWalkerOptions& options, PassiveWalkerData* data,
                             PassiveWalkerSummary* summary = nullptr);

// The linearized walker's two modes (A, b in z coordinates; C_0, C_1; K = 0, R = I)
// around the operating point z0 on slope gamma, sampled every sample_step.
Status LinearizeWalker(const Eigen::Vector4d& z0, double slope, double sample_step,
                       std::vector<AffineStateSpace>* modes);

// Linearized walker: the nonlinear walk fixes the schedule (switch indices) and each
// segment's initial state (the nonlinear state z at the segment's first sample); inside
// each segment the data are the affine recursion z[k+1] = A z[k] + b,
// y = C_mode z (then noise at snr_db as for the nonlinear walker). All steps use the
// nominal slope's modes. So data.sequence is exactly a 2-mode switching affine system.
Status SimulateLinearizedWalker(const PassiveWalkerOptions& options,
                                PassiveWalkerData* data,
                                PassiveWalkerSummary* summary = nullptr);

}  // namespace slds

#endif  // SLDS_MODELS_PASSIVE_WALKER_H_
