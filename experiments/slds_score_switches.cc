// slds_score_switches: scores detected switches against reference switches
// (detection/switch_scoring.h, docs/design.md, "Scoring"): one-to-one matching, nearest
// pairs first, within a tolerance; precision, recall, F1 and the signed offset.
//
//   build/bin/walker_simulate --snr_db=40 --summary_json=walk.json --csv_out=walk.csv
//   build/bin/slds_detect --input=walk.csv --summary_json=detected.json
//   build/bin/slds_score_switches --detected=detected.json --reference=walk.json \
//       --tolerance=3 --summary_json=score.json
//
// --detected and --reference each take either a comma list of frames ("10,52,90") or
// a JSON file holding an object with a "switches" array (the summary of slds_detect,
// walker_simulate or slds_learn; --key picks another array name). Summary keys:
// precision, recall, f1, true_positives, false_positives, false_negatives,
// offset_mean, offset_sd, matches ([detected, reference] pairs), tolerance.
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

#include <gflags/gflags.h>

#include "slds/detection/switch_scoring.h"
#include "experiments/common/program.h"
#include "slds/base/file_util.h"
#include "slds/models/model_io.h"

DEFINE_string(detected, "", "Detected switches: comma list of frames, or a JSON summary.");
DEFINE_string(reference, "", "Reference switches: comma list of frames, or a JSON summary.");
DEFINE_string(key, "switches", "Array of frames read from a JSON summary.");
DEFINE_int32(tolerance, 0, "A pair matches when |detected - reference| <= tolerance (frames).");
DEFINE_int32(begin, std::numeric_limits<int>::min(),
             "Unmatched events before this frame are ignored (clip edges).");
DEFINE_int32(end, std::numeric_limits<int>::max(),
             "Unmatched events at or after this frame are ignored (clip edges).");
DEFINE_string(summary_json, "", "Writes the score JSON here.");

namespace {

// A comma list, or (if it names a file that exists or ends in .json) the key array of
// the JSON object in the file.
std::vector<int> ReadFramesOrExit(const std::string& flag, const std::string& value) {
  if (value.empty()) slds::ExitWithFlagError(flag, "expected a comma list of frames or a JSON file");
  const bool json_path = value.size() > 5 && value.substr(value.size() - 5) == ".json";
  std::error_code error;
  if (!json_path && !std::filesystem::exists(value, error)) {
    return slds::ParseIntListOrExit(flag, value);
  }
  nlohmann::json json;
  slds::ExitIfError(slds::ReadJsonFile(value, &json));
  if (!json.is_object() || !json.contains(FLAGS_key) || !json[FLAGS_key].is_array()) {
    slds::ExitWithInputError(value + ": no array \"" + FLAGS_key + "\" in the JSON object");
  }
  std::vector<int> frames;
  for (size_t k = 0; k < json[FLAGS_key].size(); ++k) {
    const nlohmann::json& item = json[FLAGS_key][k];
    // Unsigned 4294967299 would wrap to 3 in an int.
    if (!item.is_number_integer() || item.get<int64_t>() < 0 ||
        item.get<int64_t>() > 1000000000 ||
        (item.is_number_unsigned() && item.get<uint64_t>() > 1000000000u)) {
      slds::ExitWithInputError(value + ": \"" + FLAGS_key + "\"[" + std::to_string(k) +
                               "] is not an integer frame in [0, 1e9]");
    }
    frames.push_back(item.get<int>());
  }
  return frames;
}

}  // namespace

int main(int argc, char** argv) {
  slds::ParseFlagsOrExit("Scores detected switches against reference switches.", &argc, &argv);
  slds::RequireFlagsOrExit({});  // its own checks name what is missing
  if (FLAGS_tolerance < 0) slds::ExitWithFlagError("tolerance", "expected an integer >= 0");
  if (FLAGS_begin > FLAGS_end) slds::ExitWithFlagError("begin", "expected begin <= end");
  slds::Outputs outputs;
  outputs.Declare("summary_json", FLAGS_summary_json);
  outputs.OpenOrExit();
  const std::vector<int> detected = ReadFramesOrExit("detected", FLAGS_detected);
  const std::vector<int> reference = ReadFramesOrExit("reference", FLAGS_reference);
  slds::SwitchScoreOptions options;
  options.tolerance = FLAGS_tolerance;
  options.begin = FLAGS_begin;
  options.end = FLAGS_end;
  slds::SwitchScore score;
  slds::ExitIfError(slds::ScoreSwitches(detected, reference, options, &score));
  nlohmann::json matches = nlohmann::json::array();
  for (const auto& [d, r] : score.matches) matches.push_back({d, r});
  const nlohmann::json summary = {
      {"tolerance", FLAGS_tolerance},           {"precision", score.precision},
      {"recall", score.recall},                 {"f1", score.f1},
      {"true_positives", score.true_positives}, {"false_positives", score.false_positives},
      {"false_negatives", score.false_negatives}, {"offset_mean", score.offset_mean},
      {"offset_sd", score.offset_sd},           {"matches", matches},
      {"detected", detected.size()},            {"reference", reference.size()}};
  slds::WriteSummaryOrExit(FLAGS_summary_json, summary);
  outputs.CommitOrExit();
  std::cout << score.BriefReport() << "\n";
  return 0;
}
