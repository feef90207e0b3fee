#include "slds/detection/projection_residual.h"

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <glog/logging.h>

#include "slds/base/option_checks.h"

namespace slds {
namespace {

// The two passes' kernels work on four doubles at a time (GCC/Clang vector
// extensions), as Wide (one 256-bit AVX register) on machines with AVX2 and as Narrow
// (two SSE2 registers, the x86-64 baseline) elsewhere, picked at run time. Both do the
// same lane-wise additions and multiplications in the same order (no fused
// multiply-add), so they give the same bits.
typedef double Double2 __attribute__((vector_size(16)));
typedef double Wide __attribute__((vector_size(32)));
struct Narrow {
  Double2 lo, hi;
};
constexpr int kLanes = 4;
#define SLDS_INLINE inline __attribute__((always_inline))

SLDS_INLINE Narrow operator+(Narrow a, Narrow b) { return {a.lo + b.lo, a.hi + b.hi}; }
SLDS_INLINE Narrow operator-(Narrow a, Narrow b) { return {a.lo - b.lo, a.hi - b.hi}; }
SLDS_INLINE Narrow operator*(Narrow a, Narrow b) { return {a.lo * b.lo, a.hi * b.hi}; }
SLDS_INLINE Narrow operator*(double a, Narrow b) { return {a * b.lo, a * b.hi}; }
SLDS_INLINE Narrow& operator+=(Narrow& a, Narrow b) { return a = a + b; }
SLDS_INLINE Narrow& operator-=(Narrow& a, Narrow b) { return a = a - b; }
SLDS_INLINE Narrow& operator*=(Narrow& a, double b) { return a = b * a; }
SLDS_INLINE double LaneSum(Narrow v) { return (v.lo[0] + v.lo[1]) + (v.hi[0] + v.hi[1]); }
SLDS_INLINE double LaneSum(Wide v) { return (v[0] + v[1]) + (v[2] + v[3]); }

// Zeroed storage for `count` groups of four doubles on a 32-byte boundary, viewed as
// Wide or Narrow.
class LanesBuffer {
 public:
  explicit LanesBuffer(size_t count) : storage_(count * kLanes + kLanes - 1, 0.0) {
    const uintptr_t address = reinterpret_cast<uintptr_t>(storage_.data());
    const uintptr_t aligned = (address + 8 * kLanes - 1) & ~(uintptr_t{8 * kLanes} - 1);
    data_ = reinterpret_cast<double*>(aligned);
  }
  double* doubles() { return data_; }

