// Prediction-error refinement (paper eq. 11) of one or more affine modes with Ceres.
//
// Every segment s runs mode l(s) from its own initial state x0_s; its residual is the
// one-step Kalman predictor's innovation sequence
//
//   e_s[k]      = y_s[k] - C_l xhat[k] - D_l u_s[k]
//   xhat[k+1]   = A_l xhat[k] + b_l + B_l u_s[k] + K_l e_s[k],   xhat[0] = x0_s
//   cost        = 1/2 sum_s sum_k |e_s[k]|^2
//
// one residual block per segment (DynamicAutoDiffCostFunction, stride 8), parameter
// blocks A, b, C, K (and B, D with inputs) per mode and x0 per segment. DENSE_SCHUR
// eliminates the initial states first, or DENSE_NORMAL_CHOLESKY solves the whole
// system when there are few segments (PredictionErrorOptions::linear_solver). Ablations
// hold K = 0 or C fixed.
//
// Gauge (docs/design.md, "Measured facts"): per mode the cost is flat along x -> T x (n^2
// directions) and x -> x + c with C c = 0 (n - m, from the free constant term). With
// GaugeHandling::kPrior one extra residual block per mode penalizes w U' (theta -
// theta_0), U an orthonormal basis of those directions at the start theta_0 (those that
// move only free blocks), w^2 = gauge_prior_weight * (residuals of that mode). The
// prior does not change the data cost along the orbit; compare gauge-invariant
// quantities (estimation/invariants.h) anyway.
//
// Criterion (PredictionErrorOptions::criterion). kOneStep is the cost above. kMultiStep
// sums the open-loop errors up to H = multi_step_horizon frames ahead, from the predicted
// state xhat[t] (which has seen y[0..t-1]) at every origin t = 0, stride, 2 stride, ...:
//
//   z_1 = xhat[t],  z_{k+1} = A z_k + b + B u[t+k-1],
//   r_{t,k} = y[t+k-1] - C z_k - D u[t+k-1],   k = 1 .. H,  t + k - 1 < T,
//   cost = 1/2 sum_s sum_t sum_k |r_{t,k}|^2 ;
//
// r_{t,1} = e[t], so H = 1, stride = 1 is the one-step cost exactly (the same residual
// vector). A stride of about H keeps the number of residuals near m T.
//
// Tie prior (tie_weight = lambda > 0, tie_model): one more block per mode,
// sqrt(lambda N_l) (theta_l - theta_tie) over the free blocks among A, b, K, with N_l the
// number of scalar residuals of mode l, so the prior is lambda per residual term whatever
// the amount of data; lambda -> infinity pins every mode to tie_model, lambda = 0 adds
// nothing. tie_model must be in the modes' coordinates (e.g. the linear model the modes
// start from).
//
// Stability guard: the same per-mode block returns false (Ceres rejects the step and
// shrinks the trust region) when the spectral radius of A - K C reaches
// max_predictor_spectral_radius; the start must already be below it.
//
//   std::vector<slds::PemSegment> segments = ...;   // y (m x T), mode
//   std::vector<slds::AffineStateSpace> models = {subspace.model};
//   std::vector<Eigen::VectorXd> x0 = subspace.initial_states;
//   slds::PredictionErrorSummary summary;
//   slds::Status status = slds::RefinePredictionError(segments, slds::PredictionErrorOptions(),
//                                                     &models, &x0, &summary);
//   std::cout << summary.BriefReport() << "\n";
#ifndef SLDS_ESTIMATION_PREDICTION_ERROR_H_
#define SLDS_ESTIMATION_PREDICTION_ERROR_H_

#include <string>
#include <vector>

#include <Eigen/Core>
#include <ceres/cost_function.h>

#include "slds/base/status.h"
#include "slds/models/affine_state_space.h"

