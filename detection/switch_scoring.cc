#include "slds/detection/switch_scoring.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <tuple>

#include <glog/logging.h>

#include "slds/base/option_checks.h"

namespace slds {

bool SwitchScoreOptions::IsValid(std::string* error) const {
  if (tolerance < 0) {
    return InvalidOption(error, "tolerance must be >= 0 frames, got " + std::to_string(tolerance));
  }
  if (begin > end) return InvalidOption(error, "scoring range must have begin <= end");
  return true;
}

std::string SwitchScore::BriefReport() const {
  std::ostringstream out;
  out << "TP " << true_positives << " FP " << false_positives << " FN " << false_negatives
      << "  precision " << precision << " recall " << recall << " F1 " << f1
      << "  offset " << offset_mean << " +- " << offset_sd;
  return out.str();
}

Status ScoreSwitches(const std::vector<int>& detected_in, const std::vector<int>& reference_in,
                     const SwitchScoreOptions& options, SwitchScore* score_out) {
  CHECK(score_out != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("switch scoring options: " + error);
  std::vector<int> detected = detected_in, reference = reference_in;
  std::sort(detected.begin(), detected.end());
  std::sort(reference.begin(), reference.end());
  // Candidate pairs (distance, reference index, detection index).
  std::vector<std::tuple<int, int, int>> candidates;
  size_t first = 0;
  for (size_t r = 0; r < reference.size(); ++r) {
    while (first < detected.size() && detected[first] < reference[r] - options.tolerance) {
      ++first;
    }
    for (size_t d = first;
         d < detected.size() && detected[d] <= reference[r] + options.tolerance; ++d) {
      candidates.emplace_back(std::abs(detected[d] - reference[r]), static_cast<int>(r),
                              static_cast<int>(d));
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<bool> used_detection(detected.size(), false);
  std::vector<bool> used_reference(reference.size(), false);
  SwitchScore score;
  for (const auto& [distance, r, d] : candidates) {
    (void)distance;
    if (used_reference[r] || used_detection[d]) continue;
    used_reference[r] = used_detection[d] = true;
    score.matches.emplace_back(detected[d], reference[r]);
  }
  std::sort(score.matches.begin(), score.matches.end(),
            [](const std::pair<int, int>& a, const std::pair<int, int>& b) {
              return a.second < b.second;
            });
  // Unmatched events outside [begin, end) are ignored; matched pairs always count.
  const auto inside = [&](int frame) { return frame >= options.begin && frame < options.end; };
  const int tp = static_cast<int>(score.matches.size());
  score.true_positives = tp;
  for (size_t d = 0; d < detected.size(); ++d) {
    if (!used_detection[d] && inside(detected[d])) ++score.false_positives;
  }
  for (size_t r = 0; r < reference.size(); ++r) {
    if (!used_reference[r] && inside(reference[r])) ++score.false_negatives;
  }
  score.precision = tp + score.false_positives == 0
                        ? 1.0
                        : static_cast<double>(tp) / (tp + score.false_positives);
  score.recall = tp + score.false_negatives == 0
                     ? 1.0
                     : static_cast<double>(tp) / (tp + score.false_negatives);
  const int denominator = 2 * tp + score.false_positives + score.false_negatives;
  score.f1 = denominator == 0 ? 1.0 : 2.0 * tp / denominator;
  if (tp > 0) {
    double sum = 0.0, sum_squares = 0.0;
    for (const auto& [d, r] : score.matches) {
      sum += d - r;
      sum_squares += static_cast<double>(d - r) * (d - r);
    }
    score.offset_mean = sum / tp;
    score.offset_sd =
        std::sqrt(std::max(0.0, sum_squares / tp - score.offset_mean * score.offset_mean));
  }
  *score_out = std::move(score);
  return Status::Ok();
}

}  // namespace slds
