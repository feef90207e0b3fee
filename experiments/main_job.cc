// main_job: the README's main experiment, end to end, into --output_dir (results/).
//
//   build/bin/main_job --output_dir=results                 # the shipped sample, data/cmu
//   build/bin/main_job --output_dir=out --data_dir=../shared/data/cmu   # any CMU folder
//
// Stages (each prints its progress):
//   1. walker    the passive walker: leg angles and switches, and the paper's Figures 1-2
//                (linear vs switching model residuals, detection residual).
//   2. learn     per gait (walks / runs, split by mean root speed), the switching model,
//                the single linear model and the VAR baseline from every clip of the gait
//                -> results/models/<gait>.json.
//   3. ablation  leave-one-clip-out evaluation of every variant (the default model is
//                the held-out evaluation of the report), Figure 5 on the training clips;
//                the job list is split into --threads shards run side by side and merged
//                exactly, as a Slurm array or GNU parallel would.
//   4. synthesis new walking and running from each model, feet planted: AMC, BVH,
//                filmstrips (training above, synthesis below), foot plots, realism
//                (foot skating, penetration, contact fraction, skate ratio) and gait
//                statistics beside the training clips and the linear model, raw and
//                planted; the realism table (with foot-speed p99 and maximum and the
//                landing ankle) and an animated GIF (training | switching | linear) per
//                gait.
//   5. report    results/report.md with every figure and table.
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gflags/gflags.h>

#include "experiments/common/ablation.h"
#include "slds/gait/gait_data.h"
#include "slds/gait/gait_pipeline.h"
#include "experiments/common/program.h"
#include "slds/gait/foot_planting.h"
#include "slds/gait/gait_synthesis.h"
#include "experiments/common/walker_experiment.h"
#include "experiments/common/walker_figures.h"
#include "slds/base/file_util.h"
#include "slds/mocap/bvh.h"
#include "slds/mocap/figures.h"

DEFINE_string(output_dir, "",
              "Folder for the figures, tables, models and report (required; the README "
              "uses results).");
DEFINE_string(data_dir, "data/cmu", "Folder of CMU clips (*.amc with SUBJECT.asf).");
DEFINE_int32(walker_steps, 12, "Steps of the walker demonstration, >= 1.");
DEFINE_string(variants, "", "Ablation variants (comma list; empty: all).");
DEFINE_int32(threads, 2, "Ablation shards run in parallel (>= 1).");
DEFINE_int32(state_dim, 12, "State dimension of the default model.");
DEFINE_int32(max_iterations, 10, "Ceres iterations per continuous step.");
DEFINE_int32(synthesis_frames, 600, "Frames of each synthesized motion.");
DEFINE_int32(random_seed, 1, "Seed of the synthesis.");
DEFINE_string(summary_json, "", "Summary JSON of the whole job.");

