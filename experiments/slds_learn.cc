// slds_learn: clips -> a gait model (switching, linear and VAR) in one JSON file.
//
//   build/bin/slds_learn --inputs=data/cmu/35_01.amc,data/cmu/35_02.amc --asf=data/cmu/35.asf \
//       --model_out=walk.json --summary_json=learn.json
//
// Detects the contacts (--segmentation, robust by default), segments, PCA
// (--pca_components), the single linear model (subspace identification and Ceres
// refinement, --state_dim, --refine, --max_iterations), then the switching modes: by
// default closed-form VAR modes tied to the shared VAR (--mode_family=var, --tie_weight,
// --var_order), or the paper's state-space modes with the joint Ceres refinement
// (--mode_family=state_space, --mode_start, --switching_max_iterations,
// --refine_switch_times; refused with the var family, where they do nothing). See
// gait/gait_learning.h.
// Summary: switches (per input), cost_initial, cost_final, seconds, and more.
#include <iostream>

#include <gflags/gflags.h>

#include "slds/gait/gait_data.h"
#include "slds/gait/gait_pipeline.h"
#include "experiments/common/program.h"

// Every default is the library's (GaitLearnOptions), so the two cannot drift apart.
static const slds::GaitLearnOptions kDefaults;

DEFINE_string(inputs, "", "Comma-separated AMC or BVH clips to learn from.");
SLDS_DEFINE_CLIP_INPUT_FLAGS();
DEFINE_int32(modes, kDefaults.num_modes, "Modes: 2 (left/right stance) or 4 (double and single support).");
DEFINE_int32(pca_components, kDefaults.pca_components, "PCA components the models see.");
DEFINE_int32(state_dim, kDefaults.state_dim,
             "State dimension n of the linear model (and of the modes with --mode_family=state_space).");
DEFINE_int32(block_rows, kDefaults.block_rows, "Hankel block rows i (0: smallest i with (i-1) q >= n+1).");
DEFINE_string(segmentation, slds::SegmentationSourceName(kDefaults.segmentation), "Contacts from: robust, paper, hip_extremum, reference.");
DEFINE_string(mode_start, slds::ModeStartName(kDefaults.mode_start),
              "Switching start: from_linear (modes share the linear model's state space) or "
              "subspace_per_mode (the paper: each mode identified from its segments).");
DEFINE_string(mode_family, slds::ModeFamilyName(kDefaults.mode_family),
              "Dynamics of each contact phase: var (switching VAR modes tied to the shared VAR) "
              "or state_space (the paper's affine modes, refined with Ceres).");
DEFINE_double(tie_weight, kDefaults.tie_weight,
              "var modes: tie to the shared VAR (0 free, large: shared); negative: chosen by "
              "nested cross-validation inside the training clips.");
DEFINE_int32(var_order, kDefaults.var_order, "Order p of the VAR baseline and of var modes.");
DEFINE_bool(enforce_stability, kDefaults.enforce_stability,
            "Contract the learned models until the gait cycle is stable (max_cycle_radius).");
DEFINE_double(max_cycle_radius, kDefaults.max_cycle_radius, "Bound on the worst cycle-map spectral radius, in (0, 1].");
DEFINE_bool(refine, kDefaults.refine, "Joint prediction-error refinement with Ceres.");
DEFINE_bool(refine_switch_times, kDefaults.refine_switch_times, "Also refine the switch times (+-switch_window).");
DEFINE_int32(switch_window, kDefaults.switch_window, "Frames at 120 Hz each switch may move per discrete pass (converted to the clips' rate).");
DEFINE_int32(max_iterations, kDefaults.max_iterations, "Ceres iterations per continuous step.");
DEFINE_int32(switching_max_iterations, kDefaults.switching_max_iterations,
             "Ceres iterations of the joint switching refinement (0: --max_iterations); "
             "early stopping from the linear model, see gait_pipeline.h.");
DEFINE_int32(num_threads, kDefaults.num_threads,
             "Ceres threads of the prediction-error refinements (results are bit-identical "
             "for a fixed count).");
DEFINE_string(jacobian, "autodiff",
              "Jacobians of the prediction-error refinements: autodiff, analytic (forward "
              "sensitivities) or compressed (analytic, long segments in square-root form).");
DEFINE_bool(reset_maps, kDefaults.reset_maps, "Learn contact reset maps (else the bank mean at a contact).");
DEFINE_int32(switch_latency, kDefaults.switch_latency, "Frames at 120 Hz after a contact before a predictor may use it (converted to the clips' rate).");
DEFINE_bool(log_progress, kDefaults.log_progress, "Log every Ceres iteration.");
DEFINE_string(model_out, "", "Where to write the model JSON (required).");
DEFINE_string(summary_json, "", "Summary JSON.");