 private:
  std::vector<double> storage_;
  double* data_;
};

// a . b over `quads` Lanes, with four partial sums so the additions do not wait on
// each other.
template <class Lanes>
SLDS_INLINE double Dot(const Lanes* a, const Lanes* b, int quads) {
  Lanes s0 = {}, s1 = s0, s2 = s0, s3 = s0;
  int r = 0;
  for (; r + 3 < quads; r += 4) {
    s0 += a[r] * b[r];
    s1 += a[r + 1] * b[r + 1];
    s2 += a[r + 2] * b[r + 2];
    s3 += a[r + 3] * b[r + 3];
  }
  for (; r < quads; ++r) s0 += a[r] * b[r];
  return LaneSum((s0 + s1) + (s2 + s3));
}

// Reflectors per panel of the block Householder update below.
constexpr int kPanel = 4;

// Applies the kb = KB reflectors of the panel starting at column k0 (vectors v_a in B's
// columns k0 + a, factors tau_a, gram[a][c] = v_a . v_c) to the NC columns j, j + 1, ..
// of [R; B]. Reflector a changes only R's row k0 + a and B, so with w_a = R(k0 + a, j) +
// v_a . B_j (one sweep over B_j for all KB dots) applying them in order is
// z_a = tau_a (w_a - sum_{c < a} gram[a][c] z_c), R(k0 + a, j) -= z_a, and
// B_j -= sum_a z_a v_a (a second sweep): the compact WY form of the panel.
template <class Lanes, int KB, int NC>
SLDS_INLINE void ApplyPanel(int n, int quads, int k0, const double* tau,
                            const double (*gram)[kPanel], double* R, Lanes* B, int j) {
  const Lanes* v = B + k0 * quads;
  Lanes* c = B + j * quads;
  Lanes acc[NC][KB];
  for (int s = 0; s < NC; ++s) {
    for (int a = 0; a < KB; ++a) acc[s][a] = Lanes{};
  }
  for (int r = 0; r < quads; ++r) {
    for (int s = 0; s < NC; ++s) {
      const Lanes column = c[s * quads + r];
      for (int a = 0; a < KB; ++a) acc[s][a] += v[a * quads + r] * column;
    }
  }
  double z[NC][KB];
  for (int s = 0; s < NC; ++s) {
    double* R_j = R + static_cast<Eigen::Index>(j + s) * n + k0;
    for (int a = 0; a < KB; ++a) {
      double w = R_j[a] + LaneSum(acc[s][a]);
      for (int b = 0; b < a; ++b) w -= gram[a][b] * z[s][b];
      z[s][a] = tau[a] * w;
      R_j[a] -= z[s][a];
    }
  }
  for (int r = 0; r < quads; ++r) {
    for (int s = 0; s < NC; ++s) {
      Lanes column = c[s * quads + r];
      for (int a = 0; a < KB; ++a) column -= z[s][a] * v[a * quads + r];
      c[s * quads + r] = column;
    }
  }
}

template <class Lanes, int KB>
SLDS_INLINE void ApplyPanelToTrailing(int n, int quads, int k0, const double* tau,
                                      const double (*gram)[kPanel], double* R, Lanes* B) {
  int j = k0 + KB;
  for (; j + 1 < n; j += 2) ApplyPanel<Lanes, KB, 2>(n, quads, k0, tau, gram, R, B, j);
  if (j < n) ApplyPanel<Lanes, KB, 1>(n, quads, k0, tau, gram, R, B, j);
}

// Householder QR of [R; B] in place, R n x n upper triangular (column major) and B a
// dense block of 4 quads rows (column j is B[j quads .. (j + 1) quads)): on return R is
// the R factor of the stacked matrix and B is overwritten. The reflector of column k is
// 1 at R's row k and v_k on B's rows, zero elsewhere (R is triangular), so it costs
// 4 b (n - k) flops instead of re-factoring the stacked R, 2 b n^2 per block in all;
// the reflectors are applied a panel of kPanel at a time (ApplyPanel). Same conventions
// as Eigen::HouseholderQR (beta = -sign(alpha) |x|, no reflection of a zero column).
template <class Lanes>
SLDS_INLINE void BlockHouseholderUpdate(int n, int quads, double* R, Lanes* B) {
  for (int k0 = 0; k0 < n; k0 += kPanel) {
    const int kb = std::min(kPanel, n - k0);
    double tau[kPanel];
    double gram[kPanel][kPanel];
    // The panel's own columns, one reflector at a time.
    for (int a = 0; a < kb; ++a) {
      const int k = k0 + a;
      Lanes* x = B + k * quads;
      const double sigma = Dot(x, x, quads);
      double& alpha = R[static_cast<Eigen::Index>(k) * n + k];
      if (sigma <= std::numeric_limits<double>::min()) {
        tau[a] = 0.0;
        for (int r = 0; r < quads; ++r) x[r] = Lanes{};
        continue;
      }
      double beta = std::sqrt(alpha * alpha + sigma);
      if (alpha >= 0.0) beta = -beta;
      tau[a] = (beta - alpha) / beta;
      const double scale = 1.0 / (alpha - beta);
      for (int r = 0; r < quads; ++r) x[r] *= scale;
      alpha = beta;
      for (int j = k + 1; j < k0 + kb; ++j) {
        Lanes* c = B + j * quads;
        double& R_kj = R[static_cast<Eigen::Index>(j) * n + k];
        const double z = tau[a] * (R_kj + Dot(x, c, quads));
        R_kj -= z;
        for (int r = 0; r < quads; ++r) c[r] -= z * x[r];
      }
    }
    if (k0 + kb >= n) break;
    for (int a = 1; a < kb; ++a) {
      for (int b = 0; b < a; ++b) {
        gram[a][b] = Dot(B + (k0 + a) * quads, B + (k0 + b) * quads, quads);
      }
    }
    switch (kb) {
      case 4: ApplyPanelToTrailing<Lanes, 4>(n, quads, k0, tau, gram, R, B); break;
      case 3: ApplyPanelToTrailing<Lanes, 3>(n, quads, k0, tau, gram, R, B); break;
      case 2: ApplyPanelToTrailing<Lanes, 2>(n, quads, k0, tau, gram, R, B); break;
      default: ApplyPanelToTrailing<Lanes, 1>(n, quads, k0, tau, gram, R, B); break;
    }
  }
}

// Pass 2 for q <= 4 QV outputs: norms[t] = |y_f(t) - x_1 - X_w' w_p(t)| for t = 0 .. j-1,
// with w_p(t) = data[t m .. t m + q) and y_f(t) = data[t m + q .. t m + 2q) read in
// place. A holds X_w' by columns padded to 4 QV (A + k 4 QV is the coefficient column of
// w_p(t)_k) and x1 is x_1 padded; the padding is zero, so padded lanes stay zero. Two
// frames at a time, so the additions of one do not wait on the other's.
template <class Lanes, int QV>
SLDS_INLINE void ResidualNormsFixed(const double* data, int m, int q, int j, const Lanes* A,
                                    const Lanes* x1, double* norms) {
  auto future = [q](const double* f, Lanes* out) {
    if (q == kLanes * QV) {
      std::memcpy(out, f, sizeof(Lanes) * QV);
    } else {
      double padded[kLanes * QV] = {};
      std::copy(f, f + q, padded);
      std::memcpy(out, padded, sizeof(padded));
    }
  };
  int t = 0;
  for (; t + 1 < j; t += 2) {
    const double* w0 = data + static_cast<Eigen::Index>(t) * m;
    const double* w1 = w0 + m;
    Lanes p0[QV], p1[QV];
    for (int c = 0; c < QV; ++c) p0[c] = p1[c] = x1[c];
    for (int k = 0; k < q; ++k) {
      const double a0 = w0[k], a1 = w1[k];
      for (int c = 0; c < QV; ++c) {
        p0[c] += a0 * A[k * QV + c];
        p1[c] += a1 * A[k * QV + c];
      }
    }
    Lanes f0[QV], f1[QV];
    future(w0 + q, f0);
    future(w1 + q, f1);
    Lanes s0 = {}, s1 = s0;
    for (int c = 0; c < QV; ++c) {
      const Lanes e0 = f0[c] - p0[c], e1 = f1[c] - p1[c];
      s0 += e0 * e0;
      s1 += e1 * e1;
    }
    norms[t] = std::sqrt(LaneSum(s0));
    norms[t + 1] = std::sqrt(LaneSum(s1));
  }
  for (; t < j; ++t) {
    const double* w0 = data + static_cast<Eigen::Index>(t) * m;
    Lanes p0[QV];
    for (int c = 0; c < QV; ++c) p0[c] = x1[c];
    for (int k = 0; k < q; ++k) {
      for (int c = 0; c < QV; ++c) p0[c] += w0[k] * A[k * QV + c];
    }
    Lanes f0[QV];
    future(w0 + q, f0);
    Lanes s0 = {};
    for (int c = 0; c < QV; ++c) {
      const Lanes e0 = f0[c] - p0[c];
      s0 += e0 * e0;
    }
    norms[t] = std::sqrt(LaneSum(s0));
  }
}

// Largest q (= i m) of the fixed-size pass 2; beyond it the general product is used.
constexpr int kMaxFixedOutputs = 8 * kLanes;

template <class Lanes>
SLDS_INLINE void ResidualNorms(const double* data, int m, int q, int j, const Lanes* A,
                               const Lanes* x1, double* norms) {
  switch ((q + kLanes - 1) / kLanes) {
    case 1: ResidualNormsFixed<Lanes, 1>(data, m, q, j, A, x1, norms); break;
    case 2: ResidualNormsFixed<Lanes, 2>(data, m, q, j, A, x1, norms); break;
    case 3: ResidualNormsFixed<Lanes, 3>(data, m, q, j, A, x1, norms); break;
    case 4: ResidualNormsFixed<Lanes, 4>(data, m, q, j, A, x1, norms); break;
    case 5: ResidualNormsFixed<Lanes, 5>(data, m, q, j, A, x1, norms); break;
    case 6: ResidualNormsFixed<Lanes, 6>(data, m, q, j, A, x1, norms); break;
    case 7: ResidualNormsFixed<Lanes, 7>(data, m, q, j, A, x1, norms); break;
    default: ResidualNormsFixed<Lanes, 8>(data, m, q, j, A, x1, norms); break;
  }
}

// The kernels on `doubles` (groups of four, 32-byte aligned), AVX2 where the machine
// has it.
#if defined(__x86_64__) && defined(__GNUC__)
bool HasAvx2() {
  static const bool has = __builtin_cpu_supports("avx2");
  return has;
}
__attribute__((target("avx2"))) void BlockHouseholderUpdateAvx2(int n, int quads, double* R,
                                                               double* B) {
  BlockHouseholderUpdate(n, quads, R, reinterpret_cast<Wide*>(B));
}
__attribute__((target("avx2"))) void ResidualNormsAvx2(const double* data, int m, int q, int j,
                                                      const double* A, const double* x1,
                                                      double* norms) {
  ResidualNorms(data, m, q, j, reinterpret_cast<const Wide*>(A),
                reinterpret_cast<const Wide*>(x1), norms);
}
#else
bool HasAvx2() { return false; }
void BlockHouseholderUpdateAvx2(int, int, double*, double*) {}
void ResidualNormsAvx2(const double*, int, int, int, const double*, const double*, double*) {}
#endif

void FoldBlockIntoR(int n, int quads, double* R, double* B) {
  if (HasAvx2()) {
    BlockHouseholderUpdateAvx2(n, quads, R, B);
  } else {
    BlockHouseholderUpdate(n, quads, R, reinterpret_cast<Narrow*>(B));
  }
}

void ColumnNorms(const double* data, int m, int q, int j, const double* A, const double* x1,
                 double* norms) {
  if (HasAvx2()) {
    ResidualNormsAvx2(data, m, q, j, A, x1, norms);
  } else {
    ResidualNorms(data, m, q, j, reinterpret_cast<const Narrow*>(A),
                  reinterpret_cast<const Narrow*>(x1), norms);
  }
}

// Rows of H, [1, y_t', y_{t+1}', ..., y_{t+depth-1}'] for t = 0 .. T - depth, streamed
// into R factors. y is column major, so y_t .. y_{t+depth-1} are depth m contiguous
// numbers.
class HankelRowStream {
 public:
  HankelRowStream(const double* data, int m, int depth, int chunk_rows)
      : data_(data), m_(m), depth_(depth), n_(1 + depth * m),
        block_(((std::max(1, chunk_rows) + kLanes - 1) / kLanes) * kLanes),
        buffer_(static_cast<size_t>(std::max(block_, n_ + kLanes) / kLanes) * n_),
        channel_(static_cast<size_t>(block_ + depth)) {}

