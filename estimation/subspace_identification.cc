#include "slds/estimation/subspace_identification.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <glog/logging.h>

#include "slds/base/enum_names.h"
#include "slds/base/numerics.h"
#include "slds/base/option_checks.h"

namespace slds {
namespace {

// Rows [begin, begin + count) of a row-index space, appended to indices.
void AppendRange(int begin, int count, std::vector<int>* indices) {
  for (int k = 0; k < count; ++k) indices->push_back(begin + k);
}

Eigen::MatrixXd Rows(const Eigen::MatrixXd& L, const std::vector<int>& indices) {
  Eigen::MatrixXd rows(static_cast<Eigen::Index>(indices.size()), L.cols());
  for (size_t k = 0; k < indices.size(); ++k) rows.row(k) = L.row(indices[k]);
  return rows;
}

// Least-squares coefficients Theta of the rows LY on the rows LX (both in the
// L-space, where inner products equal those of the Hankel rows): min |LY - Theta LX|.
// Rank-revealing (complete orthogonal decomposition), minimum norm. L is lower
// triangular, so rows of L before row c are zero from column c on: when all rows of
// LX are such rows, only the first c = columns columns are decomposed (the others
// change neither Theta nor the rank decisions).
Eigen::MatrixXd Regress(const Eigen::Ref<const Eigen::MatrixXd>& LY,
                        const Eigen::Ref<const Eigen::MatrixXd>& LX, int columns,
                        double tolerance) {
  // The threshold must be set before compute(): the decomposition depends on the rank.
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod;
  cod.setThreshold(tolerance);
  cod.compute(LX.leftCols(columns).transpose());
  return cod.solve(LY.leftCols(columns).transpose()).transpose();
}

// Oblique projection of the rows Y along the rows U onto the rows W (rows of L before
// row `columns`, see Regress).
Eigen::MatrixXd ObliqueProjection(const Eigen::Ref<const Eigen::MatrixXd>& LY,
                                  const Eigen::Ref<const Eigen::MatrixXd>& LW,
                                  const Eigen::Ref<const Eigen::MatrixXd>& LU, int columns,
                                  double tolerance) {
  Eigen::MatrixXd LX(LW.rows() + LU.rows(), columns);
  LX << LW.leftCols(columns), LU.leftCols(columns);
  const Eigen::MatrixXd theta = Regress(LY, LX, columns, tolerance);
  Eigen::MatrixXd projection(LY.rows(), LW.cols());
  projection.noalias() = theta.leftCols(LW.rows()) * LW;
  return projection;
}

// Removes from the rows of M their components in the row space of LU.
Eigen::MatrixXd ProjectOutRows(const Eigen::MatrixXd& M,
                               const Eigen::Ref<const Eigen::MatrixXd>& LU) {
  if (LU.rows() == 0) return M;
  Eigen::HouseholderQR<Eigen::MatrixXd> qr(LU.transpose());
  const Eigen::MatrixXd Q =
      qr.householderQ() * Eigen::MatrixXd::Identity(LU.cols(), LU.rows());
  return M - (M * Q) * Q.transpose();
}

// The R factor of a Householder QR, in place: a is overwritten with R in its upper
// triangle (upper trapezoid if rows < cols; what is below is left as scratch). With
// factored < cols, only the first `factored` columns are triangularized and the others
// are only transformed: the first `factored` rows are then those of R, the rows below
// them are not. Panels of kPanel columns are factored by Eigen's in-place
// HouseholderQR, and each panel's reflectors H_0 .. H_{b-1} reach the trailing columns
// as one block reflector (compact WY, as LAPACK dgeqrf / dlarft / dlarfb):
// H_0 .. H_{b-1} = I - V T V', V unit lower trapezoidal (the reflectors), T b x b upper
// triangular, so the trailing update Q' A = A - V T' (V' A) is two matrix products.
// Eigen's own blocking (48-column panels) leaves Hankel factors of 49-60 columns (the
// benchmark's, the dryer's) almost entirely to column-by-column rank-1 updates.
class InPlaceQr {
 public:
  void Compute(Eigen::Ref<Eigen::MatrixXd> a) { Compute(a, a.cols()); }
  void Compute(Eigen::Ref<Eigen::MatrixXd> a, Eigen::Index factored) {
    const Eigen::Index rows = a.rows(), cols = a.cols();
    const Eigen::Index size = std::min({rows, cols, factored});
    for (Eigen::Index k = 0; k < size; k += kPanel) {
      const Eigen::Index b = std::min<Eigen::Index>(kPanel, size - k);
      const Eigen::Index height = rows - k, trailing = cols - k - b;
      Eigen::Ref<Eigen::MatrixXd> panel = a.block(k, k, height, b);
      const Eigen::HouseholderQR<Eigen::Ref<Eigen::MatrixXd>> qr(panel);
      if (trailing == 0) break;
      ApplyAdjointQ(panel, qr.hCoeffs(), a.block(k, k + b, height, trailing));
    }
  }

