// Learning a gait model from clips (paper section 3; docs/design.md, "Model"): the
// switching model, and the linear and VAR models it is compared with. The stages, for
// clips c with angles a_c (56 x T_c):
// Learning (paper section 3; docs/design.md, "Model"), for clips c with angles a_c (56 x T_c):
//   1. segment: contacts from the detector (robust by default; the paper's residual
//      peaks, the hip rule, or the kinematic reference for ablations). Each labelled
//      event starts a segment of one mode: 2 modes -> left / right heel strike;
//      4 modes -> heel strike L, the toe-off that follows it, heel strike R, the other
//      toe-off (double and single support in a walk, stance and flight in a run).
//   2. PCA of all frames to q components: y_c = U' (a_c - mean).
//   3. the single linear model (same n): subspace identification on whole clips, then
//      prediction-error refinement.
//   4. the switching model: by default (ModeFamily::kAutoregressive) switching VAR(p)
//      modes on the PCA components tied to the shared VAR by a ridge
//      (estimation/switching_autoregressive.h), closed form; or (kStateSpace) the
//      paper's affine state-space modes, whose start is one of
//        kFromLinear (default): every mode starts as the refined linear model, and the
//            joint refinement holds the output matrix C shared by all modes. The modes
//            then live in one state space (y = C x in each), so the state carries over
//            a contact, as the joint angles do, and only the dynamics (A, b, K) switch;
//        kSubspacePerMode (the paper): subspace identification of each mode from all of
//            its segments at once (Hankel columns never across a contact), each mode in
//            its own coordinates;
//      then one joint Ceres problem over every mode and segment (optionally the switch
//      times too) on runs of segments whose modes follow the cyclic order.
//   5. per mode: bank of segment initial states, segment-length mean and spread, and
//      a contact reset map x0_next = G x_end + g fitted by ridge regression with the
//      ridge weight chosen by leave-one-out. The ridge shrinks toward the identity map
//      plus a mean jump when the modes share coordinates (kFromLinear), toward the
//      bank mean (G = 0) when they do not.
//   6. every switching and linear model made cycle-stable (models/cycle_stability.h);
//      a VAR(p) with a constant on the same components (the plain baseline, reported
//      but not changed), and the root motion for synthesis (gait/root_motion.h).
//
// Evaluation (docs/design.md, "Scoring") on a clip: the model's own segmentation method finds
//
//   std::vector<slds::GaitClip> clips = ...;            // slds/gait/gait_data.h
//   slds::GaitModel model;
//   slds::GaitLearnSummary summary;
//   SLDS_RETURN_IF_ERROR(slds::LearnGaitModel(clips, slds::GaitLearnOptions(), &model, &summary));
#ifndef SLDS_GAIT_GAIT_LEARNING_H_
#define SLDS_GAIT_GAIT_LEARNING_H_

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "slds/base/status.h"
#include "slds/estimation/prediction_error.h"
#include "slds/gait/gait_data.h"
#include "slds/gait/gait_model.h"
#include "slds/gait/gait_segmentation.h"
#include "slds/gait/linear_model_cache.h"

