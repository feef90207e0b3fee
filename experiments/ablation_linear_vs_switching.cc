// ablation_linear_vs_switching: what switching buys over one linear model (the paper's
// Figure 5, and more), leave-one-clip-out (or, --protocol=subject, leave-one-subject-out)
// within each gait.
//
//   build/bin/ablation_linear_vs_switching --data_dir=data/cmu --output_dir=results/ablation
//   build/bin/ablation_linear_vs_switching --protocol=subject \
//       --data_dir=../shared/data/cmu,../shared/data/cmu_more --output_dir=results/ablation_loso
//   build/bin/ablation_linear_vs_switching --flagfile=experiments/flags/ablation_segmentation.flags
//
// Variants (--variants, comma list; empty: all): default, no_refine, switching_iters10,
// subspace_per_mode, no_reset_map, refine_switch_times, paper, hip_extremum, reference,
// four_modes, n4, n8, n16 (experiments/common/ablation.h).
// Writes OUTPUT_DIR/ablation.csv, ablation.md and PNG figures.
//
// Scale-out: --shard_index=j --num_shards=N runs every N-th job and writes only the
// shard summary (--summary_json); then --report_from=s0.json,s1.json,... merges the
// shards and writes the report, identical to a single run (sums of squares merge exactly).
#include <iostream>

#include <gflags/gflags.h>

#include "experiments/common/ablation.h"
#include "slds/gait/gait_data.h"
#include "experiments/common/program.h"
#include "experiments/common/shards.h"
#include "slds/models/model_io.h"

DEFINE_string(data_dir, "data/cmu", "Folder (or comma list of folders) of AMC clips, each with SUBJECT.asf.");
DEFINE_string(protocol, "clip",
              "Held-out unit: clip (leave-one-clip-out within each gait) or subject "
              "(leave-one-subject-out: learn from the other people, score each clip of the held-out one).");
DEFINE_string(inputs, "", "Instead of --data_dir: comma-separated AMC clips.");
DEFINE_string(asf, "", "ASF of every --inputs clip (empty: SUBJECT.asf next to each).");
DEFINE_string(variants, "", "Comma-separated variants (empty: all).");
DEFINE_int32(state_dim, 12, "State dimension of the default model.");
DEFINE_int32(pca_components, 8, "PCA components.");
DEFINE_int32(max_iterations, 10, "Ceres iterations per continuous step.");
DEFINE_string(residual_carry, "adaptive",
              "What model predictions add outside their PCA subspace: none, last, window_mean or adaptive "
              "(gait/gait_pipeline.h GaitEvaluateOptions).");
DEFINE_double(subspace_offset_cycles, 1.0,
              "Model predictors run on the components minus their mean over this many "
              "recent mean gait cycles and add it back (0: off; GaitEvaluateOptions).");
DEFINE_bool(clock_diagnostics, false,
            "Also score the switching predictor with each contact schedule (gait/contact_clock.h).");
DEFINE_string(horizons, "1,10,20,40,48,120", "Prediction horizons in frames.");
DEFINE_string(interval_folds, "clip",
              "Folds of the learner's interval calibration (GaitLearnOptions::interval_folds): "
              "clip, subject or auto.");
DEFINE_double(run_speed_mps, 2.2, "Clips with a mean root speed above this are runs.");
DEFINE_string(output_dir, "",
              "Report folder (required unless --num_shards > 1; e.g. results/ablation).");
DEFINE_int32(shard_index, 0, "This shard's index in [0, num_shards).");
DEFINE_int32(num_shards, 1, "Number of shards of the job list.");
DEFINE_string(report_from, "", "Comma-separated shard summaries: merge them and write the report.");
DEFINE_string(summary_json, "", "Summary JSON (the shard summary when sharded).");

namespace {

// A sweep in which every job failed (e.g. more PCA components than channels) has no
// result: exit 2 with the first job's reason.
void ExitIfAllJobsFailed(const nlohmann::json& summary) {
  const bool none_learned = !summary.contains("learn_seconds") || summary["learn_seconds"].empty();
  if (none_learned && summary.contains("failures") && summary["failures"].is_array() &&
      !summary["failures"].empty()) {
    const nlohmann::json& first = summary["failures"][0];
    slds::ExitWithInputError(
        "all " + std::to_string(summary["failures"].size()) + " ablation jobs failed; the first (" +
        first.value("variant", std::string()) + "): " + first.value("error", std::string()));
  }
}

}  // namespace

