// Random stable affine systems with well-separated modes, for the accuracy programs,
// benchmarks and tests of the estimators (noise-free and innovations data).
//
// A = Q blockdiag(r_k R(theta_k)) Q' with Q a random orthogonal matrix, complex pairs
// r_k e^(+-i theta_k) (a real eigenvalue +-r when n is odd); the moduli r_k are drawn
// uniformly in [min_modulus, max_modulus] and rejected until every two differ by at
// least min_separation, so that every mode is visible within a short segment. C, b
// have N(0, 1) entries, K has N(0, gain_scale^2) entries (then scaled until
// rho(A - K C) < 1), R = noise_variance I.
//
//   std::mt19937_64 generator(3);
//   slds::RandomSystemOptions options;
//   slds::AffineStateSpace truth = slds::RandomSeparatedSystem(6, 3, options, &generator);
//   std::vector<Eigen::VectorXd> x0;
//   std::vector<Eigen::MatrixXd> segments = slds::SimulateSegments(truth, 20, 60, 1.0,
//                                                                  false, &generator, &x0);
#ifndef SLDS_ESTIMATION_RANDOM_SYSTEM_H_
#define SLDS_ESTIMATION_RANDOM_SYSTEM_H_

#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/models/affine_state_space.h"

namespace slds {

struct RandomSystemOptions {
  double min_modulus = 0.5;
  double max_modulus = 0.98;
  double min_separation = 0.05;  // between distinct eigenvalue moduli
  double gain_scale = 0.1;       // std of the entries of K
  double noise_variance = 0.01;  // R = noise_variance I
  int input_dim = 0;             // p; B, D then have N(0, 1) entries
  bool IsValid(std::string* error) const;
};

// A generator of test systems for code that sets its options itself: it CHECKs
// options.IsValid and that (n + 1) / 2 moduli fit min_separation apart in the range (call
// IsValid first on options that come from a user). Draws through base/random.h, so a
// seed gives the same system on every platform.
AffineStateSpace RandomSeparatedSystem(int n, int m, const RandomSystemOptions& options,
                                       std::mt19937_64* generator);

// S segments of T frames each from x0 ~ N(0, x0_scale^2 I). With innovations, e ~ N(0,
// R) drives the state through K; otherwise the runs are deterministic. inputs (if the
// model has p > 0) receives the N(0, 1) white inputs used; x0 the initial states.
std::vector<Eigen::MatrixXd> SimulateSegments(const AffineStateSpace& model, int S, int T,
                                              double x0_scale, bool innovations,
                                              std::mt19937_64* generator,
                                              std::vector<Eigen::VectorXd>* x0,
                                              std::vector<Eigen::MatrixXd>* inputs = nullptr);

}  // namespace slds

#endif  // SLDS_ESTIMATION_RANDOM_SYSTEM_H_
