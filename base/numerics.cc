#include "slds/base/numerics.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>
#include <glog/logging.h>

namespace slds {

double SpectralRadius(const Eigen::Ref<const Eigen::MatrixXd>& matrix) {
  CHECK_EQ(matrix.rows(), matrix.cols()) << "the spectral radius needs a square matrix";
  if (matrix.size() == 0) return 0.0;
  Eigen::EigenSolver<Eigen::MatrixXd> solver(matrix, /*computeEigenvectors=*/false);
  return solver.eigenvalues().cwiseAbs().maxCoeff();
}

double UpperMedian(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const size_t middle = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + middle, values.end());
  return values[middle];
}

double Median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  const size_t middle = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + middle, values.end());
  double median = values[middle];
  if (values.size() % 2 == 0) {
    // After nth_element the lower half holds the values below the middle one.
    median = 0.5 * (median + *std::max_element(values.begin(), values.begin() + middle));
  }
  return median;
}

void MeanAndStddev(const std::vector<double>& values, double* mean, double* stddev) {
  CHECK(mean != nullptr && stddev != nullptr);
  *mean = 0.0;
  *stddev = 0.0;
  if (values.empty()) return;
  for (double v : values) *mean += v;
  *mean /= static_cast<double>(values.size());
  if (values.size() < 2) return;
  double sum = 0.0;
  for (double v : values) sum += (v - *mean) * (v - *mean);
  *stddev = std::sqrt(sum / static_cast<double>(values.size() - 1));
}

}  // namespace slds
