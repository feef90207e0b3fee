#include "slds/gait/classification.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include <Eigen/Cholesky>
#include <glog/logging.h>

#include "slds/base/enum_names.h"
#include "slds/base/gnuplot.h"
#include "slds/base/option_checks.h"
#include "slds/gait/gait_pipeline.h"
#include "slds/models/switching_predictor.h"

namespace slds {
namespace {

constexpr double kLogTwoPi = 1.8378770664093453;

std::string ClipWhere(const GaitClip& clip) {
  return clip.spec.amc_path.empty() ? clip.name() : clip.spec.amc_path;
}

}  // namespace

constexpr EnumName<ComplementTerm> kComplementTermNames[] = {{ComplementTerm::kProfile, "profile"},
                                                             {ComplementTerm::kNone, "none"}};

bool ParseComplementTerm(const std::string& name, ComplementTerm* term) {
  return ParseName(kComplementTermNames, name, term);
}

const char* ComplementTermName(ComplementTerm term) {
  return NameOf(kComplementTermNames, term, "none");
}

bool ClassificationOptions::IsValid(std::string* error) const {
  if (first_frame < 1) {
    return InvalidOption(error, "first_frame must be >= 1 (frame 0 has no one-step prediction)");
  }
  if (switch_latency < -1) {
    return InvalidOption(error, "switch_latency must be >= 0, or -1 for the model's own");
  }
  return true;
}

Status ComputeClipLikelihood(const GaitModel& model, const GaitClip& clip,
                             const ClassificationOptions& options, ClipLikelihood* likelihood) {
  CHECK(likelihood != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("classification: " + error);
  const std::string where = ClipWhere(clip);
  if (clip.angle_names != model.channels) {
    if (clip.angle_names.size() != model.channels.size()) {
      return Status::Error(where + ": " + std::to_string(clip.angle_names.size()) +
                           " angle channels, the model has " +
                           std::to_string(model.channels.size()) +
                           " (the model needs the same skeleton channels)");
    }
    size_t k = 0;
    while (clip.angle_names[k] == model.channels[k]) ++k;
    return Status::Error(where + ": channel " + std::to_string(k) + " is " +
                         clip.angle_names[k] + ", the model's is " + model.channels[k] +
                         " (the model needs the same skeleton channels)");
  }
  const int T = clip.num_frames();
  if (T <= options.first_frame) {
    return Status::Error(where + ": " + std::to_string(T) + " frames; at least " +
                         std::to_string(options.first_frame + 1) + " are needed to score one");
  }
  // Mode covariances: log det and factor, once.
  const int L = model.switching.num_modes();
  const int q = model.components();
  std::vector<Eigen::LLT<Eigen::MatrixXd>> factors(L);
  std::vector<double> log_det(L);
  for (int l = 0; l < L; ++l) {
    factors[l].compute(model.switching.modes[l].model.R);
    if (factors[l].info() != Eigen::Success || model.switching.modes[l].model.R.rows() != q) {
      return Status::Error("model mode " + std::to_string(l) +
                           ": innovation covariance R is not a positive definite " +
                           std::to_string(q) + " x " + std::to_string(q) + " matrix");
    }
    const Eigen::MatrixXd Lf = factors[l].matrixL();
    log_det[l] = 2.0 * Lf.diagonal().array().log().sum();
  }
  ClipSegmentation segmentation;
  SLDS_RETURN_IF_ERROR(SegmentWithModel(model, clip, &segmentation).WithContext(where));
  const Eigen::MatrixXd y = model.Project(clip.angles);
  SwitchingPredictorOptions predictor;
  predictor.switch_latency =
      options.switch_latency >= 0 ? options.switch_latency : model.switch_latency;
  std::vector<Eigen::MatrixXd> predictions;
  SLDS_RETURN_IF_ERROR(PredictAheadSwitching(model.switching, y, segmentation.switches,
                                             segmentation.segment_modes, {1}, predictor,
                                             &predictions)
                           .WithContext(where));
  const int d = static_cast<int>(model.channels.size()) - q;
  const Eigen::MatrixXd centered = clip.angles.colwise() - model.pca_mean;
  // |r_t|^2 = |a_t - mu|^2 - |y_t|^2 (U has orthonormal columns).
  double complement_sum = 0.0;
  ClipLikelihood result;
  result.per_frame = Eigen::VectorXd::Constant(T, std::numeric_limits<double>::quiet_NaN());
  double predicted_sum = 0.0;
  int segment = 0;
  for (int t = 1; t < T; ++t) {
    while (segment < static_cast<int>(segmentation.switches.size()) &&
           segmentation.switches[segment] <= t) {
      ++segment;
    }
    if (t < options.first_frame) continue;
    const int mode = segmentation.segment_modes[segment];
    const Eigen::VectorXd e = y.col(t) - predictions[0].col(t - 1);
    const double quadratic = factors[mode].matrixL().solve(e).squaredNorm();
    const double value = -0.5 * (quadratic + log_det[mode] + q * kLogTwoPi);
    result.per_frame(t) = value;
    predicted_sum += value;
    complement_sum += std::max(0.0, centered.col(t).squaredNorm() - y.col(t).squaredNorm());
    ++result.frames_scored;
  }
  const int n = result.frames_scored;
  result.predicted_mean = predicted_sum / n;
  if (options.complement == ComplementTerm::kProfile && d > 0) {
    const double s2 = std::max(complement_sum / (static_cast<double>(n) * d), 1e-300);
    result.complement_mean = -0.5 * d * (std::log(s2) + kLogTwoPi + 1.0);
    for (int t = options.first_frame; t < T; ++t) result.per_frame(t) += result.complement_mean;
  }
  result.mean = result.predicted_mean + result.complement_mean;
  if (!std::isfinite(result.mean)) {
    return Status::Error(where + ": the log-likelihood is not finite (a diverging predictor?)");
  }
  *likelihood = std::move(result);
  return Status::Ok();
}

Status CheckModelSet(const std::vector<GaitModel>& models, const std::vector<std::string>& labels) {
  if (models.size() != labels.size()) {
    return Status::Error("classification: " + std::to_string(models.size()) + " models but " +
                         std::to_string(labels.size()) + " labels (one label per model)");
  }
  const std::set<std::string> distinct(labels.begin(), labels.end());
  if (distinct.size() < 2) {
    return Status::Error("classification: needs models of at least two distinct labels");
  }
  for (size_t k = 1; k < models.size(); ++k) {
    if (models[k].channels != models[0].channels) {
      return Status::Error("classification: model " + std::to_string(k) + " (" + labels[k] +
                           ") has " + std::to_string(models[k].channels.size()) +
                           " channels that differ from model 0 (" + labels[0] + ", " +
                           std::to_string(models[0].channels.size()) +
                           "): every model must use the same channels");
    }
  }
  return Status::Ok();
}

Status ClassifyClip(const std::vector<GaitModel>& models, const std::vector<std::string>& labels,
                    const GaitClip& clip, const ClassificationOptions& options,
                    ClipClassification* result) {
  CHECK(result != nullptr);
  SLDS_RETURN_IF_ERROR(CheckModelSet(models, labels));
  ClipClassification out;
  out.clip = clip.name();
  for (size_t k = 0; k < models.size(); ++k) {
    ClipLikelihood likelihood;
    SLDS_RETURN_IF_ERROR(ComputeClipLikelihood(models[k], clip, options, &likelihood)
                             .WithContext("model " + labels[k]));
    auto it = out.log_likelihood.find(labels[k]);
    if (it == out.log_likelihood.end() || likelihood.mean > it->second) {
      out.log_likelihood[labels[k]] = likelihood.mean;
    }
  }
  double best = -std::numeric_limits<double>::infinity();
  double second = -std::numeric_limits<double>::infinity();
  for (const auto& [label, value] : out.log_likelihood) {
    if (value > best) {
      second = best;
      best = value;
      out.label = label;
    } else if (value > second) {
      second = value;
    }
  }
  out.margin = best - second;
  *result = std::move(out);
  return Status::Ok();
}

ConfusionMatrix ComputeConfusion(const std::vector<std::string>& truth,
                                 const std::vector<std::string>& predicted) {
  CHECK_EQ(truth.size(), predicted.size());
  ConfusionMatrix result;
  std::set<std::string> classes(truth.begin(), truth.end());
  classes.insert(predicted.begin(), predicted.end());
  result.classes.assign(classes.begin(), classes.end());
  const int C = static_cast<int>(result.classes.size());
  result.counts.assign(C, std::vector<int>(C, 0));
  auto index = [&](const std::string& c) {
    return static_cast<int>(std::find(result.classes.begin(), result.classes.end(), c) -
                            result.classes.begin());
  };
  int correct = 0;
  for (size_t k = 0; k < truth.size(); ++k) {
    ++result.counts[index(truth[k])][index(predicted[k])];
    correct += truth[k] == predicted[k];
  }
  result.accuracy = truth.empty() ? 0.0 : static_cast<double>(correct) / truth.size();
  return result;
}

std::string ConfusionMatrix::ToMarkdown() const {
  std::ostringstream out;
  out << "| true \\ predicted |";
  for (const std::string& c : classes) out << " " << c << " |";
  out << "\n|---|";
  for (size_t k = 0; k < classes.size(); ++k) out << "---|";
  out << "\n";
  for (size_t i = 0; i < classes.size(); ++i) {
    out << "| " << classes[i] << " |";
    for (int n : counts[i]) out << " " << n << " |";
    out << "\n";
  }
  return out.str();
}

RocCurve ComputeRoc(const std::vector<double>& scores, const std::vector<bool>& positive) {
  CHECK_EQ(scores.size(), positive.size());
  std::vector<size_t> order(scores.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return scores[a] > scores[b]; });
  const double P = static_cast<double>(std::count(positive.begin(), positive.end(), true));
  const double N = static_cast<double>(positive.size()) - P;
  RocCurve roc;
  roc.false_positive_rate.push_back(0.0);
  roc.true_positive_rate.push_back(0.0);
  double tp = 0.0, fp = 0.0;
  for (size_t k = 0; k < order.size(); ++k) {
    (positive[order[k]] ? tp : fp) += 1.0;
    // Tied scores form one step of the curve.
    if (k + 1 < order.size() && scores[order[k + 1]] == scores[order[k]]) continue;
    roc.false_positive_rate.push_back(N > 0 ? fp / N : 0.0);
    roc.true_positive_rate.push_back(P > 0 ? tp / P : 0.0);
  }
  for (size_t k = 1; k < roc.false_positive_rate.size(); ++k) {
    roc.auc += (roc.false_positive_rate[k] - roc.false_positive_rate[k - 1]) *
               0.5 * (roc.true_positive_rate[k] + roc.true_positive_rate[k - 1]);
  }
  return roc;
}

Status RenderClassificationFigure(const std::string& title, const std::vector<std::string>& clips,
                                  const std::vector<double>& scores,
                                  const std::vector<bool>& positive,
                                  const std::string& positive_label,
                                  const std::string& png_path) {
  if (clips.size() != scores.size() || scores.size() != positive.size() || scores.empty()) {
    return Status::Error("classification figure: needs one score and truth per clip");
  }
  const RocCurve roc = ComputeRoc(scores, positive);
  std::ostringstream script;
  script << "$pos << EOD\n";
  for (size_t k = 0; k < scores.size(); ++k) {
    if (positive[k]) script << k << " " << scores[k] << "\n";
  }
  script << "EOD\n$neg << EOD\n";
  for (size_t k = 0; k < scores.size(); ++k) {
    if (!positive[k]) script << k << " " << scores[k] << "\n";
  }
  script << "EOD\n$roc << EOD\n";
  for (size_t k = 0; k < roc.false_positive_rate.size(); ++k) {
    script << roc.false_positive_rate[k] << " " << roc.true_positive_rate[k] << "\n";
  }
  script << "EOD\nset multiplot layout 1,2 title " << GnuplotQuote(title) << "\n";
  script << "set xlabel 'clip'\nset ylabel 'score (nats / frame)'\nset grid\n";
  script << "set xtics (";
  for (size_t k = 0; k < clips.size(); ++k) {
    script << (k ? ", " : "") << GnuplotQuote(clips[k]) << " " << k;
  }
  script << ") rotate by 60 right font ',7'\n";
  script << "plot $pos using 1:2 with points pt 7 ps 1.2 title "
         << GnuplotQuote("true " + positive_label) << ", $neg using 1:2 with points pt 5 ps 1.2 "
         << "title 'other', 0 with lines dt 2 lc 'black' notitle\n";
  script << "set xtics auto\nset xlabel 'false positive rate'\nset ylabel 'true positive rate'\n"
         << "set xrange [-0.02:1.02]\nset yrange [-0.02:1.02]\n";
  char auc[64];
  std::snprintf(auc, sizeof(auc), "ROC (AUC %.3f)", roc.auc);
  script << "plot $roc using 1:2 with linespoints pt 7 title " << GnuplotQuote(auc)
         << ", x with lines dt 2 lc 'gray' notitle\nunset multiplot\n";
  PlotOptions options;
  options.width = 1200;
  options.height = 500;
  return RenderGnuplotPng(script.str(), png_path, options);
}

}  // namespace slds
