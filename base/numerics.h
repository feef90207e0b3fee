// Small numeric helpers the whole library shares (one copy each):
//
//   SpectralRadius(M) = max_i |lambda_i(M)|      (0 for an empty matrix)
//   Median(v)         = middle value of sorted v, mean of the two middle ones for even
//                       sizes (0 for an empty list)
//   UpperMedian(v)    = sorted v at index N / 2: the median for odd sizes, the upper of
//                       the two middle values for even sizes (0 for an empty list)
//   MeanAndStddev(v)  = mean and sample standard deviation sqrt(sum (v - mean)^2 / (N - 1))
//                       (0 for fewer than two values; both 0 for an empty list)
//
// SpectralRadius decides stability: of A (simulation), of A - K C (the one-step predictor
// must be stable for the prediction-error cost to be finite), and of the stride map.
// MeanAndStddev gives the segment-length statistics mu_l, sigma_l of a mode (the paper's
// section 4: synthesis draws each segment's duration from N(mu_l, sigma_l)).
//
//   Eigen::MatrixXd A(2, 2);
//   A << 0.9, 0.2, -0.2, 0.9;
//   double rho = slds::SpectralRadius(A);            // |0.9 +- 0.2i| = 0.922
//   double mean, stddev;
//   slds::MeanAndStddev({66, 68, 69}, &mean, &stddev);  // 67.67, 1.53
#ifndef SLDS_BASE_NUMERICS_H_
#define SLDS_BASE_NUMERICS_H_

#include <vector>

#include <Eigen/Core>

namespace slds {

// Largest eigenvalue modulus of a square matrix (n x n); 0 when n = 0.
double SpectralRadius(const Eigen::Ref<const Eigen::MatrixXd>& matrix);

// Median of the values (empty -> 0). Takes a copy because it reorders.
double Median(std::vector<double> values);

// The upper median: the (N/2)-th smallest value, 0-based (empty -> 0). It is always one
// of the values: for an odd N the median, for an even N the larger of the two middle
// values (Median averages them). Used where the statistic must be an observed value
// (a stance height, a body size in the file's units). Takes a copy because it reorders.
double UpperMedian(std::vector<double> values);

// Mean and sample standard deviation (N - 1 in the denominator) of the values; stddev is 0
// for fewer than two values, both are 0 for none.
void MeanAndStddev(const std::vector<double>& values, double* mean, double* stddev);

}  // namespace slds

#endif  // SLDS_BASE_NUMERICS_H_
