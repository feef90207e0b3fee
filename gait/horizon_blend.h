// A per-horizon convex combination of two k-step predictors, with weights fitted on
// held-out predictions.
//
// Within a gait the long-horizon motion is the mean gait cycle: the contact-phase template
// (gait/phase_template.h) holds it at one second where a model's own cycle decays, while
// the model is better over the first steps. The combination
//   yhat_k[t] = w_k a_k[t] + (1 - w_k) b_k[t],
//   w_k = clamp(sum_t <y[t+k] - b_k[t], a_k[t] - b_k[t]> / sum_t |a_k[t] - b_k[t]|^2, 0, 1),
// is the least-squares weight of predictor a against b at horizon k over every held-out
// (t, k) pair added (the training clips' own predictions would favour whichever overfits).
// Between fitted horizons the weight is interpolated linearly in k; outside them the
// nearest fitted weight holds.
//
// Shapes: predictions as everywhere in gait/ (column t predicts truth column t + k, NaN
// where not predicted; pairs with a NaN in either are skipped).
//
//   slds::HorizonBlendFit fit;
//   fit.Add(10, switching_h10, template_h10, y, 10);   // per held-out clip and horizon
//   slds::HorizonBlend blend;
//   SLDS_RETURN_IF_ERROR(fit.Fit(&blend));
//   Eigen::MatrixXd combined = blend.Combine(10, switching_h10, template_h10);
#ifndef SLDS_GAIT_HORIZON_BLEND_H_
#define SLDS_GAIT_HORIZON_BLEND_H_

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "slds/base/status.h"

namespace slds {

struct HorizonBlend {
  std::vector<int> horizons;    // increasing, >= 1
  std::vector<double> weights;  // w_k in [0, 1], the weight of the first predictor
  bool empty() const { return horizons.empty(); }
  // w at horizon k (1 when empty: the first predictor alone).
  double WeightAt(int k) const;
  // w_k a + (1 - w_k) b, column by column; a where b is not predicted.
  Eigen::MatrixXd Combine(int k, const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) const;
  nlohmann::json ToJson() const;
  // Checks shapes, order and ranges; messages start with context.
  static Status FromJson(const nlohmann::json& json, const std::string& context, HorizonBlend* blend);
};

class HorizonBlendFit {
 public:
  // Adds the pairs (t, t + k), t >= first_frame, where both predictions are finite.
  void Add(int horizon, const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const Eigen::MatrixXd& truth,
           int first_frame);
  // One weight per horizon added; fails when nothing was added. A horizon where a and b
  // never differ gets weight 1.
  Status Fit(HorizonBlend* blend) const;
  // Held-out squared errors at horizon k of a alone, b alone and the fitted blend (NaN
  // when the horizon was not added): what the weight buys.
  void Scores(int horizon, double* a_sse, double* b_sse, double* blend_sse) const;

 private:
  struct Sums {
    double cross = 0.0;   // sum <y - b, a - b>
    double gap = 0.0;     // sum |a - b|^2
    double b_sse = 0.0;   // sum |y - b|^2
    double a_sse = 0.0;   // sum |y - a|^2
  };
  std::map<int, Sums> sums_;
};

}  // namespace slds

#endif  // SLDS_GAIT_HORIZON_BLEND_H_
