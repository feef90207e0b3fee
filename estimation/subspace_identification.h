// Subspace identification of one affine state-space model from many short segments
// (N4SID family; Van Overschee & De Moor 1996, with the paper's constant input).
//
// Model (innovations form, see models/affine_state_space.h):
//   x[k+1] = A x[k] + b + B u[k] + K e[k],   y[k] = C x[k] + D u[k] + e[k],  e ~ N(0, R).
//
// For each segment s (y_s m x T_s, u_s p x T_s) and i block rows, the block Hankel
// matrices have j_s = T_s - 2 i + 1 columns, built inside the segment only; the
// segments' columns are put side by side (never a column across a boundary):
//
//   H = [ 1 ; U_f ; U_p ; Y_p ; Y_f ]     (1 = the constant row of the affine term)
//
// The constant input is not persistently exciting (its i block rows are all equal), so
// it gets one explicit row, and every projection is taken orthogonally to it (that is,
// the data are centred over all Hankel columns). One QR of H' gives H = L Q' with
// Q' orthonormal, so every projection below is computed on the small factor L:
//
//   O_i     = Y_f  /_{U_f}  W_p,      W_p  = [U_p; Y_p]           (oblique projection)
//   O_{i-1} = Y_f- /_{U_f-} W_p+,     W_p+ = [U_p; u_i; Y_p; y_i]
//   W1 O_i W2 = U S V',  W1, W2:  N4SID  I, I
//                                 MOESP  I, Pi_{U_f perp}
//                                 CVA    (Y_f/U_f-perp)^(-1/2), Pi_{U_f perp}
//   Gamma_i = W1^-1 U_n S_n^(1/2);   C = Gamma_i(1:m, :);   A = Gamma_up \ Gamma_down
//
// A and C come from shift invariance (least squares by column-pivoted QR). Then b, B, D
// and one initial state per segment from the output-error least-squares problem
//   y_s[k] = C A^k x0_s + sum_{l<k} C A^(k-1-l) (b + B u_s[l]) + D u_s[k],
// solved segment by segment: each segment's x0 columns are eliminated by a QR, the
// reduced rows of all segments are stacked and solved for (b, B, D), then each x0 is
// back-substituted. With free initial states b is determined only up to (I - A) c with
// C c = 0 (the n - m constant-shift gauge, docs/design.md); the minimum-norm b is
// returned. Gauge-free checks use C (I - A)^-1 b, eigenvalues, C A^k B and outputs.
//
// K and R: states X_i = Gamma_i^+ O_i and X_{i+1} = Gamma_{i-1}^+ O_{i-1} give
// residuals w = X_{i+1} - A X_i - B U_i and v = Y_i - C X_i - D U_i, whose covariances
// [Q S; S' Rv] go into the Kalman Riccati equation (SolveKalmanRiccati).
//
// Order rule (order = 0): among the singular values above rank_tolerance * s_1 (and at
// most max_order, at most (i - 1) m so that shift invariance is defined), the order is
// the index of the largest logarithmic gap log(s_n / s_{n+1}) (as SLICOT IB01AD with
// TOL = -1). A singular value at the tolerance counts as zero.
//
// Shapes: y_s m x T_s, u_s p x T_s (inputs empty for p = 0); T_s >= 2 i.
//
//   slds::SubspaceOptions options;
//   options.block_rows = 4;
//   options.order = 12;
//   slds::SubspaceResult result;
//   slds::Status status = slds::IdentifySubspace(segments, {}, options, &result);
//   // result.model (A, b, C, K, R), result.initial_states[s], result.summary.
#ifndef SLDS_ESTIMATION_SUBSPACE_IDENTIFICATION_H_
#define SLDS_ESTIMATION_SUBSPACE_IDENTIFICATION_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/models/affine_state_space.h"

