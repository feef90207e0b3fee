// The five accuracy experiments of the sysid_accuracy program (estimation/): each takes
// its settings from SysidAccuracyOptions and returns its part of the program's summary
// JSON (keys in docs/design.md, "Programs"). The program parses and checks the flags and
// writes the files; these functions exit with code 2 (experiments/common/program.h) on
// unreadable data.
//
//   noise_free  random stable affine systems without noise: eigenvalue and Markov
//               parameter errors of subspace identification (target 1e-6).
//   noise       innovations data, error vs number of segments, subspace and refined.
//   refinement  the same runs: end cost vs start and vs the cost at the true parameters.
//   daisy       the DaISy dryer protocol, its 40-sample segments, the SLICOT IB01AD
//               example, and the other DaISy sets against their reference fits.
//   switching   two-mode data with known switches: joint refinement, and switches
//               started 1-3 frames off with switch-time refinement.
//
//   slds::SysidAccuracyOptions options;
//   std::mt19937_64 generator(options.random_seed);
//   nlohmann::json noise_free = slds::RunNoiseFreeSection(options, &generator);
#ifndef SLDS_EXPERIMENTS_COMMON_SYSID_SECTIONS_H_
#define SLDS_EXPERIMENTS_COMMON_SYSID_SECTIONS_H_

#include <random>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace slds {

// The program's flags of the same names (experiments/sysid_accuracy.cc documents them).
struct SysidAccuracyOptions {
  int random_seed = 1;
  int draws = 50;
  std::vector<int> noise_segments = {10, 20, 50, 100, 200, 500, 1000};
  int noise_draws = 5;
  int noise_states = 6;
  int noise_outputs = 3;
  int noise_frames = 80;
  int noise_block_rows = 6;
  double noise_variance = 0.01;
  double gain_scale = 0.3;
  int pem_max_segments = 200;
  int pem_iterations = 100;
  int switching_draws = 5;
};

// The DaISy sets the daisy section knows (for checking --daisy_sets).
std::vector<std::string> DaisySetNames();

nlohmann::json RunNoiseFreeSection(const SysidAccuracyOptions& options,
                                   std::mt19937_64* generator);

// The noise and refinement sections (one set of runs); output_dir (if not empty)
// receives noise_curve.csv, noise_curve.gp and noise_curve.png.
void RunNoiseSections(const SysidAccuracyOptions& options, const std::string& output_dir,
                      std::mt19937_64* generator, nlohmann::json* noise,
                      nlohmann::json* refinement);

// wanted: DaISy set names (empty: all); csv receives daisy.csv's text.
nlohmann::json RunDaisySection(const SysidAccuracyOptions& options, const std::string& data_dir,
                               const std::set<std::string>& wanted, std::string* csv);

nlohmann::json RunSwitchingSection(const SysidAccuracyOptions& options,
                                   std::mt19937_64* generator);

}  // namespace slds

#endif  // SLDS_EXPERIMENTS_COMMON_SYSID_SECTIONS_H_
