// The residual blocks of the prediction-error refinement (estimation/prediction_error.h):
// the predictor recursion of one segment with autodiff, analytic and compressed
// Jacobians, CreateSegmentResidual, and the data cost of a criterion.
#include "slds/estimation/internal/prediction_error_internal.h"
#include "slds/estimation/prediction_error.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <thread>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <ceres/ceres.h>
#include <glog/logging.h>

#include "slds/base/numerics.h"
#include "slds/estimation/initial_state.h"

namespace slds {
namespace {

// The predictor recursion of one segment and its residuals (see the header): for
// horizon 1 and stride 1 the one-step innovations e[0 .. T-1], otherwise the open-loop
// errors r_{t,k}, ordered by origin t, then k.
class SegmentResidual {
 public:
  SegmentResidual(const Eigen::MatrixXd* y, const Eigen::MatrixXd* u, int n, int horizon = 1,
                  int stride = 1)
      : y_(y), u_(u), n_(n), m_(static_cast<int>(y->rows())),
        p_(u == nullptr ? 0 : static_cast<int>(u->rows())),
        T_(static_cast<int>(y->cols())), horizon_(horizon), stride_(stride) {}

  template <typename T>
  bool operator()(T const* const* parameters, T* residuals) const {
    const int n = n_, m = m_, p = p_;
    const T* A = parameters[0];
    const T* b = parameters[1];
    const T* C = parameters[2];
    const T* K = parameters[3];
    const T* B = p > 0 ? parameters[4] : nullptr;
    const T* D = p > 0 ? parameters[5] : nullptr;
    const T* x0 = parameters[p > 0 ? 6 : 4];
    std::vector<T> x(x0, x0 + n), next(n), e(m), z, z_next;
    if (horizon_ > 1) {
      z.resize(n);
      z_next.resize(n);
    }
    // residual = y[k] - C state - D u[k].
    auto output_error = [&](const std::vector<T>& state, int k, T* out) {
      for (int r = 0; r < m; ++r) {
        T value = T((*y_)(r, k));
        for (int c = 0; c < n; ++c) value -= C[r + c * m] * state[c];
        for (int c = 0; c < p; ++c) value -= D[r + c * m] * (*u_)(c, k);
        out[r] = value;
      }
    };
    // out = A state + b + B u[k] (+ K e when with_gain).
    auto propagate = [&](const std::vector<T>& state, int k, bool with_gain,
                         std::vector<T>* out) {
      for (int r = 0; r < n; ++r) {
        T value = b[r];
        for (int c = 0; c < n; ++c) value += A[r + c * n] * state[c];
        if (with_gain) {
          for (int c = 0; c < m; ++c) value += K[r + c * n] * e[c];
        }
        for (int c = 0; c < p; ++c) value += B[r + c * n] * (*u_)(c, k);
        (*out)[r] = value;
      }
    };
    T* out = residuals;
    for (int k = 0; k < T_; ++k) {
      output_error(x, k, e.data());
      if (k % stride_ == 0) {
        for (int r = 0; r < m; ++r) out[r] = e[r];
        out += m;
        if (horizon_ > 1) {
          z = x;
          for (int j = 1; j < horizon_ && k + j < T_; ++j) {
            propagate(z, k + j - 1, false, &z_next);
            std::swap(z, z_next);
            output_error(z, k + j, out);
            out += m;
          }
        }
      }
      propagate(x, k, true, &next);
      std::swap(x, next);
    }
    using std::isfinite;
    for (int r = 0; r < n; ++r) {
      if (!isfinite(x[r])) return false;
    }
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::MatrixXd* y, const Eigen::MatrixXd* u,
                                     int n, int horizon = 1, int stride = 1) {
    auto* cost = new ceres::DynamicAutoDiffCostFunction<SegmentResidual, 8>(
        new SegmentResidual(y, u, n, horizon, stride));
    const int m = static_cast<int>(y->rows());
    const int p = u == nullptr ? 0 : static_cast<int>(u->rows());
    cost->AddParameterBlock(n * n);
    cost->AddParameterBlock(n);
    cost->AddParameterBlock(m * n);
    cost->AddParameterBlock(n * m);
    if (p > 0) {
      cost->AddParameterBlock(n * p);
      cost->AddParameterBlock(m * p);
    }
    cost->AddParameterBlock(n);
    cost->SetNumResiduals(
        m * MultiStepResiduals(static_cast<int>(y->cols()), horizon, stride));
    return cost;
  }

