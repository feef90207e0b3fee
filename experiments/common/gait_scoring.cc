#include "experiments/common/gait_scoring.h"

#include <cstdio>

#include <glog/logging.h>

#include "slds/base/string_printf.h"

namespace slds {

int HeelStrikeTolerance(Gait gait) { return gait == Gait::kWalk ? 4 : 6; }

SwitchScore ScoreHeelStrikes(const std::vector<int>& detected, const std::vector<int>& reference,
                             Gait gait, int frames) {
  SwitchScoreOptions options;
  options.tolerance = HeelStrikeTolerance(gait);
  options.begin = options.tolerance;
  options.end = frames - options.tolerance;
  SwitchScore score;
  // The options are built here from a known gait; only a clip shorter than twice the
  // tolerance could make them invalid, and the detectors refuse such clips first.
  const Status status = ScoreSwitches(detected, reference, options, &score);
  CHECK(status.ok()) << status.message();
  return score;
}

std::string FixedDigits(double value, int digits) { return StringPrintf("%.*f", digits, value); }

}  // namespace slds