namespace {

double Since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string Fixed(double value, int digits = 2) {
  std::ostringstream out;
  out.setf(std::ios::fixed);
  out.precision(digits);
  out << value;
  return out.str();
}

// What the stages share: the output folder, the summary and report being written, the
// clips by gait, the ablation settings and the merged ablation summary.
struct Job {
  std::string out;
  nlohmann::json summary;
  std::ostringstream report;
  std::vector<slds::GaitClip> clips;
  std::map<std::string, std::vector<slds::GaitClip>> by_gait;
  slds::AblationOptions ablation;
  nlohmann::json merged;
  // Every learning of the job shares its linear models (LinearModelCache): one per
  // training set instead of one per variant, with the same results.
  slds::LinearModelCache linear_cache;
};

// Stage 1: the passive walker demonstration and the paper's Figures 1-2.
void RunWalkerStage(Job* job) {
  const std::string& out = job->out;
  nlohmann::json& summary = job->summary;
  std::ostringstream& report = job->report;
  // 1. Walker.
  std::cout << "== [1/5] walker: passive walker demonstration (" << FLAGS_walker_steps << " steps)"
            << std::endl;
  slds::PassiveWalkerOptions walker;
  walker.steps = FLAGS_walker_steps;
  std::string error;
  if (!walker.IsValid(&error)) slds::ExitWithFlagError("walker_steps", error);
  slds::WalkerDemoResult demo;
  slds::ExitIfError(slds::RunWalkerDemo(walker, out, &demo));
  std::cout << "   " << demo.summary.BriefReport() << "\n   walker figure: " << demo.png_path << std::endl;
  summary["walker"] = {{"switches", demo.data.switches}, {"frames", demo.summary.frames},
                       {"png", demo.png_path}};
  report << "## 1. The passive walker\n\nThe simplest walking model (Garcia et al. 1998) at slope "
         << walker.slope << ", " << walker.steps << " steps: " << demo.data.switches.size()
         << " heel strikes (switches), " << demo.summary.frames << " samples.\n\n![walker](walker_angles.png)\n\n";
  slds::WalkerExperimentOptions walker_experiment;
  walker_experiment.walker = walker;
  slds::WalkerExperimentSummary walker_summary;
  nlohmann::json walker_json;
  slds::ExitIfError(slds::RunWalkerExperiment(walker_experiment, out + "/walker", &walker_summary, &walker_json));
  std::cout << "   " << walker_summary.BriefReport() << std::endl;
  summary["walker_experiment"] = walker_json;
  {
    std::string fragment = slds::WalkerExperimentMarkdown(walker_experiment, walker_summary);
    for (size_t at = fragment.find("]("); at != std::string::npos; at = fragment.find("](", at + 2)) {
      fragment.insert(at + 2, "walker/");
    }
    report << fragment << "\n\n";
  }

}

// Stage 2: load the clips, split them by gait, learn and write one model per gait.
void RunLearnStage(Job* job) {
  const std::string& out = job->out;
  nlohmann::json& summary = job->summary;
  std::ostringstream& report = job->report;
  std::vector<slds::GaitClip>& clips = job->clips;
  slds::AblationOptions& ablation = job->ablation;
  std::map<std::string, std::vector<slds::GaitClip>>& by_gait = job->by_gait;
  std::string error;
  // 2. Clips and models.
  std::vector<slds::ClipSpec> specs;
  slds::ExitIfError(slds::ResolveClipSpecs("", "", FLAGS_data_dir, &specs));
  if (specs.empty()) slds::ExitWithFlagError("data_dir", "no .amc clips in " + FLAGS_data_dir);
  std::cout << "== [2/5] learn: loading " << specs.size() << " clips from " << FLAGS_data_dir << std::endl;
  slds::ExitIfError(slds::LoadGaitClips(specs, &clips));
  ablation.base.state_dim = FLAGS_state_dim;
  ablation.base.max_iterations = FLAGS_max_iterations;
  if (!FLAGS_variants.empty()) {  // empty: every variant
    ablation.variants = slds::ParseStringListOrExit("variants", FLAGS_variants);
  }
  if (!ablation.IsValid(&error)) slds::ExitWithFlagError("variants/state_dim", error);
  report << "## 2. Learning (every clip of each gait)\n\n"
         << "| gait | clips | frames | switching cost (start -> final) | linear cost | Ceres iterations | seconds |\n"
         << "|---|---|---|---|---|---|---|\n";
  for (const slds::GaitClip& clip : clips) {
    std::string gait;
    double speed = 0.0;
    slds::ExitIfError(slds::ClassifyGait(clip, ablation.run_speed_mps, &gait, &speed));
    std::cout << "   " << clip.name() << ": " << clip.num_frames() << " frames, " << Fixed(speed)
              << " m/s -> " << gait << std::endl;
    by_gait[gait].push_back(clip);
  }
  for (const auto& [gait, members] : by_gait) {
    std::cout << "   learning the " << gait << " model from " << members.size() << " clips" << std::endl;
    slds::GaitModel model;
    slds::GaitLearnSummary learned;
    slds::ExitIfError(slds::LearnGaitModel(members, ablation.base, &model, &learned, &job->linear_cache));
    const std::string path = out + "/models/" + gait + ".json";
    slds::ExitIfError(slds::WriteGaitModel(model, path));
    int frames = 0;
    for (const slds::GaitClip& clip : members) frames += clip.num_frames();
    std::cout << "   " << learned.BriefReport() << "\n   model: " << path << std::endl;
    summary["learn"][gait] = learned.ToJson();
    summary["learn"][gait]["model"] = path;
    summary["learn"][gait]["frames"] = frames;
    report << "| " << gait << " | " << members.size() << " | " << frames << " | " << Fixed(learned.cost_initial, 0)
           << " -> " << Fixed(learned.cost_final, 0) << " | " << Fixed(learned.linear_cost_initial, 0) << " -> "
           << Fixed(learned.linear_cost_final, 0) << " | " << learned.ceres_iterations << " | "
           << Fixed(learned.seconds) << " |\n";
  }
  report << "\nCosts are 1/2 sum of squared one-step innovations over all frames (PCA components, "
            "degrees^2). Models: `models/<gait>.json` (slds_evaluate and slds_synthesize read them).\n\n";

}

// Stage 3: the leave-one-clip-out ablation in --threads shards, merged; held-out and
// training-residual sections of the report.
void RunAblationStage(Job* job) {
  const std::string& out = job->out;
  nlohmann::json& summary = job->summary;
  std::ostringstream& report = job->report;
  const std::vector<slds::GaitClip>& clips = job->clips;
  const slds::AblationOptions& ablation = job->ablation;
  const std::map<std::string, std::vector<slds::GaitClip>>& by_gait = job->by_gait;
  nlohmann::json& merged = job->merged;
  // 3. Ablation (leave-one-clip-out), sharded over threads.
  std::cout << "== [3/5] ablation: leave-one-clip-out, " << FLAGS_threads << " shards in parallel" << std::endl;
  std::vector<nlohmann::json> shards(FLAGS_threads);
  std::vector<slds::Status> statuses(FLAGS_threads);
  std::vector<std::thread> workers;
  for (int s = 0; s < FLAGS_threads; ++s) {
    workers.emplace_back([&, s] {
      statuses[s] = slds::RunAblationJobs(clips, ablation, s, FLAGS_threads, &shards[s], &job->linear_cache);
    });
  }
  for (std::thread& worker : workers) worker.join();
  for (const slds::Status& status : statuses) slds::ExitIfError(status);
  for (int s = 0; s < FLAGS_threads; ++s) {
    std::cout << "   shard " << s << ": " << shards[s]["jobs"].get<int>() << " jobs, "
              << Fixed(shards[s]["seconds"].get<double>(), 1) << " s" << std::endl;
  }
  slds::ExitIfError(slds::WriteAblationReport(shards, ablation, out + "/ablation", &merged));
  slds::PredictionErrors errors;
  slds::ExitIfError(slds::PredictionErrors::FromJson(merged["errors"], &errors));

  // Held-out evaluation of the default model, per gait, in the slds_evaluate format.
  report << "## 3. Held-out prediction (leave-one-clip-out, default model)\n\n"
         << "RMS joint-angle error in degrees over the 56 non-root angles, k frames ahead at 120 Hz; "
            "each clip predicted by a model learned from the other clips of its gait. The switching "
            "model learns of a contact " << ablation.base.switch_latency
         << " frames after it and predicts the next ones from its segment-length statistics.\n\n";
  for (const auto& [gait, members] : by_gait) {
    const std::string prefix = "default|" + gait + "|";
    slds::PredictionErrors mine = errors.Renamed([&](const std::string& p) {
      return p.rfind(prefix, 0) == 0 && p.find('|', prefix.size()) == std::string::npos
                 ? p.substr(prefix.size()) : std::string("~other");
    });
    summary["evaluation"][gait] = {{"horizons", slds::HorizonTable(mine, false)},
                                   {"horizons_near_switches", slds::HorizonTable(mine, true)}};
    report << "### " << gait << "s (" << members.size() << " clips)\n\n| predictor |";
    const std::vector<int> horizons = ablation.evaluate.horizons;
    for (int k : horizons) report << " k=" << k << " |";
    report << " near contacts k=1 / 10 / 40 |\n|---|";
    for (size_t h = 0; h <= horizons.size(); ++h) report << "---|";
    report << "\n";
    for (const char* p : {"switching", "linear", "var", "previous_stride", "zero_velocity", "pca_floor"}) {
      report << "| " << p << " |";
      for (int k : horizons) report << " " << Fixed(mine.Rms(p, k, false)) << " |";
      report << " " << Fixed(mine.Rms(p, 1, true)) << " / " << Fixed(mine.Rms(p, 10, true)) << " / "
             << Fixed(mine.Rms(p, 40, true)) << " |\n";
    }
    report << "\n![horizons](ablation/ablation_horizons_" << gait << ".png)\n\n";
    // Drawn from the default variant's held-out clips (when it ran).
    if (std::ifstream(out + "/ablation/ablation_bands_" + gait + ".png").good()) {
      report << "![95 % bands](ablation/ablation_bands_" << gait << ".png)\n\n";
    }
  }
  report << "## 4. Training residuals (the paper's Figure 5)\n\n";
  for (const auto& [gait, members] : by_gait) {
    report << "![Figure 5 " << gait << "](ablation/figure5_" << gait << ".png)\n\n";
    if (std::ifstream(out + "/ablation/figure5_held_out_" + gait + ".png").good()) {
      report << "The same on a held-out clip, 10 and 40 frames ahead, against the full 56-angle VAR:\n\n"
             << "![Figure 5 held out " << gait << "](ablation/figure5_held_out_" << gait << ".png)\n\n";
    }
  }
  report << "The full ablation (refinement, mode start, reset maps, switch times, segmentation by the "
            "paper's detector / the robust one / the hip rule / the kinematic reference, 2 vs 4 modes, "
            "state dimension 4-16) with per-clip tables and the training-residual table is in "
            "[ablation/ablation.md](ablation/ablation.md).\n\n";
  std::ifstream ablation_md(out + "/ablation/ablation.md");
  std::stringstream ablation_text;
  ablation_text << ablation_md.rdbuf();
  std::string text = ablation_text.str();
  // Embed it with its figures' paths relative to the report.
  for (size_t at = text.find("]("); at != std::string::npos; at = text.find("](", at + 2)) {
    if (text.compare(at + 2, 4, "http") != 0) text.insert(at + 2, "ablation/");
  }
  report << "## 5. Ablation\n\n" << text.substr(text.find('\n') + 1) << "\n";

}

// Stage 4: synthesis from each gait's model (AMC, BVH, filmstrips, realism).
void RunSynthesisStage(Job* job) {
  const std::string& out = job->out;
  nlohmann::json& summary = job->summary;
  std::ostringstream& report = job->report;
  const std::map<std::string, std::vector<slds::GaitClip>>& by_gait = job->by_gait;
  // 4. Synthesis from each gait's model.
  std::cout << "== [4/5] synthesis: " << FLAGS_synthesis_frames << " frames per model" << std::endl;
  report << "## 6. Synthesis\n\nEach model generates " << FLAGS_synthesis_frames
         << " frames (seed " << FLAGS_random_seed << "): the modes in their cyclic order, each segment from an "
            "initial state drawn from the mode's bank, for a length drawn from the mode's statistics "
            "(paper section 4), the root moved by the modes' root outputs; the linear model simulated "
            "from its start state for comparison. *Raw* is that motion, *planted* the same with the feet "
            "planted (the switching model where its mode schedule says a foot stands, the linear model "
            "where a foot is low and slow by thresholds learned from the training clips; the pose change "
            "is RMS degrees over the 56 joint angles). Realism on the training clip's floor: foot skating "
            "(horizontal speed of the lowest foot point while in contact), ground penetration, contact "
            "fraction and the skate ratio of motion-generation papers (frames with a foot joint below 5 cm "
            "moving faster than 0.5 m/s); the training row is the mean over the gait's clips. Files: "
            "`synthesis/<gait>.amc`, `.bvh` (planted; opens in Blender).\n\n"
         << "| gait | motion | skating (m/s) | penetration (mm) | contact fraction | skate ratio | "
            "step time (s) | speed (m/s) | pose change (deg RMS) |\n"
         << "|---|---|---|---|---|---|---|---|---|\n";
  slds::ExitIfError(slds::MakeDirectories(out + "/synthesis"));
  std::ostringstream realism_tables;
  for (const auto& [gait, members] : by_gait) {
    slds::GaitModel model;
    const std::string model_path = out + "/models/" + gait + ".json";
    slds::ExitIfError(slds::ReadGaitModel(model_path, &model));
    slds::GaitSynthesisOptions synthesis;
    synthesis.frames = FLAGS_synthesis_frames;
    synthesis.seed = static_cast<uint64_t>(FLAGS_random_seed);
    slds::GaitSynthesisResult result;
    slds::ExitIfError(slds::SynthesizeGait(model, out + "/models", synthesis, &result));
    const std::string base = out + "/synthesis/" + gait;
    slds::ExitIfError(slds::WriteAmc(base + ".amc", result.skeleton, result.motion));
    slds::ExitIfError(slds::WriteBvh(base + ".bvh", result.skeleton, result.motion));
    const int step = static_cast<int>(std::lround(model.sample_rate_hz / 10.0));
    auto frames = [&](const slds::Motion& motion, const std::string& title) {
      slds::FilmstripOptions options;
      for (int k = 0; k < 10 && k * step < motion.num_frames(); ++k) options.frames.push_back(k * step);
      options.title = title + " (every " + std::to_string(step) + " frames)";
      return options;
    };
    auto filmstrip = [&](const slds::Motion& motion, const std::string& title, const std::string& png) {
      slds::ExitIfError(slds::RenderFilmstrip(result.skeleton, motion, frames(motion, title), png));
    };
    filmstrip(result.motion, "Switching model: synthesized " + gait, base + "_switching_filmstrip.png");
    if (result.has_linear) filmstrip(result.linear_motion, "Linear model: synthesized " + gait, base + "_linear_filmstrip.png");
    if (result.has_training) {
      slds::Motion training;
      slds::ExitIfError(slds::ReadAmc(result.training_amc, result.skeleton, &training));
      training.sample_rate_hz = model.sample_rate_hz;
      slds::ExitIfError(slds::RenderFilmstripComparison(
          result.skeleton, training, frames(training, "Training clip " + slds::FileStem(result.training_amc)),
          result.skeleton, result.motion, frames(result.motion, "Switching model: synthesized " + gait),
          base + "_comparison_filmstrip.png"));
      slds::FootPlotOptions feet;
      feet.floor = result.realism.floor;
      slds::ContactMask stance;
      if (model.root_motion.present) {
        slds::ExitIfError(slds::LowAndSlowContacts(result.skeleton, training, model.root_motion,
                                                   slds::FootPlantingOptions(), &stance));
      }
      feet.title = "Training clip " + slds::FileStem(result.training_amc) + ": low-and-slow contact shaded";
      slds::ExitIfError(slds::RenderFootPlot(result.skeleton, training, stance, feet, base + "_training_feet.png"));
      feet.title = "Switching model synthesis (" + gait + "), planted: the schedule's stance shaded";
      slds::ExitIfError(slds::RenderFootPlot(result.skeleton, result.motion, result.contacts, feet,
                                             base + "_switching_feet.png"));
      std::vector<slds::AnimationPanel> panels = {
          {&result.skeleton, &training, result.realism.floor, "training " + slds::FileStem(result.training_amc)},
          {&result.skeleton, &result.motion, result.realism.floor, "switching model"}};
      if (result.has_linear) panels.push_back({&result.skeleton, &result.linear_motion, result.realism.floor, "linear model"});
      slds::AnimationOptions animation;
      animation.title = gait + ": training clip and syntheses (planted), real time";
      slds::ExitIfError(slds::RenderAnimation(panels, animation, base + "_animation.gif"));
    }
    nlohmann::json json = slds::GaitSynthesisJson(synthesis, result);
    summary["synthesis"][gait] = json;
    std::cout << "   " << gait << ": " << result.BriefReport() << std::endl;
    auto row = [&](const std::string& label, const slds::RealismSummary& r, const slds::GaitStatistics* g,
                   const slds::FootPlantingSummary* p) {
      report << "| " << gait << " | " << label << " | " << Fixed(r.skating_mean_mps, 3) << " | "
             << Fixed(1000 * r.penetration_mean_m, 1) << " | " << Fixed(r.contact_fraction, 2) << " | "
             << Fixed(r.skate_ratio, 2) << " | "
             << (g != nullptr && std::isfinite(g->step_time_s) ? Fixed(g->step_time_s, 3) : "-") << " | "
             << (g != nullptr ? Fixed(g->speed_mps, 2) : "-") << " | "
             << (p != nullptr ? Fixed(p->pose_change_rms_deg, 2) : "-") << " |\n";
    };
    const bool stats = result.has_statistics;
    const slds::FootPlantingSummary* planting = result.planted ? &result.planting : nullptr;
    const slds::FootPlantingSummary* linear_planting = result.planted ? &result.linear_planting : nullptr;
    if (stats) {
      row("training clips (mean of " + std::to_string(result.training_clips) + ")",
          result.training_mean_realism, &result.training_statistics, nullptr);
    } else if (result.has_training) {
      row("training clip " + slds::FileStem(result.training_amc), result.training_realism, nullptr, nullptr);
    }
    row("switching model, raw", result.raw_realism, stats ? &result.raw_statistics : nullptr, nullptr);
    if (result.planted) row("switching model, planted", result.realism, stats ? &result.statistics : nullptr, planting);
    if (result.has_linear) {
      row("linear model, raw", result.linear_raw_realism, stats ? &result.linear_raw_statistics : nullptr, nullptr);
      if (result.planted) {
        row("linear model, planted", result.linear_realism, stats ? &result.linear_statistics : nullptr,
            linear_planting);
      }
    }
    if (!result.root_warning.empty()) report << "\n" << gait << ": " << result.root_warning << "\n\n";
    realism_tables << "**" << gait << "** (" << result.switches.size() << " switches, timing "
                   << result.switch_timing << ", " << result.length_fallbacks
                   << " segments ended at their drawn length; training values from the "
                   << result.reference_source << "):\n\n"
                   << slds::RealismTableMarkdown(result) << "\n";
    if (result.has_training) {
      realism_tables << "![" << gait << ": training, switching and linear synthesis, animated](synthesis/" << gait
                     << "_animation.gif)\n\n";
    }
  }
  report << "\nThe realism table (issue 21's protocol): skating and penetration as above, contact fraction, "
            "the 99th percentile and maximum of the 3-D speed of the four foot points over every frame (a pop "
            "shows as a maximum above the training clips'), the mean ankle height above the floor at the "
            "kinematic heel strikes, and the skate ratio.\n\n"
         << realism_tables.str();
  for (const auto& [gait, members] : by_gait) {
    report << "![" << gait << " training above, synthesis below](synthesis/" << gait << "_comparison_filmstrip.png)\n\n";
    report << "![" << gait << " training feet](synthesis/" << gait << "_training_feet.png)\n\n";
    report << "![" << gait << " synthesized feet](synthesis/" << gait << "_switching_feet.png)\n\n";
    report << "![" << gait << " linear](synthesis/" << gait << "_linear_filmstrip.png)\n\n";
  }

}

}  // namespace

