// Gauge-invariant descriptions of a state-space model, for comparing estimates with a
// truth (the state basis and, with free initial states, the constant term are not
// identifiable; docs/design.md, "Measured facts").
//
//   eigenvalues of A                      (similarity invariant)
//   Markov parameters  C A^k G            (G = b, B or K; similarity invariant)
//   steady output      C (I - A)^-1 b     (also invariant under the constant-shift
//                                          gauge b -> b + (I - A) c with C c = 0)
//
//   double e = slds::MaxRelativeEigenvalueError(truth.A, estimate.A);
//   Eigen::MatrixXd markov = slds::MarkovParameters(estimate.A, estimate.C, estimate.K, 10);
#ifndef SLDS_ESTIMATION_INVARIANTS_H_
#define SLDS_ESTIMATION_INVARIANTS_H_

#include <Eigen/Core>

#include "slds/models/affine_state_space.h"

namespace slds {

// Eigenvalues of A matched to reference eigenvalues (same count), nearest pair first:
// entry i is the eigenvalue paired with reference(i).
Eigen::VectorXcd MatchedEigenvalues(const Eigen::MatrixXd& A, const Eigen::VectorXcd& reference);

// Eigenvalues matched nearest pair first; max over pairs of |l_est - l_true| / |l_true|
// (|l_true| floored at 1e-3). Both matrices must have the same size.
double MaxRelativeEigenvalueError(const Eigen::MatrixXd& A_true,
                                  const Eigen::MatrixXd& A_estimate);

// [C G, C A G, ..., C A^(count-1) G] stacked vertically: (count m) x columns(G).
Eigen::MatrixXd MarkovParameters(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C,
                                 const Eigen::MatrixXd& G, int count);

// C (I - A)^-1 b, the output the noise-free affine system settles at (needs no
// eigenvalue of A at 1).
Eigen::VectorXd SteadyOutput(const AffineStateSpace& model);

// |estimate - truth| / |truth| (Frobenius; truth norm floored at 1e-12).
double RelativeError(const Eigen::MatrixXd& truth, const Eigen::MatrixXd& estimate);

}  // namespace slds

#endif  // SLDS_ESTIMATION_INVARIANTS_H_
