#include "slds/estimation/invariants.h"

#include <algorithm>
#include <complex>
#include <limits>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <glog/logging.h>

namespace slds {

Eigen::VectorXcd MatchedEigenvalues(const Eigen::MatrixXd& A, const Eigen::VectorXcd& reference) {
  const Eigen::VectorXcd eigenvalues = Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues();
  const int n = static_cast<int>(reference.size());
  CHECK_EQ(eigenvalues.size(), n);
  Eigen::VectorXcd matched(n);
  std::vector<bool> used_ref(n, false), used_eig(n, false);
  for (int pair = 0; pair < n; ++pair) {
    double best = std::numeric_limits<double>::infinity();
    int bi = 0, bj = 0;
    for (int i = 0; i < n; ++i) {
      if (used_ref[i]) continue;
      for (int j = 0; j < n; ++j) {
        if (used_eig[j]) continue;
        const double d = std::abs(reference(i) - eigenvalues(j));
        if (d < best) {
          best = d;
          bi = i;
          bj = j;
        }
      }
    }
    used_ref[bi] = used_eig[bj] = true;
    matched(bi) = eigenvalues(bj);
  }
  return matched;
}

double MaxRelativeEigenvalueError(const Eigen::MatrixXd& A_true,
                                  const Eigen::MatrixXd& A_estimate) {
  CHECK_EQ(A_true.rows(), A_estimate.rows());
  const Eigen::VectorXcd truth = Eigen::EigenSolver<Eigen::MatrixXd>(A_true, false).eigenvalues();
  const Eigen::VectorXcd estimate = MatchedEigenvalues(A_estimate, truth);
  double worst = 0.0;
  for (int i = 0; i < truth.size(); ++i) {
    worst = std::max(worst, std::abs(truth(i) - estimate(i)) / std::max(1e-3, std::abs(truth(i))));
  }
  return worst;
}

Eigen::MatrixXd MarkovParameters(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C,
                                 const Eigen::MatrixXd& G, int count) {
  const Eigen::Index m = C.rows();
  Eigen::MatrixXd markov(count * m, G.cols());
  Eigen::MatrixXd AkG = G;
  for (int k = 0; k < count; ++k) {
    markov.middleRows(k * m, m) = C * AkG;
    AkG = A * AkG;
  }
  return markov;
}

Eigen::VectorXd SteadyOutput(const AffineStateSpace& model) {
  const int n = model.state_dim();
  return model.C * (Eigen::MatrixXd::Identity(n, n) - model.A).partialPivLu().solve(model.b);
}

double RelativeError(const Eigen::MatrixXd& truth, const Eigen::MatrixXd& estimate) {
  return (estimate - truth).norm() / std::max(1e-12, truth.norm());
}

}  // namespace slds
