// detection_evaluation: the switch-detection numbers of docs/detection.md.
//
//   build/bin/detection_evaluation --cmu_dir=../shared/data/cmu --output_dir=out/eval
//
// CMU walks (07_*, 35_01..04, +-4 frames) and runs (09_*, 35_17..23, +-6 frames) per
// clip for the paper's method (i = 3, rank 8, window 11, median + 3 MAD), hip_extremum
// and robust, with every learned setting (cue lags, spreads, the walk/run step
// threshold) fitted (a) on all shared clips (in-sample, for reference) and (b)
// leave-one-subject-out: fit on 07 + 09, test on 35, and fit on 35, test on 07 + 09.
// Also a table classifying the paper's peaks as near a heel strike, near a toe-off, or
// other, and the calibration learned on all clips (the library defaults).
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gflags/gflags.h>

#include "slds/detection/detection_figure.h"
#include "slds/detection/gait_events.h"
#include "slds/detection/switch_detector.h"
#include "slds/detection/switch_scoring.h"
#include "slds/gait/detection_input.h"
#include "experiments/common/gait_scoring.h"
#include "experiments/common/program.h"
#include "slds/base/file_util.h"

DEFINE_string(cmu_dir, "../shared/data/cmu", "Folder with the shared CMU clips.");
DEFINE_string(output_dir, "", "Tables, figures, JSON (required).");
DEFINE_string(lag_unit, "frames", "Lag unit of the learned cues: frames or step_fraction.");
DEFINE_bool(figures, true, "Write one figure per clip (paper residual, robust switches).");
DEFINE_string(summary_json, "", "Writes the summary JSON here.");