  // target = Q' target for Q = H_0 .. H_{b-1}, the reflectors of a Householder QR as
  // Eigen stores them (essential parts below the diagonal of reflectors' b columns,
  // coefficients tau), applied as one block reflector.
  void ApplyAdjointQ(const Eigen::Ref<const Eigen::MatrixXd>& reflectors,
                     const Eigen::Ref<const Eigen::VectorXd>& tau,
                     Eigen::Ref<Eigen::MatrixXd> target) {
    const Eigen::Index b = tau.size();
    V_ = reflectors.leftCols(b).triangularView<Eigen::StrictlyLower>();
    V_.diagonal().setOnes();
    T_.setZero(b, b);
    for (Eigen::Index c = 0; c < b; ++c) {
      T_(c, c) = tau(c);
      if (c == 0) continue;
      T_.col(c).head(c).noalias() = -tau(c) * (V_.leftCols(c).transpose() * V_.col(c));
      T_.col(c).head(c) =
          T_.topLeftCorner(c, c).triangularView<Eigen::Upper>() * T_.col(c).head(c);
    }
    W_.noalias() = V_.transpose() * target;
    W_ = T_.transpose().triangularView<Eigen::Lower>() * W_;
    target.noalias() -= V_ * W_;
  }

 private:
  static constexpr Eigen::Index kPanel = 8;
  Eigen::MatrixXd V_, T_, W_;  // workspace, reused between calls
};

Eigen::MatrixXd SolveLeastSquares(const Eigen::MatrixXd& M, const Eigen::MatrixXd& rhs) {
  return M.colPivHouseholderQr().solve(rhs);
}

// Writes the output-error regressor of one segment into phi: rows k m .. k m + m - 1
// hold [C A^k, C Z_k (b, vec B), u_k (x) I (vec D), y_k], Z_k the state sensitivity to
// [b, vec B]; the y column only with with_outputs. C A^k and Z_k run as recursions,
// C A^(k+1) = (C A^k) A and Z_(k+1) = A Z_k + [I, u_k (x) I], in buffers allocated once.
void FillRegressor(const Eigen::MatrixXd& A, const Eigen::MatrixXd& C, int nb,
                   const Eigen::MatrixXd& y, const Eigen::MatrixXd& u, bool with_outputs,
                   Eigen::MatrixXd* phi_out) {
  const int n = static_cast<int>(A.rows()), m = static_cast<int>(C.rows());
  const int p = static_cast<int>(u.rows());
  const int T = static_cast<int>(y.cols());
  const int nz = nb + n * p;  // columns of Z
  const int q = nz + m * p;
  Eigen::MatrixXd& phi = *phi_out;
  phi.resize(static_cast<Eigen::Index>(m) * T, n + q + (with_outputs ? 1 : 0));
  phi.middleCols(n + nz, m * p).setZero();
  Eigen::MatrixXd CAk = C, next_CAk(m, n);
  Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(n, nz), next_Z(n, nz);
  for (int k = 0; k < T; ++k) {
    auto block = phi.middleRows(static_cast<Eigen::Index>(k) * m, m);
    block.leftCols(n) = CAk;
    if (nz > 0) block.middleCols(n, nz).noalias() = C * Z;
    for (int c = 0; c < p; ++c) {
      block.middleCols(n + nz + c * m, m).diagonal().setConstant(u(c, k));
    }
    if (with_outputs) block.col(n + q) = y.col(k);
    if (k + 1 == T) break;
    next_CAk.noalias() = CAk * A;
    CAk.swap(next_CAk);
    if (nz > 0) {
      next_Z.noalias() = A * Z;
      if (nb > 0) next_Z.leftCols(n).diagonal().array() += 1.0;
      for (int c = 0; c < p; ++c) {
        next_Z.middleCols(nb + c * n, n).diagonal().array() += u(c, k);
      }
      Z.swap(next_Z);
    }
  }
}

// Rank of the x0 columns C A^k of a regressor, from the leading rows of their R factor
// (the top-left corner of the regressor's R, upper triangular): R11 = Q1' [C A^k] has
// the same singular values, so the column-pivoted QR of this small corner decides the
// rank as that of the m T x n columns would, to rounding.
int ObservableRank(const Eigen::MatrixXd& R11) {
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> observability(R11.rows(), R11.cols());
  observability.setThreshold(1e-10);
  observability.compute(R11);
  return static_cast<int>(observability.rank());
}

// A segment length's regressor [C A^k, C Z_k] (no outputs, no inputs) and its QR, shared
// by the segments of that length.
struct RegressorFactor {
  Eigen::HouseholderQR<Eigen::MatrixXd> qr;
  Eigen::MatrixXd R;  // (n + q) x (n + q), upper triangular
  int observable_rank = 0;
  std::vector<int> segments;
};

}  // namespace

constexpr EnumName<SubspaceWeighting> kSubspaceWeightingNames[] = {
    {SubspaceWeighting::kN4sid, "n4sid"},
    {SubspaceWeighting::kMoesp, "moesp"},
    {SubspaceWeighting::kCva, "cva"}};

bool ParseSubspaceWeighting(const std::string& name, SubspaceWeighting* weighting) {
  return ParseName(kSubspaceWeightingNames, name, weighting);
}

const char* SubspaceWeightingName(SubspaceWeighting weighting) {
  return NameOf(kSubspaceWeightingNames, weighting);
}

bool SubspaceOptions::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  if (block_rows < 0 || block_rows == 1) {
    return InvalidOption(error, "block_rows must be 0 (automatic) or >= 2");
  }
  if (order < 0) return InvalidOption(error, "order must be 0 (automatic) or >= 1");
  if (max_order < 0) return InvalidOption(error, "max_order must be 0 (automatic) or >= 1");
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) {
    return InvalidOption(error, "rank_tolerance must be in (0, 1)");
  }
  return true;
}

