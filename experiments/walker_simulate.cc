// walker_simulate: simulates the passive walker (models/passive_walker.h) and writes the
// leg angles as CSV plus a summary with the true switch indices (docs/design.md, "Programs").
//
//   build/bin/walker_simulate --steps=12 --summary_json=s.json --csv_out=w.csv
//   build/bin/walker_simulate --linearized --snr_db=30 --seed=3 --csv_out=lin.csv
#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>

#include <gflags/gflags.h>

#include "experiments/common/program.h"
#include "experiments/common/walker_figures.h"
#include "slds/models/passive_walker.h"
#include "slds/models/sequence_io.h"

DEFINE_double(slope, 0.009, "Slope gamma in radians, in [0.001, 0.015].");
DEFINE_int32(steps, 12, "Number of stance phases (steps - 1 switches), >= 1.");
DEFINE_double(dt, 0.1, "Sample step in units of sqrt(l/g), in (0, 1].");
DEFINE_double(slope_jitter, 0.0, "Standard deviation of a per-step slope perturbation.");
DEFINE_double(snr_db, std::numeric_limits<double>::infinity(),
              "Output noise: signal-to-noise ratio in dB per channel; inf = no noise.");
DEFINE_uint64(seed, 1, "Seed of the slope jitter and noise draws.");
DEFINE_bool(linearized, false,
            "Write the linearized walker (paper eq. 2): exactly a 2-mode switching "
            "affine system on the nonlinear walk's schedule.");
DEFINE_bool(csv_states, false,
            "Also write time, stance, the noise-free angles and the state to the CSV.");
DEFINE_string(csv_out, "", "Output CSV (header row, one row per sample).");
DEFINE_string(summary_json, "", "Summary JSON (switches, frames, ...).");

namespace slds {
namespace {

// Bounded work (docs/robustness.md): the samples a run writes are steps x (step time
// about 4 / dt); dt below 1e-4 or more than 2e6 samples is refused before simulating.
void CheckWalkerWorkOrExit(const PassiveWalkerOptions& options) {
  CheckFlagRangeOrExit("steps", options.steps, 1, 100000);
  if (!(options.sample_step >= 1e-4)) {
    std::ostringstream got;
    got << options.sample_step;
    ExitWithFlagError("dt", "expected a sample step >= 1e-4 (smaller steps make runs "
                            "without bound), got " + got.str());
  }
  const double samples = options.steps * 4.0 / options.sample_step;
  if (samples > 2e6) {
    ExitWithFlagError("steps", "steps x 4 / dt = " + std::to_string(std::lround(samples)) +
                                   " samples, above the maximum of 2e6; use fewer steps "
                                   "or a larger --dt");
  }
}

int Run() {
  PassiveWalkerOptions options;
  options.slope = FLAGS_slope;
  options.steps = FLAGS_steps;
  options.sample_step = FLAGS_dt;
  options.slope_jitter = FLAGS_slope_jitter;
  options.snr_db = FLAGS_snr_db;
  options.seed = FLAGS_seed;
  std::string error;
  if (!options.IsValid(&error)) ExitWithOptionError(error, {{"sample_step", "dt"}});
  CheckWalkerWorkOrExit(options);
  Outputs outputs;
  outputs.Declare("csv_out", FLAGS_csv_out);
  outputs.Declare("summary_json", FLAGS_summary_json);
  outputs.OpenOrExit();

  PassiveWalkerData data;
  PassiveWalkerSummary summary;
  ExitIfError(FLAGS_linearized ? SimulateLinearizedWalker(options, &data, &summary)
                               : SimulatePassiveWalker(options, &data, &summary));
  if (!FLAGS_csv_out.empty()) {
    ExitIfError(WriteSequenceCsv(WalkerCsvTable(data, FLAGS_csv_states), outputs.Path("csv_out")));
  }
  return FinishRunOrExit(FLAGS_summary_json, WalkerSummaryJson(options, data, summary), &outputs,
                         summary.BriefReport());
}

}  // namespace
}  // namespace slds

int main(int argc, char** argv) {
  slds::ParseFlagsOrExit("Simulates the passive walker; writes leg angles and switches.",
                         &argc, &argv);
  return slds::Run();
}
