// Uncertainty of identified models: the covariance of gauge-invariant quantities
// (eigenvalues of A, Markov parameters C A^k K, outputs) at a prediction-error estimate,
// and a parametric bootstrap to check it.
//
// Model (estimation/prediction_error.h): segments s of mode l(s), parameters
// theta = (A_l, b_l, C_l, K_l, B_l, D_l per mode; x0_s per segment), whitened one-step
// residuals r_s[k] = L_l^-1 e_s[k] with R_l = L_l L_l' (the modes' innovation
// covariances). At the maximum-likelihood estimate the Gauss-Newton (Fisher)
// covariance is
//   Cov(theta) = (J' J)^+,   J = d r / d theta,
// computed by ceres::Covariance (DENSE_SVD) on a Ceres problem of those residuals.
// J' J is singular along the gauge (docs/design.md, "Measured facts"; docs/estimation.md):
// x -> T x (n^2 directions per mode) and, with b free, x -> x + c with C c = 0
// (n - m more). The gauge is fixed by null-space projection: Ceres drops exactly
// those smallest eigenvalues (null_space_rank = the gauge dimension) and fails if what
// remains is still singular, so any further flat direction is reported, not hidden.
// A pseudo-inverse fixes the minimum-norm gauge; a gauge-invariant f(theta) has a
// Jacobian F orthogonal to the null space, so
//   Cov(f) = F Cov(theta) F'
// is the same for every gauge fixing. F is computed by central differences of f over
// the model parameters (x0 enters only through Cov(theta)).
//
// Parametric bootstrap: simulate every segment from the estimate (its inputs, lengths
// and x0, innovations e ~ N(0, R_l)), identify again with the caller's procedure,
// evaluate f; the replicates' standard deviations are the reference.
//
// Shapes: n states, m outputs, p inputs per mode; f returns a vector of any length.
//
//   std::vector<slds::AffineStateSpace> models = ...;     // after RefinePredictionError
//   std::vector<Eigen::VectorXd> x0 = ...;
//   slds::InvariantFunction f = slds::StandardInvariants(models, 5);
//   slds::ParameterCovarianceOptions options;
//   options.estimate_b = false;
//   slds::InvariantCovariance result;
//   SLDS_RETURN_IF_ERROR(slds::EstimateInvariantCovariance(segments, models, x0, f,
//                                                          options, &result));
//   // result.names[i], result.values(i) +- result.sd(i)
#ifndef SLDS_ESTIMATION_PARAMETER_COVARIANCE_H_
#define SLDS_ESTIMATION_PARAMETER_COVARIANCE_H_

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/estimation/invariants.h"
#include "slds/estimation/prediction_error.h"
#include "slds/models/affine_state_space.h"

namespace slds {

// A gauge-invariant quantity of the models, with a name per entry.
struct InvariantFunction {
  std::function<Eigen::VectorXd(const std::vector<AffineStateSpace>&)> evaluate;
  std::vector<std::string> names;
};

// Per mode: the eigenvalues of A (ordered by decreasing modulus, then decreasing
// imaginary part; later evaluations are matched to these, nearest first) as "mode l
// eig i re", "... im", "... abs", then the entries of C A^k K for k < markov_count
// ("mode l CA^kK[k](r,c)"), and with b the steady output C (I - A)^-1 b.
InvariantFunction StandardInvariants(const std::vector<AffineStateSpace>& reference,
                                     int markov_count, bool with_steady_output = false);

struct ParameterCovarianceOptions {
  bool estimate_b = true;     // b is a parameter (false: fixed, e.g. mean-removed data)
  // Smallest kept eigenvalue of J' J over the largest once the gauge is dropped.
  double min_reciprocal_condition_number = 1e-14;
  double difference_step = 1e-6;  // relative central-difference step for F
  bool IsValid(std::string* error) const;
};

struct InvariantCovariance {
  std::vector<std::string> names;
  Eigen::VectorXd values;       // f at the estimate
  Eigen::MatrixXd covariance;   // Cov(f)
  Eigen::VectorXd sd;           // sqrt(diag)
  int parameters = 0;           // model parameters + initial states
  int gauge_dimension = 0;      // directions dropped
  int residuals = 0;
  double seconds = 0.0;
};

// Fails on inconsistent shapes, a singular R, or a J' J still singular after the gauge
// (an unidentifiable direction beyond it).
Status EstimateInvariantCovariance(const std::vector<PemSegment>& segments,
                                   const std::vector<AffineStateSpace>& models,
                                   const std::vector<Eigen::VectorXd>& x0,
                                   const InvariantFunction& invariants,
                                   const ParameterCovarianceOptions& options,
                                   InvariantCovariance* result);

// Re-identification for the bootstrap: from simulated segments to models.
using IdentifyFunction = std::function<Status(const std::vector<PemSegment>& segments,
                                              std::vector<AffineStateSpace>* models)>;

struct BootstrapOptions {
  int replicates = 100;
  uint64_t seed = 1;
  bool IsValid(std::string* error) const;
};

struct BootstrapResult {
  Eigen::VectorXd mean;
  Eigen::VectorXd sd;          // sample standard deviation over replicates
  // Interquartile range / 1.349 (the sd if the replicates are normal), insensitive to
  // the few replicates where the re-identification ends in another local minimum.
  Eigen::VectorXd robust_sd;
  // The sd over the replicates that are not identification failures: a replicate is
  // one when any of its values lies more than 5 robust_sd from that value's median.
  Eigen::VectorXd inlier_sd;
  int outliers = 0;
  Eigen::MatrixXd replicates;  // values x replicates
  int failed = 0;              // replicates whose identification failed (left out)
};

// Fails if fewer than two replicates succeed.
Status ParametricBootstrap(const std::vector<PemSegment>& segments,
                           const std::vector<AffineStateSpace>& models,
                           const std::vector<Eigen::VectorXd>& x0,
                           const InvariantFunction& invariants, const IdentifyFunction& identify,
                           const BootstrapOptions& options, BootstrapResult* result);

}  // namespace slds

#endif  // SLDS_ESTIMATION_PARAMETER_COVARIANCE_H_
