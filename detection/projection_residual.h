// Projection residual of the paper's switch detector (section 3.1). Of its equations,
// (4) (the block Hankel matrices) and (8) (the projection E_hat) are computed here;
// (5)-(7) and (9) are the derivation of why E_hat peaks at a switch, not code.
//
// For outputs y_0 .. y_{T-1} in R^m and i block rows, with j = T - 2i + 1 columns:
//
//   Y_p = [ y_0     y_1   ...  y_{j-1}    ]     Y_f = [ y_i      ...  y_{i+j-1}  ]
//         [ ...                           ]           [ ...                      ]
//         [ y_{i-1} y_i   ...  y_{i+j-2}  ]           [ y_{2i-1} ...  y_{2i+j-2} ]
//
//   W_p = [ Y_p ; 1 1 ... 1 ]        ((i m + 1) x j)
//   E_hat = Y_f - M_hat W_p,  M_hat = argmin_M |Y_f - M W_p|_F   (i m x j)
//
// Between switches future outputs are an affine function of past ones (Y_f = M W_p),
// so E_hat vanishes; a state jump at sample tau leaves an impulse in the column norms
// |E_hat(:, t)| peaking at column t = tau - i. The signal returned here is aligned to
// samples: signal[s] = |E_hat(:, s - i)|, so a peak at sample s means a switch at s
// (columns that do not exist, s < i or s > T - i, hold 0).
//
// Computation (no pseudo-inverse, no normal equations): the j x (2 i m + 1) matrix
// H = [W_p' Y_f'] is reduced to its R factor by a streaming Householder QR over
// blocks of rows (TSQR), so the Hankel matrices are never stored and memory is
// O(i m chunk_columns). Each block of chunk_columns rows is gathered from the data (its
// columns are shifted copies of the m channels: the Hankel structure) and folded into
// the running R by reflectors that are 1 on R's diagonal and dense only on the block
// (R is triangular, so the stacked R is never re-factored), applied four at a time in
// compact WY form: 2 b n^2 flops for b rows and n = 2 i m + 1 columns. Segments of 16
// blocks are reduced separately and their R factors folded together in order (which
// lets a refit reuse unchanged segments, see ProjectionResidualCache). With R =
// [R11 R12; 0 R22], M_hat' solves R11 X = R12 (a complete orthogonal decomposition of
// the small R11 gives the least-squares solution when W_p is rank deficient, e.g. for
// constant or duplicated channels: the projection then uses W_p's numerical row
// space). A second pass forms e_t = y_f(t) - M_hat w_p(t) column by column, reading
// w_p(t) and y_f(t) in place (2 (i m)^2 flops a column). Cost O(T (i m)^2), linear in
// T: for m = 4, i = 3 about 1250 + 290 flops a frame. Both passes' kernels are built
// for AVX2 and for the x86-64 baseline (SSE2) and chosen at run time by the machine's
// AVX2 support; the two give the same bits (no fused multiply-add).
//
// Optional rank constraint (the paper uses r = 2m on motion capture): M_hat W_p is
// replaced by its best rank-r approximation in the Frobenius norm. Since M_hat W_p =
// R12' Q1', that is the truncated SVD of the small matrix R12' (i m x (i m + 1)); the
// truncation acts on the prediction, so it does not depend on how the constant row or
// the channels are scaled, unlike a truncated SVD of M_hat itself.
//
// Choice of i: i must be at least the observability index of the (combined, switching)
// system, i.e. i m >= the order of the data between switches; below it E_hat is nonzero
// in every column and the detector fails. A large i widens the impulse (it spans 2i - 1
// columns) so neighbouring switches merge and noise is averaged into the peak.
// SuggestBlockRows picks i from the singular values of a deep data Hankel matrix.
//
//   slds::ProjectionResidualOptions options;
//   options.block_rows = 3;
//   slds::ProjectionResidual residual;
//   slds::Status status = slds::ComputeProjectionResidual(y, options, &residual);
//   // residual.signal(s) large  <=>  a switch near sample s.
#ifndef SLDS_DETECTION_PROJECTION_RESIDUAL_H_
#define SLDS_DETECTION_PROJECTION_RESIDUAL_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"

namespace slds {

// Y_p (i m x j), Y_f (i m x j) and W_p = [Y_p; 1] (i m + 1 x j) with j = T - 2i + 1.
// Explicit matrices, for tests and small problems; ComputeProjectionResidual never
// forms them. Fails unless i >= 1 and T >= 2i.
Status BuildBlockHankel(const Eigen::Ref<const Eigen::MatrixXd>& y, int block_rows,
                        Eigen::MatrixXd* Y_p, Eigen::MatrixXd* Y_f, Eigen::MatrixXd* W_p);

struct ProjectionResidualOptions {
  // i, the number of block rows of Y_p and Y_f. The paper uses 3.
  int block_rows = 3;
  // r: if > 0, M_hat W_p is replaced by its best rank-r approximation (paper: 2m).
  // 0 keeps the full least-squares projection. Must be <= i m + 1.
  int rank = 0;
  // Relative tolerance on the pivots of R11 below which W_p is treated as rank
  // deficient (its numerical rank is reported in the summary).
  double rank_tolerance = 1e-10;
  // Rows of H per streaming QR block (a cache-size choice: the block, n x chunk
  // doubles, should stay in the level-1/2 cache; any value >= 1 gives the same result
  // up to rounding).
  int chunk_columns = 256;
  // Minimum number of Hankel columns j beyond the i m + 1 unknowns per row of M_hat:
  // T must be at least 2i - 1 + (i m + 1) + min_extra_columns, otherwise the
  // projection interpolates every column and E_hat is meaningless.
  int min_extra_columns = 4;
  // Columns left out of the least-squares fit of M_hat (empty: none). E_hat is still
  // formed for every column. Leaving out the columns around detected switches makes
  // M_hat the between-switch predictor, so E_hat is (for exact data) zero away from
  // switches and its impulses are not smeared by the fit (a robust refit).
  std::vector<bool> excluded_columns;
  // A fit through a ProjectionResidualCache that holds an earlier fit of the same
  // samples takes its R factor from that fit, updated by the rows whose exclusion
  // changed (ProjectionResidualCache explains how), when the rows taken out hold at
  // most this share of every direction of W_p; a larger share, a rank-deficient W_p,
  // or 0 here re-factors the kept rows (bit-identical to no cache). The result agrees
  // with re-factoring to rounding (at most 1 / (1 - max_downdate_share) times more of
  // it); in [0, 1). On the benchmark data (m = 4, i = 3) the robust detector's first
  // refit removes 0.991 of one direction (its impulse columns hold most of the windows
  // that straddle a switch), its later ones 0.03-0.11.
  double max_downdate_share = 0.999;

