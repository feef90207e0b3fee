#include "slds/estimation/pca.h"

#include <algorithm>
#include <sstream>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <glog/logging.h>

#include "slds/base/option_checks.h"

namespace slds {

bool PcaOptions::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  if (components < 0) return InvalidOption(error, "components must be >= 0");
  if (!(min_explained_variance >= 0.0 && min_explained_variance <= 1.0)) {
    return InvalidOption(error, "min_explained_variance must be in [0, 1]");
  }
  return true;
}

Eigen::MatrixXd Pca::Project(const Eigen::MatrixXd& x) const {
  CHECK_EQ(x.rows(), basis.rows());
  return basis.transpose() * (x.colwise() - mean);
}

Eigen::MatrixXd Pca::Reconstruct(const Eigen::MatrixXd& z) const {
  CHECK_EQ(z.rows(), basis.cols());
  return (basis * z).colwise() + mean;
}

std::string Pca::BriefReport() const {
  std::ostringstream os;
  os << "PCA: " << components() << " of " << input_dim() << " dimensions, explained "
     << 100.0 * explained_variance_ratio.sum() << " % of the variance";
  return os.str();
}

Status FitPca(const std::vector<Eigen::MatrixXd>& sequences, const PcaOptions& options,
              Pca* pca) {
  CHECK(pca != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("PCA options: " + error);
  if (sequences.empty()) return Status::Error("PCA: no sequences");
  const Eigen::Index d = sequences[0].rows();
  if (d < 1) return Status::Error("PCA: sequence 0 has no rows");
  Eigen::Index N = 0;
  for (size_t s = 0; s < sequences.size(); ++s) {
    if (sequences[s].rows() != d) {
      std::ostringstream message;
      message << "PCA: sequence " << s << " has " << sequences[s].rows() << " rows, expected "
              << d;
      return Status::Error(message.str());
    }
    for (Eigen::Index k = 0; k < sequences[s].cols(); ++k) {
      if (!sequences[s].col(k).allFinite()) {
        std::ostringstream message;
        message << "PCA: sequence " << s << " frame " << k << ": non-finite sample";
        return Status::Error(message.str());
      }
    }
    N += sequences[s].cols();
  }
  if (N < 2) return Status::Error("PCA: fewer than 2 frames in total");
  const Eigen::Index available = std::min(d, N);
  if (options.components > available) {
    std::ostringstream message;
    message << "PCA: " << options.components << " components requested, the data have "
            << available << " (min of " << d << " dimensions and " << N << " frames)";
    return Status::Error(message.str());
  }
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(d);
  for (const Eigen::MatrixXd& x : sequences) mean += x.rowwise().sum();
  mean /= static_cast<double>(N);
  // Xc' (N x d), then its R factor (d x d): Xc = R' Q', so U, S come from the SVD of R'.
  Eigen::MatrixXd Xt(N, d);
  Eigen::Index row = 0;
  for (const Eigen::MatrixXd& x : sequences) {
    Xt.middleRows(row, x.cols()) = (x.colwise() - mean).transpose();
    row += x.cols();
  }
  Eigen::MatrixXd R;
  if (N >= d) {
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(Xt);
    R = qr.matrixQR().topRows(d).triangularView<Eigen::Upper>();
  } else {
    R = Xt;  // N x d: the SVD of Xt' directly
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(R.transpose(), Eigen::ComputeThinU);
  const Eigen::VectorXd variance = svd.singularValues().array().square() / (N - 1.0);
  const double total = variance.sum();
  int k = options.components;
  if (k == 0) {
    k = static_cast<int>(available);
    if (options.min_explained_variance > 0.0 && total > 0.0) {
      double cumulative = 0.0;
      for (int j = 0; j < available; ++j) {
        cumulative += variance(j) / total;
        if (cumulative >= options.min_explained_variance * (1.0 - 1e-12)) {
          k = j + 1;
          break;
        }
      }
    }
  }
  Eigen::MatrixXd basis = svd.matrixU().leftCols(k);
  for (int j = 0; j < k; ++j) {
    Eigen::Index largest = 0;
    basis.col(j).cwiseAbs().maxCoeff(&largest);
    if (basis(largest, j) < 0.0) basis.col(j) *= -1.0;
  }
  pca->mean = mean;
  pca->basis = basis;
  pca->explained_variance = variance.head(k);
  pca->total_variance = total;
  pca->explained_variance_ratio =
      total > 0.0 ? Eigen::VectorXd(variance.head(k) / total) : Eigen::VectorXd::Zero(k);
  return Status::Ok();
}

}  // namespace slds
