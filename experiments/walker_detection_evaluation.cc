// walker_detection_evaluation: the passive-walker numbers of docs/detection.md.
//
//   build/bin/walker_detection_evaluation --output_dir=build/walker_detection \
//       --summary_json=build/walker_detection/summary.json
//
// Three experiments, all on the two leg angles (i = 3 block rows, no rank constraint):
//  1. Linearized walker (exact 2-mode switching affine data, models/passive_walker.h):
//     the robust method's switches against the true ones (exact, +-0), and for every
//     true switch tau the column of the largest |E_hat(:, t)| among the 2i - 1 columns
//     its impulse spans (the paper's "peak i samples before the switch": t = tau - i).
//  2. Nonlinear walker, no noise: F1 at +-1 sample at slopes --slopes and, at the
//     middle slope, with per-step slope jitter --slope_jitter (--jitter_seeds seeds).
//  3. Nonlinear walker with output noise at --snr_db (one value per row), --seeds seeds:
//     F1 at +-1 and +-3 for the paper's method told nothing (window-11 maxima above
//     median + 3 MAD), the paper's residual told the true number of switches (the K
//     largest window maxima: the reference figures), and the robust method
//     (automatic everything; the switch count is not given). A table and a PNG figure.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include <gflags/gflags.h>

#include "slds/detection/peaks.h"
#include "slds/detection/projection_residual.h"
#include "slds/detection/switch_detector.h"
#include "slds/detection/switch_scoring.h"
#include "experiments/common/program.h"
#include "slds/base/file_util.h"
#include "slds/base/gnuplot.h"
#include "slds/base/string_printf.h"
#include "slds/models/passive_walker.h"

DEFINE_string(output_dir, "", "Table, figure and JSON go here (required).");
DEFINE_string(slopes, "0.008,0.009,0.010,0.011,0.012", "Slopes of the no-noise runs.");
DEFINE_double(slope_jitter, 0.0005, "Per-step slope jitter (sd) of the jitter runs.");
DEFINE_int32(jitter_seeds, 10, "Seeds of the jitter runs.");
DEFINE_string(snr_db, "60,50,40,30,20", "Output SNR values (dB) of the noise table.");
DEFINE_int32(seeds, 20, "Seeds per SNR value.");
DEFINE_double(noise_slope, 0.009, "Slope of the noise runs.");
DEFINE_int32(steps, 20, "Stance phases per walk (steps - 1 switches).");
DEFINE_int32(block_rows, 3, "i, block rows of the residual.");
DEFINE_int32(linearized_block_rows, 4,
             "i for the linearized walker (at least; the two modes span 2 x 4 states and "
             "the constant, so i m + 1 >= 9).");
DEFINE_double(cadence_slack, 0.4, "Robust detector: spacing slack of the cadence chain (periods).");
DEFINE_double(chain_end_fraction, 0.5, "Robust detector: weak chain ends dropped below this.");
DEFINE_double(chain_end_slack, 0.2,
              "Robust detector: chain ends whose spacing is off the median by more than this "
              "fraction of it are dropped (0 = off).");
DEFINE_string(summary_json, "", "Writes the summary JSON here.");

namespace {

// The (staged) output folder of this run, set once in main.
std::string& OutputDir() {
  static std::string dir;
  return dir;
}

struct Scores {
  double f1_1 = 0.0;
  double f1_3 = 0.0;
};

double F1(const std::vector<int>& detected, const std::vector<int>& truth, int tolerance) {
  slds::SwitchScoreOptions options;
  options.tolerance = tolerance;
  slds::SwitchScore score;
  slds::ExitIfError(slds::ScoreSwitches(detected, truth, options, &score));
  return score.f1;
}

slds::PassiveWalkerData Walk(double slope, double jitter, double snr_db, uint64_t seed,
                             bool linearized) {
  slds::PassiveWalkerOptions options;
  options.slope = slope;
  options.steps = FLAGS_steps;
  options.slope_jitter = jitter;
  options.snr_db = snr_db;
  options.seed = seed;
  std::string error;
  if (!options.IsValid(&error)) slds::ExitWithInputError(error);
  slds::PassiveWalkerData data;
  slds::ExitIfError(linearized ? slds::SimulateLinearizedWalker(options, &data)
                               : slds::SimulatePassiveWalker(options, &data));
  return data;
}

slds::SwitchDetection Detect(const slds::Sequence& sequence, slds::DetectionMethod method,
                             int block_rows = FLAGS_block_rows) {
  slds::SwitchDetectorOptions options;
  options.method = method;
  options.residual.block_rows = block_rows;
  options.cadence_slack = FLAGS_cadence_slack;
  options.chain_end_fraction = FLAGS_chain_end_fraction;
  options.chain_end_slack = FLAGS_chain_end_slack;
  slds::SwitchDetection detection;
  slds::ExitIfError(slds::DetectSwitches(sequence, options, &detection));
  return detection;
}

// The paper's residual told the number of switches: the K largest window-11 maxima.
std::vector<int> TopKPeaks(const Eigen::VectorXd& signal, int k) {
  slds::PeakOptions options;
  std::vector<int> peaks;
  slds::ExitIfError(slds::FindWindowPeaks(signal, options, &peaks));
  std::sort(peaks.begin(), peaks.end(), [&](int a, int b) { return signal(a) > signal(b); });
  if (static_cast<int>(peaks.size()) > k) peaks.resize(k);
  std::sort(peaks.begin(), peaks.end());
  return peaks;
}

double Mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}