std::string SubspaceSummary::BriefReport() const {
  std::ostringstream os;
  os << "Subspace identification: " << segments << " segments, " << frames << " frames, "
     << hankel_columns << " Hankel columns, i = " << block_rows << ", order " << order
     << ", spectral radius " << spectral_radius << " (predictor "
     << predictor_spectral_radius << ")" << (stability_enforced ? ", stability enforced" : "")
     << (kalman_gain_estimated ? ", K by Riccati" : ", K = 0") << ", b gauge "
     << b_gauge_dimension << ", " << seconds * 1e3 << " ms; singular values";
  for (size_t k = 0; k < singular_values.size() && k < 8; ++k) {
    os << " " << singular_values[k];
  }
  if (singular_values.size() > 8) os << " ...";
  return os.str();
}

int OrderFromSingularValues(const std::vector<double>& singular_values, int max_order,
                            double tolerance) {
  CHECK_GE(max_order, 1);
  if (singular_values.empty() || !(singular_values[0] > 0.0)) return 0;
  const double floor = tolerance * singular_values[0];
  // Candidates n = 1..max_order, gap between s_n and s_{n+1} (s beyond the list or at
  // the floor count as the floor).
  int best = 1;
  double best_gap = -1.0;
  const int count = static_cast<int>(singular_values.size());
  for (int n = 1; n <= std::min(max_order, count); ++n) {
    const double here = std::max(singular_values[n - 1], floor);
    const double next = n < count ? std::max(singular_values[n], floor) : floor;
    if (singular_values[n - 1] <= floor) break;
    const double gap = std::log(here / next);
    if (gap > best_gap) {
      best_gap = gap;
      best = n;
    }
  }
  return best;
}

