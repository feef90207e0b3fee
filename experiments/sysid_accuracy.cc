// sysid_accuracy: the accuracy measurements of estimation/ (subspace identification,
// prediction-error refinement, joint switching refinement). The experiments themselves
// are in experiments/common/sysid_sections.h; this program parses and checks the flags.
//
//   build/bin/sysid_accuracy --data_dir=../shared/data/sysid --output_dir=out/sysid_accuracy \
//       --summary_json=out/sysid_accuracy/summary.json --random_seed=1
//
// Sections (--sections, comma list; all by default):
//   noise_free  random stable affine systems, n in [2, 12], m in [1, 8], S in [5, 50]
//               segments of T in [30, 100] frames, eigenvalue moduli in [0.5, 0.98] at
//               least 0.05 apart, no noise: relative errors of the eigenvalues and of the
//               first 10 Markov parameters C A^k b (raw where b is identifiable, n <= m;
//               up to the constant-shift gauge b + (I - A) c, C c = 0, for every draw),
//               target 1e-6. Draws whose (n, m, S, T) give fewer Hankel columns than
//               rows at the smallest usable block rows are redrawn (and counted).
//   noise       innovations data, error vs number of segments: eigenvalues, K (in the
//               estimate's basis, aligned by the observability matrices), C A^k K;
//               subspace alone and (up to --pem_max_segments) after refinement.
//   refinement  the same runs: refinement end cost vs its start and vs the cost at the
//               true parameters (initial states fitted in closed form for both).
//   daisy       DaISy dryer protocol (docs/design.md, "Measured facts"), its 40-sample
//               segments, the SLICOT IB01AD example (invariants), and the other sets of
//               the DaISy folder's SOURCES.md against their reference figures.
//   switching   two-mode switching data with known switches: joint refinement of both
//               modes; switches started 1-3 frames off with switch-time refinement.
// Outputs in --output_dir: noise_curve.csv, noise_curve.png (+ .gp), daisy.csv.
#include <algorithm>
#include <chrono>
#include <iostream>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <gflags/gflags.h>
#include <nlohmann/json.hpp>

#include "experiments/common/program.h"
#include "experiments/common/sysid_sections.h"
#include "slds/base/file_util.h"

DEFINE_string(sections, "noise_free,noise,refinement,daisy,switching",
              "Comma list of sections to run (see the header of experiments/sysid_accuracy.cc).");
DEFINE_int32(random_seed, 1, "Seed of every random draw.");
DEFINE_int32(draws, 50, "Noise-free random systems.");
DEFINE_string(noise_segments, "10,20,50,100,200,500,1000",
              "Numbers of segments of the noise curve (increasing).");
DEFINE_int32(noise_draws, 5, "Random systems per point of the noise curve.");
DEFINE_int32(noise_states, 6, "n of the noise-curve systems.");
DEFINE_int32(noise_outputs, 3, "m of the noise-curve systems.");
DEFINE_int32(noise_frames, 80, "Frames per segment of the noise curve.");
DEFINE_int32(noise_block_rows, 6, "Block rows of the noise-curve identification.");
DEFINE_double(noise_variance, 0.01, "Innovation variance (R = this times I).");
DEFINE_double(gain_scale, 0.3, "Standard deviation of the entries of the true K.");
DEFINE_int32(pem_max_segments, 200, "Refine (and score refinement) up to this many segments.");
DEFINE_int32(pem_iterations, 100, "Maximum Ceres iterations of each refinement.");
DEFINE_int32(switching_draws, 5, "Two-mode switching data sets.");
DEFINE_string(daisy_sets, "", "Comma list of DaISy names for the reference table (empty: all).");
DEFINE_string(data_dir, "", "DaISy folder (dryer.dat, ...); empty: skip the daisy section.");
DEFINE_string(output_dir, "", "Folder for the CSV files and the figure (empty: none).");
DEFINE_string(summary_json, "", "Summary JSON.");