int main(int argc, char** argv) {
  slds::ParseFlagsOrExit("Runs the main experiment and writes its report into --output_dir.",
                         &argc, &argv);
  slds::RequireFlagsOrExit({"output_dir"});
  if (FLAGS_output_dir.empty()) slds::ExitWithFlagError("output_dir", "must not be empty");
  if (FLAGS_threads < 1) slds::ExitWithFlagError("threads", "expected an integer >= 1");
  const auto job_start = std::chrono::steady_clock::now();
  slds::Outputs outputs;
  outputs.DeclareFolder("output_dir", FLAGS_output_dir);
  outputs.DeclareFigures("output_dir");
  outputs.Declare("summary_json", FLAGS_summary_json);
  outputs.OpenOrExit();
  const std::string out = outputs.Path("output_dir");  // staged until the job succeeds
  slds::ExitIfError(slds::MakeDirectories(out + "/models"));
  Job job;
  job.out = out;
  job.report << "# Results: switching linear dynamics of human gait\n\n"
             << "Written by `build/bin/main_job --output_dir=" << FLAGS_output_dir
             << " --data_dir=" << FLAGS_data_dir
             << "`. Every number below was measured by this run.\n\n";
  RunWalkerStage(&job);
  RunLearnStage(&job);
  RunAblationStage(&job);
  RunSynthesisStage(&job);
  nlohmann::json& summary = job.summary;
  std::ostringstream& report = job.report;
  const nlohmann::json& merged = job.merged;
  // 5. Report.
  const double seconds = Since(job_start);
  report << "---\nWhole job: " << Fixed(seconds, 1) << " s with " << FLAGS_threads << " threads; "
         << job.linear_cache.misses() << " linear models learned, " << job.linear_cache.hits()
         << " reused by learnings from the same clips (LinearModelCache).\n";
  slds::ExitIfError(slds::WriteFileAtomically(out + "/report.md", report.str()));
  summary["seconds"] = seconds;
  summary["linear_models_learned"] = job.linear_cache.misses();
  summary["linear_models_reused"] = job.linear_cache.hits();
  summary["report"] = out + "/report.md";
  summary["ablation"] = {{"learn_seconds", merged["learn_seconds"]}, {"failures", merged["failures"]},
                         {"training", nlohmann::json::array()}};
  for (const nlohmann::json& t : merged["training"]) {
    summary["ablation"]["training"].push_back({{"gait", t["gait"]}, {"clip", t["clip"]},
                                               {"switching_rms", t["switching_rms"]},
                                               {"linear_rms", t["linear_rms"]},
                                               {"switching_near_rms", t["switching_near_rms"]},
                                               {"linear_near_rms", t["linear_near_rms"]}});
  }
  slds::WriteSummaryOrExit(FLAGS_summary_json.empty() ? out + "/summary.json" : FLAGS_summary_json, summary);
  outputs.CommitOrExit();
  std::cout << "== [5/5] report: " << FLAGS_output_dir << "/report.md (" << Fixed(seconds, 1) << " s)" << std::endl;
  return 0;
}