  bool IsValid(std::string* error) const;
};

struct ProjectionResidual {
  int block_rows = 0;                // i
  int first_sample = 0;              // = i: column t of E_hat maps to sample t + i
  Eigen::VectorXd column_norms;      // |E_hat(:, t)|, t = 0 .. j-1
  Eigen::VectorXd signal;            // length T, signal[t + i] = column_norms[t]
  Eigen::MatrixXd M_hat;             // i m x (i m + 1), rank-constrained if asked
  int wp_rows = 0;                   // i m + 1
  int wp_rank = 0;                   // numerical rank of W_p
  std::vector<double> rank_singular_values;  // of R12' (the projection), descending

  std::string BriefReport() const;
};

// The R factors of the segments of H's rows from a fit, for refits of the same
// samples with other excluded_columns (the robust detector's iterations). Pass 1
// factors H in segments of 16 blocks (chunk_columns rows each) and folds the segments'
// R factors together; given a cache filled by an earlier call on the same samples
// (the same, unchanged data: only its address and size are checked) with the same
// block_rows and chunk_columns, it re-factors only the segments whose excluded columns
// changed (and does not check the samples for non-finite values again); samples that
// are not contiguous columns (they are copied) do not use it. That much is the same,
// bit for bit, as without the cache. Memory: one
// n x n matrix per segment, n = 2 i m + 1 (1.2 MB for T = 1e6, m = 4, i = 3).
//
// Updating (options.max_downdate_share > 0): the cache also keeps the top rows
// [R11 R12] of the last fit's R factor and its excluded columns. A refit then folds in
// the rows it keeps that the last fit excluded (an update) and takes out the rows it
// excludes that the last fit kept (a downdate), instead of re-factoring: with S =
// [S11 S12; 0 S22] the R factor of the rows taken out, P = S11 R11^-1 (them in the
// coordinates that whiten W_p) and I - P'P = L L', R11_kept = L' R11 and
// R12_kept = L^-1 (R12 - P' S12) have the kept rows' Gram matrices. The eigenvalues of
// P'P are the removed rows' share of each direction of W_p: the downdate is used only
// while the largest is at most max_downdate_share (the rounding it adds is then at most
// 1 / (1 - share) times QR's) and R11 is of full numerical rank; otherwise the kept
// rows are re-factored. An updated refit is not bit-identical to re-factoring: it
// agrees to rounding.
struct ProjectionResidualCache {
  // What the segments were factored for (internal to ComputeProjectionResidual).
  const double* data = nullptr;
  int channels = 0, frames = 0, depth = 0, block = 0;
  std::vector<bool> excluded_columns;
  std::vector<Eigen::MatrixXd> segment_R;
  Eigen::MatrixXd top;            // [R11 R12] of the last fit (empty until one)
  std::vector<bool> top_excluded; // its excluded columns (all false: none)
  int downdates = 0;              // fits updated from the last one (diagnostics, tests)
  double last_share = 0.0;        // largest share of the last update tried
};

// y is m x T (one column per frame). Fails with a message for: i < 1, rank out of
// range, too few frames for i (see min_extra_columns), non-finite samples (naming the
// channel row and frame). A rank-deficient W_p is not an error (see above). `cache`
// may be null (see ProjectionResidualCache).
Status ComputeProjectionResidual(const Eigen::Ref<const Eigen::MatrixXd>& y,
                                 const ProjectionResidualOptions& options,
                                 ProjectionResidual* residual,
                                 ProjectionResidualCache* cache = nullptr);

// Minimum frames ComputeProjectionResidual accepts for m channels and i block rows.
int MinimumFramesForBlockRows(int num_channels, int block_rows, int min_extra_columns = 4);

struct BlockRowsSuggestion {
  int block_rows = 0;                  // suggested i
  int order_estimate = 0;              // n_hat
  std::vector<double> singular_values; // of the depth-d Hankel matrix, descending
  std::string BriefReport() const;
};

// Suggests i from the singular values of the block Hankel matrix with max_block_rows
// block rows (mean removed, a ones row appended for the affine term): n_hat (which
// counts the constant state) is the number of singular values above
// relative_tolerance * s_1, or, if none falls below (noisy data), the position of the
// largest gap log(s_k / s_{k+1}); then i = max(1, ceil(n_hat / m)), the observability
// bound i m >= n_hat, capped at max_block_rows. Data with many switches have a larger
// Hankel rank than one mode, so this is an upper-side estimate.
Status SuggestBlockRows(const Eigen::Ref<const Eigen::MatrixXd>& y, int max_block_rows,
                        double relative_tolerance, BlockRowsSuggestion* suggestion);

}  // namespace slds

#endif  // SLDS_DETECTION_PROJECTION_RESIDUAL_H_
