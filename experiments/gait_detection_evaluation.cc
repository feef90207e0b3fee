// gait_detection_evaluation: walk/run decision and heel-strike F1 across people,
// offline and online, leave-one-subject-out (docs/detection.md, sections 6-8).
//
//   build/bin/gait_detection_evaluation --cmu_dir=../shared/data/cmu \
//       --more_dir=../shared/data/cmu_more --output_dir=build/gait_detection \
//       --summary_json=build/gait_detection/summary.json
//
// Subjects 07, 35 (walks), 09, 35 (runs) of the shared clips and 05, 06, 10 (walks), 127
// (runs) of cmu_more. For each subject, every learned constant (cue lags and spreads,
// the walk/run decision: which feature and its threshold) is fitted on the other
// subjects' clips, then the subject's clips are scored: heel strikes against the Zeni
// kinematic reference at +-4 frames (walks) and +-6 (runs), offline (DetectGaitEvents)
// and online (OnlineGaitDetector) at each latency. Per clip: the gait decided, its
// margin (spread units of the chosen feature, positive = run), and the features.
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gflags/gflags.h>

#include "slds/detection/gait_events.h"
#include "slds/detection/online_gait_events.h"
#include "slds/detection/switch_scoring.h"
#include "slds/gait/detection_input.h"
#include "experiments/common/gait_scoring.h"
#include "experiments/common/program.h"
#include "slds/base/file_util.h"

DEFINE_string(cmu_dir, "../shared/data/cmu", "Folder with the shared CMU clips.");
DEFINE_string(more_dir, "../shared/data/cmu_more", "Folder with the cmu_more clips.");
DEFINE_string(latencies, "5,10,15,20", "Online latencies L (frames).");
DEFINE_string(output_dir, "", "Tables and JSON (required).");
DEFINE_string(summary_json, "", "Writes the summary JSON here.");

// The staged output folder of this run (renamed to --output_dir when it succeeds).
static std::string g_output_dir;