namespace {

// The (staged) output folder of this run, set once in main.
std::string& OutputDir() {
  static std::string dir;
  return dir;
}

struct Clip {
  std::string name;
  std::string subject;
  slds::Gait gait;
  slds::DetectionInput input;
  Eigen::MatrixXd angles;
};

slds::GaitTrainingClip TrainingClip(const Clip& clip) {
  slds::GaitTrainingClip training;
  training.angles = clip.angles;
  training.sample_rate_hz = clip.input.sequence.sample_rate_hz;
  training.heel_strikes = clip.input.heel_strikes;
  training.toe_offs = clip.input.toe_offs;
  training.gait = clip.gait;
  return training;
}

int Tolerance(slds::Gait gait) { return slds::HeelStrikeTolerance(gait); }

slds::SwitchScore Score(const Clip& clip, const std::vector<int>& detected) {
  return slds::ScoreHeelStrikes(detected, clip.input.reference_heel_strikes, clip.gait,
                                clip.input.sequence.num_frames());
}

std::string Fixed(double value, int digits = 2) { return slds::FixedDigits(value, digits); }

// The shared CMU clips of the evaluation, with their four leg angles.
std::vector<Clip> LoadClips() {
  const std::vector<std::string> walks = {"07_01", "07_02", "07_05", "07_09", "07_11",
                                          "35_01", "35_02", "35_03", "35_04"};
  const std::vector<std::string> runs = {"09_01", "09_02", "09_04", "09_06", "09_08",
                                         "35_17", "35_18", "35_19", "35_21", "35_23"};
  std::vector<Clip> clips;
  for (const auto& [list, gait] : {std::make_pair(walks, slds::Gait::kWalk),
                                   std::make_pair(runs, slds::Gait::kRun)}) {
    for (const std::string& name : list) {
      Clip clip;
      clip.name = name;
      clip.subject = name.substr(0, 2);
      clip.gait = gait;
      slds::DetectionInputOptions options;
      options.input = FLAGS_cmu_dir + "/" + name + ".amc";
      options.asf = FLAGS_cmu_dir + "/" + clip.subject + ".asf";
      slds::ExitIfError(slds::ReadDetectionInput(options, &clip.input));
      slds::Sequence angles;
      slds::ExitIfError(clip.input.sequence.SelectChannels(
          {"lfemur.rx", "rfemur.rx", "ltibia.rx", "rtibia.rx"}, &angles));
      clip.angles = angles.samples;
      clips.push_back(std::move(clip));
    }
  }

  return clips;
}

// Cue lags and spreads learned on all clips and in each leave-one-subject-out fold.
std::string CalibrationTable(const slds::GaitEventOptions& all_options,
                             const slds::GaitEventOptions& fold_a,
                             const slds::GaitEventOptions& fold_b) {
  std::ostringstream calibration_table;
  calibration_table << "| gait | cue | lag (all) | spread | used | lag (fit 07+09) | lag (fit 35) |\n"
                    << "|---|---|---|---|---|---|---|\n";
  for (int gait = 0; gait < 2; ++gait) {
    for (int cue = 0; cue < slds::kNumGaitCues; ++cue) {
      const auto& c = all_options.calibration[gait][cue];
      calibration_table << "| " << slds::GaitName(static_cast<slds::Gait>(gait)) << " | "
                        << slds::GaitCueName(cue) << " | " << Fixed(c.lag) << " | "
                        << Fixed(c.spread) << " | " << (c.use ? "yes" : "no") << " | "
                        << Fixed(fold_a.calibration[gait][cue].lag) << " | "
                        << Fixed(fold_b.calibration[gait][cue].lag) << " |\n";
    }
  }
  auto decision_text = [](const slds::GaitDecision& d) {
    return std::string(slds::GaitFeatureName(d.feature)) + (d.direction > 0 ? " > " : " < ") +
           Fixed(d.threshold, 3);
  };
  calibration_table << "\nwalk/run decision (run if): all " << decision_text(all_options.decision)
                    << ", fit 07+09 " << decision_text(fold_a.decision) << ", fit 35 "
                    << decision_text(fold_b.decision) << "\n";

  return calibration_table.str();
}

// What the per-clip evaluation accumulates.
struct Tallies {
  std::map<std::string, std::vector<double>> means;  // key: method/gait
  int peaks_near_hs[2] = {0, 0}, peaks_near_to[2] = {0, 0}, peaks_other[2] = {0, 0};
  std::ostringstream clip_table;
  nlohmann::json per_clip = nlohmann::json::array();
};

// One clip: every method with the in-sample and the leave-one-subject-out calibration,
// its table row and JSON entry, the paper's peaks by nearest event, the figure.
void EvaluateClip(const Clip& clip, const slds::GaitEventOptions& all_options,
                  const slds::GaitEventOptions& loso, Tallies* tallies) {
  std::map<std::string, std::vector<double>>& means = tallies->means;
  int* peaks_near_hs = tallies->peaks_near_hs;
  int* peaks_near_to = tallies->peaks_near_to;
  int* peaks_other = tallies->peaks_other;
  std::ostringstream& clip_table = tallies->clip_table;
  nlohmann::json& per_clip = tallies->per_clip;
  auto run = [&](slds::DetectionMethod method, const slds::GaitEventOptions& gait_options,
                 slds::SwitchDetection* detection) {
    slds::SwitchDetectorOptions options;
    options.method = method;
    options.channels = clip.input.default_channels;
    options.gait = gait_options;
    if (method == slds::DetectionMethod::kPaper) options.residual.rank = 8;
    slds::ExitIfError(slds::DetectSwitches(clip.input.sequence, options, detection)
                          .WithContext(clip.name));
  };
  slds::SwitchDetection paper, hip_in, hip_loso, robust_in, robust_loso;
  run(slds::DetectionMethod::kPaper, all_options, &paper);
  run(slds::DetectionMethod::kHipExtremum, all_options, &hip_in);
  run(slds::DetectionMethod::kHipExtremum, loso, &hip_loso);
  run(slds::DetectionMethod::kRobust, all_options, &robust_in);
  run(slds::DetectionMethod::kRobust, loso, &robust_loso);
  const slds::SwitchScore s_paper = Score(clip, paper.switches);
  const slds::SwitchScore s_hip_in = Score(clip, hip_in.switches);
  const slds::SwitchScore s_hip_loso = Score(clip, hip_loso.switches);
  const slds::SwitchScore s_rob_in = Score(clip, robust_in.switches);
  const slds::SwitchScore s_rob_loso = Score(clip, robust_loso.switches);
  const std::string g = slds::GaitName(clip.gait);
  means["paper/" + g].push_back(s_paper.f1);
  means["hip_in/" + g].push_back(s_hip_in.f1);
  means["hip_loso/" + g].push_back(s_hip_loso.f1);
  means["robust_in/" + g].push_back(s_rob_in.f1);
  means["robust_loso/" + g].push_back(s_rob_loso.f1);
  clip_table << "| " << clip.name << " | " << g << " | "
             << clip.input.reference_heel_strikes.size() << " | " << Fixed(s_paper.f1)
             << " | " << Fixed(s_hip_in.f1) << " | " << Fixed(s_hip_loso.f1) << " | "
             << Fixed(s_rob_in.f1) << " | " << Fixed(s_rob_loso.f1) << " | "
             << Fixed(s_rob_loso.offset_mean, 1) << " +- " << Fixed(s_rob_loso.offset_sd, 1)
             << " | " << slds::GaitName(robust_loso.gait.gait) << " |\n";
  per_clip.push_back({{"clip", clip.name}, {"gait", g},
                      {"paper_f1", s_paper.f1}, {"hip_extremum_f1_in_sample", s_hip_in.f1},
                      {"hip_extremum_f1_loso", s_hip_loso.f1},
                      {"robust_f1_in_sample", s_rob_in.f1}, {"robust_f1_loso", s_rob_loso.f1},
                      {"paper_switches", paper.switches.size()},
                      {"robust_switches", robust_loso.switches},
                      {"reference_heel_strikes", clip.input.reference_heel_strikes}});
  // Paper peaks: nearer a heel strike or a toe-off (within the tolerance), or other.
  const int gait_index = static_cast<int>(clip.gait);
  const int tolerance = Tolerance(clip.gait);
  for (int p : paper.switches) {
    int d_hs = 1 << 20, d_to = 1 << 20;
    for (int r : clip.input.reference_heel_strikes) d_hs = std::min(d_hs, std::abs(p - r));
    for (int r : clip.input.reference_toe_offs) d_to = std::min(d_to, std::abs(p - r));
    if (d_hs <= tolerance && d_hs <= d_to) {
      ++peaks_near_hs[gait_index];
    } else if (d_to <= tolerance) {
      ++peaks_near_to[gait_index];
    } else {
      ++peaks_other[gait_index];
    }
  }
  if (FLAGS_figures) {
    slds::DetectionFigure figure;
    figure.title = clip.name + ": paper residual (i = 3, rank 8); red: robust (LOSO) "
                   "heel strikes, blue: kinematic reference";
    slds::ExitIfError(clip.input.sequence.SelectChannels(clip.input.default_channels,
                                                         &figure.channels));
    figure.residual = paper.residual.signal;
    figure.detected = robust_loso.switches;
    figure.reference = clip.input.reference_heel_strikes;
    slds::ExitIfError(slds::RenderDetectionFigure(
        figure, OutputDir() + "/" + clip.name + "_detection.png"));
  }
}

// Mean and minimum F1 per method and gait, and the paper's peaks by nearest event.
std::string MeanAndPeakTables(const Tallies& tallies, nlohmann::json* mean_json_out) {
  const std::map<std::string, std::vector<double>>& means = tallies.means;
  const int* peaks_near_hs = tallies.peaks_near_hs;
  const int* peaks_near_to = tallies.peaks_near_to;
  const int* peaks_other = tallies.peaks_other;
  nlohmann::json& mean_json = *mean_json_out;
  auto mean = [](const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / v.size();
  };
  auto minimum = [](const std::vector<double>& v) {
    return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end());
  };
  std::ostringstream mean_table;
  mean_table << "| method | walks mean F1 (+-4) | walks min | runs mean F1 (+-6) | runs min |\n"
             << "|---|---|---|---|---|\n";
  for (const std::string method : {"paper", "hip_in", "hip_loso", "robust_in", "robust_loso"}) {
    const std::vector<double>& w = means.at(method + "/walk");
    const std::vector<double>& r = means.at(method + "/run");
    mean_table << "| " << method << " | " << Fixed(mean(w), 3) << " | " << Fixed(minimum(w), 2)
               << " | " << Fixed(mean(r), 3) << " | " << Fixed(minimum(r), 2) << " |\n";
    mean_json[method] = {{"walk_mean_f1", mean(w)}, {"walk_min_f1", minimum(w)},
                         {"run_mean_f1", mean(r)}, {"run_min_f1", minimum(r)}};
  }
  std::ostringstream peak_table;
  peak_table << "| gait | paper peaks near a heel strike | near a toe-off | other |\n"
             << "|---|---|---|---|\n";
  for (int g = 0; g < 2; ++g) {
    peak_table << "| " << slds::GaitName(static_cast<slds::Gait>(g)) << " | " << peaks_near_hs[g]
               << " | " << peaks_near_to[g] << " | " << peaks_other[g] << " |\n";
  }
  return "## Mean F1 (lag unit: " + FLAGS_lag_unit + ")\n\n" + mean_table.str() +
         "\n## Paper peaks by nearest event\n\n" + peak_table.str();
}

}  // namespace

