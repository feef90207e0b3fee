#include "slds/gait/predictive_intervals.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include <glog/logging.h>

#include "slds/estimation/pca.h"
#include "slds/models/predictive_covariance.h"

namespace slds {
namespace {

// u_i' M u_i + v_i for every angle i, as standard deviations.
Eigen::VectorXd AngleSd(const Eigen::MatrixXd& U, const Eigen::MatrixXd& M,
                        const Eigen::VectorXd& floor_variance) {
  Eigen::VectorXd variance = (U * M).cwiseProduct(U).rowwise().sum();
  if (floor_variance.size() == variance.size()) variance += floor_variance;
  return variance.cwiseMax(0.0).cwiseSqrt();
}

}  // namespace

Status LeaveOneClipOutPcaResidualVariance(const std::vector<Eigen::MatrixXd>& angles,
                                          int components, Eigen::VectorXd* variance,
                                          int max_folds) {
  CHECK(variance != nullptr);
  if (angles.empty()) return Status::Error("no clips for the PCA residual variance");
  if (max_folds < 2) return Status::Error("max_folds must be >= 2");
  const int d = static_cast<int>(angles[0].rows());
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(d);
  double frames = 0.0;
  PcaOptions options;
  options.components = components;
  const int clips = static_cast<int>(angles.size());
  const int folds = std::min(clips, max_folds);
  for (int f = 0; f < folds; ++f) {
    std::vector<Eigen::MatrixXd> others;
    for (int o = 0; o < clips; ++o) {
      if (o % folds != f || clips == 1) others.push_back(angles[o]);
    }
    Pca pca;
    SLDS_RETURN_IF_ERROR(FitPca(others, options, &pca).WithContext("PCA residual variance"));
    for (int c = f; c < clips; c += folds) {
      const Eigen::MatrixXd residual = angles[c] - pca.Reconstruct(pca.Project(angles[c]));
      sum += residual.array().square().rowwise().sum().matrix();
      frames += static_cast<double>(angles[c].cols());
    }
  }
  *variance = sum / frames;
  return Status::Ok();
}

Status PredictiveSds(const GaitModel& model, const Eigen::MatrixXd& y,
                     const std::vector<int>& switches, const std::vector<int>& segment_modes,
                     const std::vector<int>& horizons,
                     const SwitchingPredictorOptions& switching_options,
                     std::map<std::string, std::vector<Eigen::MatrixXd>>* sds) {
  CHECK(sds != nullptr);
  const Eigen::MatrixXd& U = model.pca_basis;
  const int channels = static_cast<int>(U.rows());
  const int T = static_cast<int>(y.cols());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  SwitchingMomentOptions options;
  options.predictor = switching_options;
  PredictiveMoments moments;
  SLDS_RETURN_IF_ERROR(PredictSwitchingMoments(model.switching, y, switches, segment_modes,
                                               horizons, options, &moments));
  std::vector<Eigen::MatrixXd> switching(horizons.size(), Eigen::MatrixXd::Constant(channels, T, nan));
  std::vector<Eigen::MatrixXd> linear = switching;
  const std::vector<Eigen::MatrixXd> linear_cov = LinearPredictiveCovariances(model.linear, horizons);
  for (size_t h = 0; h < horizons.size(); ++h) {
    const Eigen::VectorXd linear_sd = AngleSd(U, linear_cov[h], model.pca_residual_variance);
    for (int t = 0; t + horizons[h] < T; ++t) {
      linear[h].col(t) = linear_sd;
      const Eigen::MatrixXd& M = moments.covariance[h][t];
      if (M.size() > 0) switching[h].col(t) = AngleSd(U, M, model.pca_residual_variance);
    }
  }
  (*sds)["switching_sd"] = std::move(switching);
  (*sds)["linear_sd"] = std::move(linear);
  return Status::Ok();
}

const std::vector<double>& IntervalScores::Levels() { return IntervalLevels(); }

void IntervalScores::Add(const std::string& predictor, int horizon,
                         const Eigen::MatrixXd& prediction, const Eigen::MatrixXd& sd,
                         const Eigen::MatrixXd& truth, int first_frame,
                         const std::vector<double>& half_widths) {
  CHECK_EQ(prediction.rows(), truth.rows());
  CHECK_EQ(sd.rows(), truth.rows());
  CHECK_EQ(sd.cols(), prediction.cols());
  const std::vector<double>& z = half_widths.empty() ? GaussianHalfWidths() : half_widths;
  CHECK_EQ(z.size(), Levels().size());
  Counts& counts = counts_[{predictor, horizon}];
  counts.inside.resize(z.size(), 0.0);
  const double log_root_two_pi = 0.5 * std::log(2.0 * M_PI);
  const int T = static_cast<int>(truth.cols());
  for (int t = std::max(0, first_frame); t + horizon < T && t < prediction.cols(); ++t) {
    for (int i = 0; i < truth.rows(); ++i) {
      const double p = prediction(i, t), s = sd(i, t);
      if (!std::isfinite(p) || !std::isfinite(s) || !(s > 0.0)) continue;
      const double r = std::abs(truth(i, t + horizon) - p) / s;
      for (size_t l = 0; l < z.size(); ++l) counts.inside[l] += r <= z[l];
      counts.count += 1.0;
      counts.log_likelihood += -0.5 * r * r - std::log(s) - log_root_two_pi;
    }
  }
}

double IntervalScores::Coverage(const std::string& predictor, int horizon, double level) const {
  const auto it = counts_.find({predictor, horizon});
  const std::vector<double>& levels = Levels();
  const auto l = std::find_if(levels.begin(), levels.end(),
                              [&](double v) { return std::abs(v - level) < 1e-9; });
  CHECK(l != levels.end()) << "level " << level << " is not counted";
  if (it == counts_.end() || it->second.count == 0.0) return std::numeric_limits<double>::quiet_NaN();
  return it->second.inside[l - levels.begin()] / it->second.count;
}

double IntervalScores::MeanLogLikelihood(const std::string& predictor, int horizon) const {
  const auto it = counts_.find({predictor, horizon});
  if (it == counts_.end() || it->second.count == 0.0) return std::numeric_limits<double>::quiet_NaN();
  return it->second.log_likelihood / it->second.count;
}

void IntervalScores::Merge(const IntervalScores& other) {
  for (const auto& [key, counts] : other.counts_) {
    Counts& mine = counts_[key];
    mine.inside.resize(counts.inside.size(), 0.0);
    for (size_t l = 0; l < counts.inside.size(); ++l) mine.inside[l] += counts.inside[l];
    mine.count += counts.count;
    mine.log_likelihood += counts.log_likelihood;
  }
}

nlohmann::json IntervalScores::ToJson() const {
  nlohmann::json entries = nlohmann::json::array();
  for (const auto& [key, counts] : counts_) {
    entries.push_back({{"predictor", key.first},
                       {"frames", key.second},
                       {"levels", Levels()},
                       {"inside", counts.inside},
                       {"count", counts.count},
                       {"log_likelihood", counts.log_likelihood}});
  }
  return entries;
}

Status IntervalScores::FromJson(const nlohmann::json& json, IntervalScores* scores) {
  CHECK(scores != nullptr);
  if (!json.is_array()) return Status::Error("interval scores: expected an array");
  IntervalScores result;
  try {
    for (const nlohmann::json& entry : json) {
      Counts counts;
      counts.inside = entry.at("inside").get<std::vector<double>>();
      counts.count = entry.at("count").get<double>();
      counts.log_likelihood = entry.at("log_likelihood").get<double>();
      if (counts.inside.size() != Levels().size()) {
        return Status::Error("interval scores: \"inside\" needs one count per level");
      }
      result.counts_[{entry.at("predictor").get<std::string>(), entry.at("frames").get<int>()}] = counts;
    }
  } catch (const nlohmann::json::exception& e) {
    return Status::Error(std::string("interval scores: ") + e.what());
  }
  *scores = std::move(result);
  return Status::Ok();
}

std::vector<std::string> IntervalScores::Predictors() const {
  std::set<std::string> names;
  for (const auto& entry : counts_) names.insert(entry.first.first);
  return {names.begin(), names.end()};
}

std::vector<int> IntervalScores::Horizons() const {
  std::set<int> horizons;
  for (const auto& entry : counts_) horizons.insert(entry.first.second);
  return {horizons.begin(), horizons.end()};
}

void AddIntervalColumns(const IntervalScores& scores, nlohmann::json* horizon_table) {
  CHECK(horizon_table != nullptr);
  for (nlohmann::json& entry : *horizon_table) {
    const int k = entry["frames"].get<int>();
    nlohmann::json c50 = nlohmann::json::object(), c95 = nlohmann::json::object();
    nlohmann::json ll = nlohmann::json::object();
    for (const std::string& predictor : scores.Predictors()) {
      const double coverage = scores.Coverage(predictor, k, 0.95);
      if (!std::isfinite(coverage)) continue;
      c50[predictor] = scores.Coverage(predictor, k, 0.5);
      c95[predictor] = coverage;
      ll[predictor] = scores.MeanLogLikelihood(predictor, k);
    }
    if (c95.empty()) continue;
    entry["coverage50"] = c50;
    entry["coverage95"] = c95;
    entry["log_likelihood"] = ll;
  }
}

}  // namespace slds