namespace slds {

struct PemSegment {
  Eigen::MatrixXd y;  // m x T
  Eigen::MatrixXd u;  // p x T (empty when the models have no input)
  int mode = 0;
};

enum class GaugeHandling { kPrior, kNone };

// The prediction-error criterion (see the header comment).
enum class PredictionCriterion { kOneStep, kMultiStep };

// How the segment residuals' Jacobians are computed: Ceres autodiff (Jets over the free
// blocks), forward sensitivities (the recursion differentiated by hand, equal to
// autodiff to rounding), or forward sensitivities with each long segment's block handed
// to Ceres in square-root-information form (R' R = J' J, R' z = J' r, same cost: the
// same trust-region steps to rounding from P + 1 instead of m T rows; see
// docs/estimation.md).
enum class JacobianMethod { kAutodiff, kAnalytic, kAnalyticCompressed };
// "autodiff" / "analytic" / "compressed"; false if unknown.
bool ParseJacobianMethod(const std::string& name, JacobianMethod* method);

// How Ceres solves each trust-region step's linear system. Both are the Gauss-Newton
// normal equations (Schur elimination eliminates the initial states from them first), so
// they take the same steps to rounding (the walk sample's linear model: final costs equal
// to 1e-15, docs/estimation.md). kDenseSchur eliminates the per-segment initial states
// block by block; kDenseNormalCholesky forms J' J of the whole Jacobian at once with
// Eigen's blocked product (about 3 times faster per multiply-add than Ceres's
// dynamic-size Schur kernels on this library's blocks, measured) and pays for the
// initial states' zeros. kAutomatic estimates both costs,
//   dense  N P^2 / 2                   (N residual rows, P free parameters in all),
//   schur  3 sum_s N_s (P_l(s) + n)^2  (N_s rows of segment s, P_l its mode's free blocks),
// and picks the cheaper, dense only while the initial states are at most half of the P
// columns (so that the dense Jacobian's memory stays linear in the frames): dense for a
// few long segments (the linear model over whole clips), Schur for many short ones (the
// switching refinement) or many clips.
enum class LinearSolverChoice { kAutomatic, kDenseSchur, kDenseNormalCholesky };

struct PredictionErrorOptions {
  int max_iterations = 50;
  // About 1; Ceres's default 1e4 made the predictor diverge (docs/design.md, "Measured facts").
  double initial_trust_region_radius = 1.0;
  double function_tolerance = 1e-10;
  double gradient_tolerance = 1e-12;
  double parameter_tolerance = 1e-10;
  bool hold_K_zero = false;  // K = 0 and fixed: output-error (simulation) refinement
  bool hold_C = false;       // C fixed at its start value
  bool estimate_b = true;    // false: b fixed (at zero for mean-removed data)
  GaugeHandling gauge = GaugeHandling::kPrior;
  double gauge_prior_weight = 1e-6;
  // Steps with rho(A - K C) >= this are rejected.
  double max_predictor_spectral_radius = 1.0;
  // Re-fit every x0 in closed form for the start models before solving.
  bool refit_initial_states = true;
  bool log_progress = false;  // LOG(INFO) one line per iteration
  // Threads evaluating the segment residual blocks (> 1: all blocks at each new point,
  // block j on thread j mod num_threads, before Ceres reads them; Ceres itself runs on
  // one thread). The result is bit-identical for every thread count: no sum depends on
  // the schedule, and the parameter blocks live in one array so that Ceres's
  // address-ordered elimination groups keep one order from run to run.
  int num_threads = 1;
  JacobianMethod jacobian = JacobianMethod::kAutodiff;
  LinearSolverChoice linear_solver = LinearSolverChoice::kAutomatic;
  // kAutodiff and kAnalytic: hand Ceres every segment with more than 4 (P + 1) residuals
  // (P its block's parameters) as P + 1 rows M with M' M = [J r]' [J r], M from a pivoted
  // LDL' of that Gram matrix formed by Eigen's blocked product. The same trust-region
  // steps to rounding (Ceres forms J' J anyway), in time and memory linear in the frames
  // for any number of segments (docs/estimation.md). kAnalyticCompressed uses a QR.
  bool compress_long_segments = true;
  // kMultiStep: the sum of the 1 .. multi_step_horizon step open-loop errors from every
  // multi_step_stride-th predicted state. Initial states are still re-fitted (when
  // refit_initial_states) by the one-step closed form, then refined under the criterion.
  PredictionCriterion criterion = PredictionCriterion::kOneStep;
  int multi_step_horizon = 1;  // H >= 1
  int multi_step_stride = 1;   // >= 1
  // Tie prior towards tie_model on A, b, K of every mode (0: none).
  double tie_weight = 0.0;
  AffineStateSpace tie_model;

