// The switching predictor's per-horizon combination with the contact-phase template,
// weights fitted by cross-validation inside the training clips (gait/horizon_blend.h).
//
// For each fold (a set of held-out training clips): the switching model is refitted on the
// other clips by the caller's fitter, the phase template (gait/phase_template.h) is fitted
// on them, and both predict each held-out clip causally the way the evaluation does: on
// the components minus their mean over the last mean gait cycle (the subspace offset of
// GaitEvaluateOptions, zero until a whole cycle is seen), the switching model with the
// contact clock (gait/contact_clock.h), the template falling back to the switching
// prediction before the first known contact. The pairs (prediction at t, truth at t + k)
// of every held-out clip and horizon give the least-squares weight of the switching
// prediction against the template per horizon (HorizonBlendFit).
//
// Shapes: y[c] q x T_c; switches[c] / segment_modes[c] the clip's segmentation
// (gait/gait_pipeline.h ClipSegmentation); folds: indices of held-out clips.
//
//   slds::HeldOutBlendOptions options;
//   slds::HorizonBlend blend;
//   slds::HeldOutBlendSummary summary;
//   SLDS_RETURN_IF_ERROR(slds::FitHeldOutBlend(y, switches, modes, folds, fitter, options,
//                                              &blend, &summary));
#ifndef SLDS_GAIT_HELD_OUT_BLEND_H_
#define SLDS_GAIT_HELD_OUT_BLEND_H_

#include <functional>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/gait/contact_clock.h"
#include "slds/gait/horizon_blend.h"
#include "slds/gait/phase_template.h"
#include "slds/models/switching_system.h"

namespace slds {

struct HeldOutBlendOptions {
  std::vector<int> horizons = {1, 10, 20, 40, 120};
  int first_frame = 10;                  // scored start frames, as the evaluation's
  double subspace_offset_cycles = 1.0;   // as GaitEvaluateOptions (0: off)
  ContactClockOptions clock;             // switch_latency inside is the model's
  PhaseTemplateOptions phase;
  bool IsValid(std::string* error) const;
};

struct HeldOutBlendSummary {
  int folds = 0;
  // Per blend horizon: held-out sums of squared errors of the switching prediction, the
  // template and the blend.
  std::vector<double> switching_sse, template_sse, blend_sse;
};

// Fits the switching model of the clips given (indices into y), e.g. the learner's VAR
// modes at its tie weight.
using SwitchingFitter = std::function<Status(const std::vector<int>& training, SwitchingSystem* system)>;

Status FitHeldOutBlend(const std::vector<Eigen::MatrixXd>& y, const std::vector<std::vector<int>>& switches,
                       const std::vector<std::vector<int>>& segment_modes,
                       const std::vector<std::vector<int>>& folds, const SwitchingFitter& fitter,
                       const HeldOutBlendOptions& options, HorizonBlend* blend, HeldOutBlendSummary* summary);

// The evaluation's subspace offset of y (q x T): column t the mean of the last
// round(cycles x cycle_frames) columns, zero until that many frames exist.
Eigen::MatrixXd CausalCycleOffset(const Eigen::MatrixXd& y, double cycles, double cycle_frames);

}  // namespace slds

#endif  // SLDS_GAIT_HELD_OUT_BLEND_H_