namespace slds {

// What each contact phase's dynamics are (docs/design.md, "prediction"):
//   kAutoregressive (default): switching VAR(p) modes on the PCA components, tied to the
//       shared VAR(p) by a ridge whose weight is chosen by nested cross-validation inside
//       the training clips (estimation/switching_autoregressive.h);
//   kStateSpace: the paper's affine state-space modes of dimension n, identified and
//       refined with Ceres (mode_start says how they start).
enum class ModeFamily { kAutoregressive, kStateSpace };
// "var", "state_space"; false if unknown.
bool ParseModeFamily(const std::string& name, ModeFamily* family);
const char* ModeFamilyName(ModeFamily family);

enum class ModeStart { kFromLinear, kSubspacePerMode };
// "from_linear", "subspace_per_mode"; false if unknown.
bool ParseModeStart(const std::string& name, ModeStart* start);
const char* ModeStartName(ModeStart start);

struct GaitLearnOptions {
  SegmentationSource segmentation = SegmentationSource::kRobust;
  ModeFamily mode_family = ModeFamily::kAutoregressive;
  // kAutoregressive: the tie weight lambda of the modes to the shared VAR (relative to
  // each coefficient's data weight; 0 free modes, infinity the shared VAR). Negative:
  // chosen from tie_weight_grid by nested cross-validation inside the training clips
  // (leave-one-subject-out when they hold two or more subjects, else leave-one-clip-out),
  // on the k-step errors at cv_horizons relative to the shared VAR's.
  // Default 10, chosen leave-one-subject-out (ablation --protocol=subject over the five
  // walking and three running people of ../shared/data/cmu and cmu_more; the RMS error
  // inside the PCA subspace relative to VAR(2) at k = 10 / 20 / 40 / 120, range over k):
  // walks lambda 0.1 +4.8 to +10.6 %, 0.3 +3.1 to +6.7 %, 1 +1.1 to +3.3 % (the earlier
  // default, chosen on two held-out clips of the training people), 3 0.0 to +1.2 %,
  // 10 -0.2 to +0.3 %; runs 1 +0.8 to +2.6 %, 10 -0.1 to +0.1 %; free modes +10 to +15 %
  // (runs +33 to +60 %); the nested cross-validation -0.3 to -0.1 % on walks but +2 to
  // +12 % on runs. Across people the modes' own dynamics do not carry over, so the
  // weight that wins keeps them near the shared VAR; within a person a weaker tie gains
  // (README, "Prediction").
  double tie_weight = 10.0;
  std::vector<double> tie_weight_grid = {0.0, 0.001, 0.003, 0.01, 0.03, 0.1, 0.3, 1.0, 3.0};
  std::vector<int> cv_horizons = {1, 10, 20, 40, 120};
  // kAutoregressive: also the per-horizon combination of the switching prediction with the
  // contact-phase template (gait/horizon_blend.h, gait/held_out_blend.h), its weights fitted
  // on held-out predictions inside the training clips at cv_horizons, the folds given by
  // blend_folds: "clip" (leave-one-clip-out: new trials of the training people), "subject"
  // (leave-one-subject-out: new people) or "auto" (subject when the clips hold two or
  // more subjects, else clip).
  // Off by default: measured on both protocols (ablation, issue 20) the weights fitted inside
  // the training clips do not carry to held-out clips: new trials of known walkers
  // k = 10 / 20 / 40 / 120 3.414 / 4.839 / 5.713 / 6.548 -> 3.361 / 4.774 / 5.750 / 7.054
  // degrees, runs 3.432 -> 3.580 at 10; new walkers 3.674 -> 3.742 at 10 (6.891 -> 6.728 at 120),
  // new runners 5.098 -> 5.462 at 10.
  bool phase_blend = false;
  std::string blend_folds = "auto";
  // kAutoregressive: calibrate the switching predictor's intervals on held-out folds of
  // the training clips (gait/interval_calibration.h, gait/held_out_intervals.h): the modes
  // refitted on the other folds, the held-out clips predicted with the default
  // GaitEvaluateOptions at cv_horizons, the quantiles of |error| / sd stored in the model.
  // interval_folds: "clip" (up to interval_max_folds folds of clips, clip c in fold
  // c mod interval_max_folds; leave-one-clip-out up to that many clips), "subject" (one
  // fold per subject; none with one subject) or "auto" (subject with two or more
  // subjects, else clip). State-space modes are not calibrated (their fold refits are
  // Ceres problems): their intervals stay Gaussian, and so do the linear model's.
  bool interval_calibration = true;
  std::string interval_folds = "clip";
  int interval_max_folds = 5;
  // Every learned switching and linear model is made cycle-stable: the worst cycle
  // radius over segment lengths within one standard deviation of their means at most
  // max_cycle_radius (models/cycle_stability.h), by the smallest uniform contraction.
  bool enforce_stability = true;
  double max_cycle_radius = 0.95;
  ModeStart mode_start = ModeStart::kFromLinear;
  int num_modes = 2;          // 2 (left/right stance) or 4 (with toe-offs)
  int pca_components = 8;     // q
  int state_dim = 12;         // n, for the switching modes and the linear model
  int block_rows = 0;         // i; 0: the smallest i with (i - 1) q >= n + 1
  bool refine = true;         // joint Ceres refinement (prediction error)
  bool refine_switch_times = false;
  int switch_window = 3;      // +-w frames per switch when refining switch times
  int max_iterations = 10;    // Ceres iterations of the linear model's refinement
  // Ceres iterations of the joint switching refinement (0: max_iterations). From the
  // kFromLinear start this is early stopping, the only regularization of the modes:
  // more iterations lower the training cost but raise the held-out k-step errors.
  // Leave-one-clip-out on two subjects' walks (RMS degrees at k = 10 / 40 / 120):
  //   subject 35:  1 iteration 2.54 / 2.99 / 3.35,  3: 2.56 / 3.10 / 3.67,  10: 2.62 / 3.62 / 4.56
  //   subject 07:  1 iteration 4.77 / 7.16 / 9.05,  3: 4.99 / 7.89 / 11.13, 10: 5.66 / 9.43 / 11.57
  int switching_max_iterations = 1;
  // Ceres threads and Jacobian method of both prediction-error refinements (the linear
  // model's and, for kStateSpace, the joint switching one; estimation/prediction_error.h).
  // A fixed thread count gives bit-identical models from run to run; kAnalytic and
  // kAnalyticCompressed give autodiff's costs to rounding.
  int num_threads = 1;        // >= 1
  JacobianMethod jacobian = JacobianMethod::kAutodiff;
  int var_order = 2;          // VAR(p) baseline
  // Learn contact reset maps. Without: the state carries over a contact unchanged
  // (kFromLinear) or restarts from the next mode's bank mean (kSubspacePerMode).
  bool reset_maps = true;
  // switch_window and switch_latency are frames at 120 Hz (CMU); LearnGaitModel converts
  // them to the clips' rate (gait_data.h FramesAtRate) and stores the converted latency.
  int switch_latency = 10;    // stored in the model for causal evaluation
  bool log_progress = false;  // one line per Ceres iteration
  bool IsValid(std::string* error) const;
};

struct GaitLearnSummary {
  std::vector<std::string> clips;
  std::vector<ClipSegmentation> segmentations;  // per clip (after switch refinement)
  double pca_explained_variance = 0.0;          // fraction kept by q components
  int block_rows = 0;
  int segments_used = 0;                        // segments in the joint problem
  int segments_total = 0;
  // Which stages ran: "var" (closed-form switching VAR modes: no joint problem, the
  // switching costs stay 0) or "state_space" (the joint Ceres problem).
  std::string mode_family;
  double cost_initial = 0.0;                    // joint one-step cost, subspace start
  double cost_final = 0.0;                      // after refinement
  double linear_cost_initial = 0.0;
  double linear_cost_final = 0.0;
  int ceres_iterations = 0;                     // both refinements
  int linear_ceres_iterations = 0;              // the linear model's (stage 3)
  int switching_ceres_iterations = 0;           // the joint switching problem's
  int switches_moved = 0;
  double seconds = 0.0;                         // wall time of the whole learning
  // Process CPU seconds (std::clock: every thread of the process, user and system) of each
  // stage in the order run: segmentation, pca, linear_model (records, subspace
  // identification, Ceres refinement), switching_modes, stability, var_baseline,
  // pca_floor, full_var, phase_template, phase_blend, root_motion. They add up to the
  // learning's CPU time (benchmarks/learning_benchmark.cc reports them as counters).
  std::vector<std::pair<std::string, double>> stage_seconds;
  std::vector<double> reset_ridge;              // chosen ridge weight per mode
  // kAutoregressive: the tie weight used, and each grid weight's cross-validated score
  // (mean over cv_horizons of the k-step MSE relative to the shared VAR's; 1 = no gain).
  double tie_weight = 0.0;
  std::string tie_weight_folds;                  // "subject", "clip" or "none"
  std::vector<double> tie_weight_scores;
  // The stability projection's factors (1: the learned model was already stable).
  double switching_contraction = 1.0;
  double linear_contraction = 1.0;
  bool linear_model_cached = false;             // stage 3 came from a LinearModelCache
  // The contact-phase template (gait/phase_template.h): contacts averaged per mode, or
  // why it could not be learned (the model then has none and evaluation omits it).
  std::vector<int> phase_template_contacts;
  std::string phase_template_error;
  // The phase blend (GaitLearnOptions::phase_blend): fold kind, weights per cv horizon and
  // the held-out sums of squared errors (PCA units) of switching / template / blend; or why
  // it was not fitted.
  std::string blend_folds;
  std::vector<double> blend_weights, blend_switching_sse, blend_template_sse, blend_sse;
  std::string blend_error;
  // The interval calibration: fold kind and count, its wall and process CPU time, or why
  // there is none.
  std::string interval_folds;
  int interval_fold_count = 0;
  double interval_seconds = 0.0;
  double interval_cpu_seconds = 0.0;
  std::string interval_error;
  std::string BriefReport() const;
  nlohmann::json ToJson() const;
};

// cache (optional) memoizes stage 3 across calls; summary->linear_model_cached says
// whether this call reused it.
Status LearnGaitModel(const std::vector<GaitClip>& clips, const GaitLearnOptions& options,
                      GaitModel* model, GaitLearnSummary* summary,
                      LinearModelCache* cache = nullptr);

// The tie weight of switching VAR modes by nested cross-validation (see GaitLearnOptions):
// y and segmentations per clip, clip_names give the subjects ("35_01" -> 35). *scores
// has one entry per grid weight and one for infinity (the shared VAR, score 1).
Status ChooseTieWeight(const std::vector<Eigen::MatrixXd>& y,
                       const std::vector<ClipSegmentation>& segmentations,
                       const std::vector<std::string>& clip_names, const GaitLearnOptions& options,
                       double* tie_weight, std::string* fold_kind, std::vector<double>* scores);

}  // namespace slds

#endif  // SLDS_GAIT_GAIT_LEARNING_H_
