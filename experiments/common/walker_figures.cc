#include "experiments/common/walker_figures.h"

#include <cmath>
#include <sstream>
#include <vector>

#include <glog/logging.h>

#include "slds/base/file_util.h"
#include "slds/base/gnuplot.h"
#include "slds/models/sequence_io.h"

namespace slds {

Sequence WalkerCsvTable(const PassiveWalkerData& data, bool with_states) {
  Sequence table;
  table.sample_rate_hz = data.sequence.sample_rate_hz;
  table.segment_starts = data.sequence.segment_starts;
  table.mode_labels = data.sequence.mode_labels;
  if (!with_states) {
    table.samples = data.sequence.samples;
    table.channel_names = data.sequence.channel_names;
    return table;
  }
  const Eigen::Index T = data.sequence.samples.cols();
  table.channel_names = {"left_leg",       "right_leg",  "time",  "stance",
                         "left_leg_clean", "right_leg_clean", "z_stance", "z_swing",
                         "z_stance_rate",  "z_swing_rate"};
  table.samples.resize(static_cast<Eigen::Index>(table.channel_names.size()), T);
  table.samples.topRows(2) = data.sequence.samples;
  table.samples.row(2) = data.times.transpose();
  size_t segment = 0;
  for (Eigen::Index k = 0; k < T; ++k) {
    while (segment < data.switches.size() && k >= data.switches[segment]) ++segment;
    table.samples(3, k) = static_cast<double>(segment % 2);
  }
  table.samples.middleRows(4, 2) = data.clean_outputs;
  table.samples.bottomRows(4) = data.states;
  return table;
}

nlohmann::json WalkerSummaryJson(const PassiveWalkerOptions& options,
                                 const PassiveWalkerData& data,
                                 const PassiveWalkerSummary& summary) {
  const WalkerFixedPoint& fixed = summary.fixed_point;
  nlohmann::json eigenvalues = nlohmann::json::array();
  for (int i = 0; i < 2; ++i) {
    eigenvalues.push_back({{"real", fixed.eigenvalues[i].real()},
                           {"imag", fixed.eigenvalues[i].imag()},
                           {"modulus", std::abs(fixed.eigenvalues[i])}});
  }
  nlohmann::json json = {
      {"switches", data.switches},
      {"frames", summary.frames},
      {"channels", data.sequence.channel_names},
      {"linearized", summary.linearized},
      {"slope", options.slope},
      {"steps", options.steps},
      {"dt", options.sample_step},
      {"slope_jitter", options.slope_jitter},
      {"seed", options.seed},
      {"strike_times", data.strike_times},
      {"step_slopes", data.step_slopes},
      {"mean_step_time", summary.mean_step_time},
      {"max_strike_residual", summary.max_strike_residual},
      {"noise_stddev", {data.noise_stddev[0], data.noise_stddev[1]}},
      {"fixed_point",
       {{"theta", fixed.state[0]},
        {"theta_dot", fixed.state[1]},
        {"phi", fixed.state[2]},
        {"phi_dot", fixed.state[3]},
        {"step_time", fixed.step_time},
        {"eigenvalues", eigenvalues}}}};
  // JSON has no infinity: without noise the SNR is left out (docs/robustness.md).
  if (std::isfinite(options.snr_db)) json["snr_db"] = options.snr_db;
  return json;
}

Status PlotWalkerAngles(const PassiveWalkerData& data, const std::string& title,
                        const std::string& png_path) {
  const Eigen::VectorXd left = data.sequence.samples.row(0).transpose();
  const Eigen::VectorXd right = data.sequence.samples.row(1).transpose();
  std::ostringstream script;
  script << GnuplotDataBlock("angles", {data.times, left, right});
  script << "set title " << GnuplotQuote(title) << "\n"
         << "set xlabel 'time (units of sqrt(l/g))'\n"
         << "set ylabel 'leg angle from the slope normal (rad)'\n"
         << "set key outside bottom center horizontal\nset grid\n";
  for (size_t s = 0; s < data.switches.size(); ++s) {
    const double t = data.times[data.switches[s]];
    script << "set arrow from " << t << ", graph 0 to " << t
           << ", graph 1 nohead dashtype 2 linecolor rgb 'gray40'\n";
  }
  script << "plot $angles using 1:2 with lines linewidth 2 title 'left leg', "
         << "$angles using 1:3 with lines linewidth 2 title 'right leg', "
         << "NaN with lines dashtype 2 linecolor rgb 'gray40' "
         << "title 'switch (first sample of a new stance)'\n";
  return RenderGnuplotPng(script.str(), png_path);
}

Status RunWalkerDemo(const PassiveWalkerOptions& options, const std::string& output_dir,
                     WalkerDemoResult* result) {
  CHECK(result != nullptr);
  SLDS_RETURN_IF_ERROR(MakeDirectories(output_dir));
  SLDS_RETURN_IF_ERROR(SimulatePassiveWalker(options, &result->data, &result->summary));
  result->csv_path = output_dir + "/walker.csv";
  result->png_path = output_dir + "/walker_angles.png";
  result->summary_path = output_dir + "/walker_summary.json";
  SLDS_RETURN_IF_ERROR(WriteSequenceCsv(WalkerCsvTable(result->data, true), result->csv_path));
  std::ostringstream title;
  title << "Passive walker on slope " << options.slope << ": " << options.steps
        << " steps, " << result->data.switches.size() << " switches";
  SLDS_RETURN_IF_ERROR(PlotWalkerAngles(result->data, title.str(), result->png_path));
  return WriteFileAtomically(
      result->summary_path,
      WalkerSummaryJson(options, result->data, result->summary).dump(2) + "\n");
}

}  // namespace slds