  int block() const { return block_; }

  // Folds the rows begin .. end - 1 not flagged in `excluded` (empty: none) into R
  // (n x n upper triangular, column major): blocks of up to block() kept rows (a short
  // block zero-padded to a multiple of 4 rows, which changes nothing) are transposed
  // into a column-major buffer and folded in by BlockHouseholderUpdate.
  void Fold(int begin, int end, const std::vector<bool>& excluded, double* R) {
    double* B = buffer_.doubles();
    int t = begin;
    while (t < end) {
      // The block's kept rows as runs of consecutive rows: (first row, length).
      int rows = 0;
      runs_.clear();
      for (; t < end && rows < block_; ++t) {
        if (!excluded.empty() && excluded[t]) continue;
        if (!runs_.empty() && runs_.back().first + runs_.back().second == t) {
          ++runs_.back().second;
        } else {
          runs_.emplace_back(t, 1);
        }
        ++rows;
      }
      if (rows == 0) break;
      GatherAndFold(rows, B, R);
    }
  }

  // Folds the rows listed in `rows` (increasing) into R, as Fold does.
  void FoldRows(const std::vector<int>& rows, double* R) {
    double* B = buffer_.doubles();
    size_t k = 0;
    while (k < rows.size()) {
      const size_t first = k;
      runs_.clear();
      for (; k < rows.size() && static_cast<int>(k - first) < block_; ++k) {
        const int t = rows[k];
        if (!runs_.empty() && runs_.back().first + runs_.back().second == t) {
          ++runs_.back().second;
        } else {
          runs_.emplace_back(t, 1);
        }
      }
      GatherAndFold(static_cast<int>(k - first), B, R);
    }
  }

