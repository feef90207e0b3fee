#include "experiments/common/gait_scoring.h"

#include <cstdio>

namespace slds {

int HeelStrikeTolerance(Gait gait) { return gait == Gait::kWalk ? 4 : 6; }

SwitchScore ScoreHeelStrikes(const std::vector<int>& detected, const std::vector<int>& reference,
                             Gait gait, int frames) {
  SwitchScoreOptions options;
  options.tolerance = HeelStrikeTolerance(gait);
  options.begin = options.tolerance;
  options.end = frames - options.tolerance;
  return ScoreSwitches(detected, reference, options);
}

std::string FixedDigits(double value, int digits) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.*f", digits, value);
  return buffer;
}

}  // namespace slds
