// slds_classify: which learned gait model explains each clip best (model likelihood).
//
//   build/bin/slds_classify --models=walk.json,run.json --labels=walk,run \
//       --inputs=35_01.amc,35_17.amc --asf=35.asf --truth=walk,run \
//       --figure_png=scores.png --summary_json=classify.json
//
// Per clip and model: the mean per-frame one-step predictive log-likelihood (nats per
// frame; gait/classification.h), the label of the highest, and the margin (best minus
// second best). Summary: {"clips": [{"clip", "label", "margin", "log_likelihood":
// {label: value}}]}, with --truth also "accuracy" and "confusion" ({"classes", "counts"}
// with counts[true][predicted]). --figure_png (two labels and --truth): the score
// (first label minus second) per clip and its ROC curve.
#include <algorithm>
#include <iostream>
#include <set>

#include <gflags/gflags.h>

#include "slds/gait/classification.h"
#include "slds/gait/gait_data.h"
#include "slds/gait/gait_model.h"
#include "experiments/common/program.h"

DEFINE_string(models, "", "Comma list of gait model JSON files (slds_learn), required.");
DEFINE_string(labels, "", "Comma list of labels, one per model, required.");
DEFINE_string(inputs, "", "Comma list of AMC or BVH clips to classify.");
SLDS_DEFINE_CLIP_INPUT_FLAGS();
DEFINE_string(truth, "", "Optional comma list of true labels, one per clip.");
DEFINE_string(complement, "profile", "What the PCA basis leaves out: profile or none.");
DEFINE_int32(first_frame, 10, "First frame scored (>= 1).");
DEFINE_string(figure_png, "", "Score and ROC figure (two labels, with --truth).");
DEFINE_string(summary_json, "", "Summary JSON.");

int main(int argc, char** argv) {
  slds::ParseFlagsOrExit("Classifies gait clips by model likelihood.", &argc, &argv);
  if (FLAGS_models.empty()) slds::ExitWithFlagError("models", "required (comma list of model files)");
  if (FLAGS_labels.empty()) slds::ExitWithFlagError("labels", "required (one label per model)");
  const std::vector<std::string> model_paths = slds::ParseStringListOrExit("models", FLAGS_models);
  const std::vector<std::string> labels = slds::ParseStringListOrExit("labels", FLAGS_labels);
  if (labels.size() != model_paths.size()) {
    slds::ExitWithFlagError("labels", "expected " + std::to_string(model_paths.size()) +
                                          " labels (one per model), got " +
                                          std::to_string(labels.size()));
  }
  slds::ClassificationOptions options;
  if (!slds::ParseComplementTerm(FLAGS_complement, &options.complement)) {
    slds::ExitWithFlagError("complement", "expected profile or none, got '" + FLAGS_complement + "'");
  }
  options.first_frame = FLAGS_first_frame;
  std::string error;
  if (!options.IsValid(&error)) slds::ExitWithFlagError("first_frame", error);
  std::vector<slds::ClipSpec> specs;
  slds::ExitIfError(slds::ResolveClipSpecs(FLAGS_inputs, FLAGS_asf, FLAGS_data_dir, &specs, FLAGS_skeleton_map));
  if (specs.empty()) slds::ExitWithFlagError("inputs", "no clips given");
  std::vector<std::string> truth;
  if (!FLAGS_truth.empty()) {
    truth = slds::ParseStringListOrExit("truth", FLAGS_truth);
    if (truth.size() != specs.size()) {
      slds::ExitWithFlagError("truth", "expected " + std::to_string(specs.size()) +
                                           " labels (one per clip), got " +
                                           std::to_string(truth.size()));
    }
    for (const std::string& label : truth) {
      if (std::find(labels.begin(), labels.end(), label) == labels.end()) {
        slds::ExitWithFlagError("truth", "label '" + label + "' is not one of --labels=" +
                                             FLAGS_labels);
      }
    }
  }
  const std::set<std::string> distinct(labels.begin(), labels.end());
  if (!FLAGS_figure_png.empty() && (distinct.size() != 2 || truth.empty())) {
    slds::ExitWithFlagError("figure_png", "needs exactly two labels and --truth");
  }
  slds::Outputs outputs;
  outputs.Declare("figure_png", FLAGS_figure_png);
  outputs.Declare("summary_json", FLAGS_summary_json);
  outputs.OpenOrExit();
  std::vector<slds::GaitModel> models(model_paths.size());
  for (size_t k = 0; k < models.size(); ++k) {
    slds::ExitIfError(slds::ReadGaitModel(model_paths[k], &models[k]));
  }
  slds::Status set_status = slds::CheckModelSet(models, labels);
  if (!set_status.ok()) slds::ExitWithFlagError("models", set_status.message());

  nlohmann::json clips = nlohmann::json::array();
  std::vector<std::string> predicted, names;
  std::vector<double> scores;
  for (const slds::ClipSpec& spec : specs) {
    slds::GaitClip clip;
    slds::ExitIfError(slds::LoadGaitClip(spec, &clip));
    slds::ClipClassification result;
    slds::ExitIfError(slds::ClassifyClip(models, labels, clip, options, &result));
    std::cout << clip.name() << ": " << result.label << " (margin " << result.margin << ")";
    for (const auto& [label, value] : result.log_likelihood) std::cout << "  " << label << " " << value;
    std::cout << "\n";
    clips.push_back({{"clip", result.clip}, {"label", result.label}, {"margin", result.margin},
                     {"log_likelihood", result.log_likelihood}});
    predicted.push_back(result.label);
    names.push_back(result.clip);
    if (distinct.size() == 2) {
      scores.push_back(result.log_likelihood[*distinct.begin()] -
                       result.log_likelihood[*distinct.rbegin()]);
    }
  }
  nlohmann::json summary = {{"clips", clips}, {"models", model_paths}, {"labels", labels},
                            {"complement", slds::ComplementTermName(options.complement)}};
  if (!truth.empty()) {
    const slds::ConfusionMatrix confusion = slds::ComputeConfusion(truth, predicted);
    summary["accuracy"] = confusion.accuracy;
    summary["confusion"] = {{"classes", confusion.classes}, {"counts", confusion.counts}};
    std::cout << "accuracy " << confusion.accuracy << "\n" << confusion.ToMarkdown();
    if (!FLAGS_figure_png.empty()) {
      std::vector<bool> positive;
      for (const std::string& t : truth) positive.push_back(t == *distinct.begin());
      slds::ExitIfError(slds::RenderClassificationFigure(
          "log-likelihood " + *distinct.begin() + " minus " + *distinct.rbegin(), names, scores,
          positive, *distinct.begin(), outputs.Path("figure_png")));
    }
  }
  slds::WriteSummaryOrExit(FLAGS_summary_json, summary);
  outputs.CommitOrExit();
  return 0;
}
