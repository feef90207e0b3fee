// Heel-strike scoring shared by the detection evaluations: the tolerance per gait (+-4
// frames for walks, +-6 for runs) with the clip edges ignored (docs/design.md, "Scoring"), and
// fixed-digit formatting for the tables.
//
//   slds::SwitchScore score = slds::ScoreHeelStrikes(detected, reference, slds::Gait::kRun, T);
#ifndef SLDS_EXPERIMENTS_COMMON_GAIT_SCORING_H_
#define SLDS_EXPERIMENTS_COMMON_GAIT_SCORING_H_

#include <string>
#include <vector>

#include "slds/detection/gait_events.h"
#include "slds/detection/switch_scoring.h"

namespace slds {

int HeelStrikeTolerance(Gait gait);

// Detected against reference heel strikes of a clip of `frames` frames; unmatched
// events within the tolerance of either end are ignored.
SwitchScore ScoreHeelStrikes(const std::vector<int>& detected, const std::vector<int>& reference,
                             Gait gait, int frames);

// printf("%.*f").
std::string FixedDigits(double value, int digits = 2);

}  // namespace slds

#endif  // SLDS_EXPERIMENTS_COMMON_GAIT_SCORING_H_