namespace slds {

enum class SubspaceWeighting { kN4sid, kMoesp, kCva };

// "n4sid", "moesp", "cva"; false if unknown.
bool ParseSubspaceWeighting(const std::string& name, SubspaceWeighting* weighting);
const char* SubspaceWeightingName(SubspaceWeighting weighting);

struct SubspaceOptions {
  // Block rows i of the Hankel matrices. 0: automatic, the smallest i with
  // (i - 1) m >= max(order, 1) + 1, at least 2 (then capped by the shortest segment).
  int block_rows = 0;
  // State dimension n; 0 chooses it from the singular values (rule above).
  int order = 0;
  // Upper bound for the automatic order; 0 means (i - 1) m.
  int max_order = 0;
  SubspaceWeighting weighting = SubspaceWeighting::kN4sid;
  // Estimate the constant term b (explicit constant row). false: b = 0 and no
  // centring (data whose means were removed beforehand, e.g. the DaISy protocol).
  bool affine = true;
  // Estimate K and R by the Riccati equation. false: K = 0 and R = the sample
  // covariance of the output-error residuals (noise-free or deterministic use).
  bool estimate_kalman_gain = true;
  // If A comes out with spectral radius >= 1, re-estimate it as
  // A = Gamma_i^+ [Gamma_down; 0] (Maciejowski 1995), which is stable.
  bool enforce_stability = false;
  // Relative threshold (to the largest singular value / pivot) below which singular
  // values and pivots of the projections count as zero.
  double rank_tolerance = 1e-10;

  bool IsValid(std::string* error) const;
};

struct SubspaceSummary {
  std::vector<double> singular_values;  // of the weighted projection, i m of them
  int order = 0;
  int block_rows = 0;
  int segments = 0;
  int frames = 0;              // sum of T_s
  int hankel_columns = 0;      // sum of j_s
  double spectral_radius = 0.0;            // of A
  double predictor_spectral_radius = 0.0;  // of A - K C
  bool stability_enforced = false;         // A was re-estimated to be stable
  bool kalman_gain_estimated = false;
  int b_gauge_dimension = 0;   // directions of b left free by the data (n - m typically)
  double simulation_cost = 0.0;  // 0.5 sum |y - yhat|^2 of the output-error fit
  double seconds = 0.0;
  std::string BriefReport() const;
};

struct SubspaceResult {
  AffineStateSpace model;
  std::vector<Eigen::VectorXd> initial_states;  // one per segment (simulation x0)
  SubspaceSummary summary;
};

// outputs[s] is m x T_s; inputs is empty (no exogenous input) or has one p x T_s
// matrix per segment. Fails with a one-line message on: no segments, inconsistent
// shapes, non-finite samples ("segment 2 frame 17: non-finite sample"), a segment
// shorter than 2 i, fewer Hankel columns than rows, an order above i m (or above
// (i - 1) m), rank-deficient data, an unobservable segment initial state, a singular
// residual covariance or a Riccati equation without a stabilizing solution.
Status IdentifySubspace(const std::vector<Eigen::MatrixXd>& outputs,
                        const std::vector<Eigen::MatrixXd>& inputs,
                        const SubspaceOptions& options, SubspaceResult* result);

// The order rule above, on given singular values (exposed for tests and programs).
// max_order >= 1; values <= tolerance * s_1 count as zero.
int OrderFromSingularValues(const std::vector<double>& singular_values, int max_order,
                            double tolerance);

// Given A and C (and the model's shapes), the least-squares b, B, D and per-segment
// initial states (the second half of IdentifySubspace; also used after refinement).
// With affine = false, b is held at zero.
Status EstimateOutputErrorTerms(const std::vector<Eigen::MatrixXd>& outputs,
                                const std::vector<Eigen::MatrixXd>& inputs, bool affine,
                                double rank_tolerance, AffineStateSpace* model,
                                std::vector<Eigen::VectorXd>* initial_states,
                                double* cost, int* b_gauge_dimension);

}  // namespace slds

#endif  // SLDS_ESTIMATION_SUBSPACE_IDENTIFICATION_H_
