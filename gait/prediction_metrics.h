// k-step-ahead prediction errors (docs/design.md, "Scoring") and the plain predictors.
//
// A "prediction" at horizon k is a matrix P with the shape of the data y (channels x
// T): column t predicts y[:, t + k] from y[:, 0..t]; NaN marks frames not predicted.
// Errors are RMS over every predicted frame and channel, in the data's units (degrees
// for joint angles). Errors are kept as sums of squares and counts per clip, so shards
// of a sweep merge exactly.
//
//   std::vector<Eigen::MatrixXd> zero = slds::ZeroVelocityPredictions(angles, {1, 10});
//   slds::PredictionErrors errors;
//   errors.Add("zero_velocity", 10, zero[1], angles, first_frame, near_switch_mask);
//   double rms = errors.Rms("zero_velocity", 10, /*near_switches=*/false);
#ifndef SLDS_GAIT_PREDICTION_METRICS_H_
#define SLDS_GAIT_PREDICTION_METRICS_H_

#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "slds/base/status.h"

namespace slds {

// y[t + k] predicted by y[t] (repeat the last frame).
std::vector<Eigen::MatrixXd> ZeroVelocityPredictions(const Eigen::MatrixXd& y,
                                                     const std::vector<int>& horizons);

// The previous-stride copy: y[t + k] predicted by y[t + k - j P], j the smallest
// integer with t + k - j P <= t, where the stride period P is estimated from y[0..t]
// alone: the lag in [min_period, max_period] minimizing the mean squared difference
// between the last `window` frames and the frames P before them (window = max(P, 30)).
// Until t allows min_period + 30 frames of history it repeats the last frame.
// period_features (channels x T, e.g. PCA components) is what the period is estimated
// on; the copy itself is of y.
std::vector<Eigen::MatrixXd> PreviousStridePredictions(const Eigen::MatrixXd& y,
                                                       const Eigen::MatrixXd& period_features,
                                                       const std::vector<int>& horizons,
                                                       int min_period, int max_period);

// Frames within +-radius of any switch (true) - the windows where contact matters.
std::vector<bool> NearSwitchMask(int frames, const std::vector<int>& switches, int radius);

// Sums of squared errors per (predictor, horizon), overall and near switches.
class PredictionErrors {
 public:
  struct Sums {
    double squared_error = 0.0;
    double count = 0.0;  // number of (frame, channel) terms
    double near_squared_error = 0.0;
    double near_count = 0.0;
  };

  // Adds the errors of prediction (column t predicts truth column t + k) for every t
  // >= first_frame with t + k < T and a non-NaN prediction. near marks target frames
  // (t + k) that count as near a switch (may be empty).
  void Add(const std::string& predictor, int horizon, const Eigen::MatrixXd& prediction,
           const Eigen::MatrixXd& truth, int first_frame, const std::vector<bool>& near);

  // NaN when nothing was added.
  double Rms(const std::string& predictor, int horizon, bool near_switches) const;

  void Merge(const PredictionErrors& other);
  // The same sums with every predictor name mapped through rename (names that map to
  // the same new name are summed).
  PredictionErrors Renamed(const std::function<std::string(const std::string&)>& rename) const;
  nlohmann::json ToJson() const;
  static Status FromJson(const nlohmann::json& json, PredictionErrors* errors);

  std::vector<std::string> Predictors() const;
  std::vector<int> Horizons() const;
  // The sums of (predictor, horizon), nullptr when nothing was added.
  const Sums* Find(const std::string& predictor, int horizon) const;

 private:
  std::map<std::pair<std::string, int>, Sums> sums_;
};

// The summary lists of the slds_evaluate contract: [{"frames": k, "<predictor>": rms,
// ...}, ...] for every horizon, over all predicted frames or (near_switches) only the
// frames near switches. Predictors without data at a horizon are left out.
nlohmann::json HorizonTable(const PredictionErrors& errors, bool near_switches);

}  // namespace slds

#endif  // SLDS_GAIT_PREDICTION_METRICS_H_
