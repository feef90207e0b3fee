#include "slds/detection/projection_residual.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <glog/logging.h>

namespace slds {
namespace {

// R factor (n x n, upper triangular, n = 1 + depth m) of the tall matrix whose row t is
// [1, y_t', y_{t+1}', ..., y_{t+depth-1}'] for t = 0 .. T - depth. Because y is stored
// column major, y_t .. y_{t+depth-1} are depth*m contiguous numbers, so a row of H is
// one copy. Streaming TSQR: R is stacked on top of each block of rows and re-factored.
Eigen::MatrixXd StreamingHankelR(const double* data, int m, int T, int depth,
                                 int chunk_rows,
                                 const std::vector<bool>& excluded = std::vector<bool>()) {
  const int n = 1 + depth * m;
  const int rows_total = T - depth + 1;
  CHECK_GE(rows_total, 1);
  chunk_rows = std::max(1, std::min(chunk_rows, rows_total));
  Eigen::MatrixXd stacked(n + chunk_rows, n);
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(n, n);
  Eigen::HouseholderQR<Eigen::MatrixXd> qr;
  bool first = true;
  for (int start = 0; start < rows_total; start += chunk_rows) {
    const int span = std::min(chunk_rows, rows_total - start);
    const int top = first ? 0 : n;
    if (!first) stacked.topRows(n) = R;
    int rows = 0;
    for (int r = 0; r < span; ++r) {
      if (!excluded.empty() && excluded[start + r]) continue;
      stacked(top + rows, 0) = 1.0;
      const double* source = data + static_cast<Eigen::Index>(start + r) * m;
      for (int k = 0; k < depth * m; ++k) stacked(top + rows, 1 + k) = source[k];
      ++rows;
    }
    if (rows == 0) continue;
    qr.compute(stacked.topRows(top + rows));
    const int kept = std::min(n, top + rows);
    R.setZero();
    R.topRows(kept) = qr.matrixQR().topRows(kept).triangularView<Eigen::Upper>();
    first = false;
  }
  return R;
}

Status CheckFinite(const Eigen::Ref<const Eigen::MatrixXd>& y) {
  for (Eigen::Index t = 0; t < y.cols(); ++t) {
    for (Eigen::Index c = 0; c < y.rows(); ++c) {
      if (!std::isfinite(y(c, t))) {
        return Status::Error("sample of channel " + std::to_string(c) + " at frame " +
                             std::to_string(t) + " is not a finite number (NaN or Inf)");
      }
    }
  }
  return Status::Ok();
}

}  // namespace

Status BuildBlockHankel(const Eigen::Ref<const Eigen::MatrixXd>& y, int block_rows,
                        Eigen::MatrixXd* Y_p, Eigen::MatrixXd* Y_f, Eigen::MatrixXd* W_p) {
  const int m = static_cast<int>(y.rows());
  const int T = static_cast<int>(y.cols());
  const int i = block_rows;
  if (i < 1) {
    return Status::Error("block Hankel: block rows must be >= 1, got " + std::to_string(i));
  }
  if (T < 2 * i) {
    return Status::Error("block Hankel: " + std::to_string(T) + " samples, fewer than 2 i = " +
                         std::to_string(2 * i));
  }
  const int j = T - 2 * i + 1;
  Eigen::MatrixXd past(i * m, j), future(i * m, j);
  for (int k = 0; k < i; ++k) {
    past.middleRows(k * m, m) = y.middleCols(k, j);
    future.middleRows(k * m, m) = y.middleCols(i + k, j);
  }
  if (W_p != nullptr) {
    W_p->resize(i * m + 1, j);
    W_p->topRows(i * m) = past;
    W_p->row(i * m).setOnes();
  }
  if (Y_p != nullptr) *Y_p = std::move(past);
  if (Y_f != nullptr) *Y_f = std::move(future);
  return Status::Ok();
}

bool ProjectionResidualOptions::IsValid(std::string* error) const {
  if (block_rows < 1) {
    *error = "block_rows (i) must be >= 1, got " + std::to_string(block_rows);
    return false;
  }
  if (rank < 0) {
    *error = "rank must be >= 0 (0 = no rank constraint), got " + std::to_string(rank);
    return false;
  }
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) {
    *error = "rank_tolerance must be in (0, 1)";
    return false;
  }
  if (chunk_columns < 1) {
    *error = "chunk_columns must be >= 1";
    return false;
  }
  if (min_extra_columns < 0) {
    *error = "min_extra_columns must be >= 0";
    return false;
  }
  return true;
}