Status EstimateOutputErrorTerms(const std::vector<Eigen::MatrixXd>& outputs,
                                const std::vector<Eigen::MatrixXd>& inputs, bool affine,
                                double rank_tolerance, AffineStateSpace* model,
                                std::vector<Eigen::VectorXd>* initial_states,
                                double* cost, int* b_gauge_dimension) {
  CHECK(model != nullptr && initial_states != nullptr);
  const int n = model->state_dim(), m = model->output_dim(), p = model->input_dim();
  const int nb = affine ? n : 0;
  const int q = nb + n * p + m * p;  // shared unknowns [b; vec B; vec D]
  const int S = static_cast<int>(outputs.size());
  const Eigen::MatrixXd& A = model->A;
  const Eigen::MatrixXd& C = model->C;
  // Per segment, the QR of its regressor [O G y] (O = C A^k, G the columns of the
  // shared unknowns) gives n rows [R11 R12 r1y] for x0 and the reduced rows [R22 r2y]
  // for the shared unknowns, whose last row (if the segment has more rows than [O G]
  // has columns) holds the norm of the part of y that no column explains. The reduced
  // rows of all segments are stacked in one matrix.
  // Without exogenous inputs [O G] depends only on the segment length T, so its QR is
  // computed once per distinct length, and its reflectors are applied to the outputs of
  // all segments of that length at once, as one block reflector (same factors as the
  // QR of [O G y]).
  auto is_shared = [&](int s) {
    return p == 0 && static_cast<Eigen::Index>(m) * outputs[s].cols() >= n + q + 1;
  };
  std::vector<Eigen::Index> offset(S + 1, 0);  // rows of the stacked reduced problem
  for (int s = 0; s < S; ++s) {
    const Eigen::Index rows = static_cast<Eigen::Index>(m) * outputs[s].cols();
    const Eigen::Index keep =
        is_shared(s) ? q + 1 : std::max<Eigen::Index>(0, std::min<Eigen::Index>(rows, n + q + 1) - n);
    offset[s + 1] = offset[s] + keep;
  }
  Eigen::MatrixXd stacked(offset[S], q + 1);
  std::vector<Eigen::MatrixXd> tops(S);  // [R11 R12 r1y] (n x (n + q + 1)), own QR only
  std::vector<const RegressorFactor*> shared_factor(S, nullptr);
  Eigen::MatrixXd r1y_shared(n, S);
  std::map<int, RegressorFactor> factors;
  Eigen::MatrixXd phi;
  InPlaceQr qr;
  for (int s = 0; s < S; ++s) {
    const Eigen::MatrixXd& y = outputs[s];
    const int T = static_cast<int>(y.cols());
    const Eigen::Index rows = static_cast<Eigen::Index>(m) * T;
    int observable_rank = 0;
    if (is_shared(s)) {
      auto [it, inserted] = factors.try_emplace(T);
      RegressorFactor& factor = it->second;
      if (inserted) {
        FillRegressor(A, C, nb, y, Eigen::MatrixXd(), /*with_outputs=*/false, &phi);
        factor.qr.compute(phi);
        factor.R = factor.qr.matrixQR().topRows(n + q).triangularView<Eigen::Upper>();
        factor.observable_rank = ObservableRank(factor.R.topLeftCorner(n, n));
      }
      factor.segments.push_back(s);
      shared_factor[s] = &factor;
      observable_rank = factor.observable_rank;
    } else {
      FillRegressor(A, C, nb, y, p > 0 ? inputs[s] : Eigen::MatrixXd(), true, &phi);
      qr.Compute(phi);
      const Eigen::Index top = std::min<Eigen::Index>(rows, n);
      observable_rank = ObservableRank(
          phi.topLeftCorner(top, n).triangularView<Eigen::Upper>().toDenseMatrix());
      if (observable_rank == n) {
        tops[s] = phi.topRows(n).triangularView<Eigen::Upper>();
        const Eigen::Index keep = offset[s + 1] - offset[s];
        stacked.middleRows(offset[s], keep) =
            phi.block(n, n, keep, q + 1).triangularView<Eigen::Upper>();
      }
    }
    if (observable_rank < n) {
      std::ostringstream message;
      const double radius = SpectralRadius(A);
      if (radius > 1.0) {
        // C A^k grows like radius^k: over a long segment the regressor's columns differ
        // by radius^T in scale, so x0 is numerically undetermined.
        message << "segment " << s << ": A is unstable (spectral radius " << radius
                << "), so its initial state is numerically undetermined over its " << T
                << " frames (rank " << observable_rank << " of " << n
                << "); use enforce_stability, shorter segments or a lower order";
      } else {
        message << "segment " << s << ": its initial state is not observable from its " << T
                << " frames (rank " << observable_rank << " of " << n
                << "); use longer segments or a lower order";
      }
      return Status::Error(message.str());
    }
  }
  for (const auto& [T, factor] : factors) {
    const Eigen::Index rows = static_cast<Eigen::Index>(m) * T;
    const int count = static_cast<int>(factor.segments.size());
    Eigen::MatrixXd v(rows, count);  // the outputs as vectors, then Q' times them
    for (int g = 0; g < count; ++g) {
      v.col(g) = Eigen::Map<const Eigen::VectorXd>(outputs[factor.segments[g]].data(), rows);
    }
    // Either application costs about 4 (n + q) m T flops per segment; the block
    // reflector runs them as two matrix products but first builds T, about
    // (n + q)^2 m T flops, which pays once there are as many segments as reflectors.
    if (count >= n + q) {
      qr.ApplyAdjointQ(factor.qr.matrixQR(), factor.qr.hCoeffs(), v);
    } else {
      v.applyOnTheLeft(factor.qr.householderQ().adjoint());
    }
    for (int g = 0; g < count; ++g) {
      const int s = factor.segments[g];
      r1y_shared.col(s) = v.col(g).head(n);
      auto block = stacked.middleRows(offset[s], q + 1);
      block.topLeftCorner(q, q) = factor.R.bottomRightCorner(q, q);
      block.col(q).head(q) = v.col(g).segment(n, q);
      block.row(q).head(q).setZero();
      block(q, q) = v.col(g).tail(rows - n - q).norm();
    }
  }
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(q);
  int gauge = 0;
  if (q > 0) {
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod;
    cod.setThreshold(rank_tolerance);
    cod.compute(stacked.leftCols(q));
    theta = cod.solve(stacked.col(q));
    gauge = q - static_cast<int>(cod.rank());
    if (!theta.allFinite()) {
      return Status::Error("output-error least squares for b, B, D is not finite");
    }
  }
  if (affine) {
    model->b = theta.head(n);
  } else {
    model->b.setZero();
  }
  for (int c = 0; c < p; ++c) {
    model->B.col(c) = theta.segment(nb + c * n, n);
    model->D.col(c) = theta.segment(nb + n * p + c * m, m);
  }
  initial_states->resize(S);
  for (int s = 0; s < S; ++s) {
    const Eigen::MatrixXd& R = shared_factor[s] != nullptr ? shared_factor[s]->R : tops[s];
    const Eigen::VectorXd r1y =
        shared_factor[s] != nullptr ? r1y_shared.col(s) : tops[s].col(n + q);
    (*initial_states)[s] = R.topLeftCorner(n, n).triangularView<Eigen::Upper>().solve(
        r1y - R.block(0, n, n, q) * theta);
  }
  // With each x0 back-substituted, segment s leaves exactly the residual of its reduced
  // rows, so 0.5 sum |y - yhat|^2 of the simulated outputs is that of the stacked rows.
  Eigen::VectorXd residual = stacked.col(q);
  if (q > 0) residual.noalias() -= stacked.leftCols(q) * theta;
  const double total = 0.5 * residual.squaredNorm();
  if (cost != nullptr) *cost = total;
  if (b_gauge_dimension != nullptr) *b_gauge_dimension = gauge;
  return Status::Ok();
}

