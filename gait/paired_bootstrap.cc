#include "slds/gait/paired_bootstrap.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include <glog/logging.h>

#include "slds/base/option_checks.h"
#include "slds/base/random.h"

namespace slds {
namespace {

struct Totals {
  double a = 0.0, b = 0.0, count = 0.0;
  void Add(const PairedUnit& u) {
    a += u.squared_error_a;
    b += u.squared_error_b;
    count += u.count;
  }
  double Difference() const { return std::sqrt(a / count) - std::sqrt(b / count); }
};

// Percentile of sorted values by linear interpolation (type 7).
double Percentile(const std::vector<double>& sorted, double p) {
  const double position = p * (sorted.size() - 1);
  const size_t below = static_cast<size_t>(std::floor(position));
  const size_t above = std::min(below + 1, sorted.size() - 1);
  const double fraction = position - below;
  return sorted[below] * (1.0 - fraction) + sorted[above] * fraction;
}

}  // namespace

bool PairedBootstrapOptions::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  if (replicates < 10) {
    return InvalidOption(error, "replicates must be >= 10, got " + std::to_string(replicates));
  }
  if (!(confidence > 0.0 && confidence < 1.0)) {
    return InvalidOption(error, "confidence must lie in (0, 1)");
  }
  return true;
}

Status PairedBootstrapRmsDifference(const std::vector<PairedUnit>& units,
                                    const PairedBootstrapOptions& options,
                                    BootstrapInterval* interval) {
  CHECK(interval != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("paired bootstrap: " + error);
  if (units.empty()) return Status::Error("paired bootstrap: no units");
  std::map<std::string, std::vector<int>> by_group;
  Totals all;
  for (size_t u = 0; u < units.size(); ++u) {
    const PairedUnit& unit = units[u];
    if (!std::isfinite(unit.squared_error_a) || !std::isfinite(unit.squared_error_b) ||
        unit.squared_error_a < 0.0 || unit.squared_error_b < 0.0 || !(unit.count > 0.0) ||
        !std::isfinite(unit.count)) {
      return Status::Error("paired bootstrap: unit " + std::to_string(u) +
                           " needs finite sums >= 0 and a count > 0");
    }
    by_group[unit.group].push_back(static_cast<int>(u));
    all.Add(unit);
  }
  std::vector<const std::vector<int>*> groups;
  for (const auto& entry : by_group) groups.push_back(&entry.second);
  const int G = static_cast<int>(groups.size());
  std::mt19937_64 generator(options.seed);
  std::vector<double> replicates;
  replicates.reserve(options.replicates);
  for (int r = 0; r < options.replicates; ++r) {
    Totals totals;
    for (int g = 0; g < G; ++g) {
      const std::vector<int>& members = *groups[G == 1 ? 0 : DrawIndex(G, &generator)];
      const int size = static_cast<int>(members.size());
      for (int k = 0; k < size; ++k) totals.Add(units[members[DrawIndex(size, &generator)]]);
    }
    replicates.push_back(totals.Difference());
  }
  std::sort(replicates.begin(), replicates.end());
  const double tail = 0.5 * (1.0 - options.confidence);
  BootstrapInterval result;
  result.estimate = all.Difference();
  result.lo = Percentile(replicates, tail);
  result.hi = Percentile(replicates, 1.0 - tail);
  result.units = static_cast<int>(units.size());
  result.groups = G;
  *interval = result;
  return Status::Ok();
}

std::vector<PairedUnit> PairedUnits(const PredictionErrors& errors,
                                    const std::vector<PairedNames>& pairs, int horizon,
                                    bool near_switches) {
  std::vector<PairedUnit> units;
  for (const PairedNames& names : pairs) {
    const PredictionErrors::Sums* sa = errors.Find(names.a, horizon);
    const PredictionErrors::Sums* sb = errors.Find(names.b, horizon);
    if (sa == nullptr || sb == nullptr) continue;
    const double na = near_switches ? sa->near_count : sa->count;
    const double nb = near_switches ? sb->near_count : sb->count;
    if (!(na > 0.0) || na != nb) continue;
    PairedUnit unit;
    unit.squared_error_a = near_switches ? sa->near_squared_error : sa->squared_error;
    unit.squared_error_b = near_switches ? sb->near_squared_error : sb->squared_error;
    unit.count = na;
    unit.group = names.group;
    units.push_back(unit);
  }
  return units;
}

Status AddComparisonIntervals(const PredictionErrors& by_clip, const std::vector<std::string>& others,
                              const PairedBootstrapOptions& options, nlohmann::json* horizon_table) {
  CHECK(horizon_table != nullptr);
  const std::string prefix = "switching|";
  std::vector<std::string> clips;
  for (const std::string& name : by_clip.Predictors()) {
    if (name.compare(0, prefix.size(), prefix) == 0) clips.push_back(name.substr(prefix.size()));
  }
  for (nlohmann::json& entry : *horizon_table) {
    const int k = entry["frames"].get<int>();
    for (const std::string& other : others) {
      std::vector<PairedNames> pairs;
      for (const std::string& clip : clips) {
        pairs.push_back({prefix + clip, other + "|" + clip, clip.substr(0, clip.find('_'))});
      }
      const std::vector<PairedUnit> units = PairedUnits(by_clip, pairs, k, false);
      if (units.empty()) continue;
      BootstrapInterval ci;
      SLDS_RETURN_IF_ERROR(PairedBootstrapRmsDifference(units, options, &ci));
      entry["switching_minus_" + other + "_ci"] = {ci.lo, ci.hi};
      entry["switching_minus_" + other] = ci.estimate;
    }
  }
  return Status::Ok();
}

}  // namespace slds
