// classification_evaluation: gait recognition by model likelihood on held-out clips
// (docs/detection.md, section 9).
//
//   build/bin/classification_evaluation --cmu_dir=../shared/data/cmu \
//       --more_dir=../shared/data/cmu_more --output_dir=build/classification \
//       --summary_json=build/classification/summary.json
//
// Tasks (each model learned by LearnGaitModel on the training clips only):
//   walk_run_loco     shared clips; a walk and a run model from every other clip
//   walk_run_loso     every subject (07, 09, 35, 05, 06, 10, 127): models from the other
//                     subjects' walks and runs, tested on all of the subject's clips
//   subject_walks     07 vs 35 from held-out walk trials (leave-one-clip-out)
//   subject_runs      09 vs 35 from held-out run trials (leave-one-clip-out)
// Per task: per clip label and margin, accuracy, confusion matrix, and the score figure
// (log-likelihood of the first label minus the second, with its ROC curve).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <gflags/gflags.h>

#include "slds/gait/classification.h"
#include "slds/gait/gait_data.h"
#include "slds/gait/gait_pipeline.h"
#include "experiments/common/program.h"
#include "slds/base/file_util.h"

DEFINE_string(cmu_dir, "../shared/data/cmu", "Folder with the shared CMU clips.");
DEFINE_string(more_dir, "../shared/data/cmu_more", "Folder with the cmu_more clips.");
DEFINE_string(output_dir, "", "Tables, figures, JSON (required).");
DEFINE_int32(pca_components, 8, "q of every learned model.");
DEFINE_int32(state_dim, 12, "n of every learned model.");
DEFINE_bool(refine, false, "Joint Ceres refinement when learning (slower).");
DEFINE_string(complement, "profile", "What the PCA basis leaves out: profile or none.");
DEFINE_string(tasks, "walk_run_loco,walk_run_loso,subject_walks,subject_runs",
              "Comma list of tasks to run.");
DEFINE_string(summary_json, "", "Summary JSON.");

// The staged output folder of this run (renamed to --output_dir when it succeeds).
static std::string g_output_dir;