double Minimum(const std::vector<double>& v) {
  return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end());
}

std::string Fixed(double value, int digits = 3) {
  return slds::StringPrintf("%.*f", digits, value);
}

// 1. The linearized walker (exact switching data): robust switches exact, and where the
// largest residual column of each impulse lies.
void LinearizedSection(const std::vector<double>& slopes, std::ostringstream* report_out, nlohmann::json* summary_out) {
  std::ostringstream& report = *report_out;
  nlohmann::json& summary = *summary_out;
  const double inf = std::numeric_limits<double>::infinity();
  int exact = 0, total = 0, false_switches = 0, peak_at_tau_minus_i = 0;
  std::vector<int> peak_offsets;
  // Both modes together span 2 x 4 states + the constant: i m + 1 >= 9, i >= 4.
  // SuggestBlockRows reads it from the data.
  int i = 0;
  std::vector<int> suggested;
  for (double slope : slopes) {
    const slds::PassiveWalkerData data = Walk(slope, 0.0, inf, 1, /*linearized=*/true);
    slds::BlockRowsSuggestion suggestion;
    slds::ExitIfError(slds::SuggestBlockRows(data.sequence.samples, 8, 1e-8, &suggestion));
    suggested.push_back(suggestion.block_rows);
    i = std::max(FLAGS_linearized_block_rows, suggestion.block_rows);
    const slds::SwitchDetection robust =
        Detect(data.sequence, slds::DetectionMethod::kRobust, i);
    slds::SwitchScore score;
    slds::ExitIfError(slds::ScoreSwitches(robust.switches, data.switches, {}, &score));
    exact += score.true_positives;
    false_switches += score.false_positives;
    total += static_cast<int>(data.switches.size());
    const Eigen::VectorXd& norms =
        Detect(data.sequence, slds::DetectionMethod::kPaper, i).residual.column_norms;
    for (int tau : data.switches) {
      const int begin = std::max(0, tau - 2 * i + 1);
      const int end = std::min(static_cast<int>(norms.size()) - 1, tau - 1);
      if (begin > end) continue;
      Eigen::Index best = 0;
      norms.segment(begin, end - begin + 1).maxCoeff(&best);
      const int offset = tau - (begin + static_cast<int>(best));  // i when "i before"
      peak_offsets.push_back(offset);
      if (offset == i) ++peak_at_tau_minus_i;
    }
  }
  std::vector<int> histogram(2 * i, 0);
  for (int o : peak_offsets) ++histogram[o];
  report << "## Linearized walker (exact data), slopes " << FLAGS_slopes
         << ", i = " << i << " (SuggestBlockRows:";
  for (int s : suggested) report << " " << s;
  report << "; it reads one mode's order, 2 x 4 + 1 = 9 needs i m + 1 >= 9)";
  report << "\n\nrobust switches exact (+-0): " << exact << " of " << total
         << ", false switches: " << false_switches
         << "\nlargest residual column of each impulse at tau - i: " << peak_at_tau_minus_i
         << " of " << peak_offsets.size() << " (offset tau - t histogram:";
  for (int o = 1; o < 2 * i; ++o) report << " " << o << ":" << histogram[o];
  report << ")\n\n";
  summary["linearized"] = {{"block_rows", suggested}, {"switches", total}, {"robust_exact", exact},
                           {"robust_false_switches", false_switches},
                           {"peak_at_tau_minus_i", peak_at_tau_minus_i},
                           {"peak_offset_histogram", histogram}};
}