 private:
  const Eigen::MatrixXd* y_;
  const Eigen::MatrixXd* u_;
  int n_, m_, p_, T_, horizon_, stride_;
};

// The same residuals with forward sensitivities: S[k] = d xhat[k] / d theta (n x P over
// the blocks Ceres asks derivatives for) follows
//
//   S[k+1] = (A - K C) S[k] + d_x[k] + K d_e[k],   S[0] = d x0 / d theta,
//   d e[k] / d theta = -C S[k] + d_e[k],
//
// where d_x[k] (A: x[k]' (x) I, b: I, K: e[k]' (x) I, B: u[k]' (x) I) and d_e[k] (C:
// -x[k]' (x) I, D: -u[k]' (x) I) are the explicit derivatives, sparse Kronecker blocks
// added entry by entry. The open-loop errors of the multi-step criterion propagate
// Z[j+1] = A Z[j] + d_x (A: z', b: I, B: u') from Z[1] = S[t]. Cost per frame
// O((n^2 + n m) P) against autodiff's O((n^2 + n m) P) per 8 derivatives (stride 8).
class AnalyticSegmentResidual : public ceres::CostFunction {
 public:
  AnalyticSegmentResidual(const Eigen::MatrixXd* y, const Eigen::MatrixXd* u, int n, int horizon,
                          int stride)
      : functor_(y, u, n, horizon, stride), y_(y), u_(u), n_(n),
        m_(static_cast<int>(y->rows())), p_(u == nullptr ? 0 : static_cast<int>(u->rows())),
        T_(static_cast<int>(y->cols())), horizon_(horizon), stride_(stride) {
    const int m = m_, p = p_;
    mutable_parameter_block_sizes()->assign({n * n, n, m * n, n * m});
    if (p > 0) {
      mutable_parameter_block_sizes()->push_back(n * p);
      mutable_parameter_block_sizes()->push_back(m * p);
    }
    mutable_parameter_block_sizes()->push_back(n);
    set_num_residuals(m * MultiStepResiduals(T_, horizon, stride));
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    if (jacobians == nullptr) return functor_(parameters, residuals);
    std::vector<bool> active;
    for (size_t k = 0; k < parameter_block_sizes().size(); ++k) {
      active.push_back(jacobians[k] != nullptr);
    }
    return Run(parameters, active, residuals, jacobians, nullptr);
  }

  // Residuals and the Jacobian of the active blocks as one column-major matrix
  // (num_residuals x their total size, blocks in order).
  bool EvaluateDense(double const* const* parameters, const std::vector<bool>& active,
                     double* residuals, Eigen::MatrixXd* dense) const {
    return Run(parameters, active, residuals, nullptr, dense);
  }

