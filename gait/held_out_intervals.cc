#include "slds/gait/held_out_intervals.h"

#include <algorithm>
#include <cmath>

#include <glog/logging.h>

namespace slds {

std::vector<std::vector<int>> ClipFolds(int clips, int max_folds) {
  std::vector<std::vector<int>> folds;
  if (clips < 2 || max_folds < 2) return folds;
  folds.resize(std::min(clips, max_folds));
  for (int c = 0; c < clips; ++c) folds[c % folds.size()].push_back(c);
  return folds;
}

Status CalibrateIntervalsOnHeldOutClips(const GaitModel& model, const std::vector<GaitClip>& clips,
                                        const std::vector<std::vector<int>>& folds,
                                        const SwitchingFitter& fitter, const GaitEvaluateOptions& evaluate,
                                        const std::vector<int>& horizons, IntervalCalibration* calibration) {
  CHECK(calibration != nullptr);
  if (folds.empty()) return Status::Error("interval calibration: no folds");
  GaitEvaluateOptions options = evaluate;
  options.horizons = horizons;
  options.predictive_sds = true;
  std::vector<std::vector<double>> abs_z(horizons.size());
  GaitModel fold_model = model;
  fold_model.full_var = AffineStateSpace();
  if (fold_model.phase_blend.empty()) fold_model.phase_template = PhaseTemplate();
  for (const std::vector<int>& held_out : folds) {
    std::vector<int> training;
    for (int c = 0; c < static_cast<int>(clips.size()); ++c) {
      if (std::find(held_out.begin(), held_out.end(), c) == held_out.end()) training.push_back(c);
    }
    if (held_out.empty() || training.empty()) return Status::Error("interval calibration: an empty fold");
    SLDS_RETURN_IF_ERROR(fitter(training, &fold_model.switching).WithContext("interval calibration fold"));
    for (int c : held_out) {
      const GaitClip& clip = clips[c];
      PredictionErrors errors;
      ClipPredictions predictions;
      SLDS_RETURN_IF_ERROR(EvaluateGaitClip(fold_model, clip, options, &errors, &predictions)
                               .WithContext("interval calibration"));
      const int first = FramesAtRate(options.first_frame, clip.sample_rate_hz, 0);
      const int T = clip.num_frames();
      for (size_t h = 0; h < horizons.size(); ++h) {
        const Eigen::MatrixXd& p = predictions.at("switching")[h];
        const Eigen::MatrixXd& s = predictions.at("switching_sd")[h];
        for (int t = first; t + horizons[h] < T; ++t) {
          for (int i = 0; i < p.rows(); ++i) {
            const double e = clip.angles(i, t + horizons[h]) - p(i, t);
            if (std::isfinite(e) && std::isfinite(s(i, t)) && s(i, t) > 0.0) abs_z[h].push_back(std::abs(e) / s(i, t));
          }
        }
      }
    }
  }
  IntervalCalibration result;
  SLDS_RETURN_IF_ERROR(FitIntervalCalibration(horizons, std::move(abs_z), &result));
  result.fold_count = static_cast<int>(folds.size());
  *calibration = std::move(result);
  return Status::Ok();
}

}  // namespace slds
