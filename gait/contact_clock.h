// The gait's own clock: causal k-step prediction with a switching model whose future
// contacts are scheduled from the clip's own recent steps, predicting by the expectation
// over when the next contact comes.
//
// The causal switching predictor (models/switching_predictor.h) knows a contact only
// switch_latency frames after it and assumes every unknown contact where the segment
// reaches the training mean length round(mu_l). A person walks at their own cadence, so
// this predictor schedules from the clip itself:
//
//   1. step scale. The complete segments known at t (between two known contacts) have
//      lengths d_j in modes m_j; the last recent_steps of them give
//        r = (sum_j d_j + w mubar) / (sum_j mu_{m_j} + w mubar),
//      mubar the mean of the modes' mean lengths, w = prior_steps: the training lengths
//      count as w steps of prior, so r = 1 (the training mean) before the clip has a step
//      and r -> the clip's own ratio as its steps accumulate. Mode l's step is r mu_l.
//   2. the next contact. The current segment started at the last known contact s* (mode
//      l*); its length L is taken as Normal(r mu_{l*}, (spread_scale r sigma_{l*})^2)
//      (sigma the training spread), conditioned on L > t - s* - switch_latency (a contact
//      before that would be known by now). The prediction is the expectation over L by
//      quadrature_points equal-weight points at the conditional quantiles (i + 1/2) / M,
//      rounded to frames (points on the same frame merge their weights); every later
//      contact follows r mu_l after the previous one. A point in the past (L <= t - s*:
//      a contact that happened but is not reported yet) re-filters the frames after it
//      in the next mode.
//   3. each branch is the mode-conditioned Kalman predictor of
//      models/switching_predictor.h (filter to t, open loop after t; contacts cross by
//      the reset map, or to the next mode's bank mean without one); the prediction is
//      the weighted mean of the branches' outputs (the model is linear in its state given
//      the contact times, so this is the expectation under the quadrature).
//
// kTrainingMean with one point reproduces PredictAheadSwitching's schedule except that
// a segment already longer than its mean is continued at the conditional median rather
// than switched at once. kOracle uses the clip's contacts themselves, known the frame they
// happen and into the future (the bound on what timing can give; not causal).
//
// Shapes: y is m x T (the model's outputs, e.g. PCA components); switches are the first
// frames of each new segment (increasing, inside (0, T)); segment_modes has
// switches.size() + 1 entries, or is empty to alternate cyclically from mode 0. Output:
// per horizon an m x T matrix whose column t predicts y[t + k] (NaN where t + k >= T).
//
//   slds::ContactClockOptions options;          // clip steps, 5 points
//   options.switch_latency = model.switch_latency;
//   std::vector<Eigen::MatrixXd> predictions;
//   slds::ContactClockSummary summary;
//   SLDS_RETURN_IF_ERROR(slds::PredictAheadContactClock(model.switching, y, switches, modes,
//                                                       {1, 10, 40}, options, &predictions,
//                                                       &summary));
#ifndef SLDS_GAIT_CONTACT_CLOCK_H_
#define SLDS_GAIT_CONTACT_CLOCK_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/models/switching_system.h"

namespace slds {

enum class ContactClockSource { kTrainingMean, kClipSteps, kOracle };
// "training_mean", "clip_steps", "oracle"; false if unknown.
bool ParseContactClockSource(const std::string& name, ContactClockSource* source);
const char* ContactClockSourceName(ContactClockSource source);

struct ContactClockOptions {
  ContactClockSource source = ContactClockSource::kClipSteps;
  int switch_latency = 10;     // frames after a contact before it is known (>= 0)
  int recent_steps = 4;        // complete segments of the clip averaged (>= 1)
  double prior_steps = 2.0;    // weight w of the training lengths, in steps (>= 0)
  // Points of the next contact's conditional distribution (>= 1; 1: its median).
  int quadrature_points = 5;
  // The next contact's spread relative to the training spread of the mode's lengths
  // (>= 0; 0: a point at r mu_l, or just past the latency bound when later than that).
  double spread_scale = 1.0;
  bool IsValid(std::string* error) const;
};

struct ContactClockSummary {
  double mean_step_scale = 1.0;   // r averaged over the predicted frames
  double mean_branches = 0.0;     // distinct contact frames per prediction, averaged
};

Status PredictAheadContactClock(const SwitchingSystem& system, const Eigen::MatrixXd& y,
                                const std::vector<int>& switches,
                                const std::vector<int>& segment_modes,
                                const std::vector<int>& horizons,
                                const ContactClockOptions& options,
                                std::vector<Eigen::MatrixXd>* predictions,
                                ContactClockSummary* summary = nullptr);

}  // namespace slds

#endif  // SLDS_GAIT_CONTACT_CLOCK_H_
