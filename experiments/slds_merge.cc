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
#include "experiments/common/shards.h"
#include "slds/models/model_io.h"

DEFINE_string(inputs, "", "Comma-separated per-shard summary JSON files.");
DEFINE_string(summary_json, "", "Where to write the merged summary.");

int main(int argc, char** argv) {
  slds::ParseFlagsOrExit("Merges per-shard summaries of a sharded sweep.", &argc, &argv);
  slds::RequireFlagsOrExit({});  // its own checks name what is missing
  const std::vector<std::string> inputs = slds::ParseStringListOrExit("inputs", FLAGS_inputs);
  if (inputs.empty()) slds::ExitWithFlagError("inputs", "expected at least one summary file");
  if (FLAGS_summary_json.empty()) slds::ExitWithFlagError("summary_json", "required");
  slds::Outputs outputs;
  outputs.Declare("summary_json", FLAGS_summary_json);
  outputs.OpenOrExit();
  slds::PredictionErrors errors, by_clip;
  slds::IntervalScores intervals;
  bool uncertainty = true;  // every shard carries interval counts and per-clip sums
  nlohmann::json clips = nlohmann::json::array();
  nlohmann::json merged;
  std::vector<nlohmann::json> shards(inputs.size());
  for (size_t s = 0; s < inputs.size(); ++s) {
    slds::ExitIfError(slds::ReadJsonFile(inputs[s], &shards[s]));
    if (!shards[s].is_object() || !shards[s].contains("errors")) {
      slds::ExitWithInputError(inputs[s] + ": not a shard summary (no \"errors\" field)");
    }
  }
  slds::ExitIfError(slds::CheckShardSet(shards, inputs, "slds_evaluate"));
  slds::ExitIfError(slds::CheckShardErrors(shards, inputs, /*same_entries=*/true));
  for (size_t s = 0; s < inputs.size(); ++s) {
    const std::string& path = inputs[s];
    nlohmann::json& shard = shards[s];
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
          item.key() != "seconds" && item.key() != "num_shards") {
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
  outputs.CommitOrExit();
  std::cout << "merged " << inputs.size() << " shards (" << clips.size() << " clips) into "
            << FLAGS_summary_json << "\n";
  return 0;
}
