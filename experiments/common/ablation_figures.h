// What the ablation (experiments/common/ablation.h) reports about the default variant on
// held-out clips beyond its error tables: the predictive intervals' coverage, the
// paper's Figure 5 for held-out clips, and the horizon plot with 95 % bands.
//
//   intervals: per gait, the share of held-out (frame, angle) truths inside the 50 % and
//     95 % intervals of the switching model (calibrated on held-out folds at learning
//     time, gait/interval_calibration.h), the same predictions' Gaussian intervals
//     ("switching_gaussian") and the linear model's (Gaussian), per horizon; IntervalScores
//     under the names "GAIT|PREDICTOR".
//   held-out Figure 5: for the first clip of the gait, the k-step error per frame
//     e(t + k) = |a[t + k] - prediction(t)| / sqrt(56) (degrees per angle) at k = 10 and
//     40 (the scored horizons nearest), of the default switching model and of the best
//     plain predictor (the full 56-angle VAR, gait/full_var_baseline.h, when the model has
//     it; else the VAR on the components), with the reference heel strikes marked.
//   horizon bands: every predictor's RMS against the horizon with its 95 % bootstrap
//     interval over the held-out clips (two-stage over subjects when there are several;
//     gait/paired_bootstrap.h with the second predictor's sums set to 0, so that the
//     interval is that of the RMS itself).
//
//   nlohmann::json trace = slds::HeldOutErrorTrace(clip, predictions, horizons, "walk", 10);
//   SLDS_RETURN_IF_ERROR(slds::WriteHeldOutFigure5({trace}, "walk", "out", &md));
#ifndef SLDS_EXPERIMENTS_COMMON_ABLATION_FIGURES_H_
#define SLDS_EXPERIMENTS_COMMON_ABLATION_FIGURES_H_

#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "slds/base/status.h"
#include "slds/gait/gait_data.h"
#include "slds/gait/gait_pipeline.h"
#include "slds/gait/predictive_intervals.h"

namespace slds {

// Adds the clip's intervals of the switching model (calibrated when the model is, and
// the Gaussian ones as "switching_gaussian") and the linear model under "GAIT|...".
// predictions must hold switching, linear and their _sd entries for the horizons.
void AddAblationIntervals(const GaitModel& model, const GaitClip& clip, const ClipPredictions& predictions,
                          const std::vector<int>& horizons, int first_frame, const std::string& gait,
                          IntervalScores* scores);

// The per-frame k-step errors of the held-out Figure 5 (see above) for the horizons
// nearest 10 and 40: {"gait", "clip", "horizons": [k...], "comparison": name,
// "start": [t...] per horizon, "switching": [...], "<comparison>": [...],
// "reference_heel_strikes": [...]}. Frames t >= first_frame where both predict.
nlohmann::json HeldOutErrorTrace(const GaitClip& clip, const ClipPredictions& predictions,
                                 const std::vector<int>& horizons, const std::string& gait, int first_frame);

// The interval coverage table of a gait (no output when scores has none of it).
void WriteIntervalTable(const IntervalScores& scores, const std::string& gait, std::ostringstream* md);

// DIR/figure5_held_out_<gait>.png from the gait's first trace, and its Markdown.
Status WriteHeldOutFigure5(const nlohmann::json& traces, const std::string& gait, const std::string& directory,
                           std::ostringstream* md);

// DIR/ablation_bands_<gait>.png: the lead variant's predictors (names "LEAD|GAIT|p|CLIP"
// per clip in errors) with 95 % bands; *bands receives {"predictor", "frames", "rms",
// "ci": [lo, hi]} rows. clips: the ablation's clip list ({"clip", "gait"}).
Status WriteHorizonBandFigure(const PredictionErrors& errors, const std::string& lead, const std::string& gait,
                              const std::vector<int>& horizons, const nlohmann::json& clips,
                              const std::string& directory, std::ostringstream* md, nlohmann::json* bands);

}  // namespace slds

#endif  // SLDS_EXPERIMENTS_COMMON_ABLATION_FIGURES_H_