// 2. The nonlinear walker without noise, each slope and one slope with jitter.
void NoNoiseSection(const std::vector<double>& slopes, std::ostringstream* report_out, nlohmann::json* summary_out) {
  std::ostringstream& report = *report_out;
  nlohmann::json& summary = *summary_out;
  const double inf = std::numeric_limits<double>::infinity();
  report << "## Nonlinear walker, no noise (F1 at +-1 sample)\n\n"
         << "| walk | paper | robust | robust offset mean |\n|---|---|---|---|\n";
  nlohmann::json rows = nlohmann::json::array();
  auto row = [&](const std::string& name, double slope, double jitter, int seeds) {
    std::vector<double> paper, robust, offsets;
    for (int seed = 1; seed <= seeds; ++seed) {
      const slds::PassiveWalkerData data = Walk(slope, jitter, inf, seed, false);
      const slds::SwitchDetection p = Detect(data.sequence, slds::DetectionMethod::kPaper);
      const slds::SwitchDetection r = Detect(data.sequence, slds::DetectionMethod::kRobust);
      paper.push_back(F1(p.switches, data.switches, 1));
      slds::SwitchScoreOptions options;
      options.tolerance = 1;
      slds::SwitchScore score;
      slds::ExitIfError(slds::ScoreSwitches(r.switches, data.switches, options, &score));
      robust.push_back(score.f1);
      offsets.push_back(score.offset_mean);
    }
    report << "| " << name << " | " << Fixed(Mean(paper)) << " | " << Fixed(Mean(robust))
           << " (min " << Fixed(Minimum(robust)) << ") | " << Fixed(Mean(offsets), 2) << " |\n";
    rows.push_back({{"walk", name}, {"slope", slope}, {"slope_jitter", jitter},
                    {"seeds", seeds}, {"paper_f1_1", Mean(paper)},
                    {"robust_f1_1", Mean(robust)}, {"robust_f1_1_min", Minimum(robust)}});
  };
  for (double slope : slopes) row("slope " + Fixed(slope), slope, 0.0, 1);
  const double middle = slopes[slopes.size() / 2];
  row("slope " + Fixed(middle) + ", jitter " + Fixed(FLAGS_slope_jitter, 4) + " (" +
          std::to_string(FLAGS_jitter_seeds) + " seeds)",
      middle, FLAGS_slope_jitter, FLAGS_jitter_seeds);
  report << "\n";
  summary["no_noise"] = rows;
}

