// Scoring detected switches against reference switches (docs/design.md, "Scoring").
//
// Matching is one to one, nearest pairs first: every pair (d, r) with |d - r| <=
// tolerance is a candidate; candidates are taken in order of increasing |d - r| (ties:
// earlier reference, then earlier detection) while neither member is used. Then
//
//   precision = TP / (TP + FP),  recall = TP / (TP + FN),  F1 = 2 TP / (2 TP + FP + FN)
//
// (each is 1 when its denominator is 0: nothing detected and nothing to detect is a
// perfect score), and the signed offset d - r of the matched pairs has a mean and a
// standard deviation (population). Matching uses every event; an unmatched detection
// or reference outside [begin, end) is ignored, so a clip's edges, where the reference
// cannot exist, do not count as misses or false alarms (a matched pair always counts).
//
//   slds::SwitchScoreOptions options;
//   options.tolerance = 4;
//   slds::SwitchScore score;
//   slds::Status status = slds::ScoreSwitches({10, 52, 90}, {11, 50}, options, &score);
//   // score.true_positives = 2, score.false_positives = 1, score.f1 = 0.8.
#ifndef SLDS_DETECTION_SWITCH_SCORING_H_
#define SLDS_DETECTION_SWITCH_SCORING_H_

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "slds/base/status.h"

namespace slds {

struct SwitchScoreOptions {
  int tolerance = 0;  // frames; a pair matches when |detected - reference| <= tolerance
  int begin = std::numeric_limits<int>::min();  // frames outside [begin, end) ignored
  int end = std::numeric_limits<int>::max();
  bool IsValid(std::string* error) const;
};

struct SwitchScore {
  int true_positives = 0;
  int false_positives = 0;
  int false_negatives = 0;
  double precision = 1.0;
  double recall = 1.0;
  double f1 = 1.0;
  double offset_mean = 0.0;  // mean of detected - reference over matched pairs
  double offset_sd = 0.0;
  std::vector<std::pair<int, int>> matches;  // (detected, reference) frames
  std::string BriefReport() const;
};

// Inputs need not be sorted. Options that are not valid (a negative tolerance, begin >
// end) give an error naming the option and leave score unchanged.
Status ScoreSwitches(const std::vector<int>& detected, const std::vector<int>& reference,
                     const SwitchScoreOptions& options, SwitchScore* score);

}  // namespace slds

#endif  // SLDS_DETECTION_SWITCH_SCORING_H_
