// Gait recognition by model likelihood: which of several learned gait models (walk and
// run, or one per person) explains a clip best.
//
// For a clip a_0 .. a_{T-1} (the model's 56 joint-angle channels) and one GaitModel
// (PCA mean mu, basis U (56 x q), switching modes l with innovation covariances R_l):
//
//   y_t   = U' (a_t - mu)                        the model's components
//   yhat_t  the switching model's causal one-step prediction of y_t (the predictor of
//           models/switching_predictor.h, horizon 1, with the model's switch latency),
//           on the model's own segmentation of the clip (SegmentWithModel)
//   e_t   = y_t - yhat_t,   l_t the mode of frame t in that segmentation
//   log p(y_t | past) = -1/2 ( e_t' R_l^-1 e_t + log det(2 pi R_l) )
//
// Models with different PCA bases see different parts of a_t, so each also scores what
// its basis leaves out, r_t = (I - U U')(a_t - mu) in d = 56 - q dimensions, as isotropic
// Gaussian noise with the variance that fits the clip best (profile likelihood):
//
//   s^2 = sum_t |r_t|^2 / (T' d),   per frame  -1/2 d (log(2 pi s^2) + 1)
//
// (ComplementTerm::kProfile, the default; kNone scores y alone). The score of a model is
// the mean over frames t >= first_frame of the sum of both terms (nats per frame), the
// label is that of the highest score, the margin the best minus the second best label.
//
//   std::vector<slds::GaitModel> models = ...;   // e.g. read with ReadGaitModel
//   slds::ClassificationOptions options;
//   slds::ClipClassification result;
//   SLDS_RETURN_IF_ERROR(slds::ClassifyClip(models, {"walk", "run"}, clip, options, &result));
//   // result.label, result.margin, result.log_likelihood["walk"]
#ifndef SLDS_GAIT_CLASSIFICATION_H_
#define SLDS_GAIT_CLASSIFICATION_H_

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/gait/gait_data.h"
#include "slds/gait/gait_model.h"

namespace slds {

enum class ComplementTerm { kProfile, kNone };
// "profile", "none"; false if unknown.
bool ParseComplementTerm(const std::string& name, ComplementTerm* term);
const char* ComplementTermName(ComplementTerm term);

struct ClassificationOptions {
  ComplementTerm complement = ComplementTerm::kProfile;
  // Frames before this are not scored (the predictor starts from the bank mean).
  int first_frame = 10;
  // Switch latency of the causal predictor; -1: the model's own (switch_latency).
  int switch_latency = -1;
  bool IsValid(std::string* error) const;
};

// Per-frame log-likelihood of the clip under one model: log_likelihood(t) for every
// frame (NaN before first_frame), and the mean over the scored frames.
struct ClipLikelihood {
  Eigen::VectorXd per_frame;   // T
  double mean = 0.0;           // nats per frame (both terms)
  double predicted_mean = 0.0;   // the components' term alone
  double complement_mean = 0.0;  // the complement term alone (0 for kNone)
  int frames_scored = 0;
};

// Fails (one line naming the clip) when the clip's channels differ from the model's,
// the clip has no frame to score, or a mode's R is not positive definite.
Status ComputeClipLikelihood(const GaitModel& model, const GaitClip& clip,
                             const ClassificationOptions& options, ClipLikelihood* likelihood);

struct ClipClassification {
  std::string clip;
  std::string label;                              // of the best score
  double margin = 0.0;                            // best minus second best label
  std::map<std::string, double> log_likelihood;   // label -> best mean of its models
};

// labels[k] names models[k] (a label may repeat: its best model counts). Fails when the
// sizes differ, fewer than two labels are distinct, or the models' channels differ from
// each other (naming the first model that differs).
Status ClassifyClip(const std::vector<GaitModel>& models, const std::vector<std::string>& labels,
                    const GaitClip& clip, const ClassificationOptions& options,
                    ClipClassification* result);

// Checks a model set once (sizes, distinct labels, shared channels).
Status CheckModelSet(const std::vector<GaitModel>& models, const std::vector<std::string>& labels);

// Confusion matrix and accuracy of predicted against true labels; classes are the
// distinct labels of both lists, sorted. confusion[i][j]: true class i, predicted j.
struct ConfusionMatrix {
  std::vector<std::string> classes;
  std::vector<std::vector<int>> counts;
  double accuracy = 0.0;
  std::string ToMarkdown() const;
};
ConfusionMatrix ComputeConfusion(const std::vector<std::string>& truth,
                                 const std::vector<std::string>& predicted);

// ROC of a binary score (larger = positive) against truth: (false positive rate, true
// positive rate) points from the highest threshold down, and the area under the curve.
struct RocCurve {
  std::vector<double> false_positive_rate;
  std::vector<double> true_positive_rate;
  double auc = 0.0;
};
RocCurve ComputeRoc(const std::vector<double>& scores, const std::vector<bool>& positive);

// A two-panel figure: the score (label a minus label b, per clip, coloured by truth)
// and the ROC curve.
Status RenderClassificationFigure(const std::string& title, const std::vector<std::string>& clips,
                                  const std::vector<double>& scores,
                                  const std::vector<bool>& positive,
                                  const std::string& positive_label,
                                  const std::string& png_path);

}  // namespace slds

#endif  // SLDS_GAIT_CLASSIFICATION_H_