int MinimumFramesForBlockRows(int num_channels, int block_rows, int min_extra_columns) {
  return 2 * block_rows - 1 + (block_rows * num_channels + 1) + min_extra_columns;
}

std::string ProjectionResidual::BriefReport() const {
  std::ostringstream out;
  out << "projection residual: i = " << block_rows << ", " << column_norms.size()
      << " columns, W_p rank " << wp_rank << " of " << wp_rows;
  if (column_norms.size() > 0) {
    out << ", max |E_hat(:,t)| = " << column_norms.maxCoeff();
  }
  return out.str();
}

Status ComputeProjectionResidual(const Eigen::Ref<const Eigen::MatrixXd>& y_in,
                                 const ProjectionResidualOptions& options,
                                 ProjectionResidual* residual) {
  CHECK(residual != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("projection residual: " + error);
  const int m = static_cast<int>(y_in.rows());
  const int T = static_cast<int>(y_in.cols());
  const int i = options.block_rows;
  if (m < 1) return Status::Error("projection residual: the series has no channels");
  const int p = i * m + 1;  // rows of W_p
  const int q = i * m;      // rows of Y_f
  if (options.rank > p) {
    return Status::Error("projection residual: rank " + std::to_string(options.rank) +
                         " exceeds the i m + 1 = " + std::to_string(p) + " rows of W_p");
  }
  const int min_frames = MinimumFramesForBlockRows(m, i, options.min_extra_columns);
  if (T < min_frames) {
    return Status::Error("projection residual: series has " + std::to_string(T) +
                         " frames; i = " + std::to_string(i) + " block rows of " +
                         std::to_string(m) + " channels need at least " +
                         std::to_string(min_frames) + " (2i - 1 + i m + 1 + " +
                         std::to_string(options.min_extra_columns) + ")");
  }
  SLDS_RETURN_IF_ERROR(CheckFinite(y_in).WithContext("projection residual"));
  // Contiguous columns: frames t .. t + 2i - 1 are then 2 i m consecutive numbers.
  Eigen::MatrixXd copy;
  const double* data = y_in.data();
  if (y_in.outerStride() != m) {
    copy = y_in;
    data = copy.data();
  }

  // Pass 1: R of H = [1, W_p-rows, Y_f-rows] (the ones column first; the row space of
  // W_p, hence E_hat, does not depend on the order of its rows).
  const int j = T - 2 * i + 1;
  if (!options.excluded_columns.empty()) {
    if (static_cast<int>(options.excluded_columns.size()) != j) {
      return Status::Error("projection residual: excluded_columns has " +
                           std::to_string(options.excluded_columns.size()) +
                           " entries for " + std::to_string(j) + " Hankel columns");
    }
    const int kept = static_cast<int>(std::count(options.excluded_columns.begin(),
                                                 options.excluded_columns.end(), false));
    if (kept < p + options.min_extra_columns) {
      return Status::Error("projection residual: only " + std::to_string(kept) +
                           " Hankel columns left after exclusions; at least " +
                           std::to_string(p + options.min_extra_columns) + " are needed");
    }
  }
  const Eigen::MatrixXd R = StreamingHankelR(data, m, T, 2 * i, options.chunk_columns,
                                             options.excluded_columns);
  const Eigen::MatrixXd R11 = R.topLeftCorner(p, p);
  const Eigen::MatrixXd R12 = R.topRightCorner(p, q);
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod;
  cod.setThreshold(options.rank_tolerance);
  cod.compute(R11);
  Eigen::MatrixXd X = cod.solve(R12);  // p x q, M_hat' in the [1; Y_p] row order
  const Eigen::MatrixXd projection = (R11 * X).transpose();  // q x p, = M_hat W_p Q1
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(projection, Eigen::ComputeThinU | Eigen::ComputeThinV);
  residual->rank_singular_values.assign(svd.singularValues().data(),
                                        svd.singularValues().data() +
                                            svd.singularValues().size());
  if (options.rank > 0 && options.rank < svd.singularValues().size()) {
    const int r = options.rank;
    const Eigen::MatrixXd truncated = svd.matrixU().leftCols(r) *
                                      svd.singularValues().head(r).asDiagonal() *
                                      svd.matrixV().leftCols(r).transpose();
    X = cod.solve(Eigen::MatrixXd(truncated.transpose()));
  }

  // Pass 2: e_t = y_f(t) - X' [1; w_p(t)], a block of columns at a time. The rows w_p(t)'
  // and y_f(t)' are overlapping windows of the column-major data (row t starts at t m),
  // so they are read in place as strided maps, never copied.
  residual->column_norms.resize(j);
  const int chunk = std::max(1, std::min(options.chunk_columns * 4, j));
  using Windows = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                                 Eigen::RowMajor>,
                             0, Eigen::OuterStride<>>;
  const Eigen::MatrixXd X_w = X.bottomRows(q);  // q x q
  const Eigen::RowVectorXd x_1 = X.row(0);     // the constant row's coefficients
  Eigen::MatrixXd E(chunk, q);
  for (int start = 0; start < j; start += chunk) {
    const int rows = std::min(chunk, j - start);
    const double* first = data + static_cast<Eigen::Index>(start) * m;
    const Windows W_p(first, rows, q, Eigen::OuterStride<>(m));
    const Windows Y_f(first + q, rows, q, Eigen::OuterStride<>(m));
    auto block = E.topRows(rows);
    block = Y_f.rowwise() - x_1;
    block.noalias() -= W_p * X_w;
    residual->column_norms.segment(start, rows) = block.rowwise().norm();
  }
  residual->block_rows = i;
  residual->first_sample = i;
  residual->signal = Eigen::VectorXd::Zero(T);
  residual->signal.segment(i, j) = residual->column_norms;
  // Report M_hat in the paper's [Y_p; 1] column order.
  residual->M_hat.resize(q, p);
  residual->M_hat.leftCols(q) = X.bottomRows(q).transpose();
  residual->M_hat.col(q) = X.row(0).transpose();
  residual->wp_rows = p;
  residual->wp_rank = static_cast<int>(cod.rank());
  return Status::Ok();
}

std::string BlockRowsSuggestion::BriefReport() const {
  std::ostringstream out;
  out << "suggested block rows i = " << block_rows << " (order estimate " << order_estimate
      << " including the constant state)";
  return out.str();
}

Status SuggestBlockRows(const Eigen::Ref<const Eigen::MatrixXd>& y, int max_block_rows,
                        double relative_tolerance, BlockRowsSuggestion* suggestion) {
  CHECK(suggestion != nullptr);
  if (max_block_rows < 1) {
    return Status::Error("suggest block rows: max_block_rows must be >= 1, got " +
                         std::to_string(max_block_rows));
  }
  if (!(relative_tolerance > 0.0 && relative_tolerance < 1.0)) {
    return Status::Error("suggest block rows: relative_tolerance must be in (0, 1)");
  }
  const int m = static_cast<int>(y.rows());
  const int T = static_cast<int>(y.cols());
  const int d = max_block_rows;
  if (m < 1 || T - d + 1 < d * m + 1 + 4) {
    return Status::Error("suggest block rows: series has " + std::to_string(T) +
                         " frames; a depth-" + std::to_string(d) + " Hankel matrix of " +
                         std::to_string(m) + " channels needs at least " +
                         std::to_string(d * m + d + 4));
  }
  SLDS_RETURN_IF_ERROR(CheckFinite(y).WithContext("suggest block rows"));
  const Eigen::VectorXd mean = y.rowwise().mean();
  const Eigen::MatrixXd centered = y.colwise() - mean;
  const Eigen::MatrixXd R = StreamingHankelR(centered.data(), m, T, d, 256);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(R);
  const Eigen::VectorXd s = svd.singularValues();
  suggestion->singular_values.assign(s.data(), s.data() + s.size());
  int order = 0;
  if (s(0) > 0.0) {
    for (int k = 0; k < s.size(); ++k) {
      if (s(k) > relative_tolerance * s(0)) order = k + 1;
    }
    if (order == s.size()) {
      // No clear rank drop: take the largest gap of the log singular values.
      double best_gap = -1.0;
      for (int k = 0; k + 1 < s.size(); ++k) {
        const double gap = std::log(s(k) / std::max(s(k + 1), 1e-300));
        if (gap > best_gap) {
          best_gap = gap;
          order = k + 1;
        }
      }
    }
  }
  suggestion->order_estimate = order;
  suggestion->block_rows = std::min(d, std::max(1, (order + m - 1) / m));
  return Status::Ok();
}

}  // namespace slds
