// Predictive intervals of the gait predictions in joint-angle degrees, and how often
// held-out truths fall inside them.
//
// The models predict PCA components y = U' (a - mean) (gait/gait_model.h) with a
// predictive covariance M (models/predictive_covariance.h: Kalman recursion, and for
// the switching model a mixture over the next contact's time). A held-out angle vector
// differs from the reconstructed prediction U yhat + mean by U (y - yhat) plus the part
// of a that the q components cannot represent, r = (I - U U')(a - mean). Treating the
// two as independent, the predictive variance of angle i is
//   s_i^2 = u_i' M u_i + v_i,
// u_i' the i-th row of U and v_i the PCA floor's residual variance of angle i, which
// the model file keeps (estimated by leave-one-clip-out PCA on the training clips: the
// training clips' own residuals are smaller than a new clip's). Intervals are Gaussian
// marginals, prediction +- z_p s_i (z = 0.674 for 50 %, 1.960 for 95 %), or, with a
// held-out calibration in the model file (gait/interval_calibration.h), prediction +-
// q_p(k) s_i with q_p(k) the p-quantile of |e| / s on clips left out of the fit.
//
// IntervalScores counts, per (predictor, horizon), the (frame, angle) truths inside the
// central intervals of nominal levels 10 %, 20 %, ..., 90 %, 95 %, 99 %, and sums the
// Gaussian log-likelihood log N(a_i; prediction_i, s_i^2) (nats per angle).
//
//   std::map<std::string, std::vector<Eigen::MatrixXd>> sds;
//   SLDS_RETURN_IF_ERROR(slds::PredictiveSds(model, y, switches, modes, {1, 10},
//                                            switching_options, &sds));
//   slds::IntervalScores scores;
//   scores.Add("switching", 10, prediction_h10, sds["switching_sd"][1], angles, 10);
//   double c95 = scores.Coverage("switching", 10, 0.95);
#ifndef SLDS_GAIT_PREDICTIVE_INTERVALS_H_
#define SLDS_GAIT_PREDICTIVE_INTERVALS_H_

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "slds/base/status.h"
#include "slds/gait/gait_model.h"
#include "slds/gait/interval_calibration.h"
#include "slds/models/switching_predictor.h"

namespace slds {

// Per-angle variance of the PCA reconstruction residual (I - U U')(a - mean) of clips
// that took no part in the PCA: for each clip c, the PCA with q components of the other
// clips, residual variance on c; averaged over all frames (one clip: its own PCA).
// angles: channels x T_c per clip. With more than max_folds clips the clips are dealt
// into max_folds folds (clip c into fold c mod max_folds) and each fold is held out in
// turn, so that the cost stays max_folds PCA fits, linear in the frames (one PCA per
// clip made learning quadratic in the number of clips); up to max_folds clips it is
// leave-one-clip-out exactly.
Status LeaveOneClipOutPcaResidualVariance(const std::vector<Eigen::MatrixXd>& angles,
                                          int components, Eigen::VectorXd* variance,
                                          int max_folds = 10);

// Predictive standard deviations in degrees of the switching and linear predictions of
// one clip: (*sds)["switching_sd"] and (*sds)["linear_sd"], one channels x T matrix per
// horizon (column t: the prediction of frame t + k; NaN where not predicted). y are the
// clip's PCA components, switches and segment_modes its segmentation.
Status PredictiveSds(const GaitModel& model, const Eigen::MatrixXd& y,
                     const std::vector<int>& switches, const std::vector<int>& segment_modes,
                     const std::vector<int>& horizons,
                     const SwitchingPredictorOptions& switching_options,
                     std::map<std::string, std::vector<Eigen::MatrixXd>>* sds);

// Coverage counts and log-likelihood sums per (predictor, horizon); exact to merge.
class IntervalScores {
 public:
  // The nominal central-interval levels counted.
  static const std::vector<double>& Levels();

  // For every start frame t >= first_frame with t + k < T and a finite prediction and
  // positive sd: each angle's truth a(i, t + k) against prediction(i, t) +- q sd(i, t),
  // q per level the Gaussian z (half_widths empty) or half_widths (one per level, e.g.
  // IntervalCalibration::HalfWidths(k) of gait/interval_calibration.h). The
  // log-likelihood stays the Gaussian one of sd.
  void Add(const std::string& predictor, int horizon, const Eigen::MatrixXd& prediction,
           const Eigen::MatrixXd& sd, const Eigen::MatrixXd& truth, int first_frame,
           const std::vector<double>& half_widths = {});

  // Share of truths inside the central interval of the given level (one of Levels());
  // NaN when nothing was added.
  double Coverage(const std::string& predictor, int horizon, double level) const;
  // Mean log-likelihood per (frame, angle), nats.
  double MeanLogLikelihood(const std::string& predictor, int horizon) const;

  void Merge(const IntervalScores& other);
  nlohmann::json ToJson() const;
  static Status FromJson(const nlohmann::json& json, IntervalScores* scores);
  std::vector<std::string> Predictors() const;
  std::vector<int> Horizons() const;

 private:
  struct Counts {
    std::vector<double> inside;  // per level
    double count = 0.0;
    double log_likelihood = 0.0;
  };
  std::map<std::pair<std::string, int>, Counts> counts_;
};

// Adds "coverage50", "coverage95" and "log_likelihood" objects ({"switching": x,
// "linear": y, ...}) to every entry of a HorizonTable list (gait/prediction_metrics.h)
// for which scores have data.
void AddIntervalColumns(const IntervalScores& scores, nlohmann::json* horizon_table);

}  // namespace slds

#endif  // SLDS_GAIT_PREDICTIVE_INTERVALS_H_
