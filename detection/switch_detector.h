// Switch detection on a Sequence: the paper's method, a robust default, a baseline.
//
// Methods (SwitchDetectorOptions::method):
//
//  kPaper        the paper, faithfully: E_hat on the chosen channels (projection_residual.h,
//                i block rows, optional rank r), peaks = window-local maxima (11 frames)
//                above the threshold (a number, or automatic: median + 3 MAD of the
//                signal); a peak at sample s (= column s - i) is a switch at s.
//
//  kRobust       (default) no per-clip tuning.
//                * Gait data (the four gait channels, by default lfemur.rx, rfemur.rx,
//                  ltibia.rx, rtibia.rx, are in the sequence): heel strikes and toe-offs,
//                  left and right, from the joint-angle cues of gait_events.h, fused by a
//                  weighted median with lags learned on training clips; cadence from the
//                  autocorrelation, alternation and a minimum step time. On real motion
//                  capture the residual's peaks are 5-15 frames off the heel strike and
//                  also mark toe-offs (docs/design.md, "Measured facts"), so here the residual is
//                  reported, not used for timing.
//                * Any other data (the residual path):
//                  1. Iterative robust refit (refit_iterations): columns of |E_hat| above
//                     the robust threshold (median + robust_mad_k MAD of the columns not
//                     yet excluded) and above exclusion_relative_level of the largest are
//                     taken as switch impulses; every column straddling such a switch
//                     ([c - 2i + 2, c + 2i - 2]) is left out of the fit of M_hat, M_hat is
//                     re-fitted and E_hat recomputed, until the set is stable (or would
//                     exceed max_excluded_fraction). For exact data E_hat then vanishes
//                     away from switches. A refit re-factors only the segments of the
//                     TSQR whose exclusions changed (ProjectionResidualCache), and
//                     forms every column of E_hat again.
//                  2. Exact data (refit floor <= exact_floor_ratio * peak): window peaks
//                     above the threshold, clusters within min_separation merged, and each
//                     switch placed at its impulse onset + 2i - 1 (or its last column + 1)
//                     at a level a quarter of the way from the floor to the peak in log
//                     scale: exact even when the largest column is not tau - i.
//                  3. Noisy data (use_cadence): if the impulse energy (|E_hat|^2 summed
//                     over 2i - 1 columns) is periodic (autocorrelation at its period >=
//                     min_periodicity), one switch per period: the chain of energy maxima
//                     with spacings within +-cadence_slack periods that maximizes the
//                     summed energy above its median (dynamic programming), each placed at
//                     the residual's maximum within +-i. Otherwise as in 2, at the peak.
//                  Switches nearer the ends than 2i samples are not reported (their
//                  impulse is not complete in the record).
//                  4. Too little found (fewer than fallback_fraction of the paper's
//                     peaks on noisy data): the paper's peaks are reported, with a note.
//
//  kHipExtremum  baseline: each hip's femur.rx maxima (5-frame moving average, one per
//                stride) shifted by one learned lag per gait -> the other foot's heel
//                strike. Needs the gait channels.
//
// The detector reads only the chosen channels' samples (and the four gait channels for
// the gait path): never forward kinematics, foot positions or a contact reference.
//
//   slds::SwitchDetectorOptions options;          // robust, i = 3
//   slds::SwitchDetection detection;
//   slds::Status status = slds::DetectSwitches(sequence, options, &detection);
//   for (int s : detection.switches) std::cout << s << "\n";  // heel strikes / switches
#ifndef SLDS_DETECTION_SWITCH_DETECTOR_H_
#define SLDS_DETECTION_SWITCH_DETECTOR_H_

#include <array>
#include <string>
#include <vector>

#include "slds/base/status.h"
#include "slds/detection/gait_events.h"
#include "slds/detection/projection_residual.h"
#include "slds/models/sequence.h"

