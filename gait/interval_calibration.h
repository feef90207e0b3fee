// Held-out calibration of the predictive intervals (gait/predictive_intervals.h): per
// horizon and nominal level, the half-width of the central interval in units of the
// model's predictive standard deviation, learned on clips the predictor did not see.
//
// The Gaussian intervals prediction +- z_p s (s from the Kalman predictive covariance
// plus the PCA floor) were calibrated before the default predictor carried the residual
// outside its subspace and ran on the components minus their last-cycle mean: its
// held-out errors are smaller than s says at short horizons and heavier-tailed than a
// Gaussian. So at learning time each fold of the training clips is held out in turn, the
// switching modes are refitted on the other clips (the closed-form VAR modes: cheap), and
// the held-out clips are predicted exactly as the evaluation does (EvaluateGaitClip with
// the default options). Every scored (frame t, angle i) term at horizon k gives the
// standardized error z = (a_i[t + k] - prediction_i) / s_i, and
//   q_p(k) = the p-quantile of |z| over the held-out terms at k,
// one number per nominal level p (not one variance scale: the tails are not Gaussian).
// The intervals are then prediction +- q_p(k) s. Between learned horizons k_j < k < k_j+1
// q_p is interpolated linearly in k; below the first and above the last learned horizon
// it is the end value.
//
// Model file key (gait/gait_model.h): "interval_calibration": {"version": 1,
// "predictor": "switching", "folds": "clip", "fold_count": 5, "horizons": [...],
// "levels": [...], "half_widths": [[one per level] per horizon], "terms": [per horizon]}.
// A file without it keeps the Gaussian intervals (z_p).
//
//   slds::IntervalCalibration calibration;
//   SLDS_RETURN_IF_ERROR(slds::FitIntervalCalibration({1, 10}, abs_z, &calibration));
//   std::vector<double> q = calibration.HalfWidths(20);  // per IntervalLevels() entry
#ifndef SLDS_GAIT_INTERVAL_CALIBRATION_H_
#define SLDS_GAIT_INTERVAL_CALIBRATION_H_

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "slds/base/status.h"

namespace slds {

// The nominal central-interval levels: 10 %, 20 %, ..., 90 %, 95 %, 99 %.
const std::vector<double>& IntervalLevels();
// The standard normal quantiles z_p of (1 + p) / 2 for IntervalLevels().
const std::vector<double>& GaussianHalfWidths();

struct IntervalCalibration {
  static constexpr int kVersion = 1;
  std::string predictor = "switching";  // the predictor whose intervals it calibrates
  std::string folds;                    // "clip" or "subject": what a fold held out
  int fold_count = 0;
  std::vector<int> horizons;            // ascending, >= 1
  // half_widths[h][l]: q of IntervalLevels()[l] at horizons[h]; ascending in l.
  std::vector<std::vector<double>> half_widths;
  std::vector<double> terms;            // held-out (frame, angle) terms per horizon

  bool empty() const { return horizons.empty(); }
  // q_p(k) for every level of IntervalLevels() (interpolated, see above); empty(): the
  // Gaussian z_p.
  std::vector<double> HalfWidths(int horizon) const;
  bool IsValid(std::string* error) const;
  nlohmann::json ToJson() const;
  // Messages start with what (e.g. "field interval_calibration").
  static Status FromJson(const nlohmann::json& json, const std::string& what,
                         IntervalCalibration* calibration);
};

// From |z| samples per horizon (abs_z[h] for horizons[h]; each needs >= 1 finite value):
// the quantile of every level (the order statistic at ceil(p n), the smallest q with at
// least p n samples <= q, so that the held-out share inside is at least p).
Status FitIntervalCalibration(const std::vector<int>& horizons, std::vector<std::vector<double>> abs_z,
                              IntervalCalibration* calibration);

}  // namespace slds

#endif  // SLDS_GAIT_INTERVAL_CALIBRATION_H_