int main(int argc, char** argv) {
  slds::ParseFlagsOrExit("Learns a switching gait model from motion capture clips.", &argc, &argv);
  slds::RequireFlagsOrExit({});  // its own checks name what is missing
  if (FLAGS_model_out.empty()) slds::ExitWithFlagError("model_out", "required");
  slds::GaitLearnOptions options;
  if (!slds::ParseSegmentationSource(FLAGS_segmentation, &options.segmentation)) {
    slds::ExitWithFlagError("segmentation", "expected robust, paper, hip_extremum or reference, got \"" +
                                                FLAGS_segmentation + "\"");
  }
  if (!slds::ParseModeStart(FLAGS_mode_start, &options.mode_start)) {
    slds::ExitWithFlagError("mode_start", "expected from_linear or subspace_per_mode, got \"" +
                                              FLAGS_mode_start + "\"");
  }
  if (!slds::ParseModeFamily(FLAGS_mode_family, &options.mode_family)) {
    slds::ExitWithFlagError("mode_family", "expected var or state_space, got \"" + FLAGS_mode_family + "\"");
  }
  if (!slds::ParseJacobianMethod(FLAGS_jacobian, &options.jacobian)) {
    slds::ExitWithFlagError("jacobian", "expected autodiff, analytic or compressed, got \"" +
                                            FLAGS_jacobian + "\"");
  }
  if (FLAGS_num_threads < 1) slds::ExitWithFlagError("num_threads", "expected an integer >= 1");
  options.num_threads = FLAGS_num_threads;
  options.tie_weight = FLAGS_tie_weight;
  options.var_order = FLAGS_var_order;
  options.enforce_stability = FLAGS_enforce_stability;
  options.max_cycle_radius = FLAGS_max_cycle_radius;
  options.num_modes = FLAGS_modes;
  options.pca_components = FLAGS_pca_components;
  options.state_dim = FLAGS_state_dim;
  options.block_rows = FLAGS_block_rows;
  options.refine = FLAGS_refine;
  options.refine_switch_times = FLAGS_refine_switch_times;
  options.switch_window = FLAGS_switch_window;
  options.max_iterations = FLAGS_max_iterations;
  options.switching_max_iterations = FLAGS_switching_max_iterations;
  options.reset_maps = FLAGS_reset_maps;
  options.switch_latency = FLAGS_switch_latency;
  options.log_progress = FLAGS_log_progress;
  std::string error;
  if (!options.IsValid(&error)) slds::ExitWithFlagError("modes/pca_components/state_dim/block_rows", error);
  // A flag that the chosen mode family never reads is refused, not silently ignored.
  const bool var_modes = options.mode_family == slds::ModeFamily::kAutoregressive;
  for (const char* name : {"mode_start", "refine_switch_times", "switch_window", "switching_max_iterations"}) {
    if (var_modes && !gflags::GetCommandLineFlagInfoOrDie(name).is_default) {
      slds::ExitWithFlagError(name, "has no effect with --mode_family=var (closed-form VAR modes, no joint "
                                    "Ceres problem); pass --mode_family=state_space to use it");
    }
  }
  if (!var_modes && !gflags::GetCommandLineFlagInfoOrDie("tie_weight").is_default) {
    slds::ExitWithFlagError("tie_weight", "has no effect with --mode_family=state_space (it ties VAR modes)");
  }

  slds::Outputs outputs;
  outputs.Declare("model_out", FLAGS_model_out);
  outputs.Declare("summary_json", FLAGS_summary_json);
  outputs.OpenOrExit();
  std::vector<slds::ClipSpec> specs;
  slds::ExitIfError(slds::ResolveClipSpecs(FLAGS_inputs, FLAGS_asf, FLAGS_data_dir, &specs, FLAGS_skeleton_map));
  if (specs.empty()) slds::ExitWithFlagError("inputs", "no clips given");
  std::vector<slds::GaitClip> clips;
  slds::ExitIfError(slds::LoadGaitClips(specs, &clips));
  std::cout << "== learning from " << clips.size() << " clips" << std::endl;
  slds::GaitModel model;
  slds::GaitLearnSummary summary;
  slds::ExitIfError(slds::LearnGaitModel(clips, options, &model, &summary));
  slds::ExitIfError(slds::WriteGaitModel(model, outputs.Path("model_out")));
  std::cout << summary.BriefReport() << "\nmodel: " << FLAGS_model_out << std::endl;
  nlohmann::json json = summary.ToJson();
  json["model"] = FLAGS_model_out;
  json["modes"] = options.num_modes;
  json["pca_components"] = options.pca_components;
  json["state_dim"] = options.state_dim;
  json["segmentation"] = FLAGS_segmentation;
  json["mode_start"] = FLAGS_mode_start;
  json["mode_events"] = model.mode_events;
  json["mode_family"] = model.mode_family;
  json["num_threads"] = options.num_threads;
  json["jacobian"] = FLAGS_jacobian;
  slds::GaitModelStability stability;
  slds::ExitIfError(slds::AnalyzeGaitModelStability(model, &stability));
  json["stability"] = stability.ToJson();
  nlohmann::json continuity = nlohmann::json::object();
  for (const slds::GaitClip& clip : clips) continuity[clip.name()] = clip.continuity.ToJson();
  json["continuity"] = continuity;
  slds::WriteSummaryOrExit(FLAGS_summary_json, json);
  outputs.CommitOrExit();
  return 0;
}