// 3. Output noise: F1 of paper, paper told K and robust per SNR, table and figure.
void NoiseSection(const std::vector<double>& snrs, std::ostringstream* report_out, nlohmann::json* summary_out) {
  std::ostringstream& report = *report_out;
  nlohmann::json& summary = *summary_out;
    report << "## Nonlinear walker with output noise (slope " << Fixed(FLAGS_noise_slope)
         << ", " << FLAGS_steps - 1 << " switches, " << FLAGS_seeds
         << " seeds; mean F1, min in brackets)\n\n"
         << "| SNR dB | paper +-1 | paper +-3 | paper told K +-1 | paper told K +-3 | "
            "robust +-1 | robust +-3 |\n|---|---|---|---|---|---|---|\n";
  nlohmann::json rows = nlohmann::json::array();
  std::vector<Eigen::VectorXd> columns(7, Eigen::VectorXd(snrs.size()));
  for (size_t k = 0; k < snrs.size(); ++k) {
    std::vector<double> f[6];
    for (int seed = 1; seed <= FLAGS_seeds; ++seed) {
      const slds::PassiveWalkerData data =
          Walk(FLAGS_noise_slope, 0.0, snrs[k], 1000 + seed, false);
      const slds::SwitchDetection p = Detect(data.sequence, slds::DetectionMethod::kPaper);
      const slds::SwitchDetection r = Detect(data.sequence, slds::DetectionMethod::kRobust);
      const std::vector<int> told =
          TopKPeaks(p.residual.signal, static_cast<int>(data.switches.size()));
      f[0].push_back(F1(p.switches, data.switches, 1));
      f[1].push_back(F1(p.switches, data.switches, 3));
      f[2].push_back(F1(told, data.switches, 1));
      f[3].push_back(F1(told, data.switches, 3));
      f[4].push_back(F1(r.switches, data.switches, 1));
      f[5].push_back(F1(r.switches, data.switches, 3));
    }
    report << "| " << Fixed(snrs[k], 0);
    columns[0](k) = snrs[k];
    nlohmann::json row = {{"snr_db", snrs[k]}};
    const char* keys[6] = {"paper_f1_1", "paper_f1_3", "paper_told_k_f1_1",
                           "paper_told_k_f1_3", "robust_f1_1", "robust_f1_3"};
    for (int c = 0; c < 6; ++c) {
      report << " | " << Fixed(Mean(f[c]), 3) << " (" << Fixed(Minimum(f[c]), 2) << ")";
      columns[c + 1](k) = Mean(f[c]);
      row[keys[c]] = Mean(f[c]);
      row[std::string(keys[c]) + "_min"] = Minimum(f[c]);
    }
    report << " |\n";
    rows.push_back(row);
  }
  summary["noise"] = rows;
  std::string script = slds::GnuplotDataBlock("f1", columns);
  script +=
      "set title 'Passive walker: switch detection under output noise (" +
      std::to_string(FLAGS_seeds) + " seeds, mean F1)'\nset xlabel 'output SNR (dB)'\n"
      "set ylabel 'F1'\nset yrange [0:1.05]\nset grid\nset key bottom right\nplot "
      "$f1 using 1:2 with linespoints lc rgb '#1f77b4' dt 2 title 'paper +-1', "
      "$f1 using 1:3 with linespoints lc rgb '#1f77b4' title 'paper +-3', "
      "$f1 using 1:4 with linespoints lc rgb '#7f7f7f' dt 2 title 'paper told K +-1', "
      "$f1 using 1:5 with linespoints lc rgb '#7f7f7f' title 'paper told K +-3', "
      "$f1 using 1:6 with linespoints lc rgb '#d62728' dt 2 title 'robust +-1', "
      "$f1 using 1:7 with linespoints lc rgb '#d62728' title 'robust +-3'\n";
  slds::PlotOptions plot;
  plot.width = 900;
  plot.height = 550;
  slds::ExitIfError(
      slds::RenderGnuplotPng(script, OutputDir() + "/walker_noise_f1.png", plot));
}

}  // namespace

int main(int argc, char** argv) {
  slds::ParseFlagsOrExit("Evaluates the switch detectors on the passive walker.", &argc, &argv);
  slds::RequireFlagsOrExit({"output_dir"});
  if (FLAGS_seeds < 1) slds::ExitWithFlagError("seeds", "expected an integer >= 1");
  if (FLAGS_jitter_seeds < 1) slds::ExitWithFlagError("jitter_seeds", "expected an integer >= 1");
  if (FLAGS_steps < 3) slds::ExitWithFlagError("steps", "expected an integer >= 3");
  if (FLAGS_block_rows < 1) slds::ExitWithFlagError("block_rows", "expected an integer >= 1");
  const std::vector<double> slopes = slds::ParseDoubleListOrExit("slopes", FLAGS_slopes);
  const std::vector<double> snrs = slds::ParseDoubleListOrExit("snr_db", FLAGS_snr_db);
  // The walker's range (models/passive_walker.h: WalkerOptions::IsValid).
  for (double slope : slopes) {
    if (!(slope >= 0.001 && slope <= 0.015)) {
      slds::ExitWithFlagError("slopes", "expected slopes in [0.001, 0.015] radians");
    }
  }
  if (!(FLAGS_slope_jitter >= 0.0 && FLAGS_slope_jitter <= 0.005)) {
    slds::ExitWithFlagError("slope_jitter", "expected a number in [0, 0.005]");
  }
  for (double snr : snrs) {
    if (!(snr >= -100.0 && snr <= 300.0)) {
      slds::ExitWithFlagError("snr_db", "expected values in [-100, 300] dB");
    }
  }
  slds::Outputs outputs;
  outputs.DeclareFigures("output_dir");
  OutputDir() = outputs.OpenReportFolderOrExit(FLAGS_output_dir, FLAGS_summary_json);  // staged
  std::ostringstream report;
  nlohmann::json summary;
  LinearizedSection(slopes, &report, &summary);
  NoNoiseSection(slopes, &report, &summary);
  NoiseSection(snrs, &report, &summary);
  slds::ExitIfError(
      slds::WriteFileAtomically(OutputDir() + "/walker_tables.md", report.str()));
  std::cout << report.str();
  slds::WriteSummaryOrExit(FLAGS_summary_json, summary);
  outputs.CommitOrExit();
  return 0;
}