  bool IsValid(std::string* error) const;
};

struct PredictionErrorSummary {
  double initial_cost = 0.0;   // data cost (of the criterion) at the start (after x0 refit)
  double final_cost = 0.0;     // data cost at the end
  double final_prior_cost = 0.0;  // gauge and tie prior part of Ceres's final cost
  int iterations = 0;
  int successful_steps = 0;
  int unsuccessful_steps = 0;  // includes steps rejected by the stability guard
  double seconds = 0.0;
  std::string termination;     // Ceres termination type and message
  bool converged = false;      // Ceres reported CONVERGENCE
  int residual_blocks = 0;
  int parameters = 0;
  int gauge_directions = 0;    // summed over modes (prior rows)
  std::string linear_solver;   // "dense_schur" or "dense_normal_cholesky" (as used)
  std::vector<double> cost_per_iteration;  // Ceres cost (data + prior) per iteration
  std::string BriefReport() const;
};

// Refines models (one per mode) and initial_states (one per segment) in place; R of
// each mode is set to the covariance of its final innovations. Fails (models untouched)
// on: options invalid, no segments, a mode index out of range, shape mismatch,
// non-finite data or parameters, a start with rho(A - K C) >= the guard, or Ceres
// failing to evaluate the start.
Status RefinePredictionError(const std::vector<PemSegment>& segments,
                             const PredictionErrorOptions& options,
                             std::vector<AffineStateSpace>* models,
                             std::vector<Eigen::VectorXd>* initial_states,
                             PredictionErrorSummary* summary);

// The data cost 1/2 sum |e|^2 for the given models, each segment's x0 fitted in closed
// form (estimation/initial_state.h); x0 (optional) receives them, costs (optional) the
// per-segment costs.
Status PredictionErrorCost(const std::vector<PemSegment>& segments,
                           const std::vector<AffineStateSpace>& models, double* cost,
                           std::vector<Eigen::VectorXd>* x0 = nullptr,
                           std::vector<double>* costs = nullptr);

// The residual block of one segment, for tests and custom problems: parameter blocks
// in the order A (n x n), b (n), C (m x n), K (n x m), [B (n x p), D (m x p)], x0 (n),
// matrices column-major (Eigen's layout); m T residuals (one-step). y and u must
// outlive it.
ceres::CostFunction* CreateSegmentResidual(const Eigen::MatrixXd* y, const Eigen::MatrixXd* u,
                                           int n);
// The same for the criterion and Jacobian method of options (m x MultiStepResiduals(T,
// H, stride) residuals for kMultiStep).
ceres::CostFunction* CreateSegmentResidual(const Eigen::MatrixXd* y, const Eigen::MatrixXd* u,
                                           int n, const PredictionErrorOptions& options);

// Number of residual vectors (of m) of a T-frame segment under the multi-step criterion:
// sum over origins t = 0, stride, ... < T of min(H, T - t).
int MultiStepResiduals(int T, int horizon, int stride);

// The data cost of the options' criterion for given models and initial states (one per
// segment).
Status CriterionCost(const std::vector<PemSegment>& segments,
                     const std::vector<AffineStateSpace>& models,
                     const std::vector<Eigen::VectorXd>& initial_states,
                     const PredictionErrorOptions& options, double* cost);

}  // namespace slds

#endif  // SLDS_ESTIMATION_PREDICTION_ERROR_H_