  // Folds the n x n upper triangular S into R, as n more rows.
  void FoldTriangle(const Eigen::MatrixXd& S, double* R) {
    const int stride = ((n_ + kLanes - 1) / kLanes) * kLanes;
    double* B = buffer_.doubles();
    for (int k = 0; k < n_; ++k) {
      double* column = B + static_cast<Eigen::Index>(k) * stride;
      std::fill(column, column + stride, 0.0);
      std::copy(S.col(k).data(), S.col(k).data() + k + 1, column);
    }
    FoldBlockIntoR(n_, stride / kLanes, R, B);
  }

  // The `rows` rows of the runs in runs_ gathered into B (a short block zero-padded to a
  // multiple of 4 rows, which changes nothing) and folded into R.
  void GatherAndFold(int rows, double* B, double* R) {
    const int stride = ((rows + kLanes - 1) / kLanes) * kLanes;
    std::fill(B, B + rows, 1.0);
    int at = 0;
    for (const auto& [first, length] : runs_) {
      // Channel c of frames first .. first + length + depth - 2: the run's rows hold it
      // at offsets c, c + m, .., c + (depth - 1) m, each one frame further on (the
      // Hankel structure), so each of B's columns is a contiguous copy of part of it.
      for (int c = 0; c < m_; ++c) {
        const double* source = data_ + static_cast<Eigen::Index>(first) * m_ + c;
        for (int u = 0; u < length + depth_ - 1; ++u) {
          channel_[u] = source[static_cast<Eigen::Index>(u) * m_];
        }
        for (int d = 0; d < depth_; ++d) {
          std::copy(channel_.begin() + d, channel_.begin() + d + length,
                    B + static_cast<Eigen::Index>(1 + d * m_ + c) * stride + at);
        }
      }
      at += length;
    }
    for (int k = 0; k < n_; ++k) {
      std::fill(B + static_cast<Eigen::Index>(k) * stride + rows,
                B + static_cast<Eigen::Index>(k + 1) * stride, 0.0);
    }
    FoldBlockIntoR(n_, stride / kLanes, R, B);
  }

