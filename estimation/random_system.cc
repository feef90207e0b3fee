#include "slds/estimation/random_system.h"

#include <cmath>

#include <Eigen/QR>
#include <glog/logging.h>

#include "slds/base/option_checks.h"
#include "slds/base/random.h"

namespace slds {

bool RandomSystemOptions::IsValid(std::string* error) const {
  if (!(0.0 <= min_modulus && min_modulus <= max_modulus && max_modulus < 1.0)) {
    return InvalidOption(error, "moduli must satisfy 0 <= min_modulus <= max_modulus < 1");
  }
  if (!(min_separation >= 0.0) || !(gain_scale >= 0.0) || !(noise_variance >= 0.0) ||
      input_dim < 0) {
    return InvalidOption(error,
                         "min_separation, gain_scale, noise_variance and input_dim must be >= 0");
  }
  return true;
}

AffineStateSpace RandomSeparatedSystem(int n, int m, const RandomSystemOptions& options,
                                       std::mt19937_64* generator) {
  CHECK(generator != nullptr);
  CHECK_GE(n, 1);
  CHECK_GE(m, 1);
  // Every draw goes through base/random.h, so a seed gives the same system with every
  // standard library (std:: distributions are implementation-defined).
  const auto modulus = [&] {
    return options.min_modulus +
           (options.max_modulus - options.min_modulus) * DrawUniform(generator);
  };
  const auto angle = [&] { return 0.15 + (2.9 - 0.15) * DrawUniform(generator); };
  const auto normal = [&] { return DrawStandardNormal(generator); };
  std::string error;
  CHECK(options.IsValid(&error)) << error;
  const int blocks = (n + 1) / 2;
  CHECK_LE((blocks - 1) * options.min_separation,
           options.max_modulus - options.min_modulus)
      << "cannot separate " << blocks << " moduli by " << options.min_separation;
  std::vector<double> moduli;
  for (int attempt = 0;; ++attempt) {
    CHECK_LT(attempt, 100000) << "could not draw separated eigenvalue moduli";
    moduli.clear();
    for (int k = 0; k < blocks; ++k) moduli.push_back(modulus());
    bool separated = true;
    for (int a = 0; a < blocks && separated; ++a)
      for (int c = a + 1; c < blocks; ++c)
        if (std::abs(moduli[a] - moduli[c]) < options.min_separation) separated = false;
    if (separated) break;
  }
  Eigen::MatrixXd block = Eigen::MatrixXd::Zero(n, n);
  for (int k = 0, row = 0; k < blocks; ++k) {
    const double r = moduli[k];
    if (row + 1 < n) {
      const double theta = angle();
      block(row, row) = r * std::cos(theta);
      block(row, row + 1) = r * std::sin(theta);
      block(row + 1, row) = -r * std::sin(theta);
      block(row + 1, row + 1) = r * std::cos(theta);
      row += 2;
    } else {
      block(row, row) = (normal() > 0 ? 1.0 : -1.0) * r;
      row += 1;
    }
  }
  Eigen::MatrixXd random(n, n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) random(r, c) = normal();
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(random).householderQ();
  const int p = options.input_dim;
  AffineStateSpace model(n, m, p);
  model.A = Q * block * Q.transpose();
  for (int r = 0; r < m; ++r)
    for (int c = 0; c < n; ++c) model.C(r, c) = normal();
  for (int r = 0; r < n; ++r) model.b(r) = normal();
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < m; ++c) model.K(r, c) = options.gain_scale * normal();
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < p; ++c) model.B(r, c) = normal();
  for (int r = 0; r < m; ++r)
    for (int c = 0; c < p; ++c) model.D(r, c) = normal();
  while (model.PredictorSpectralRadius() >= 0.98) model.K *= 0.5;
  model.R = options.noise_variance * Eigen::MatrixXd::Identity(m, m);
  return model;
}

std::vector<Eigen::MatrixXd> SimulateSegments(const AffineStateSpace& model, int S, int T,
                                              double x0_scale, bool innovations,
                                              std::mt19937_64* generator,
                                              std::vector<Eigen::VectorXd>* x0,
                                              std::vector<Eigen::MatrixXd>* inputs) {
  CHECK(generator != nullptr);
  const auto normal = [&] { return DrawStandardNormal(generator); };
  const int n = model.state_dim(), p = model.input_dim();
  std::vector<Eigen::MatrixXd> segments(S);
  if (x0 != nullptr) x0->resize(S);
  if (inputs != nullptr) inputs->assign(S, Eigen::MatrixXd());
  for (int s = 0; s < S; ++s) {
    Eigen::VectorXd start(n);
    for (int k = 0; k < n; ++k) start(k) = x0_scale * normal();
    Eigen::MatrixXd u(p, T);
    for (int r = 0; r < p; ++r)
      for (int k = 0; k < T; ++k) u(r, k) = normal();
    segments[s] = innovations ? SimulateWithInnovations(model, start, T, generator, u)
                              : Simulate(model, start, T, u);
    if (x0 != nullptr) (*x0)[s] = start;
    if (inputs != nullptr) (*inputs)[s] = u;
  }
  return segments;
}

}  // namespace slds
