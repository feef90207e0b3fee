// Principal component analysis of stacked sequences (the paper's dimensionality
// reduction before identification: 8 components of the joint angles).
//
// All frames of all sequences (each d x T_s) are stacked, X = [X_1 ... X_S] (d x N):
//   mean  mu = X 1 / N,   Xc = X - mu 1',   Xc = U S V'   (thin SVD, by a QR of Xc')
//   basis W = U(:, 1:k) (d x k, orthonormal columns, sign: largest entry positive)
//   explained variance  lambda_j = s_j^2 / (N - 1),  ratio lambda_j / sum(lambda)
//   Project(x) = W' (x - mu),   Reconstruct(z) = W z + mu.
//
//   slds::PcaOptions options;
//   options.components = 8;
//   slds::Pca pca;
//   slds::Status status = slds::FitPca({walk.samples}, options, &pca);
//   Eigen::MatrixXd z = pca.Project(walk.samples);      // 8 x T
//   Eigen::MatrixXd back = pca.Reconstruct(z);          // d x T
#ifndef SLDS_ESTIMATION_PCA_H_
#define SLDS_ESTIMATION_PCA_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"

namespace slds {

struct PcaOptions {
  // Number of components k; 0 means choose the smallest k whose explained variance
  // ratio reaches min_explained_variance (and all components if that is 0).
  int components = 0;
  double min_explained_variance = 0.0;  // in [0, 1]
  bool IsValid(std::string* error) const;
};

struct Pca {
  Eigen::VectorXd mean;                 // d
  Eigen::MatrixXd basis;                // d x k
  Eigen::VectorXd explained_variance;   // k, variance along each component
  Eigen::VectorXd explained_variance_ratio;  // k, fraction of the total variance
  double total_variance = 0.0;          // sum over all d directions

  int input_dim() const { return static_cast<int>(basis.rows()); }
  int components() const { return static_cast<int>(basis.cols()); }
  Eigen::MatrixXd Project(const Eigen::MatrixXd& x) const;      // d x T -> k x T
  Eigen::MatrixXd Reconstruct(const Eigen::MatrixXd& z) const;  // k x T -> d x T
  std::string BriefReport() const;
};

// Fails on: no sequences, different row counts, non-finite samples (named by sequence
// and frame), fewer than 2 frames in total, more components than min(d, N).
Status FitPca(const std::vector<Eigen::MatrixXd>& sequences, const PcaOptions& options,
              Pca* pca);

}  // namespace slds

#endif  // SLDS_ESTIMATION_PCA_H_
