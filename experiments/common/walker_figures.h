// The passive-walker pieces the programs share: the CSV and summary of a simulated walk
// (walker_simulate's contract, docs/design.md) and the demonstration figure (leg
// angles with the switch instants marked) that the main job draws.
//
//   slds::PassiveWalkerOptions options;
//   slds::WalkerDemoResult demo;
//   slds::Status status = slds::RunWalkerDemo(options, "results", &demo);
//   // demo.csv_path = results/walker.csv, demo.png_path = results/walker_angles.png
#ifndef SLDS_EXPERIMENTS_COMMON_WALKER_FIGURES_H_
#define SLDS_EXPERIMENTS_COMMON_WALKER_FIGURES_H_

#include <string>

#include <nlohmann/json.hpp>

#include "slds/base/status.h"
#include "slds/models/passive_walker.h"
#include "slds/models/sequence.h"

namespace slds {

// The CSV table of a walk: channels left_leg, right_leg (noisy if snr_db is finite);
// with states also time, stance (0 left, 1 right), the noise-free leg angles and the
// leg-coordinate state z (stance, swing, stance_rate, swing_rate).
Sequence WalkerCsvTable(const PassiveWalkerData& data, bool with_states);

// The summary object: switches, frames, strike_times, step_slopes, the fixed point
// (theta, theta_dot, phi, phi_dot, step_time, eigenvalues), noise_stddev, options.
nlohmann::json WalkerSummaryJson(const PassiveWalkerOptions& options,
                                 const PassiveWalkerData& data,
                                 const PassiveWalkerSummary& summary);

// A PNG of both leg angles over time with a vertical line at each switch.
Status PlotWalkerAngles(const PassiveWalkerData& data, const std::string& title,
                        const std::string& png_path);

struct WalkerDemoResult {
  std::string csv_path;
  std::string png_path;
  std::string summary_path;
  PassiveWalkerData data;
  PassiveWalkerSummary summary;
};

// Simulates the walker and writes output_dir/walker.csv (with states),
// output_dir/walker_angles.png and output_dir/walker_summary.json (creating output_dir).
Status RunWalkerDemo(const PassiveWalkerOptions& options, const std::string& output_dir,
                     WalkerDemoResult* result);

}  // namespace slds

#endif  // SLDS_EXPERIMENTS_COMMON_WALKER_FIGURES_H_
