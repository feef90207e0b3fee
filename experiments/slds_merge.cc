// Merges the per-shard summaries of a sharded sweep (slds_evaluate, and any program
// whose summary carries an "errors" list of sums) into one summary, exactly as a
// single run over all clips would have written it.
//
//   slds_evaluate --model=m.json --data_dir=clips --shard_index=0 --num_shards=4 \
//       --summary_json=shard0.json      # ... one per shard (Slurm array, GNU parallel)
//   slds_merge --inputs=shard0.json,shard1.json,shard2.json,shard3.json \
//       --summary_json=all.json
#include <iostream>

#include <gflags/gflags.h>

#include "slds/gait/paired_bootstrap.h"
#include "slds/gait/prediction_metrics.h"
#include "slds/gait/predictive_intervals.h"
#include "experiments/common/program.h"
#include "slds/models/model_io.h"

DEFINE_string(inputs, "", "Comma-separated per-shard summary JSON files.");
DEFINE_string(summary_json, "", "Where to write the merged summary.");

int main(int argc, char** argv) {
  slds::ParseFlagsOrExit("Merges per-shard summaries of a sharded sweep.", &argc, &argv);
  const std::vector<std::string> inputs = slds::ParseStringListOrExit("inputs", FLAGS_inputs);
  if (inputs.empty()) slds::ExitWithFlagError("inputs", "expected at least one summary file");
  if (FLAGS_summary_json.empty()) slds::ExitWithFlagError("summary_json", "required");
  slds::PredictionErrors errors, by_clip;
  slds::IntervalScores intervals;
  bool uncertainty = true;  // every shard carries interval counts and per-clip sums
  nlohmann::json clips = nlohmann::json::array();
  nlohmann::json merged;
  for (const std::string& path : inputs) {
    nlohmann::json shard;
    slds::ExitIfError(slds::ReadJsonFile(path, &shard));
    if (!shard.is_object() || !shard.contains("errors")) {
      slds::ExitWithInputError(path + ": not a shard summary (no \"errors\" field)");
    }
    slds::PredictionErrors shard_errors;
    slds::ExitIfError(slds::PredictionErrors::FromJson(shard["errors"], &shard_errors)
                          .WithContext(path));
    errors.Merge(shard_errors);
    if (shard.contains("intervals") && shard.contains("errors_by_clip")) {
      slds::IntervalScores shard_intervals;
      slds::PredictionErrors shard_by_clip;
      slds::ExitIfError(slds::IntervalScores::FromJson(shard["intervals"], &shard_intervals).WithContext(path));
      slds::ExitIfError(slds::PredictionErrors::FromJson(shard["errors_by_clip"], &shard_by_clip).WithContext(path));
      intervals.Merge(shard_intervals);
      by_clip.Merge(shard_by_clip);
    } else {
      uncertainty = false;
    }
    if (shard.contains("clips") && shard["clips"].is_array()) {
      for (const nlohmann::json& clip : shard["clips"]) clips.push_back(clip);
    }
    // Keys that are the same for every shard (model, horizons asked for) are kept.
    for (const auto& item : shard.items()) {
      if (item.key() != "errors" && item.key() != "clips" && item.key() != "horizons" &&
          item.key() != "horizons_near_switches" && item.key() != "shard_index" &&
          item.key() != "intervals" && item.key() != "errors_by_clip" &&
          item.key() != "seconds") {
        merged[item.key()] = item.value();
      }
    }
  }
  merged["num_shards_merged"] = inputs.size();
  merged["clips"] = clips;
  merged["errors"] = errors.ToJson();
  nlohmann::json horizons = slds::HorizonTable(errors, false);
  if (uncertainty) {
    // Coverage and the comparisons' intervals as one run over all clips gives them.
    slds::PairedBootstrapOptions bootstrap;
    if (merged.contains("bootstrap")) {
      bootstrap.replicates = merged["bootstrap"].value("replicates", bootstrap.replicates);
      bootstrap.seed = merged["bootstrap"].value("seed", bootstrap.seed);
    }
    std::string error;
    if (!bootstrap.IsValid(&error)) slds::ExitWithInputError("bootstrap settings: " + error);
    slds::AddIntervalColumns(intervals, &horizons);
    slds::ExitIfError(slds::AddComparisonIntervals(by_clip, {"linear", "var"}, bootstrap, &horizons));
    merged["intervals"] = intervals.ToJson();
    merged["errors_by_clip"] = by_clip.ToJson();
  }
  merged["horizons"] = horizons;
  merged["horizons_near_switches"] = slds::HorizonTable(errors, true);
  slds::WriteSummaryOrExit(FLAGS_summary_json, merged);
  std::cout << "merged " << inputs.size() << " shards (" << clips.size() << " clips) into "
            << FLAGS_summary_json << "\n";
  return 0;
}