namespace {

// Shapes and finiteness of the data; sets S, m, p, the shortest segment and the frames.
Status CheckSubspaceData(const std::vector<Eigen::MatrixXd>& outputs,
                         const std::vector<Eigen::MatrixXd>& inputs, int* S_out, int* m_out,
                         int* p_out, int* shortest_out, int* frames_out) {
  const int S = static_cast<int>(outputs.size());
  const int m = static_cast<int>(outputs[0].rows());
  if (m < 1) return Status::Error("subspace identification: segment 0 has no output rows");
  if (!inputs.empty() && static_cast<int>(inputs.size()) != S) {
    std::ostringstream message;
    message << "subspace identification: " << inputs.size() << " input records for " << S
            << " output segments";
    return Status::Error(message.str());
  }
  const int p = inputs.empty() ? 0 : static_cast<int>(inputs[0].rows());
  int shortest = static_cast<int>(outputs[0].cols());
  int frames = 0;
  for (int s = 0; s < S; ++s) {
    const Eigen::MatrixXd& y = outputs[s];
    if (y.rows() != m) {
      std::ostringstream message;
      message << "segment " << s << " has " << y.rows() << " output rows, expected " << m;
      return Status::Error(message.str());
    }
    if (p > 0 || !inputs.empty()) {
      if (inputs[s].rows() != p || inputs[s].cols() != y.cols()) {
        std::ostringstream message;
        message << "segment " << s << ": input is " << inputs[s].rows() << " x "
                << inputs[s].cols() << ", expected " << p << " x " << y.cols();
        return Status::Error(message.str());
      }
    }
    for (Eigen::Index k = 0; k < y.cols(); ++k) {
      if (!y.col(k).allFinite() || (p > 0 && !inputs[s].col(k).allFinite())) {
        std::ostringstream message;
        message << "segment " << s << " frame " << k << ": non-finite sample";
        return Status::Error(message.str());
      }
    }
    shortest = std::min(shortest, static_cast<int>(y.cols()));
    frames += static_cast<int>(y.cols());
  }
  *S_out = S;
  *m_out = m;
  *p_out = p;
  *shortest_out = shortest;
  *frames_out = frames;
  return Status::Ok();
}

// Block rows i (options.block_rows, or the rule of the header) and the checks that i
// fits every segment and the order.
Status ChooseBlockRows(const std::vector<Eigen::MatrixXd>& outputs,
                       const SubspaceOptions& options, int m, int shortest, int* i_out) {
  const int S = static_cast<int>(outputs.size());
  int i = options.block_rows;
  if (i == 0) {
    const int target = std::max(1, options.order > 0 ? options.order
                                     : options.max_order > 0 ? options.max_order : 10);
    i = std::max(2, (target + 1 + m - 1) / m + 1);
    i = std::max(2, std::min(i, shortest / 2));
  }
  for (int s = 0; s < S; ++s) {
    if (outputs[s].cols() < 2 * i) {
      std::ostringstream message;
      message << "segment " << s << " has " << outputs[s].cols()
              << " frames, fewer than 2 i = " << 2 * i << " (block rows i = " << i << ")";
      return Status::Error(message.str());
    }
  }
  if (options.order > i * m) {
    std::ostringstream message;
    message << "order " << options.order << " is above block rows times outputs (i m = "
            << i << " x " << m << " = " << i * m << ")";
    return Status::Error(message.str());
  }
  if (options.order > (i - 1) * m) {
    std::ostringstream message;
    message << "order " << options.order << " needs (i - 1) m >= order for shift "
            << "invariance, but (i - 1) m = " << (i - 1) * m << "; raise block rows";
    return Status::Error(message.str());
  }
  *i_out = i;
  return Status::Ok();
}

// Row offsets of H' = [1, U_f, U_p, Y_p, Y_f] (one row per Hankel column).
struct HankelLayout {
  int i = 0, m = 0, p = 0;
  int o = 0;  // 1 with the constant row
  int r = 0;  // rows of H
  int uf = 0, up = 0, yp = 0, yf = 0;
  HankelLayout(int i_in, int m_in, int p_in, bool affine)
      : i(i_in), m(m_in), p(p_in), o(affine ? 1 : 0) {
    r = o + 2 * i * p + 2 * i * m;
    uf = o;
    up = o + i * p;
    yp = o + 2 * i * p;
    yf = o + 2 * i * p + i * m;
  }
};

// The first `kept` columns of L (r x r) with L L' = H H', from a streaming QR of H'.
Eigen::MatrixXd HankelFactor(const std::vector<Eigen::MatrixXd>& outputs,
                             const std::vector<Eigen::MatrixXd>& inputs,
                             const HankelLayout& layout, int kept) {
  const int S = static_cast<int>(outputs.size());
  const int i = layout.i, m = layout.m, p = layout.p, o = layout.o, r = layout.r;
  const int uf = layout.uf, up = layout.up, yp = layout.yp, yf = layout.yf;
  // H' (j x r), one row per Hankel column: [1, U_f, U_p, Y_p, Y_f]. Its R factor is
  // accumulated chunk by chunk (QR of [R; next rows of H'], as in a tall-skinny QR),
  // so the j x r matrix is never formed and the cost is linear in the number of
  // frames. Only the first `kept` rows of R (the first `kept` columns of L = R') are
  // formed: a Householder QR that stops after `kept` columns leaves them exact, and the
  // later rows of R enter no later merge. Each merge refactors those rows of R (at
  // most 4/3 r^3 flops against 2 r^2 c for c new rows), so a chunk holds 16 r rows:
  // about 4 % overhead, in a work matrix of at most 17 r x r (0.5 MB for r = 60).
  // The first QR has no R yet and factors the new rows alone (a data set of at most
  // one chunk, such as one long record, is one QR). Any R with R'R = H H' serves:
  // every projection below uses only inner products of the rows of L = R'.
  const int chunk = std::max(16 * r, 256);
  Eigen::MatrixXd work(kept + chunk, r);
  InPlaceQr qr;
  int filled = 0;       // rows of H' in work below row kept
  bool have_r = false;  // rows 0 .. kept - 1 of work hold those of R of the rows so far
  auto compress = [&]() {
    const int top = have_r ? 0 : kept;  // j >= r: the first QR has at least r rows
    qr.Compute(work.middleRows(top, kept - top + filled), kept);
    if (!have_r) work.topRows(kept) = work.middleRows(kept, kept);
    work.topRows(kept).triangularView<Eigen::StrictlyLower>().setZero();
    have_r = true;
    filled = 0;
  };
  for (int s = 0; s < S; ++s) {
    const Eigen::MatrixXd& y = outputs[s];
    const int js = static_cast<int>(y.cols()) - 2 * i + 1;
    for (int c0 = 0; c0 < js;) {
      const int count = std::min(js - c0, chunk - filled);
      auto rows = work.middleRows(kept + filled, count);
      // Column by column of H' (contiguous in memory): row k m + a of the future
      // block of column c is y(a, c + i + k), of the past block y(a, c + k).
      if (o) rows.col(0).setOnes();
      for (int k = 0; k < i; ++k) {
        for (int a = 0; a < p; ++a) {
          rows.col(uf + k * p + a) = inputs[s].row(a).segment(c0 + i + k, count).transpose();
          rows.col(up + k * p + a) = inputs[s].row(a).segment(c0 + k, count).transpose();
        }
        for (int a = 0; a < m; ++a) {
          rows.col(yp + k * m + a) = y.row(a).segment(c0 + k, count).transpose();
          rows.col(yf + k * m + a) = y.row(a).segment(c0 + i + k, count).transpose();
        }
      }
      filled += count;
      c0 += count;
      if (filled == chunk) compress();
    }
  }
  if (filled > 0) compress();
  Eigen::MatrixXd L = work.topRows(kept).transpose();
  if (o) L.col(0).setZero();  // orthogonal to the constant row: centred data
  return L;
}

// K and R of the model from the state sequences of the L-space (Riccati), or, without
// a Kalman gain, R from the output-error residuals.
Status EstimateNoiseModel(const std::vector<Eigen::MatrixXd>& outputs,
                          const std::vector<Eigen::MatrixXd>& inputs,
                          const SubspaceOptions& options, const HankelLayout& layout,
                          const Eigen::MatrixXd& L, const Eigen::MatrixXd& Gamma,
                          const Eigen::MatrixXd& Oi, int j, int frames,
                          AffineStateSpace* model_out, SubspaceResult* result) {
  const int S = static_cast<int>(outputs.size());
  const int i = layout.i, m = layout.m, p = layout.p;
  const double tol = options.rank_tolerance;
  AffineStateSpace& model = *model_out;
  SubspaceSummary& summary = result->summary;
  if (options.estimate_kalman_gain) {
    // States in the L-space, residuals, covariances. W_p+ = [U_p; u_i; Y_p; y_i] and
    // U_f- are gathered; the other blocks are contiguous rows of L.
    std::vector<int> wp_plus, uf_minus;
    AppendRange(layout.up, i * p, &wp_plus);
    AppendRange(layout.uf, p, &wp_plus);
    AppendRange(layout.yp, i * m, &wp_plus);
    AppendRange(layout.yf, m, &wp_plus);
    AppendRange(layout.uf + p, (i - 1) * p, &uf_minus);
    const auto Ui = L.middleRows(layout.uf, p);
    const auto Yi = L.middleRows(layout.yf, m);
    const Eigen::MatrixXd Xi = SolveLeastSquares(Gamma, Oi);
    const Eigen::MatrixXd Oi1 =
        ObliqueProjection(L.middleRows(layout.yf + m, (i - 1) * m), Rows(L, wp_plus),
                          Rows(L, uf_minus), layout.yf + m, tol);
    const Eigen::MatrixXd Xi1 = SolveLeastSquares(Gamma.topRows((i - 1) * m), Oi1);
    Eigen::MatrixXd w = Xi1;
    w.noalias() -= model.A * Xi;
    Eigen::MatrixXd v = Yi;
    v.noalias() -= model.C * Xi;
    if (p > 0) {
      w.noalias() -= model.B * Ui;
      v.noalias() -= model.D * Ui;
    }
    const double scale = 1.0 / j;
    const Eigen::MatrixXd Q = scale * w * w.transpose();
    const Eigen::MatrixXd Sc = scale * w * v.transpose();
    const Eigen::MatrixXd Rv = scale * v * v.transpose();
    const double output_scale = scale * Yi.squaredNorm() / m;
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> rv_eigen(0.5 * (Rv + Rv.transpose()),
                                                            Eigen::EigenvaluesOnly);
    if (!(rv_eigen.eigenvalues().minCoeff() > 1e-10 * output_scale)) {
      std::ostringstream message;
      message << "the residual output covariance is singular (smallest eigenvalue "
              << rv_eigen.eigenvalues().minCoeff() << ", output variance " << output_scale
              << "): noise-free or collinear outputs; set estimate_kalman_gain = false";
      return Status::Error(message.str());
    }
    RiccatiSolution riccati;
    const Status status = SolveKalmanRiccati(model.A, model.C, Q, Rv, Sc, &riccati);
    if (!status.ok()) return status.WithContext("subspace identification");
    model.K = riccati.K;
    model.R = riccati.Re;
    summary.kalman_gain_estimated = true;
  } else {
    model.K.setZero();
    Eigen::MatrixXd covariance = Eigen::MatrixXd::Zero(m, m);
    for (int s = 0; s < S; ++s) {
      const Eigen::MatrixXd e =
          outputs[s] - Simulate(model, result->initial_states[s],
                                static_cast<int>(outputs[s].cols()),
                                p > 0 ? inputs[s] : Eigen::MatrixXd());
      covariance += e * e.transpose();
    }
    model.R = covariance / frames;
    model.R = 0.5 * (model.R + model.R.transpose()).eval();
  }
  return Status::Ok();
}

}  // namespace