namespace {

struct Clip {
  std::string name;
  std::string subject;
  bool shared = true;  // from the shared folder (else cmu_more: people never seen)
  slds::Gait gait = slds::Gait::kWalk;
  slds::DetectionInput input;
  Eigen::MatrixXd angles;
};


slds::SwitchScore Score(const Clip& clip, const std::vector<int>& detected) {
  return slds::ScoreHeelStrikes(detected, clip.input.reference_heel_strikes, clip.gait,
                                clip.input.sequence.num_frames());
}

std::string Fixed(double value, int digits = 2) { return slds::FixedDigits(value, digits); }

std::string Group(const Clip& clip) {
  return std::string(clip.shared ? "shared" : "new") + "/" + slds::GaitName(clip.gait);
}

void LoadClips(const std::string& dir, const std::vector<std::string>& names,
               slds::Gait gait, bool shared, std::vector<Clip>* clips) {
  for (const std::string& name : names) {
    Clip clip;
    clip.name = name;
    clip.subject = name.substr(0, name.find('_'));
    clip.shared = shared;
    clip.gait = gait;
    slds::DetectionInputOptions options;
    options.input = dir + "/" + name + ".amc";
    options.asf = dir + "/" + clip.subject + ".asf";
    slds::ExitIfError(slds::ReadDetectionInput(options, &clip.input));
    slds::Sequence angles;
    slds::ExitIfError(clip.input.sequence.SelectChannels(clip.input.default_channels, &angles));
    clip.angles = angles.samples;
    clips->push_back(std::move(clip));
  }
}

// Online heel strikes; *max_delay receives the largest reported_at - frame.
std::vector<int> OnlineStrikes(const Clip& clip, const slds::GaitEventOptions& gait, int latency,
                               int* max_delay, slds::Gait* final_gait) {
  slds::OnlineGaitOptions options;
  options.latency = latency;
  options.gait = gait;
  options.sample_rate_hz = clip.input.sequence.sample_rate_hz;
  slds::OnlineGaitDetector detector;
  slds::ExitIfError(detector.Reset(options));
  std::vector<slds::OnlineGaitEvent> events;
  for (int t = 0; t < clip.angles.cols(); ++t) {
    slds::ExitIfError(detector.AddFrame(clip.angles.col(t), &events).WithContext(clip.name));
  }
  detector.Finish(&events);
  std::vector<int> strikes;
  *max_delay = 0;
  for (const slds::OnlineGaitEvent& e : events) {
    *max_delay = std::max(*max_delay, e.reported_at - e.event.frame);
    if (e.event.kind == slds::EventKind::kHeelStrike) strikes.push_back(e.event.frame);
  }
  *final_gait = detector.gait();
  return strikes;
}

// One calibration per held-out subject (the detector's lags and the walk/run decision
// learned from every other subject's clips).
void LearnFolds(const std::vector<Clip>& clips, const std::set<std::string>& subjects,
                std::map<std::string, slds::GaitEventOptions>* folds_out,
                std::map<std::string, slds::GaitCalibrationSummary>* summaries_out) {
  std::map<std::string, slds::GaitEventOptions>& folds = *folds_out;
  std::map<std::string, slds::GaitCalibrationSummary>& fold_summaries = *summaries_out;
  for (const std::string& held_out : subjects) {
    std::vector<slds::GaitTrainingClip> training;
    for (const Clip& clip : clips) {
      if (clip.subject == held_out) continue;
      slds::GaitTrainingClip t;
      t.angles = clip.angles;
      t.sample_rate_hz = clip.input.sequence.sample_rate_hz;
      t.heel_strikes = clip.input.heel_strikes;
      t.toe_offs = clip.input.toe_offs;
      t.gait = clip.gait;
      training.push_back(std::move(t));
    }
    slds::GaitEventOptions options;
    slds::ExitIfError(slds::LearnGaitCalibration(training, &options, &fold_summaries[held_out])
                          .WithContext("fold without subject " + held_out));
    folds[held_out] = options;
  }

}

// The walk/run decision learned on every clip (what the library defaults hold).
slds::GaitDecision LearnDecisionOnAllClips(const std::vector<Clip>& clips) {
  slds::GaitDecision all_decision;
  std::vector<slds::GaitFeatures> features;
  std::vector<slds::Gait> labels;
  for (const Clip& clip : clips) {
    slds::GaitFeatures f;
    slds::ExitIfError(slds::ComputeClipGaitFeatures(
        clip.angles, clip.input.sequence.sample_rate_hz, slds::GaitEventOptions(), &f));
    features.push_back(f);
    labels.push_back(clip.gait);
  }
  slds::GaitDecisionSummary summary;
  slds::ExitIfError(slds::LearnGaitDecision(features, labels, &all_decision, &summary));
  return all_decision;
}

// The per-fold decision table.
std::string FoldTable(const std::map<std::string, slds::GaitEventOptions>& folds,
                      const std::map<std::string, slds::GaitCalibrationSummary>& fold_summaries) {
  std::ostringstream fold_table;
  fold_table << "| held-out subject | decision (run if) | separation (gap / spread) per feature |\n"
             << "|---|---|---|\n";
  for (const auto& [subject, options] : folds) {
    const slds::GaitDecision& d = options.decision;
    fold_table << "| " << subject << " | " << slds::GaitFeatureName(d.feature)
               << (d.direction > 0 ? " > " : " < ") << Fixed(d.threshold, 3) << " | ";
    for (int f = 0; f < slds::kNumGaitFeatures; ++f) {
      fold_table << (f ? ", " : "") << slds::GaitFeatureName(f) << " "
                 << Fixed(fold_summaries.at(subject).decision.separation[f], 2);
    }
    fold_table << " |\n";
  }
  return fold_table.str();
}

// Offline and online detection of every clip with its fold's calibration: the per-clip
// table and JSON, F1 per "group/offline" and "group/L<latency>", the decisions.
struct ClipResults {
  std::ostringstream clip_table;
  std::map<std::string, std::vector<double>> f1;
  int decisions_correct = 0, online_decisions_correct = 0, max_delay_all = 0;
  nlohmann::json per_clip = nlohmann::json::array();
};

void EvaluateClips(const std::vector<Clip>& clips, const std::vector<int>& latencies,
                   const std::map<std::string, slds::GaitEventOptions>& folds, ClipResults* results) {
  std::ostringstream& clip_table = results->clip_table;
  std::map<std::string, std::vector<double>>& f1 = results->f1;
  int& decisions_correct = results->decisions_correct;
  int& online_decisions_correct = results->online_decisions_correct;
  int& max_delay_all = results->max_delay_all;
  nlohmann::json& per_clip = results->per_clip;
  clip_table << "| clip | gait | decided | margin | support phase | stance knee | knee range "
                "| hip range | step s | offline F1 |";
  for (int L : latencies) clip_table << " online L=" << L << " |";
  clip_table << " online gait (L=10) |\n|---|---|---|---|---|---|---|---|---|---|";
  for (size_t k = 0; k < latencies.size(); ++k) clip_table << "---|";
  clip_table << "---|\n";
  for (const Clip& clip : clips) {
    const slds::GaitEventOptions& options = folds.at(clip.subject);
    slds::GaitEvents offline;
    slds::ExitIfError(slds::DetectGaitEvents(clip.angles, clip.input.sequence.sample_rate_hz,
                                             slds::GaitMethod::kRobust, options, &offline)
                          .WithContext(clip.name));
    const slds::SwitchScore offline_score = Score(clip, offline.heel_strikes);
    decisions_correct += offline.gait == clip.gait;
    f1[Group(clip) + "/offline"].push_back(offline_score.f1);
    const auto& v = offline.features.values;
    clip_table << "| " << clip.name << " | " << slds::GaitName(clip.gait) << " | "
               << slds::GaitName(offline.gait) << " | " << Fixed(offline.gait_margin, 1) << " | "
               << Fixed(v[slds::kFeatureSupportPhase], 3) << " | "
               << Fixed(v[slds::kFeatureStanceKneeFlexion], 1) << " | "
               << Fixed(v[slds::kFeatureKneeRange], 1) << " | "
               << Fixed(v[slds::kFeatureHipRange], 1) << " | "
               << Fixed(v[slds::kFeatureStepSeconds], 3) << " | " << Fixed(offline_score.f1)
               << " |";
    nlohmann::json online_json;
    std::string online_gait;
    for (int L : latencies) {
      int max_delay = 0;
      slds::Gait final_gait;
      const std::vector<int> strikes = OnlineStrikes(clip, options, L, &max_delay, &final_gait);
      const slds::SwitchScore score = Score(clip, strikes);
      f1[Group(clip) + "/L" + std::to_string(L)].push_back(score.f1);
      clip_table << " " << Fixed(score.f1) << " |";
      online_json[std::to_string(L)] = {{"f1", score.f1}, {"max_delay", max_delay},
                                        {"gait", slds::GaitName(final_gait)}};
      max_delay_all = std::max(max_delay_all, max_delay - L);
      if (L == 10) {
        online_gait = slds::GaitName(final_gait);
        online_decisions_correct += final_gait == clip.gait;
      }
    }
    clip_table << " " << online_gait << " |\n";
    nlohmann::json features;
    for (int f = 0; f < slds::kNumGaitFeatures; ++f) features[slds::GaitFeatureName(f)] = v[f];
    per_clip.push_back({{"clip", clip.name}, {"gait", slds::GaitName(clip.gait)},
                        {"decided", slds::GaitName(offline.gait)},
                        {"margin", offline.gait_margin}, {"features", features},
                        {"offline_f1", offline_score.f1}, {"online", online_json}});
  }
}

// Mean F1 per group (shared/new people, walks/runs), offline and per latency.
std::string MeanTable(const std::map<std::string, std::vector<double>>& f1_in,
                      const std::vector<int>& latencies, nlohmann::json* means_out) {
  std::map<std::string, std::vector<double>> f1 = f1_in;
  nlohmann::json& means = *means_out;
  auto mean = [](const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / v.size();
  };
  std::ostringstream mean_table;
  mean_table << "| clips | offline |";
  for (int L : latencies) mean_table << " online L=" << L << " |";
  mean_table << "\n|---|---|";
  for (size_t k = 0; k < latencies.size(); ++k) mean_table << "---|";
  mean_table << "\n";
  for (const std::string group : {"shared/walk", "shared/run", "new/walk", "new/run"}) {
    mean_table << "| " << group << " (" << f1[group + "/offline"].size() << ") | "
               << Fixed(mean(f1[group + "/offline"]), 3) << " |";
    means[group]["offline"] = mean(f1[group + "/offline"]);
    for (int L : latencies) {
      const std::string key = group + "/L" + std::to_string(L);
      mean_table << " " << Fixed(mean(f1[key]), 3) << " |";
      means[group]["L" + std::to_string(L)] = mean(f1[key]);
    }
    mean_table << "\n";
  }
  return mean_table.str();
}

}  // namespace

