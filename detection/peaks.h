// Peak picking on a 1-D detection signal (the residual column norms).
//
// The paper (section 4): "switches are detected as the maxima on a window of 11 frames
// that are larger than a predefined threshold". FindWindowPeaks does exactly that:
// sample s is a peak when
//
//   signal[s] >= signal[s'] for every s' in [s - w/2, s + w/2]   (w = window, odd)
//   signal[s] >  threshold
//
// with ties on a plateau resolved to its first sample. RobustThreshold derives a
// threshold from the signal itself: median + k * MAD (MAD = median absolute deviation,
// of the nonzero samples by default, so the zero padding outside E_hat's columns does
// not bias it), never below relative_floor * max so that rounding noise on exact data
// is not taken for peaks.
//
//   slds::PeakOptions options;           // window 11
//   options.threshold = slds::RobustThreshold(signal, 3.0, 1e-6);
//   std::vector<int> peaks;
//   slds::Status status = slds::FindWindowPeaks(signal, options, &peaks);
#ifndef SLDS_DETECTION_PEAKS_H_
#define SLDS_DETECTION_PEAKS_H_

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "slds/base/numerics.h"  // Median, which the thresholds here are built on
#include "slds/base/status.h"

namespace slds {

struct PeakOptions {
  int window = 11;         // odd, >= 1 (the paper's 11 frames)
  double threshold = 0.0;  // a peak must exceed it
  bool IsValid(std::string* error) const;
};

// Samples of the window-local maxima above the threshold, increasing. Options that are
// not valid give an error naming the option (peaks is left unchanged).
Status FindWindowPeaks(const Eigen::Ref<const Eigen::VectorXd>& signal,
                       const PeakOptions& options, std::vector<int>* peaks);

// median + k * MAD of the samples (nonzero samples if any), at least relative_floor
// times the maximum.
double RobustThreshold(const Eigen::Ref<const Eigen::VectorXd>& signal, double k,
                       double relative_floor);

// slds::Median(*values), the same number (the middle order statistic, or the mean of
// the two middle ones), reordering *values instead of copying them. Large inputs are
// first narrowed by a sample: 4096 evenly spaced values bracket the middle ranks, one
// pass keeps the values inside the bracket, and only those are partitioned (an
// unlucky bracket falls back to partitioning everything), so a median of 1e6 values
// costs about one pass instead of several. For finite values.
double SelectMedian(std::vector<double>* values);

// Weighted median of (value, weight) pairs (non-empty, weights > 0): the smallest value
// at which the cumulative weight reaches half the total; an exact half split averages
// the two middle values. (The plain median is slds::Median in slds/base/numerics.h.)
double WeightedMedian(std::vector<std::pair<double, double>> values);

// Centered moving average of odd width w (edges use the samples available).
Eigen::VectorXd MovingAverage(const Eigen::Ref<const Eigen::VectorXd>& x, int width);

// Samples s with x[s] >= every x in [s - half_width, s + half_width] (first of a plateau),
// strict local maxima of a smooth signal at a minimum spacing. No threshold.
std::vector<int> WindowMaxima(const Eigen::Ref<const Eigen::VectorXd>& x, int half_width);

}  // namespace slds

#endif  // SLDS_DETECTION_PEAKS_H_
