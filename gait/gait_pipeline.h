// The gait pipeline of slds_learn, slds_evaluate and the ablation, in one include:
// segment clips at their contacts (gait/gait_segmentation.h), learn the switching model
// and the linear and VAR models it is compared with (gait/gait_learning.h, with the
// stage-3 memo gait/linear_model_cache.h), and score k-step-ahead predictions on clips
// (gait/gait_evaluation.h).
//
//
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
// the contacts, the causal predictors (models/switching_predictor.h) use a contact only
// switch_latency frames after it, and errors are RMS degrees over the 56 angles at each
// horizon, overall and within +-near_radius frames of the reference heel strikes.
//
//   std::vector<slds::GaitClip> clips = ...;            // slds/gait/gait_data.h
//   slds::GaitModel model;
//   slds::GaitLearnSummary summary;
//   SLDS_RETURN_IF_ERROR(slds::LearnGaitModel(clips, slds::GaitLearnOptions(), &model, &summary));
//   slds::PredictionErrors errors;
//   SLDS_RETURN_IF_ERROR(slds::EvaluateGaitClip(model, held_out, slds::GaitEvaluateOptions(),
//                                               &errors, nullptr));
#ifndef SLDS_GAIT_GAIT_PIPELINE_H_
#define SLDS_GAIT_GAIT_PIPELINE_H_

#include "slds/gait/gait_evaluation.h"
#include "slds/gait/gait_learning.h"
#include "slds/gait/gait_segmentation.h"
#include "slds/gait/linear_model_cache.h"

#endif  // SLDS_GAIT_GAIT_PIPELINE_H_