int main(int argc, char** argv) {
  slds::ParseFlagsOrExit("Evaluates the switch detectors on the shared CMU clips.", &argc, &argv);
  slds::RequireFlagsOrExit({"output_dir"});
  slds::LagUnit lag_unit = slds::LagUnit::kFrames;
  if (FLAGS_lag_unit == "step_fraction") {
    lag_unit = slds::LagUnit::kStepFraction;
  } else if (FLAGS_lag_unit != "frames") {
    slds::ExitWithFlagError("lag_unit", "expected frames or step_fraction");
  }
  slds::Outputs outputs;
  if (FLAGS_figures) outputs.DeclareFigures("output_dir");
  OutputDir() = outputs.OpenReportFolderOrExit(FLAGS_output_dir, FLAGS_summary_json);  // staged
  const std::vector<Clip> clips = LoadClips();
  // Calibrations: all clips, and the two leave-one-subject-out folds.
  auto learn = [&](const std::vector<std::string>& subjects, slds::GaitEventOptions* options,
                   slds::GaitCalibrationSummary* summary) {
    std::vector<slds::GaitTrainingClip> training;
    for (const Clip& clip : clips) {
      if (std::find(subjects.begin(), subjects.end(), clip.subject) != subjects.end()) {
        training.push_back(TrainingClip(clip));
      }
    }
    options->lag_unit = lag_unit;
    slds::ExitIfError(slds::LearnGaitCalibration(training, options, summary));
  };
  slds::GaitEventOptions all_options, fold_a, fold_b;
  slds::GaitCalibrationSummary all_summary, summary_a, summary_b;
  learn({"07", "09", "35"}, &all_options, &all_summary);
  learn({"07", "09"}, &fold_a, &summary_a);  // tests 35
  learn({"35"}, &fold_b, &summary_b);        // tests 07, 09

  const std::string calibration_table = CalibrationTable(all_options, fold_a, fold_b);

  // Per-clip table.
  Tallies tallies;
  tallies.clip_table << "| clip | gait | ref HS | paper F1 | hip (in-sample) | hip (LOSO) | robust "
                        "(in-sample) | robust (LOSO) | robust LOSO offset | gait classified |\n"
                     << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Clip& clip : clips) {
    // Subject 35 is tested by fold a (fit on 07 + 09), the others by fold b (fit on 35).
    EvaluateClip(clip, all_options, clip.subject == "35" ? fold_a : fold_b, &tallies);
  }
  nlohmann::json mean_json;
  const std::string tables = MeanAndPeakTables(tallies, &mean_json);
  const std::string report = tables + "\n## Per clip\n\n" + tallies.clip_table.str() +
                             "\n## Calibration\n\n" + calibration_table;
  slds::ExitIfError(
      slds::WriteFileAtomically(OutputDir() + "/cmu_tables_" + FLAGS_lag_unit + ".md", report));
  std::cout << report;
  nlohmann::json summary = {{"means", mean_json}, {"clips", tallies.per_clip}, {"lag_unit", FLAGS_lag_unit}};
  slds::WriteSummaryOrExit(FLAGS_summary_json, summary);
  outputs.CommitOrExit();
  return 0;
}