 private:
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  bool Run(double const* const* parameters, const std::vector<bool>& active, double* residuals,
           double** jacobians, Eigen::MatrixXd* dense) const {
    const int n = n_, m = m_, p = p_;
    const int blocks = static_cast<int>(parameter_block_sizes().size());
    // Column offsets of the blocks with a Jacobian (-1: none).
    enum { kA = 0, kb = 1, kC = 2, kK = 3, kB = 4, kD = 5 };
    const int x0_block = p > 0 ? 6 : 4;
    std::vector<int> offset(blocks, -1);
    int P = 0;
    for (int k = 0; k < blocks; ++k) {
      if (active[k]) {
        offset[k] = P;
        P += parameter_block_sizes()[k];
      }
    }
    if (dense != nullptr) dense->resize(num_residuals(), P);
    const Eigen::Map<const Eigen::MatrixXd> A(parameters[kA], n, n);
    const Eigen::Map<const Eigen::VectorXd> b(parameters[kb], n);
    const Eigen::Map<const Eigen::MatrixXd> C(parameters[kC], m, n);
    const Eigen::Map<const Eigen::MatrixXd> K(parameters[kK], n, m);
    const Eigen::Map<const Eigen::MatrixXd> B(p > 0 ? parameters[kB] : nullptr, n, p);
    const Eigen::Map<const Eigen::MatrixXd> D(p > 0 ? parameters[kD] : nullptr, m, p);
    const Eigen::MatrixXd F = A - K * C;
    Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(parameters[x0_block], n);
    Eigen::VectorXd e(m), z, uk;
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(n, P), S_next(n, P), Z, Z_next;
    RowMatrix J(m, P);
    if (offset[x0_block] >= 0) S.middleCols(offset[x0_block], n).setIdentity();
    int row = 0;
    for (int k = 0; k < T_; ++k) {
      if (p > 0) uk = u_->col(k);
      e = y_->col(k) - C * x;
      if (p > 0) e -= D * uk;
      if (k % stride_ == 0) {
        OutputJacobian(C, S, x, uk, offset, &J);
        Store(e, J, offset, row, residuals, jacobians, dense);
        ++row;
        if (horizon_ > 1) {
          z = x;
          Z = S;
          for (int j = 1; j < horizon_ && k + j < T_; ++j) {
            // Z[j+1] = A Z[j] + d_x(z, u[k+j-1]); z[j+1] = A z + b + B u.
            Z_next.noalias() = A * Z;
            Eigen::VectorXd u_prev;
            if (p > 0) u_prev = u_->col(k + j - 1);
            AddStateDirect(z, u_prev, Eigen::VectorXd(), nullptr, offset, &Z_next);
            Eigen::VectorXd z_next = A * z + b;
            if (p > 0) z_next += B * u_prev;
            z.swap(z_next);
            Z.swap(Z_next);
            Eigen::VectorXd u_now;
            if (p > 0) u_now = u_->col(k + j);
            Eigen::VectorXd r = y_->col(k + j) - C * z;
            if (p > 0) r -= D * u_now;
            OutputJacobian(C, Z, z, u_now, offset, &J);
            Store(r, J, offset, row, residuals, jacobians, dense);
            ++row;
          }
        }
      }
      // S[k+1] = F S[k] + d_x + K d_e.
      S_next.noalias() = F * S;
      AddStateDirect(x, uk, e, &K, offset, &S_next);
      S.swap(S_next);
      Eigen::VectorXd x_next = A * x + b + K * e;
      if (p > 0) x_next += B * uk;
      x.swap(x_next);
    }
    return x.allFinite();
  }

  // J = -C S + d_e(state, u): d e / d vec(C)_(r + c m) = -state[c] e_r, likewise D.
  void OutputJacobian(const Eigen::Map<const Eigen::MatrixXd>& C, const Eigen::MatrixXd& S,
                      const Eigen::VectorXd& state, const Eigen::VectorXd& u,
                      const std::vector<int>& offset, RowMatrix* J) const {
    const int n = n_, m = m_;
    J->noalias() = -C * S;
    if (offset[2] >= 0) {
      for (int c = 0; c < n; ++c) {
        for (int r = 0; r < m; ++r) (*J)(r, offset[2] + r + c * m) -= state[c];
      }
    }
    if (p_ > 0 && offset[5] >= 0) {
      for (int c = 0; c < p_; ++c) {
        for (int r = 0; r < m; ++r) (*J)(r, offset[5] + r + c * m) -= u[c];
      }
    }
  }

