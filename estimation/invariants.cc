#include "slds/estimation/invariants.h"

#include <algorithm>
#include <complex>
#include <limits>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <glog/logging.h>

namespace slds {

double MaxRelativeEigenvalueError(const Eigen::MatrixXd& A_true,
                                  const Eigen::MatrixXd& A_estimate) {
  CHECK_EQ(A_true.rows(), A_estimate.rows());
  const Eigen::VectorXcd truth = Eigen::EigenSolver<Eigen::MatrixXd>(A_true, false).eigenvalues();
  const Eigen::VectorXcd estimate =
      Eigen::EigenSolver<Eigen::MatrixXd>(A_estimate, false).eigenvalues();
  const int n = static_cast<int>(truth.size());
  std::vector<bool> used_true(n, false), used_estimate(n, false);
  double worst = 0.0;
  for (int pair = 0; pair < n; ++pair) {
    double best = std::numeric_limits<double>::infinity();
    int bt = -1, be = -1;
    for (int a = 0; a < n; ++a) {
      if (used_true[a]) continue;
      for (int c = 0; c < n; ++c) {
        if (used_estimate[c]) continue;
        const double distance = std::abs(truth(a) - estimate(c));
        if (distance < best) {
          best = distance;
          bt = a;
          be = c;
        }
      }
    }
    used_true[bt] = used_estimate[be] = true;
    worst = std::max(worst, best / std::max(1e-3, std::abs(truth(bt))));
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
