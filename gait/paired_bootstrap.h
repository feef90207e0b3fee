// Paired bootstrap interval of the difference of two RMS errors scored on the same
// units (clips): how sure is "model a beats model b by x degrees"?
//
// Unit u carries the sums of squared errors of both predictors on the same (frame,
// angle) terms, S_a(u), S_b(u), and their number N(u). The statistic over a set of
// units is
//   D = sqrt(sum_u S_a(u) / sum_u N(u)) - sqrt(sum_u S_b(u) / sum_u N(u)),
// i.e. exactly the difference of the pooled RMS errors a report states. A replicate
// draws units with replacement (paired: a unit brings both predictors' sums), and with
// more than one group (subject) it draws in two stages: groups with replacement, then
// units with replacement inside each drawn group, so that the interval also covers
// the variation between people. The interval is the percentile interval of the
// replicates at the given confidence; draws come from base/random.h, so a seed gives
// the same interval everywhere. "Significant" means the interval excludes 0.
//
//   std::vector<slds::PairedUnit> units = {{s_a, s_b, count, "35"}, ...};
//   slds::BootstrapInterval interval;
//   SLDS_RETURN_IF_ERROR(slds::PairedBootstrapRmsDifference(units, {}, &interval));
//   // interval.estimate, interval.lo, interval.hi; interval.Significant()
#ifndef SLDS_GAIT_PAIRED_BOOTSTRAP_H_
#define SLDS_GAIT_PAIRED_BOOTSTRAP_H_

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "slds/base/status.h"
#include "slds/gait/prediction_metrics.h"

namespace slds {

struct PairedUnit {
  double squared_error_a = 0.0;
  double squared_error_b = 0.0;
  double count = 0.0;  // terms in both sums
  std::string group;   // e.g. the subject; "" everywhere: one group
};

struct PairedBootstrapOptions {
  int replicates = 2000;
  uint64_t seed = 1;
  double confidence = 0.95;  // in (0, 1)
  bool IsValid(std::string* error) const;
};

struct BootstrapInterval {
  double estimate = 0.0;  // D on all units
  double lo = 0.0;
  double hi = 0.0;
  int units = 0;
  int groups = 0;
  bool Significant() const { return lo > 0.0 || hi < 0.0; }
};

// Fails on no units, a unit with a negative or non-finite sum or a count <= 0.
Status PairedBootstrapRmsDifference(const std::vector<PairedUnit>& units,
                                    const PairedBootstrapOptions& options,
                                    BootstrapInterval* interval);

// The units of a comparison from kept sums (gait/prediction_metrics.h): unit u pairs
// the sums of predictor names a and b (e.g. "switching|CLIP" and "linear|CLIP") at the
// horizon, over all frames or those near switches. Pairs where either has no terms,
// or the two were scored on different numbers of terms, are left out (not paired).
struct PairedNames {
  std::string a, b;
  std::string group;
};
std::vector<PairedUnit> PairedUnits(const PredictionErrors& errors,
                                    const std::vector<PairedNames>& pairs, int horizon,
                                    bool near_switches);

// Adds "switching_minus_<other>_ci": [lo, hi] and "switching_minus_<other>" to every
// entry of a HorizonTable list (gait/prediction_metrics.h), for each other predictor,
// from per-clip sums named "PREDICTOR|CLIP" (the group of a clip: its name up to the
// first '_', the CMU subject).
Status AddComparisonIntervals(const PredictionErrors& by_clip, const std::vector<std::string>& others,
                              const PairedBootstrapOptions& options, nlohmann::json* horizon_table);

}  // namespace slds

#endif  // SLDS_GAIT_PAIRED_BOOTSTRAP_H_