  // Adds d_x (A: state, b, B: u, and with gain: K: e) and K d_e (C: state, D: u) to S.
  void AddStateDirect(const Eigen::VectorXd& state, const Eigen::VectorXd& u,
                      const Eigen::VectorXd& e, const Eigen::Map<const Eigen::MatrixXd>* K,
                      const std::vector<int>& offset, Eigen::MatrixXd* S) const {
    const int n = n_, m = m_, p = p_;
    if (offset[0] >= 0) {
      for (int c = 0; c < n; ++c) {
        for (int r = 0; r < n; ++r) (*S)(r, offset[0] + r + c * n) += state[c];
      }
    }
    if (offset[1] >= 0) {
      for (int r = 0; r < n; ++r) (*S)(r, offset[1] + r) += 1.0;
    }
    if (p > 0 && offset[4] >= 0) {
      for (int c = 0; c < p; ++c) {
        for (int r = 0; r < n; ++r) (*S)(r, offset[4] + r + c * n) += u[c];
      }
    }
    if (K == nullptr) return;
    if (offset[3] >= 0) {
      for (int c = 0; c < m; ++c) {
        for (int r = 0; r < n; ++r) (*S)(r, offset[3] + r + c * n) += e[c];
      }
    }
    if (offset[2] >= 0) {
      for (int c = 0; c < n; ++c) {
        for (int r = 0; r < m; ++r) S->col(offset[2] + r + c * m) -= K->col(r) * state[c];
      }
    }
    if (p > 0 && offset[5] >= 0) {
      for (int c = 0; c < p; ++c) {
        for (int r = 0; r < m; ++r) S->col(offset[5] + r + c * m) -= K->col(r) * u[c];
      }
    }
  }

  // Residual vector number `row` (m values) and its Jacobian rows, block by block.
  void Store(const Eigen::VectorXd& r, const RowMatrix& J, const std::vector<int>& offset,
             int row, double* residuals, double** jacobians, Eigen::MatrixXd* dense) const {
    const int m = m_;
    Eigen::Map<Eigen::VectorXd>(residuals + static_cast<Eigen::Index>(row) * m, m) = r;
    if (dense != nullptr) {
      dense->middleRows(static_cast<Eigen::Index>(row) * m, m) = J;
      return;
    }
    for (size_t k = 0; k < offset.size(); ++k) {
      if (offset[k] < 0) continue;
      const int size = parameter_block_sizes()[k];
      Eigen::Map<RowMatrix>(jacobians[k] + static_cast<Eigen::Index>(row) * m * size, m, size) =
          J.middleCols(offset[k], size);
    }
  }

  SegmentResidual functor_;
  const Eigen::MatrixXd* y_;
  const Eigen::MatrixXd* u_;
  int n_, m_, p_, T_, horizon_, stride_;
};

// A segment's residual block in square-root-information form: for the analytic r (N)
// and J (N x P, the blocks Ceres asks) the Householder QR
//
//   [ J  r ] = Q [ R  z ; 0  rho ],   returned as residuals [ z ; rho ], Jacobian [ R ; 0 ]
//
// (P + 1 rows). Then R' R = J' J, R' z = J' r and |z|^2 + rho^2 = |r|^2: cost, gradient,
// Gauss-Newton matrix and so every trust-region step equal those of the N-row block to
// rounding, but Ceres forms its Schur complement from P + 1 rows instead of N (Ceres's
// outer products were 80 % of the time), and the QR is blocked Eigen code. Without
// Jacobians it returns [|r|; 0; ...] (only the cost is used then). A correct
// Gauss-Newton model, not a derivative of its own residuals: only for Ceres's
// trust-region solvers.
class CompressedSegmentResidual : public ceres::CostFunction {
 public:
  CompressedSegmentResidual(const Eigen::MatrixXd* y, const Eigen::MatrixXd* u, int n,
                            int horizon, int stride)
      : inner_(y, u, n, horizon, stride) {
    *mutable_parameter_block_sizes() = inner_.parameter_block_sizes();
    int P = 0;
    for (int size : parameter_block_sizes()) P += size;
    set_num_residuals(P + 1);
  }