 private:
  const double* data_;
  const int m_, depth_, n_, block_;
  LanesBuffer buffer_;  // n columns of a block (or of an n x n triangle)
  std::vector<double> channel_;
  std::vector<std::pair<int, int>> runs_;
};

// Blocks per segment: segments' R factors are what ProjectionResidualCache keeps.
constexpr int kBlocksPerSegment = 16;

// R factor (n x n, upper triangular, n = 1 + depth m) of the rows of H not flagged in
// `excluded` (empty: none): each segment of kBlocksPerSegment blocks is factored on
// its own and the segments' R factors are folded together in order (a two-level TSQR
// tree). With a cache filled for the same data, size, depth and block, a segment whose
// excluded flags did not change is taken from it; the cache is then updated.
Eigen::MatrixXd HankelR(const double* data, int m, int T, int depth, int chunk_rows,
                        const std::vector<bool>& excluded, ProjectionResidualCache* cache) {
  const int n = 1 + depth * m;
  const int rows_total = T - depth + 1;
  CHECK_GE(rows_total, 1);
  HankelRowStream stream(data, m, depth, std::min(chunk_rows, rows_total));
  const int segment_rows = kBlocksPerSegment * stream.block();
  const int segments = (rows_total + segment_rows - 1) / segment_rows;
  std::vector<bool> flags = excluded;
  if (flags.empty()) flags.assign(rows_total, false);
  const bool reuse = cache != nullptr && cache->data == data && cache->channels == m &&
                     cache->frames == T && cache->depth == depth &&
                     cache->block == stream.block() &&
                     static_cast<int>(cache->segment_R.size()) == segments &&
                     static_cast<int>(cache->excluded_columns.size()) == rows_total;
  // Without a cache one segment's R at a time (memory O(n^2 + block n)).
  Eigen::MatrixXd local;
  if (cache != nullptr && !reuse) {
    cache->segment_R.assign(segments, Eigen::MatrixXd());
    cache->top.resize(0, 0);  // it belonged to other samples
  }
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(n, n);
  for (int s = 0; s < segments; ++s) {
    const int begin = s * segment_rows;
    const int end = std::min(rows_total, begin + segment_rows);
    Eigen::MatrixXd& segment_R = cache != nullptr ? cache->segment_R[s] : local;
    if (!reuse || !std::equal(flags.begin() + begin, flags.begin() + end,
                              cache->excluded_columns.begin() + begin)) {
      segment_R.setZero(n, n);
      stream.Fold(begin, end, flags, segment_R.data());
    }
    stream.FoldTriangle(segment_R, R.data());
  }
  if (cache != nullptr) {
    cache->data = data;
    cache->channels = m;
    cache->frames = T;
    cache->depth = depth;
    cache->block = stream.block();
    cache->excluded_columns = std::move(flags);
  }
  return R;
}

// The top rows [R11 R12] (p x n) of the R factor of the rows of H not flagged in
// `excluded`, from those of the cache's last fit (cache.top, for cache.top_excluded)
// when that is well conditioned (else false): the rows the new mask keeps and the last
// one excluded are folded in (an update, backward stable), then the rows the new mask
// excludes and the last one kept are taken out. With S the R factor of those rows
// alone and P = S11 R11^-1 (them in the coordinates that whiten W_p over the rows
// before the downdate), the remaining rows' Gram matrix is R11' (I - P'P) R11 for W_p
// and R11' (R12 - P' S12) against Y_f, so with I - P'P = L L' (Cholesky):
//   R11_kept = L' R11,   R12_kept = L^-1 (R12 - P' S12).
// The eigenvalues of P'P are the removed rows' share of each direction of W_p; the
// downdate is used only while the largest is at most max_share, so that rounding is
// amplified by at most 1 / (1 - max_share) (1000 at the default 0.999), and R11 must
// have full numerical rank.
// Only the top p rows of R enter (the Householder steps of W_p's columns never touch
// R's lower rows), so cache.top keeps p rows.
bool UpdateTop(const double* data, int m, int T, int depth, int chunk_rows,
               const std::vector<bool>& excluded, double rank_tolerance, double max_share,
               ProjectionResidualCache* cache, Eigen::MatrixXd* top) {
  const int n = 1 + depth * m;
  const int p = 1 + (depth / 2) * m;
  const int q = n - p;
  const int rows_total = T - depth + 1;
  if (cache->data != data || cache->channels != m || cache->frames != T ||
      cache->depth != depth || cache->top.rows() != p || cache->top.cols() != n ||
      static_cast<int>(cache->top_excluded.size()) != rows_total) {
    return false;
  }
  std::vector<int> added, removed;
  for (int t = 0; t < rows_total; ++t) {
    const bool before = cache->top_excluded[t], now = excluded[t];
    if (before && !now) added.push_back(t);
    if (!before && now) removed.push_back(t);
  }
  HankelRowStream stream(data, m, depth, std::min(chunk_rows, rows_total));
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(n, n);
  R.topRows(p) = cache->top;
  stream.FoldRows(added, R.data());
  const Eigen::MatrixXd R11 = R.topLeftCorner(p, p);
  const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(R11).singularValues();
  if (!(sv(p - 1) > rank_tolerance * sv(0))) return false;
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(n, n);
  stream.FoldRows(removed, S.data());
  // P = S11 R11^-1, from P R11 = S11.
  const Eigen::MatrixXd P =
      R11.triangularView<Eigen::Upper>().solve<Eigen::OnTheRight>(S.topLeftCorner(p, p));
  const double largest = Eigen::JacobiSVD<Eigen::MatrixXd>(P).singularValues()(0);
  cache->last_share = largest * largest;
  if (!(largest * largest <= max_share)) return false;
  Eigen::LLT<Eigen::MatrixXd> llt(Eigen::MatrixXd::Identity(p, p) - P.transpose() * P);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::MatrixXd L = llt.matrixL();
  top->resize(p, n);
  top->leftCols(p) = L.transpose().triangularView<Eigen::Upper>() * R11;
  top->rightCols(q) = L.triangularView<Eigen::Lower>().solve(
      R.topRightCorner(p, q) - P.transpose() * S.topRightCorner(p, q));
  return true;
}

Status CheckFinite(const Eigen::Ref<const Eigen::MatrixXd>& y) {
  if (y.allFinite()) return Status::Ok();  // vectorized; the loop below names the sample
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
    return InvalidOption(error, "block_rows (i) must be >= 1, got " + std::to_string(block_rows));
  }
  if (rank < 0) {
    return InvalidOption(error,
                         "rank must be >= 0 (0 = no rank constraint), got " + std::to_string(rank));
  }
  if (!(rank_tolerance > 0.0 && rank_tolerance < 1.0)) {
    return InvalidOption(error, "rank_tolerance must be in (0, 1)");
  }
  if (chunk_columns < 1) return InvalidOption(error, "chunk_columns must be >= 1");
  if (min_extra_columns < 0) return InvalidOption(error, "min_extra_columns must be >= 0");
  if (!(max_downdate_share >= 0.0 && max_downdate_share < 1.0)) {
    return InvalidOption(error, "max_downdate_share must be in [0, 1)");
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
                                 ProjectionResidual* residual, ProjectionResidualCache* cache) {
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
  // A cache filled for these very samples means they were checked by that call.
  const bool checked = cache != nullptr && cache->data == y_in.data() &&
                       cache->channels == m && cache->frames == T && y_in.outerStride() == m;
  if (!checked) SLDS_RETURN_IF_ERROR(CheckFinite(y_in).WithContext("projection residual"));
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
  // A copy's address says nothing about its samples: no cache for it.
  ProjectionResidualCache* usable = copy.size() == 0 ? cache : nullptr;
  Eigen::MatrixXd top;  // [R11 R12], p x (p + q)
  if (usable != nullptr) {
    std::vector<bool> mask = options.excluded_columns;
    if (mask.empty()) mask.assign(j, false);
    if (options.max_downdate_share > 0.0 &&
        UpdateTop(data, m, T, 2 * i, options.chunk_columns, mask, options.rank_tolerance,
                  options.max_downdate_share, usable, &top)) {
      ++usable->downdates;
    } else {
      top = HankelR(data, m, T, 2 * i, options.chunk_columns, options.excluded_columns, usable)
                .topRows(p);
    }
    usable->top = top;
    usable->top_excluded = std::move(mask);
  } else {
    top = HankelR(data, m, T, 2 * i, options.chunk_columns, options.excluded_columns, nullptr)
              .topRows(p);
  }
  const Eigen::MatrixXd R11 = top.leftCols(p);
  const Eigen::MatrixXd R12 = top.rightCols(q);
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

  // Pass 2: e_t = y_f(t) - X' [1; w_p(t)]. The rows w_p(t)' and y_f(t)' are overlapping
  // windows of the column-major data (row t starts at t m), read in place.
  residual->column_norms.resize(j);
  const Eigen::MatrixXd X_w = X.bottomRows(q);  // q x q
  const Eigen::RowVectorXd x_1 = X.row(0);     // the constant row's coefficients
  if (q <= kMaxFixedOutputs) {
    const int lanes = (q + kLanes - 1) / kLanes;
    LanesBuffer A(static_cast<size_t>(q) * lanes), x1(lanes);
    Eigen::Map<Eigen::MatrixXd>(A.doubles(), lanes * kLanes, q).topRows(q) = X_w.transpose();
    Eigen::Map<Eigen::VectorXd>(x1.doubles(), q) = x_1.transpose();
    ColumnNorms(data, m, q, j, A.doubles(), x1.doubles(), residual->column_norms.data());
  } else {
    // Many outputs: a block of columns at a time through Eigen's matrix product.
    const int chunk = std::max(1, std::min(options.chunk_columns * 4, j));
    using Windows = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic,
                                                   Eigen::RowMajor>,
                               0, Eigen::OuterStride<>>;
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
  }
  residual->block_rows = i;
  residual->first_sample = i;
  residual->signal.resize(T);
  residual->signal.head(i).setZero();
  residual->signal.segment(i, j) = residual->column_norms;
  residual->signal.tail(T - i - j).setZero();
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
  const Eigen::MatrixXd R = HankelR(centered.data(), m, T, d, 256, {}, nullptr);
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