int main(int argc, char** argv) {
  slds::ParseFlagsOrExit("Walk/run decision and heel-strike F1 across people.", &argc, &argv);
  const std::vector<int> latencies = slds::ParseIntListOrExit("latencies", FLAGS_latencies);
  for (int L : latencies) {
    if (L < 1) slds::ExitWithFlagError("latencies", "expected integers >= 1");
  }
  slds::RequireFlagsOrExit({"output_dir"});
  slds::Outputs outputs;
  g_output_dir = outputs.OpenReportFolderOrExit(FLAGS_output_dir, FLAGS_summary_json);  // staged
  std::vector<Clip> clips;
  LoadClips(FLAGS_cmu_dir, {"07_01", "07_02", "07_05", "07_09", "07_11", "35_01", "35_02",
                            "35_03", "35_04"}, slds::Gait::kWalk, true, &clips);
  LoadClips(FLAGS_cmu_dir, {"09_01", "09_02", "09_04", "09_06", "09_08", "35_17", "35_18",
                            "35_19", "35_21", "35_23"}, slds::Gait::kRun, true, &clips);
  LoadClips(FLAGS_more_dir, {"05_01", "06_01", "10_04"}, slds::Gait::kWalk, false, &clips);
  LoadClips(FLAGS_more_dir, {"127_06", "127_07", "127_08"}, slds::Gait::kRun, false, &clips);
  std::set<std::string> subjects;
  for (const Clip& clip : clips) subjects.insert(clip.subject);

  std::map<std::string, slds::GaitEventOptions> folds;
  std::map<std::string, slds::GaitCalibrationSummary> fold_summaries;
  LearnFolds(clips, subjects, &folds, &fold_summaries);
  const slds::GaitDecision all_decision = LearnDecisionOnAllClips(clips);
  const std::string fold_table = FoldTable(folds, fold_summaries);
  ClipResults results;
  EvaluateClips(clips, latencies, folds, &results);
  const std::ostringstream& clip_table = results.clip_table;
  const int decisions_correct = results.decisions_correct;
  const int online_decisions_correct = results.online_decisions_correct;
  const int max_delay_all = results.max_delay_all;
  const nlohmann::json& per_clip = results.per_clip;
  nlohmann::json means;
  const std::string mean_table = MeanTable(results.f1, latencies, &means);
  const std::string report =
      "## Mean heel-strike F1, leave-one-subject-out (+-4 walks, +-6 runs)\n\n" +
      mean_table + "\nwalk/run decided correctly: offline " +
      std::to_string(decisions_correct) + " of " + std::to_string(clips.size()) +
      ", online (L = 10, final) " + std::to_string(online_decisions_correct) + " of " +
      std::to_string(clips.size()) + "\n\n## Per clip\n\n" + clip_table.str() +
      "\n## Decision per fold\n\n" + fold_table + "\nall clips: " +
      slds::GaitFeatureName(all_decision.feature) + (all_decision.direction > 0 ? " > " : " < ") +
      Fixed(all_decision.threshold, 4) + ", scale " + Fixed(all_decision.scale, 4) +
      ", fallback step " + Fixed(all_decision.fallback_step_seconds, 3) + " s\n";
  slds::ExitIfError(slds::WriteFileAtomically(g_output_dir + "/gait_detection.md", report));
  std::cout << report;
  slds::WriteSummaryOrExit(FLAGS_summary_json,
                           {{"means", means}, {"clips", per_clip},
                            {"decisions_correct", decisions_correct},
                            {"online_decisions_correct", online_decisions_correct},
                            {"latency_violation", max_delay_all > 0}});
  outputs.CommitOrExit();
  return 0;
}