  // Worth it when the segment has several times more residuals than the compressed
  // block (measured: at 640 rows for 373 the QR costs more than Ceres saves).
  static bool Pays(const Eigen::MatrixXd& y, int n, int p, int horizon, int stride) {
    const int m = static_cast<int>(y.rows());
    const int P = n * n + n + 2 * m * n + n * p + m * p + n;
    return m * MultiStepResiduals(static_cast<int>(y.cols()), horizon, stride) > 4 * (P + 1);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int rows = num_residuals();
    Eigen::Map<Eigen::VectorXd> out(residuals, rows);
    Eigen::VectorXd r(inner_.num_residuals());
    if (jacobians == nullptr) {
      if (!inner_.Evaluate(parameters, r.data(), nullptr)) return false;
      out.setZero();
      out(0) = r.norm();
      return true;
    }
    std::vector<bool> active;
    for (size_t k = 0; k < parameter_block_sizes().size(); ++k) {
      active.push_back(jacobians[k] != nullptr);
    }
    // [J r] = Q [R z; 0 rho] (Householder QR in place; only the triangle is kept).
    Eigen::MatrixXd J;
    if (!inner_.EvaluateDense(parameters, active, r.data(), &J)) return false;
    const int P = static_cast<int>(J.cols());
    const Eigen::Index N = J.rows();
    J.conservativeResize(Eigen::NoChange, P + 1);
    J.col(P) = r;
    Eigen::HouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(J);
    const int kept = static_cast<int>(std::min<Eigen::Index>(N, P + 1));
    const Eigen::MatrixXd R_aug =
        J.topRows(kept).triangularView<Eigen::Upper>();  // kept x (P + 1)
    out.setZero();
    out.head(kept) = R_aug.col(P);
    int offset = 0;
    for (size_t k = 0; k < parameter_block_sizes().size(); ++k) {
      const int size = parameter_block_sizes()[k];
      if (jacobians[k] == nullptr) continue;
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> block(
          jacobians[k], rows, size);
      block.setZero();
      block.topRows(kept) = R_aug.middleCols(offset, size);
      offset += size;
    }
    return true;
  }