namespace slds {
namespace {

// The --daisy_sets names (empty set: all), checked before any work is done.
std::set<std::string> ParseDaisySetsOrExit() {
  std::set<std::string> wanted;
  if (FLAGS_daisy_sets.empty()) return wanted;
  const std::vector<std::string> known = DaisySetNames();
  for (const std::string& name : ParseStringListOrExit("daisy_sets", FLAGS_daisy_sets)) {
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      ExitWithFlagError("daisy_sets", "unknown data set '" + name + "'");
    }
    wanted.insert(name);
  }
  return wanted;
}

int Run() {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<std::string> list = ParseStringListOrExit("sections", FLAGS_sections);
  const std::set<std::string> known = {"noise_free", "noise", "refinement", "daisy", "switching"};
  std::set<std::string> sections;
  for (const std::string& s : list) {
    if (!known.count(s)) {
      ExitWithFlagError("sections", "unknown section '" + s +
                                        "' (expected noise_free, noise, refinement, daisy, "
                                        "switching)");
    }
    sections.insert(s);
  }
  if (FLAGS_draws < 1) ExitWithFlagError("draws", "expected an integer >= 1");
  if (FLAGS_noise_draws < 1) ExitWithFlagError("noise_draws", "expected an integer >= 1");
  if (FLAGS_switching_draws < 1) ExitWithFlagError("switching_draws", "expected an integer >= 1");
  if (FLAGS_pem_iterations < 1) ExitWithFlagError("pem_iterations", "expected an integer >= 1");
  if (FLAGS_noise_states < 1 || FLAGS_noise_outputs < 1) {
    ExitWithFlagError("noise_states", "noise_states and noise_outputs must be >= 1");
  }
  // The noise curve identifies with noise_block_rows past and future rows of each
  // segment: a segment needs more frames than 2 * noise_block_rows.
  if (FLAGS_noise_frames <= 2 * FLAGS_noise_block_rows) {
    ExitWithFlagError("noise_frames", "expected more than 2 * --noise_block_rows (" +
                                          std::to_string(2 * FLAGS_noise_block_rows) +
                                          ") frames per segment");
  }
  const std::vector<int> counts = ParseIntListOrExit("noise_segments", FLAGS_noise_segments);
  for (size_t k = 0; k < counts.size(); ++k) {
    if (counts[k] < 1 || (k > 0 && counts[k] <= counts[k - 1])) {
      ExitWithFlagError("noise_segments", "expected increasing integers >= 1");
    }
  }
  if (sections.count("daisy") && FLAGS_data_dir.empty()) {
    ExitWithFlagError("data_dir", "required for the daisy section (e.g. ../shared/data/sysid)");
  }
  const std::set<std::string> daisy_sets = ParseDaisySetsOrExit();
  Outputs outputs;
  outputs.DeclareFolder("output_dir", FLAGS_output_dir);
  outputs.DeclareFigures("output_dir");
  outputs.Declare("summary_json", FLAGS_summary_json);
  outputs.OpenOrExit();
  const std::string output_dir = outputs.Path("output_dir");  // staged until the run succeeds
  if (!output_dir.empty()) ExitIfError(MakeDirectories(output_dir));
  SysidAccuracyOptions options;
  options.random_seed = FLAGS_random_seed;
  options.draws = FLAGS_draws;
  options.noise_segments = counts;
  options.noise_draws = FLAGS_noise_draws;
  options.noise_states = FLAGS_noise_states;
  options.noise_outputs = FLAGS_noise_outputs;
  options.noise_frames = FLAGS_noise_frames;
  options.noise_block_rows = FLAGS_noise_block_rows;
  options.noise_variance = FLAGS_noise_variance;
  options.gain_scale = FLAGS_gain_scale;
  options.pem_max_segments = FLAGS_pem_max_segments;
  options.pem_iterations = FLAGS_pem_iterations;
  options.switching_draws = FLAGS_switching_draws;
  std::mt19937_64 generator(FLAGS_random_seed);
  nlohmann::json summary;
  summary["random_seed"] = FLAGS_random_seed;
  if (sections.count("noise_free")) summary["noise_free"] = RunNoiseFreeSection(options, &generator);
  if (sections.count("noise") || sections.count("refinement")) {
    nlohmann::json noise, refinement;
    RunNoiseSections(options, output_dir, &generator, &noise, &refinement);
    if (sections.count("noise")) summary["noise"] = noise;
    if (sections.count("refinement")) summary["refinement"] = refinement;
  }
  if (sections.count("daisy")) {
    std::string csv;
    summary["daisy"] = RunDaisySection(options, FLAGS_data_dir, daisy_sets, &csv);
    if (!FLAGS_output_dir.empty()) {
      ExitIfError(WriteFileAtomically(output_dir + "/daisy.csv", csv));
    }
  }
  if (sections.count("switching")) summary["switching"] = RunSwitchingSection(options, &generator);
  summary["seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  WriteSummaryOrExit(FLAGS_summary_json, summary);
  outputs.CommitOrExit();
  return 0;
}

}  // namespace
}  // namespace slds

int main(int argc, char** argv) {
  slds::ParseFlagsOrExit("Accuracy of subspace identification and refinement; see "
                         "the header of experiments/sysid_accuracy.cc.",
                         &argc, &argv);
  // Every section runs by default (minutes): ask for at least one flag.
  slds::RequireFlagsOrExit({});
  return slds::Run();
}