namespace slds {

enum class DetectionMethod { kRobust, kPaper, kHipExtremum };
const char* DetectionMethodName(DetectionMethod method);
// "robust", "paper", "hip_extremum"; false for anything else.
bool ParseDetectionMethod(const std::string& name, DetectionMethod* method);

enum class CadenceLocalization { kEnergy, kResidualPeak };

struct SwitchDetectorOptions {
  DetectionMethod method = DetectionMethod::kRobust;
  // Channels the residual is computed on; empty = every channel of the sequence.
  std::vector<std::string> channels;
  // Gait channels (left hip, right hip, left knee, right knee sagittal angles).
  std::vector<std::string> gait_channels = {"lfemur.rx", "rfemur.rx", "ltibia.rx",
                                            "rtibia.rx"};
  // Each gait channel is multiplied by its sign so that hips read negative in flexion
  // and knees positive, as CMU's (mocap/skeleton_map.h gives them for other skeletons).
  std::array<double, 4> gait_signs = {1.0, 1.0, 1.0, 1.0};
  // Residual: i, rank r (0 = none), etc.
  ProjectionResidualOptions residual;
  // Peak picking: window (odd frames) and threshold; automatic_threshold uses median +
  // paper_mad_k MAD (paper) or median + robust_mad_k MAD (robust) instead of `threshold`.
  int window = 11;
  bool automatic_threshold = true;
  double threshold = 0.0;
  double paper_mad_k = 3.0;
  // Robust residual path (non-gait data).
  double robust_mad_k = 8.0;
  double robust_relative_floor = 1e-6;  // threshold >= floor * max (rounding noise)
  int min_separation = 0;               // frames; 0 = 2 i
  // A refit noise floor below this fraction of the peak counts as exact data (onset
  // localization); above it the peak is used.
  double exact_floor_ratio = 1e-6;
  // Iterations of the robust refit (columns above the threshold left out of M_hat).
  int refit_iterations = 3;
  // A column is left out when above the robust threshold and above this fraction of
  // the largest column; a refit leaving out more than max_excluded_fraction of the
  // columns is not done.
  double exclusion_relative_level = 0.05;
  double max_excluded_fraction = 0.85;
  // Noisy, periodic records (autocorrelation of the impulse energy at the period at
  // least min_periodicity): one switch per period, spacings within +-cadence_slack.
  bool use_cadence = true;
  double min_periodicity = 0.3;
  double cadence_slack = 0.4;
  // A first or last switch of the chain with less impulse energy than this fraction
  // of the chain's median is dropped (record-edge transients).
  double chain_end_fraction = 0.5;
  // A first or last switch of the chain whose spacing to its neighbour differs from the
  // chain's median spacing by more than this fraction of it is dropped (repeatedly; 0 =
  // off). Chosen on the passive walker at 40 dB, seeds 1011-1040 (0.15 and 0.2 tie:
  // mean F1 +-3 0.957 against 0.948 without); docs/detection.md, section 5.
  double chain_end_slack = 0.2;
  // The period is read from the autocorrelation of the first cadence_window samples
  // (lags 4i .. cadence_window / 2), which bounds its cost; >= 16.
  int cadence_window = 4096;
  // Where a chained switch is placed: at the energy maximum (the matched filter of the
  // impulse) or at the residual's largest sample within +-i of it.
  CadenceLocalization cadence_localization = CadenceLocalization::kEnergy;
  // Noisy data: if the robust path finds fewer than this fraction of the switches the
  // paper's peak picking finds on the plain residual, the paper's peaks are reported
  // (SwitchDetection::fell_back and note say so). 0 disables.
  double fallback_fraction = 0.5;
  // Gait cues (robust and hip_extremum on gait data).
  GaitEventOptions gait;
  // Robust only: use the gait path when the gait channels are present.
  bool use_gait_cues = true;

  bool IsValid(std::string* error) const;
};

struct SwitchDetection {
  std::vector<int> switches;       // heel strikes, or every switch for non-gait data
  std::vector<GaitEvent> events;   // labelled events (kind kSwitch for non-gait data)
  ProjectionResidual residual;     // on the chosen channels (always computed)
  double threshold = 0.0;          // the residual threshold used (0 on the gait path)
  bool used_gait_cues = false;
  GaitEvents gait;                 // when used_gait_cues
  std::vector<std::string> channels;  // the channels the residual used
  bool fell_back = false;          // robust path reported the paper's peaks (noise)
  std::string note;                // why, when it did
  int refits = 0;                  // robust residual path: refits of M_hat computed
  int refits_downdated = 0;        // of which downdated (ProjectionResidualCache)
  std::string BriefReport() const;
};

// Fails with a one-line message: unknown channel names, too few frames for i,
// non-finite samples, i < 1, rank out of range, hip_extremum without gait channels.
Status DetectSwitches(const Sequence& sequence, const SwitchDetectorOptions& options,
                      SwitchDetection* detection);

}  // namespace slds

#endif  // SLDS_DETECTION_SWITCH_DETECTOR_H_
