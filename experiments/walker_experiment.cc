// walker_experiment: the paper's Figures 1 and 2 on the passive walker (section 5.1):
// a single linear model against the 2-mode switching model at the same state
// dimension (simulated outputs, one-step and simulation residuals), and the switch
// detection residual with its peaks i samples before the switches. Library:
// experiments/common/walker_experiment.h.
//
//   build/bin/walker_experiment --output_dir=results/walker --summary_json=walker.json
//   build/bin/walker_experiment --linearized --snr_db=40 --state_dim=4 --output_dir=out
#include <iostream>
#include <limits>
#include <string>

#include <gflags/gflags.h>

#include "experiments/common/program.h"
#include "experiments/common/walker_experiment.h"

DEFINE_string(output_dir, "",
              "Folder for the figures, walker_experiment.json and walker_experiment.md "
              "(required).");
DEFINE_string(summary_json, "", "Summary JSON (also written to output_dir).");
DEFINE_int32(steps, 12, "Stance phases of the walk (steps - 1 switches), >= 3.");
DEFINE_double(slope, 0.009, "Slope gamma in radians, in [0.001, 0.015].");
DEFINE_double(dt, 0.1, "Sample step in units of sqrt(l/g), in (0, 1].");
DEFINE_double(snr_db, std::numeric_limits<double>::infinity(),
              "Output noise, signal-to-noise ratio in dB per channel; inf = none.");
DEFINE_uint64(random_seed, 1, "Seed of the noise draws.");
DEFINE_bool(linearized, false,
            "Use the linearized walker (exactly 2-mode switching affine data).");
DEFINE_int32(state_dim, 4, "State dimension n of both models, >= 1.");
DEFINE_int32(block_rows, 0, "Subspace identification block rows; 0 = automatic.");
DEFINE_bool(refine, true, "Prediction-error refinement of both models.");
DEFINE_bool(refine_switch_times, false, "Also refine the switch times (switching model).");
DEFINE_string(segmentation, "true",
              "Switches the switching model is cut at: 'true' or 'detected' (robust).");
DEFINE_int32(detection_block_rows, 3, "i of the detection residual (paper: 3), >= 1.");
DEFINE_int32(near_switch_window, 3, "Samples either side of a switch for near-switch RMS.");

namespace slds {
namespace {

int Run() {
  WalkerExperimentOptions options;
  options.walker.steps = FLAGS_steps;
  options.walker.slope = FLAGS_slope;
  options.walker.sample_step = FLAGS_dt;
  options.walker.snr_db = FLAGS_snr_db;
  options.walker.seed = FLAGS_random_seed;
  options.linearized = FLAGS_linearized;
  options.state_dim = FLAGS_state_dim;
  options.block_rows = FLAGS_block_rows;
  options.refine = FLAGS_refine;
  options.refine_switch_times = FLAGS_refine_switch_times;
  if (FLAGS_segmentation != "true" && FLAGS_segmentation != "detected") {
    ExitWithFlagError("segmentation", "expected 'true' or 'detected', got '" +
                                          FLAGS_segmentation + "'");
  }
  options.detected_switches = FLAGS_segmentation == "detected";
  options.detection_block_rows = FLAGS_detection_block_rows;
  options.near_switch_window = FLAGS_near_switch_window;
  std::string error;
  if (!options.IsValid(&error)) ExitWithOptionError(error, {{"sample_step", "dt"}});
  if (FLAGS_output_dir.empty()) ExitWithFlagError("output_dir", "must not be empty");
  Outputs outputs;
  outputs.DeclareFolder("output_dir", FLAGS_output_dir);
  outputs.DeclareFigures("output_dir");
  outputs.Declare("summary_json", FLAGS_summary_json);
  outputs.OpenOrExit();

  WalkerExperimentSummary summary;
  nlohmann::json json;
  ExitIfError(RunWalkerExperiment(options, outputs.Path("output_dir"), &summary, &json));
  return FinishRunOrExit(FLAGS_summary_json, json, &outputs, summary.BriefReport());
}

}  // namespace
}  // namespace slds

int main(int argc, char** argv) {
  slds::ParseFlagsOrExit(
      "Passive walker: linear vs switching model and the detection residual (paper "
      "Figures 1-2).",
      &argc, &argv);
  slds::RequireFlagsOrExit({"output_dir"});
  return slds::Run();
}