int main(int argc, char** argv) {
  slds::ParseFlagsOrExit("Ablation of linear vs switching gait models.", &argc, &argv);
  slds::RequireFlagsOrExit({});
  slds::AblationOptions options;
  options.base.state_dim = FLAGS_state_dim;
  options.base.pca_components = FLAGS_pca_components;
  options.base.max_iterations = FLAGS_max_iterations;
  options.base.interval_folds = FLAGS_interval_folds;
  options.evaluate.horizons = slds::ParseIntListOrExit("horizons", FLAGS_horizons);
  for (int k : options.evaluate.horizons) slds::CheckFlagRangeOrExit("horizons", k, 1, 100000);
  if (!FLAGS_variants.empty()) {  // empty: every variant
    options.variants = slds::ParseStringListOrExit("variants", FLAGS_variants);
  }
  options.run_speed_mps = FLAGS_run_speed_mps;
  std::string error;
  if (!slds::ParseResidualCarry(FLAGS_residual_carry, &options.evaluate.residual_carry)) {
    slds::ExitWithFlagError("residual_carry", "expected none, last, window_mean or adaptive, got \"" +
                                                  FLAGS_residual_carry + "\"");
  }
  options.evaluate.subspace_offset_cycles = FLAGS_subspace_offset_cycles;
  options.evaluate.clock_diagnostics = FLAGS_clock_diagnostics;
  if (!slds::ParseAblationProtocol(FLAGS_protocol, &options.protocol).ok()) {
    slds::ExitWithFlagError("protocol", "expected clip or subject, got \"" + FLAGS_protocol + "\"");
  }
  if (!options.IsValid(&error)) slds::ExitWithFlagError("variants/state_dim/horizons", error);
  if (FLAGS_num_shards < 1) slds::ExitWithFlagError("num_shards", "expected an integer >= 1");
  if (FLAGS_shard_index < 0 || FLAGS_shard_index >= FLAGS_num_shards) {
    slds::ExitWithFlagError("shard_index", "expected 0 <= shard_index < num_shards");
  }
  // One shard of several writes only its summary; a whole run or a merge writes the report.
  if (FLAGS_num_shards == 1 && FLAGS_output_dir.empty()) {
    slds::ExitWithFlagError("output_dir", "required (see --help)");
  }
  slds::Outputs outputs;
  outputs.DeclareFolder("output_dir", FLAGS_num_shards > 1 && FLAGS_report_from.empty()
                                          ? std::string() : FLAGS_output_dir);
  outputs.DeclareFigures("output_dir");  // the report's PNG figures
  outputs.Declare("summary_json", FLAGS_summary_json);
  outputs.OpenOrExit();
  std::vector<nlohmann::json> shards;
  if (!FLAGS_report_from.empty()) {
    const std::vector<std::string> paths =
        slds::ParseStringListOrExit("report_from", FLAGS_report_from);
    for (const std::string& path : paths) {
      nlohmann::json shard;
      slds::ExitIfError(slds::ReadJsonFile(path, &shard));
      shards.push_back(shard);
    }
    slds::ExitIfError(slds::CheckShardSet(shards, paths, "ablation_linear_vs_switching"));
    slds::ExitIfError(slds::CheckShardErrors(shards, paths, /*same_entries=*/false));
  } else {
    std::vector<slds::ClipSpec> specs;
    slds::ExitIfError(slds::ResolveClipSpecs(FLAGS_inputs, FLAGS_asf,
                                             FLAGS_inputs.empty() ? FLAGS_data_dir : "", &specs));
    if (specs.empty()) slds::ExitWithFlagError("data_dir", "no clips found");
    std::vector<slds::GaitClip> clips;
    slds::ExitIfError(slds::LoadGaitClips(specs, &clips));
    nlohmann::json shard;
    slds::ExitIfError(slds::RunAblationJobs(clips, options, FLAGS_shard_index, FLAGS_num_shards, &shard));
    shard["run_id"] = slds::RunIdFromFlags({"shard_index", "summary_json", "output_dir"});
    shard["program"] = "ablation_linear_vs_switching";
    ExitIfAllJobsFailed(shard);
    if (FLAGS_num_shards > 1) {
      slds::WriteSummaryOrExit(FLAGS_summary_json, shard);
      outputs.CommitOrExit();
      std::cout << "shard " << FLAGS_shard_index << "/" << FLAGS_num_shards << ": " << shard["jobs"]
                << " jobs; merge with --report_from" << std::endl;
      return 0;
    }
    shards.push_back(shard);
  }
  nlohmann::json merged;
  slds::ExitIfError(
      slds::WriteAblationReport(shards, options, outputs.Path("output_dir"), &merged));
  ExitIfAllJobsFailed(merged);
  std::cout << "ablation report: " << FLAGS_output_dir << "/ablation.md" << std::endl;
  slds::WriteSummaryOrExit(FLAGS_summary_json, merged);
  outputs.CommitOrExit();
  return 0;
}