 private:
  AnalyticSegmentResidual inner_;
};

// Any segment residual block in square-root-information form by its Gram matrix: for
// the inner block's r (N) and J (N x P, the blocks Ceres asks for)
//
//   G = [J r]' [J r] = M' M,   M = D^(1/2) L' P   (pivoted LDL' of G, D clamped at 0),
//
// returned as residuals M(:, P) (scaled to norm |r| exactly) and Jacobian M(:, 0..P-1),
// P + 1 rows. M' M = G gives the same cost, gradient J' r and Gauss-Newton matrix J' J as
// the N-row block, so every trust-region step is the same to rounding: Ceres's Schur
// elimination and its dense normal equations form J' J anyway; here it is formed once per
// segment by Eigen's blocked symmetric product (about 3 times Ceres's dynamic-size
// kernels per multiply-add), and Ceres then works on P + 1 rows instead of N. Used for
// the segments where the QR form would pay (CompressedSegmentResidual::Pays). G is singular along
// the gauge directions; the pivoted LDL' handles that (D's rounding-level negative
// entries are set to 0). Without Jacobians it returns [|r|; 0; ...] (only the cost is
// used then). Like CompressedSegmentResidual, only for Ceres's trust-region solvers.
// The Jacobian copies of GramCompressedResidual, kept per thread between evaluations: N x P
// doubles (10 MB for a 430-frame clip at q = 8, n = 12) allocated afresh at every
// evaluation cost more in page faults and heap trimming (system time) than the copies.
// Capacity only grows; ReleaseGramScratch() frees the calling thread's at the end of a
// refinement.
struct GramScratch {
  std::vector<double, Eigen::aligned_allocator<double>> blocks;     // row-major blocks of J
  std::vector<double, Eigen::aligned_allocator<double>> augmented;  // [J r], column-major
};
GramScratch& ThreadGramScratch() {
  thread_local GramScratch scratch;
  return scratch;
}

class GramCompressedResidual : public ceres::CostFunction {
 public:
  explicit GramCompressedResidual(ceres::CostFunction* inner) : inner_(inner) {
    *mutable_parameter_block_sizes() = inner_->parameter_block_sizes();
    int P = 0;
    for (int size : parameter_block_sizes()) P += size;
    set_num_residuals(P + 1);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int rows = num_residuals();
    const int N = inner_->num_residuals();
    Eigen::Map<Eigen::VectorXd> out(residuals, rows);
    Eigen::VectorXd r(N);
    if (jacobians == nullptr) {
      if (!inner_->Evaluate(parameters, r.data(), nullptr)) return false;
      out.setZero();
      out(0) = r.norm();
      return true;
    }
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    const std::vector<int32_t>& sizes = parameter_block_sizes();
    GramScratch& scratch = ThreadGramScratch();
    std::vector<double*> pointers(sizes.size(), nullptr);
    int P = 0;
    for (size_t k = 0; k < sizes.size(); ++k) {
      if (jacobians[k] != nullptr) P += sizes[k];
    }
    scratch.blocks.resize(static_cast<size_t>(N) * P);
    for (size_t k = 0, offset = 0; k < sizes.size(); ++k) {
      if (jacobians[k] == nullptr) continue;
      pointers[k] = scratch.blocks.data() + offset;
      offset += static_cast<size_t>(N) * sizes[k];
    }
    if (!inner_->Evaluate(parameters, r.data(), pointers.data())) return false;
    scratch.augmented.resize(static_cast<size_t>(N) * (P + 1));
    Eigen::Map<Eigen::MatrixXd, Eigen::Aligned16> augmented(scratch.augmented.data(), N, P + 1);  // [J r]
    int offset = 0;
    for (size_t k = 0; k < sizes.size(); ++k) {
      if (jacobians[k] == nullptr) continue;
      augmented.middleCols(offset, sizes[k]) = Eigen::Map<const RowMajor, Eigen::Aligned16>(pointers[k], N, sizes[k]);
      offset += sizes[k];
    }
    augmented.col(P) = r;
    Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(P + 1, P + 1);
    gram.selfadjointView<Eigen::Lower>().rankUpdate(augmented.transpose());
    const Eigen::LDLT<Eigen::MatrixXd, Eigen::Lower> ldlt(gram);
    // G = P' L D L' P (P the pivoting)  ->  M = D^(1/2) L' P.
    Eigen::MatrixXd M = ldlt.matrixU();
    M = ldlt.vectorD().cwiseMax(0.0).cwiseSqrt().asDiagonal() * M;
    M = M * ldlt.transpositionsP().transpose();
    if (!M.allFinite()) return false;
    // |M(:, P)|^2 = r' r to the factorization's rounding, which is relative to |G| and so
    // may be large against a small cost: scaled to |r| exactly, so that the cost Ceres
    // reads here equals the one of the evaluations without Jacobians.
    // Constant blocks (no Jacobian asked) leave P below the block's parameter count:
    // the rows past P + 1 are zero.
    const double norm = M.col(P).norm();
    out.setZero();
    out.head(P + 1) = norm > 0.0 ? Eigen::VectorXd(M.col(P) * (r.norm() / norm)) : Eigen::VectorXd(M.col(P));
    offset = 0;
    for (size_t k = 0; k < sizes.size(); ++k) {
      if (jacobians[k] == nullptr) continue;
      Eigen::Map<RowMajor> block(jacobians[k], rows, sizes[k]);
      block.setZero();
      block.topRows(P + 1) = M.middleCols(offset, sizes[k]);
      offset += sizes[k];
    }
    return true;
  }

