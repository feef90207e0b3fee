// The held-out fold refits behind the interval calibration (gait/interval_calibration.h).
//
// For each fold (a set of held-out training clips): the model's switching modes are
// refitted on the other clips by the caller's fitter (the learner's VAR modes at its tie
// weight), every other part of the model is kept (the PCA, its floor, which is itself a
// leave-one-clip-out estimate, and the segment statistics), and each held-out clip is
// predicted and given predictive standard deviations by EvaluateGaitClip with the
// evaluation's options (the residual carry, the subspace offset, the online contacts).
// Every scored term (start frame t >= first_frame, angle i, horizon k) gives
// |z| = |a_i[t + k] - prediction_i(t)| / s_i(t), and FitIntervalCalibration turns them
// into per-horizon, per-level half-widths. The full 56-angle VAR and (without a phase
// blend) the phase template are left out of the fold models: they are not the switching
// prediction, and they would only cost time.
//
// Cost: the fits of the folds (closed form) and one evaluation of every training clip at
// the calibration horizons.
//
//   slds::IntervalCalibration calibration;
//   SLDS_RETURN_IF_ERROR(slds::CalibrateIntervalsOnHeldOutClips(model, clips, folds, fitter,
//                                                               slds::GaitEvaluateOptions(),
//                                                               {1, 10, 20, 40, 120}, &calibration));
#ifndef SLDS_GAIT_HELD_OUT_INTERVALS_H_
#define SLDS_GAIT_HELD_OUT_INTERVALS_H_

#include <vector>

#include "slds/base/status.h"
#include "slds/gait/gait_data.h"
#include "slds/gait/gait_evaluation.h"
#include "slds/gait/gait_model.h"
#include "slds/gait/held_out_blend.h"
#include "slds/gait/interval_calibration.h"

namespace slds {

// folds: indices of held-out clips (each fold non-empty, every clip in at most one);
// the clips' order is the fitter's. evaluate: the evaluation's options (its horizons
// and predictive_sds are replaced by horizons and true). Fails when a fold's fit or a
// clip's evaluation fails, or no term is scored at some horizon.
Status CalibrateIntervalsOnHeldOutClips(const GaitModel& model, const std::vector<GaitClip>& clips,
                                        const std::vector<std::vector<int>>& folds,
                                        const SwitchingFitter& fitter, const GaitEvaluateOptions& evaluate,
                                        const std::vector<int>& horizons, IntervalCalibration* calibration);

// Up to max_folds folds of the clips: clip c in fold c mod max_folds (leave-one-clip-out
// when there are at most max_folds clips); none for fewer than two clips.
std::vector<std::vector<int>> ClipFolds(int clips, int max_folds);

}  // namespace slds

#endif  // SLDS_GAIT_HELD_OUT_INTERVALS_H_
