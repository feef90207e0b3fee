// Figures of the predictive intervals (docs/uncertainty.md), drawn with gnuplot
// (base/gnuplot.h):
//   bands: the true angle and the k-step prediction of the switching and the linear
//          model side by side, with their 50 % and 95 % bands, for two
//          channels (a hip and a knee) over one held-out clip;
//   calibration: empirical coverage of the central intervals against their nominal
//          level, one curve per (model, horizon), with the diagonal.
//
//   SLDS_RETURN_IF_ERROR(slds::WriteBandFigure(clip, predictions, horizons, 1, {"lfemur.rx",
//                                              "ltibia.rx"}, 10, "out/bands.png"));
//   SLDS_RETURN_IF_ERROR(slds::WriteCalibrationFigure(scores, "out/calibration.png"));
#ifndef SLDS_EXPERIMENTS_COMMON_UNCERTAINTY_FIGURES_H_
#define SLDS_EXPERIMENTS_COMMON_UNCERTAINTY_FIGURES_H_

#include <string>
#include <vector>

#include "slds/base/status.h"
#include "slds/gait/gait_data.h"
#include "slds/gait/gait_pipeline.h"
#include "slds/gait/predictive_intervals.h"

namespace slds {

// predictions must hold "switching", "linear", "switching_sd" and "linear_sd" for the
// horizons; horizon_index selects the horizon drawn; start frames from first_frame on
// (the filter's warm-up left out). Fails naming an unknown channel. The bands of the
// predictor a non-empty calibration names are its held-out half-widths
// (gait/interval_calibration.h), the others Gaussian.
Status WriteBandFigure(const GaitClip& clip, const ClipPredictions& predictions,
                       const std::vector<int>& horizons, int horizon_index,
                       const std::vector<std::string>& channels, int first_frame,
                       const std::string& png_path,
                       const IntervalCalibration& calibration = IntervalCalibration());

Status WriteCalibrationFigure(const IntervalScores& scores, const std::string& png_path);

}  // namespace slds

#endif  // SLDS_EXPERIMENTS_COMMON_UNCERTAINTY_FIGURES_H_