 private:
  std::unique_ptr<ceres::CostFunction> inner_;
};

// Parameter blocks of one mode (column-major copies Ceres works on).
// The blocks of one mode, pointers into the problem's one parameter array.
}  // namespace

int MultiStepResiduals(int T, int horizon, int stride) {
  CHECK_GE(horizon, 1);
  CHECK_GE(stride, 1);
  int count = 0;
  for (int t = 0; t < T; t += stride) count += std::min(horizon, T - t);
  return count;
}

ceres::CostFunction* CreateSegmentResidual(const Eigen::MatrixXd* y, const Eigen::MatrixXd* u,
                                           int n) {
  CHECK(y != nullptr);
  return SegmentResidual::Create(y, (u != nullptr && u->rows() > 0) ? u : nullptr, n);
}

ceres::CostFunction* CreateSegmentResidual(const Eigen::MatrixXd* y, const Eigen::MatrixXd* u,
                                           int n, const PredictionErrorOptions& options) {
  CHECK(y != nullptr);
  const bool multi = options.criterion == PredictionCriterion::kMultiStep;
  const int horizon = multi ? options.multi_step_horizon : 1;
  const int stride = multi ? options.multi_step_stride : 1;
  const Eigen::MatrixXd* inputs = (u != nullptr && u->rows() > 0) ? u : nullptr;
  if (options.jacobian == JacobianMethod::kAnalyticCompressed &&
      CompressedSegmentResidual::Pays(*y, n, inputs == nullptr ? 0 : static_cast<int>(inputs->rows()),
                                      horizon, stride)) {
    return new CompressedSegmentResidual(y, inputs, n, horizon, stride);
  }
  ceres::CostFunction* residual =
      options.jacobian != JacobianMethod::kAutodiff
          ? static_cast<ceres::CostFunction*>(new AnalyticSegmentResidual(y, inputs, n, horizon, stride))
          : SegmentResidual::Create(y, inputs, n, horizon, stride);
  if (options.compress_long_segments &&
      CompressedSegmentResidual::Pays(*y, n, inputs == nullptr ? 0 : static_cast<int>(inputs->rows()),
                                      horizon, stride)) {
    return new GramCompressedResidual(residual);
  }
  return residual;
}

namespace pem_internal {

void ReleaseGramScratch() {
  GramScratch& scratch = ThreadGramScratch();
  decltype(scratch.blocks)().swap(scratch.blocks);
  decltype(scratch.augmented)().swap(scratch.augmented);
}

// Data cost of the options' criterion for given x0 (the one-step cost through Predict,
// the multi-step one through the residual functor evaluated on doubles).
double DataCost(const std::vector<PemSegment>& segments,
                const std::vector<AffineStateSpace>& models,
                const std::vector<Eigen::VectorXd>& x0, const PredictionErrorOptions& options) {
  double cost = 0.0;
  const bool one_step = options.criterion == PredictionCriterion::kOneStep;
  for (size_t s = 0; s < segments.size(); ++s) {
    const AffineStateSpace& model = models[segments[s].mode];
    const bool inputs = model.input_dim() > 0;
    if (one_step) {
      cost += 0.5 * Predict(model, segments[s].y, x0[s],
                            inputs ? segments[s].u : Eigen::MatrixXd())
                        .innovations.squaredNorm();
      continue;
    }
    const SegmentResidual residual(&segments[s].y, inputs ? &segments[s].u : nullptr,
                                   model.state_dim(), options.multi_step_horizon,
                                   options.multi_step_stride);
    std::vector<const double*> parameters = {model.A.data(), model.b.data(), model.C.data(),
                                             model.K.data()};
    if (inputs) {
      parameters.push_back(model.B.data());
      parameters.push_back(model.D.data());
    }
    parameters.push_back(x0[s].data());
    Eigen::VectorXd r(model.output_dim() *
                      MultiStepResiduals(static_cast<int>(segments[s].y.cols()),
                                         options.multi_step_horizon,
                                         options.multi_step_stride));
    if (!residual(parameters.data(), r.data())) return std::numeric_limits<double>::infinity();
    cost += 0.5 * r.squaredNorm();
  }
  return cost;
}

}  // namespace pem_internal
}  // namespace slds