namespace {

struct Item {
  slds::GaitClip clip;
  std::string subject;
  std::string gait;  // "walk" or "run"
  bool shared = true;
};

std::vector<Item> g_items;
slds::GaitLearnOptions g_learn;
std::map<std::string, slds::GaitModel> g_cache;  // key: sorted clip names
double g_learn_seconds = 0.0;
int g_learned = 0;

const slds::GaitModel& ModelOf(const std::vector<int>& indices) {
  std::string key;
  for (int k : indices) key += g_items[k].clip.name() + ",";
  auto it = g_cache.find(key);
  if (it != g_cache.end()) return it->second;
  std::vector<slds::GaitClip> clips;
  for (int k : indices) clips.push_back(g_items[k].clip);
  slds::GaitModel model;
  slds::GaitLearnSummary summary;
  const auto start = std::chrono::steady_clock::now();
  slds::ExitIfError(slds::LearnGaitModel(clips, g_learn, &model, &summary).WithContext("learning from " + key));
  g_learn_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ++g_learned;
  return g_cache.emplace(key, std::move(model)).first->second;
}

void Load(const std::string& dir, const std::vector<std::string>& names, const std::string& gait,
          bool shared) {
  for (const std::string& name : names) {
    Item item;
    const std::string subject = name.substr(0, name.find('_'));
    slds::ClipSpec spec{dir + "/" + subject + ".asf", dir + "/" + name + ".amc", name};
    slds::ExitIfError(slds::LoadGaitClip(spec, &item.clip));
    item.subject = subject;
    item.gait = gait;
    item.shared = shared;
    g_items.push_back(std::move(item));
  }
}

// A test: clip index, its truth, and for each label the training clip indices.
struct Case {
  int clip = 0;
  std::string truth;
  std::map<std::string, std::vector<int>> training;
};

nlohmann::json RunTask(const std::string& task, const std::vector<Case>& cases,
                       const slds::ClassificationOptions& options, std::string* markdown) {
  std::vector<std::string> truth, predicted, names;
  std::vector<double> scores;
  std::ostringstream table;
  table << "| clip | truth | label | margin (nats/frame) |";
  const std::vector<std::string> labels = [&] {
    std::vector<std::string> l;
    for (const auto& [label, list] : cases.front().training) l.push_back(label);
    return l;
  }();
  for (const std::string& l : labels) table << " " << l << " |";
  table << "\n|---|---|---|---|";
  for (size_t k = 0; k < labels.size(); ++k) table << "---|";
  table << "\n";
  nlohmann::json clips = nlohmann::json::array();
  for (const Case& c : cases) {
    std::vector<slds::GaitModel> models;
    std::vector<std::string> model_labels;
    for (const auto& [label, indices] : c.training) {
      models.push_back(ModelOf(indices));
      model_labels.push_back(label);
    }
    slds::ClipClassification result;
    slds::ExitIfError(slds::ClassifyClip(models, model_labels, g_items[c.clip].clip, options, &result));
    truth.push_back(c.truth);
    predicted.push_back(result.label);
    names.push_back(result.clip);
    scores.push_back(result.log_likelihood[labels.front()] - result.log_likelihood[labels.back()]);
    char margin[32];
    std::snprintf(margin, sizeof(margin), "%.2f", result.margin);
    table << "| " << result.clip << " | " << c.truth << " | " << result.label << " | " << margin << " |";
    for (const std::string& l : labels) {
      char v[32];
      std::snprintf(v, sizeof(v), "%.2f", result.log_likelihood[l]);
      table << " " << v << " |";
    }
    table << "\n";
    clips.push_back({{"clip", result.clip}, {"truth", c.truth}, {"label", result.label},
                     {"margin", result.margin}, {"log_likelihood", result.log_likelihood}});
  }
  const slds::ConfusionMatrix confusion = slds::ComputeConfusion(truth, predicted);
  std::vector<bool> positive;
  for (const std::string& t : truth) positive.push_back(t == labels.front());
  const slds::RocCurve roc = slds::ComputeRoc(scores, positive);
  slds::ExitIfError(slds::RenderClassificationFigure(
      task + ": log-likelihood " + labels.front() + " minus " + labels.back(), names, scores,
      positive, labels.front(), g_output_dir + "/" + task + ".png"));
  char line[160];
  std::snprintf(line, sizeof(line), "accuracy %.3f (%d of %zu), ROC AUC %.3f\n\n",
                confusion.accuracy,
                static_cast<int>(std::lround(confusion.accuracy * truth.size())), truth.size(),
                roc.auc);
  *markdown += "## " + task + "\n\n" + line + confusion.ToMarkdown() + "\n" + table.str() + "\n";
  return {{"clips", clips}, {"accuracy", confusion.accuracy}, {"auc", roc.auc},
          {"confusion", {{"classes", confusion.classes}, {"counts", confusion.counts}}}};
}

std::vector<int> Select(const std::function<bool(const Item&)>& keep) {
  std::vector<int> out;
  for (size_t k = 0; k < g_items.size(); ++k) {
    if (keep(g_items[k])) out.push_back(static_cast<int>(k));
  }
  return out;
}

std::vector<int> Without(std::vector<int> list, int k) {
  list.erase(std::remove(list.begin(), list.end(), k), list.end());
  return list;
}

}  // namespace