Status IdentifySubspace(const std::vector<Eigen::MatrixXd>& outputs,
                        const std::vector<Eigen::MatrixXd>& inputs,
                        const SubspaceOptions& options, SubspaceResult* result) {
  CHECK(result != nullptr);
  const auto start_time = std::chrono::steady_clock::now();
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("subspace options: " + error);
  if (outputs.empty()) return Status::Error("subspace identification: no segments");
  int S = 0, m = 0, p = 0, shortest = 0, frames = 0;
  SLDS_RETURN_IF_ERROR(CheckSubspaceData(outputs, inputs, &S, &m, &p, &shortest, &frames));
  int i = 0;
  SLDS_RETURN_IF_ERROR(ChooseBlockRows(outputs, options, m, shortest, &i));
  const HankelLayout layout(i, m, p, options.affine);
  const int r = layout.r;
  const int up = layout.up, uf = layout.uf, yf = layout.yf;
  int j = 0;
  for (int s = 0; s < S; ++s) j += static_cast<int>(outputs[s].cols()) - 2 * i + 1;
  if (j < r) {
    std::ostringstream message;
    message << "too little data: the Hankel matrices have " << j << " columns for " << r
            << " rows (block rows " << i << "); add segments or reduce block rows";
    return Status::Error(message.str());
  }
  // The columns of L that the projections use: the first yf + m, where the rows of
  // W_p+ and U_f- (which include those of W_p and U_f) end; the CVA weighting also
  // needs the future outputs' own columns.
  const int kept = options.weighting == SubspaceWeighting::kCva ? r : yf + m;
  const Eigen::MatrixXd L = HankelFactor(outputs, inputs, layout, kept);
  const double tol = options.rank_tolerance;

  // The row blocks of H are contiguous rows of L: W_p = [U_p; Y_p] is rows up .. yf - 1.
  const auto LUf = L.middleRows(uf, i * p);
  const auto LYf = L.middleRows(yf, i * m);
  const Eigen::MatrixXd Oi = ObliqueProjection(LYf, L.middleRows(up, yf - up), LUf, yf, tol);

  // Weighted SVD.
  Eigen::MatrixXd weighted;
  Eigen::MatrixXd W1_inverse;  // empty = identity
  if (options.weighting == SubspaceWeighting::kN4sid) {
    weighted = Oi;
  } else {
    weighted = ProjectOutRows(Oi, LUf);
    if (options.weighting == SubspaceWeighting::kCva) {
      const Eigen::MatrixXd Yfp = ProjectOutRows(LYf, LUf);
      Eigen::HouseholderQR<Eigen::MatrixXd> yqr(Yfp.transpose());
      const Eigen::MatrixXd Ry = yqr.matrixQR()
                                     .topRows(i * m)
                                     .triangularView<Eigen::Upper>()
                                     .toDenseMatrix();
      const double largest = Ry.diagonal().cwiseAbs().maxCoeff();
      if (!(Ry.diagonal().cwiseAbs().minCoeff() > 1e-8 * largest)) {
        return Status::Error("CVA weighting: the future outputs are rank deficient "
                             "(noise-free data?); use the N4SID or MOESP weighting");
      }
      // (Yfp Yfp')^(-1/2) up to an orthogonal factor: Ry^(-T).
      weighted = Ry.transpose().triangularView<Eigen::Lower>().solve(weighted);
      W1_inverse = Ry.transpose();
    }
  }
  // Every weighting leaves the columns from yf on zero (Oi lies in the rows of W_p), so
  // the SVD is taken of the first yf columns.
  Eigen::BDCSVD<Eigen::MatrixXd> svd(weighted.leftCols(yf), Eigen::ComputeThinU);
  const Eigen::VectorXd sv = svd.singularValues();
  SubspaceSummary& summary = result->summary;
  summary = SubspaceSummary();
  summary.singular_values.assign(sv.data(), sv.data() + sv.size());
  summary.block_rows = i;
  summary.segments = S;
  summary.frames = frames;
  summary.hankel_columns = j;
  if (!(sv.size() > 0 && sv(0) > 0.0)) {
    return Status::Error("subspace identification: the projection is zero (constant "
                         "data?)");
  }
  int n = options.order;
  if (n == 0) {
    int max_order = (i - 1) * m;
    if (options.max_order > 0) max_order = std::min(max_order, options.max_order);
    n = OrderFromSingularValues(summary.singular_values, max_order, tol);
    if (n < 1) return Status::Error("subspace identification: no order found");
  }
  if (!(sv(n - 1) > tol * sv(0))) {
    std::ostringstream message;
    message << "data are rank deficient: singular value " << n << " is " << sv(n - 1)
            << " (largest " << sv(0) << "), so order " << n
            << " is not supported; lower the order or add data";
    return Status::Error(message.str());
  }
  summary.order = n;
  Eigen::MatrixXd Gamma =
      svd.matrixU().leftCols(n) * sv.head(n).cwiseSqrt().asDiagonal();
  if (W1_inverse.size() > 0) Gamma = W1_inverse * Gamma;

  AffineStateSpace model(n, m, p);
  model.C = Gamma.topRows(m);
  const Eigen::MatrixXd Gamma_up = Gamma.topRows((i - 1) * m);
  const Eigen::MatrixXd Gamma_down = Gamma.bottomRows((i - 1) * m);
  model.A = SolveLeastSquares(Gamma_up, Gamma_down);
  if (options.enforce_stability && SpectralRadius(model.A) >= 1.0) {
    Eigen::MatrixXd shifted = Eigen::MatrixXd::Zero(i * m, n);
    shifted.topRows((i - 1) * m) = Gamma_down;
    model.A = SolveLeastSquares(Gamma, shifted);
    summary.stability_enforced = true;
  }
  if (!model.A.allFinite() || !model.C.allFinite()) {
    return Status::Error("subspace identification: A or C is not finite (ill-conditioned "
                         "data)");
  }

  double cost = 0.0;
  int gauge = 0;
  SLDS_RETURN_IF_ERROR(EstimateOutputErrorTerms(outputs, inputs, options.affine, tol,
                                                &model, &result->initial_states, &cost,
                                                &gauge));
  summary.simulation_cost = cost;
  summary.b_gauge_dimension = gauge;

  SLDS_RETURN_IF_ERROR(EstimateNoiseModel(outputs, inputs, options, layout, L, Gamma, Oi, j,
                                          frames, &model, result));
  summary.spectral_radius = model.SpectralRadius();
  summary.predictor_spectral_radius = model.PredictorSpectralRadius();
  result->model = std::move(model);
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return Status::Ok();
}

}  // namespace slds