int main(int argc, char** argv) {
  slds::ParseFlagsOrExit("Gait recognition by model likelihood on held-out clips.", &argc, &argv);
  slds::ClassificationOptions options;
  if (!slds::ParseComplementTerm(FLAGS_complement, &options.complement)) {
    slds::ExitWithFlagError("complement", "expected profile or none");
  }
  g_learn.pca_components = FLAGS_pca_components;
  g_learn.state_dim = FLAGS_state_dim;
  g_learn.refine = FLAGS_refine;
  std::string error;
  if (!g_learn.IsValid(&error)) slds::ExitWithFlagError("pca_components/state_dim", error);
  const std::vector<std::string> tasks = slds::ParseStringListOrExit("tasks", FLAGS_tasks);
  slds::RequireFlagsOrExit({"output_dir"});
  slds::Outputs outputs;
  outputs.DeclareFigures("output_dir");
  g_output_dir = outputs.OpenReportFolderOrExit(FLAGS_output_dir, FLAGS_summary_json);  // staged
  Load(FLAGS_cmu_dir, {"07_01", "07_02", "07_05", "07_09", "07_11", "35_01", "35_02", "35_03", "35_04"},
       "walk", true);
  Load(FLAGS_cmu_dir, {"09_01", "09_02", "09_04", "09_06", "09_08", "35_17", "35_18", "35_19",
                       "35_21", "35_23"}, "run", true);
  Load(FLAGS_more_dir, {"05_01", "06_01", "10_04"}, "walk", false);
  Load(FLAGS_more_dir, {"127_06", "127_07", "127_08"}, "run", false);

  std::string markdown;
  nlohmann::json summary;
  for (const std::string& task : tasks) {
    std::vector<Case> cases;
    if (task == "walk_run_loco") {
      const std::vector<int> walks = Select([](const Item& i) { return i.shared && i.gait == "walk"; });
      const std::vector<int> runs = Select([](const Item& i) { return i.shared && i.gait == "run"; });
      for (int k : Select([](const Item& i) { return i.shared; })) {
        cases.push_back({k, g_items[k].gait, {{"walk", Without(walks, k)}, {"run", Without(runs, k)}}});
      }
    } else if (task == "walk_run_loso") {
      std::vector<std::string> subjects;
      for (const Item& i : g_items) {
        if (std::find(subjects.begin(), subjects.end(), i.subject) == subjects.end()) {
          subjects.push_back(i.subject);
        }
      }
      for (const std::string& s : subjects) {
        const std::vector<int> walks = Select([&](const Item& i) { return i.subject != s && i.gait == "walk"; });
        const std::vector<int> runs = Select([&](const Item& i) { return i.subject != s && i.gait == "run"; });
        for (int k : Select([&](const Item& i) { return i.subject == s; })) {
          cases.push_back({k, g_items[k].gait, {{"walk", walks}, {"run", runs}}});
        }
      }
    } else if (task == "subject_walks" || task == "subject_runs") {
      const bool walks = task == "subject_walks";
      const std::string other = walks ? "07" : "09";
      const std::string gait = walks ? "walk" : "run";
      const std::vector<int> a = Select([&](const Item& i) { return i.subject == other && i.gait == gait; });
      const std::vector<int> b = Select([&](const Item& i) { return i.subject == "35" && i.gait == gait; });
      for (int k : a) cases.push_back({k, other, {{other, Without(a, k)}, {"35", b}}});
      for (int k : b) cases.push_back({k, "35", {{other, a}, {"35", Without(b, k)}}});
    } else {
      slds::ExitWithFlagError("tasks", "unknown task '" + task + "'");
    }
    summary[task] = RunTask(task, cases, options, &markdown);
    std::cout << markdown << std::flush;
  }
  char timing[128];
  std::snprintf(timing, sizeof(timing), "%d models learned in %.1f s\n", g_learned, g_learn_seconds);
  markdown += timing;
  slds::ExitIfError(slds::WriteFileAtomically(g_output_dir + "/classification.md", markdown));
  std::cout << timing;
  summary["models_learned"] = g_learned;
  summary["learn_seconds"] = g_learn_seconds;
  summary["refine"] = FLAGS_refine;
  summary["complement"] = FLAGS_complement;
  slds::WriteSummaryOrExit(FLAGS_summary_json, summary);
  outputs.CommitOrExit();
  return 0;
}
