// slds_synthesize: new motion from a gait model (paper section 4): the switching
// model's seeded synthesis with its modelled root and planted feet as AMC and BVH,
// filmstrips and foot plots, and the realism metrics (foot skating, ground
// penetration, contact fraction, skate ratio) and gait statistics beside the training
// clips' and the linear model's, raw and planted (docs/design.md, "Programs"). Library:
// gait/gait_synthesis.h.
//
//   build/bin/slds_synthesize --model=walk_model.json --frames=600 --seed=3 \
//       --amc_out=synth.amc --bvh_out=synth.bvh --filmstrip_png=synth.png \
//       --comparison_filmstrip_png=compare.png --foot_plot_png=feet.png \
//       --training_foot_plot_png=training_feet.png --animation_gif=walk.gif \
//       --summary_json=synth.json
//
// The model file is enough (format version 3: skeleton, banks, root model, floor,
// planting thresholds and the training clips' realism inside); only the training-clip
// figures need the training files.
#include <cmath>
#include <iostream>
#include <string>

#include <gflags/gflags.h>

#include "slds/gait/foot_planting.h"
#include "slds/gait/gait_model.h"
#include "slds/gait/gait_synthesis.h"
#include "experiments/common/program.h"
#include "slds/base/file_util.h"
#include "slds/mocap/bvh.h"
#include "slds/mocap/figures.h"
#include "slds/mocap/motion.h"

DEFINE_string(model, "", "Gait model JSON (slds_learn --model_out).");
DEFINE_bool(allow_unstable, false, "Use a model whose A has spectral radius above 1.05.");
DEFINE_int32(frames, 600, "Frames to synthesize, >= 2.");
DEFINE_uint64(seed, 1, "Seed of the synthesis (same seed, same motion).");
DEFINE_int32(first_mode, 0, "Mode of the first segment.");
DEFINE_bool(add_innovations, false,
            "Draw innovations e ~ N(0, R) in every step (default: the paper's "
            "deterministic segments from drawn initial states).");
DEFINE_bool(compare_linear, true, "Also synthesize and score the single linear model.");
DEFINE_bool(regress_root, true,
            "Root path, height and orientation from a least-squares map of the pose learned "
            "on the first training clip (false: the model's straight constant-speed line).");
DEFINE_bool(plant_feet, true,
            "Plant the feet where the mode schedule says a foot stands (version-2 models).");
DEFINE_bool(anchor_root, true,
            "Before planting, the root follows the stance foot horizontally and the stance leg "
            "in height (gait/stance_root.h; version-2 models).");
DEFINE_bool(anchor_horizontal, true, "With --anchor_root: the root follows the stance foot horizontally.");
DEFINE_bool(anchor_height, slds::StanceRootOptions().height,
            "With --anchor_root: the root height from the stance legs too.");
DEFINE_double(anchor_height_smoothing_s, slds::StanceRootOptions().height_smoothing_s,
              "With --anchor_root: sigma (s) of the Gaussian smoothing the root's height correction, > 0.");
DEFINE_double(anchor_correction_fraction, slds::GaitSynthesisOptions().anchor_correction_fraction,
              "With --anchor_root: the horizontal correction's speed is at most this fraction of "
              "the training clips' mean speed (version-3 models; 0: no limit).");
DEFINE_double(anchor_release_height_m, slds::StanceRootOptions().release_height_m,
              "With --anchor_root: a stance goes on past its scheduled end while the foot's lowest "
              "point is below this height (m; 0: never), >= 0.");
DEFINE_bool(anchor_toe_pivot, slds::StanceRootOptions().toe_pivot,
            "With --anchor_root: a standing foot turns about its toe tip where that is lower than "
            "its ball.");
DEFINE_string(anchor_stances, slds::StanceRootOptions().stance_source,
              "With --anchor_root: the stances the root follows: schedule (the modes' contact "
              "schedule) or kinematic (where the feet are low after the height correction).");
DEFINE_double(anchor_ground_height_m, slds::StanceRootOptions().ground_height_m,
              "With --anchor_stances=kinematic: a foot whose lowest point is below this height stands.");
DEFINE_string(anchor_height_target, slds::StanceRootOptions().height_target,
              "With --anchor_root: the lift puts the scheduled stance ball at its stance height "
              "(ball) or the lowest foot point on the floor where some foot stands (support).");
DEFINE_int32(anchor_edge_frames, slds::StanceRootOptions().edge_frames,
             "With --anchor_root: ramp at a stance edge without double support, in frames at "
             "120 Hz (converted to the model's rate), >= 1.");
DEFINE_int32(blend_frames, 6, "Frames over which each plant blends in and out at least, >= 0.");
DEFINE_int32(switch_blend_frames, 12,
             "Frames over which each switch cross-fades the previous segment into the new one "
             "(0: none).");
DEFINE_string(switch_timing, "length",
              "When a segment ends: contact (the swing foot's ankle comes down to the training "
              "landing height) or length (the drawn segment length).");
DEFINE_string(plant_height, "stance",
              "Height of a planted ball: stance (the learned stance height) or landed (where it "
              "touched down, not below the stance height).");
DEFINE_bool(leave_own_plants, true,
            "Leave a plant alone where the raw foot already stands (below the learned contact "
            "height, no faster than the training feet skate).");
DEFINE_string(animation_gif, "",
              "Animated side-by-side GIF: the first training clip (when its file is readable), "
              "the switching and the linear model's synthesis.");
DEFINE_bool(write_raw, false,
            "Write --amc_out, --bvh_out and --linear_amc_out from the raw synthesis instead of "
            "the planted one.");
DEFINE_string(amc_out, "", "Synthesized motion as AMC (on the training skeleton; an ASF one).");
DEFINE_string(raw_amc_out, "", "The raw (unplanted) synthesis as AMC (optional).");
DEFINE_string(comparison_filmstrip_png, "",
              "Filmstrips of the first training clip (above) and the synthesis (below).");
DEFINE_string(foot_plot_png, "",
              "Foot height and horizontal speed of the synthesis against time, planted frames "
              "shaded.");
DEFINE_string(training_foot_plot_png, "",
              "The same for the first training clip, its low-and-slow contact frames shaded.");
DEFINE_string(bvh_out, "", "Synthesized motion as BVH (metres).");
DEFINE_string(linear_amc_out, "", "The linear model's motion as AMC (optional).");
DEFINE_string(filmstrip_png, "", "Stick-figure filmstrip of the synthesized motion.");
DEFINE_int32(filmstrip_frames, 10, "Frames drawn in the filmstrip, >= 1.");
DEFINE_int32(filmstrip_step, 12,
             "Frames between drawn frames, from frame 0 (12 at 120 Hz: ten frames span about "
             "one stride; a step near the segment length would draw one phase only), >= 1.");
DEFINE_string(linear_filmstrip_png, "", "Filmstrip of the linear model's motion (optional).");
DEFINE_string(training_filmstrip_png, "", "Filmstrip of the first training clip (optional).");
DEFINE_string(summary_json, "", "Summary JSON (frames, switches, realism, ...).");

namespace slds {
namespace {

std::string DirectoryOf(const std::string& path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

// The files the model names are inputs too (found as given or beside the model), so no
// output may overwrite them.
void DeclareModelInputs(const GaitModel& model, const std::string& model_path, Outputs* outputs) {
  for (const std::vector<std::string>* files : {&model.training_asf, &model.training_amc}) {
    for (const std::string& file : *files) {
      outputs->DeclareInput(file);
      if (!file.empty() && file[0] != '/') outputs->DeclareInput(DirectoryOf(model_path) + "/" + file);
    }
  }
}

// The switch cross-fade and the stance-anchored root from their flags.
void ApplyRootFlags(GaitSynthesisOptions* options) {
  options->switch_blend_frames = FLAGS_switch_blend_frames;
  options->anchor_root = FLAGS_anchor_root;
  options->stance_root.height = FLAGS_anchor_height;
  options->stance_root.horizontal = FLAGS_anchor_horizontal;
  options->stance_root.height_smoothing_s = FLAGS_anchor_height_smoothing_s;
  options->anchor_correction_fraction = FLAGS_anchor_correction_fraction;
  options->stance_root.edge_frames = FLAGS_anchor_edge_frames;
  options->stance_root.release_height_m = FLAGS_anchor_release_height_m;
  options->stance_root.toe_pivot = FLAGS_anchor_toe_pivot;
  options->stance_root.stance_source = FLAGS_anchor_stances;
  options->stance_root.height_target = FLAGS_anchor_height_target;
  if (FLAGS_anchor_height_target != "ball" && FLAGS_anchor_height_target != "support") {
    ExitWithFlagError("anchor_height_target", "expected ball or support, got \"" + FLAGS_anchor_height_target + "\"");
  }
  options->stance_root.ground_height_m = FLAGS_anchor_ground_height_m;
  if (FLAGS_anchor_stances != "schedule" && FLAGS_anchor_stances != "kinematic") {
    ExitWithFlagError("anchor_stances", "expected schedule or kinematic, got \"" + FLAGS_anchor_stances + "\"");
  }
  if (!(FLAGS_anchor_release_height_m >= 0.0) || !std::isfinite(FLAGS_anchor_release_height_m)) {
    ExitWithFlagError("anchor_release_height_m", "expected a finite number >= 0");
  }
  if (!(FLAGS_anchor_height_smoothing_s > 0.0)) {
    ExitWithFlagError("anchor_height_smoothing_s", "expected a number > 0");
  }
  if (!(FLAGS_anchor_correction_fraction >= 0.0) || !std::isfinite(FLAGS_anchor_correction_fraction)) {
    ExitWithFlagError("anchor_correction_fraction", "expected a finite number >= 0");
  }
  if (FLAGS_anchor_edge_frames < 1) ExitWithFlagError("anchor_edge_frames", "expected an integer >= 1");
}

// The synthesis options from the flags (exits 2 on a bad one).
GaitSynthesisOptions SynthesisOptionsOrExit() {
  if (FLAGS_model.empty()) ExitWithFlagError("model", "a gait model JSON is required");
  if (FLAGS_filmstrip_frames < 1) {
    ExitWithFlagError("filmstrip_frames", "expected an integer >= 1");
  }
  if (FLAGS_filmstrip_step < 1) ExitWithFlagError("filmstrip_step", "expected an integer >= 1");
  GaitSynthesisOptions options;
  std::string error;
  options.frames = FLAGS_frames;
  options.seed = FLAGS_seed;
  options.first_mode = FLAGS_first_mode;
  options.add_innovations = FLAGS_add_innovations;
  options.compare_linear = FLAGS_compare_linear;
  options.regress_root = FLAGS_regress_root;
  options.plant_feet = FLAGS_plant_feet;
  options.planting.blend_frames = FLAGS_blend_frames;
  options.planting.plant_height = FLAGS_plant_height;
  options.switch_timing = FLAGS_switch_timing;
  options.leave_own_plants = FLAGS_leave_own_plants;
  ApplyRootFlags(&options);
  if (!options.planting.IsValid(&error)) {
    ExitWithFlagError(error.rfind("plant_height", 0) == 0 ? "plant_height" : "blend_frames", error);
  }
  if (FLAGS_switch_timing != "contact" && FLAGS_switch_timing != "length") {
    ExitWithFlagError("switch_timing", "expected contact or length, got \"" + FLAGS_switch_timing + "\"");
  }
  if (!options.IsValid(&error)) ExitWithOptionError(error);
  return options;
}

// Declares the outputs, reads and checks --model (a BVH-skeleton model writes no AMC) and
// opens the outputs.
void ReadModelOrExit(Outputs* outputs, GaitModel* model) {
  for (const char* flag : {"amc_out", "bvh_out", "linear_amc_out", "filmstrip_png",
                           "linear_filmstrip_png", "training_filmstrip_png", "raw_amc_out",
                           "comparison_filmstrip_png", "foot_plot_png", "training_foot_plot_png",
                           "animation_gif", "summary_json"}) {
    outputs->Declare(flag, gflags::GetCommandLineFlagInfoOrDie(flag).current_value);
  }
  ExitIfError(ReadGaitModel(FLAGS_model, model));
  ExitIfError(CheckGaitModelForUse(*model, FLAGS_allow_unstable).WithContext(FLAGS_model));
  // A model learned on BVH clips has a BVH skeleton: AMC needs an ASF one.
  if (!model->training_asf.empty() && model->training_asf[0].empty()) {
    for (const char* flag : {"amc_out", "raw_amc_out", "linear_amc_out"}) {
      if (!gflags::GetCommandLineFlagInfoOrDie(flag).current_value.empty()) {
        ExitWithFlagError(flag, "the model's training skeleton is a BVH one (" +
                                    model->training_amc[0] + "): write --bvh_out instead");
      }
    }
  }
  DeclareModelInputs(*model, FLAGS_model, outputs);
  outputs->OpenOrExit();
}

// --amc_out, --raw_amc_out, --linear_amc_out and --bvh_out.
void WriteMotionsOrExit(const GaitSynthesisResult& result, Outputs* outputs) {
  const Motion& written = FLAGS_write_raw ? result.raw_motion : result.motion;
  if (!FLAGS_amc_out.empty()) {
    ExitIfError(WriteAmc(outputs->Path("amc_out"), result.skeleton, written));
  }
  if (!FLAGS_raw_amc_out.empty()) {
    ExitIfError(WriteAmc(outputs->Path("raw_amc_out"), result.skeleton, result.raw_motion));
  }
  if (!FLAGS_linear_amc_out.empty() && result.has_linear) {
    ExitIfError(WriteAmc(outputs->Path("linear_amc_out"), result.skeleton,
                         FLAGS_write_raw ? result.linear_raw_motion : result.linear_motion));
  }
  if (!FLAGS_bvh_out.empty()) {
    ExitIfError(WriteBvh(outputs->Path("bvh_out"), result.skeleton, written));
  }
}

// A filmstrip of motion every --filmstrip_step frames into png (none when png is empty).
void FilmstripOrExit(const GaitSynthesisResult& result, const Motion& motion, const std::string& title,
                     const std::string& png) {
  if (png.empty()) return;
  FilmstripOptions options;
  for (int k = 0; k < FLAGS_filmstrip_frames; ++k) {
    const int frame = k * FLAGS_filmstrip_step;
    if (frame < motion.num_frames()) options.frames.push_back(frame);
  }
  options.title = title + " (every " + std::to_string(FLAGS_filmstrip_step) + " frames)";
  ExitIfError(RenderFilmstrip(result.skeleton, motion, options, png));
}

// The first training clip into *training when a figure needs it (the model file holds only
// its realism), and its filmstrip; false when it is not read. A figure that needs it exits 2
// when it cannot be read; the animation goes on without it.
bool ReadTrainingMotionOrExit(const GaitModel& model, const GaitSynthesisResult& result, Outputs* outputs,
                              Motion* training) {
  const bool training_figures = !FLAGS_training_filmstrip_png.empty() ||
                                !FLAGS_comparison_filmstrip_png.empty() ||
                                !FLAGS_training_foot_plot_png.empty();
  if (!((training_figures || !FLAGS_animation_gif.empty()) && result.has_training)) return false;
  const Status read = model.training_asf.empty()
                          ? Status::Error("the model names no training clip")
                          : ReadAmc(result.training_amc, result.skeleton, training);
  const bool has_training_motion = read.ok();
  if (!read.ok() && training_figures) {
    for (const char* flag : {"training_filmstrip_png", "comparison_filmstrip_png", "training_foot_plot_png"}) {
      if (!gflags::GetCommandLineFlagInfoOrDie(flag).current_value.empty()) {
        ExitWithFlagError(flag, "needs the first training clip, which cannot be read: " + read.message());
      }
    }
  }
  if (!read.ok()) {
    std::cerr << "warning: --animation_gif: the training clip cannot be read (" << read.message()
              << "); the animation shows the syntheses only\n";
  }
  training->sample_rate_hz = model.sample_rate_hz;
  if (has_training_motion) {
    FilmstripOrExit(result, *training, "Training clip " + result.training_amc, outputs->Path("training_filmstrip_png"));
  }
  return has_training_motion;
}

// --animation_gif and --comparison_filmstrip_png (training: empty without has_training_motion).
void WriteComparisonFiguresOrExit(const GaitSynthesisResult& result, const Motion& training,
                                  bool has_training_motion, Outputs* outputs) {
  if (!FLAGS_animation_gif.empty()) {
    std::vector<AnimationPanel> panels;
    const Eigen::Vector3d floor = result.realism.floor;
    if (has_training_motion) panels.push_back({&result.skeleton, &training, floor, "training " + FileStem(result.training_amc)});
    panels.push_back({&result.skeleton, FLAGS_write_raw ? &result.raw_motion : &result.motion, floor,
                      "switching, seed " + std::to_string(FLAGS_seed)});
    if (result.has_linear) {
      panels.push_back({&result.skeleton, FLAGS_write_raw ? &result.linear_raw_motion : &result.linear_motion,
                        floor, "linear"});
    }
    ExitIfError(RenderAnimation(panels, AnimationOptions(), outputs->Path("animation_gif")));
  }
  if (!FLAGS_comparison_filmstrip_png.empty() && has_training_motion) {
    FilmstripOptions top, bottom;
    for (int k = 0; k < FLAGS_filmstrip_frames; ++k) {
      const int frame = k * FLAGS_filmstrip_step;
      if (frame < training.num_frames()) top.frames.push_back(frame);
      if (frame < result.motion.num_frames()) bottom.frames.push_back(frame);
    }
    top.title = "Training clip " + FileStem(result.training_amc) + " (every " +
                std::to_string(FLAGS_filmstrip_step) + " frames)";
    bottom.title = std::string("Switching model synthesis, seed ") + std::to_string(FLAGS_seed) +
                   (result.planted && !FLAGS_write_raw ? ", planted" : ", raw");
    ExitIfError(RenderFilmstripComparison(result.skeleton, training, top, result.skeleton,
                                          FLAGS_write_raw ? result.raw_motion : result.motion,
                                          bottom, outputs->Path("comparison_filmstrip_png")));
  }
}

// --foot_plot_png and --training_foot_plot_png.
void WriteFootPlotsOrExit(const GaitModel& model, const GaitSynthesisResult& result, const Motion& training,
                          bool has_training_motion, Outputs* outputs) {
  FootPlotOptions feet;
  feet.floor = result.realism.floor;
  if (!FLAGS_foot_plot_png.empty()) {
    feet.title = std::string("Switching model synthesis, seed ") + std::to_string(FLAGS_seed) +
                 (result.planted ? ": planted feet, schedule's stance shaded" : ": raw");
    ExitIfError(RenderFootPlot(result.skeleton, result.motion, result.contacts, feet,
                               outputs->Path("foot_plot_png")));
  }
  if (!FLAGS_training_foot_plot_png.empty() && has_training_motion) {
    ContactMask stance;
    if (model.root_motion.present) {
      ExitIfError(LowAndSlowContacts(result.skeleton, training, model.root_motion,
                                     FootPlantingOptions(), &stance));
    }
    feet.title = "Training clip " + FileStem(result.training_amc) + ": low-and-slow contact shaded";
    ExitIfError(RenderFootPlot(result.skeleton, training, stance, feet,
                               outputs->Path("training_foot_plot_png")));
  }
}

int Run() {
  const GaitSynthesisOptions options = SynthesisOptionsOrExit();
  Outputs outputs;
  GaitModel model;
  ReadModelOrExit(&outputs, &model);

  GaitSynthesisResult result;
  const Status status = SynthesizeGait(model, DirectoryOf(FLAGS_model), options, &result);
  // An old file's warning joins a refusal's one line, or is printed once the run succeeds.
  const std::string old_file = model.format_warning.empty() ? "" : " (" + model.format_warning + ")";
  if (!status.ok()) ExitWithInputError(FLAGS_model + ": " + status.message() + old_file);
  if (!old_file.empty()) std::cerr << "warning: " << FLAGS_model << ":" << old_file << "\n";

  WriteMotionsOrExit(result, &outputs);
  FilmstripOrExit(result, result.motion, "Switching model synthesis, seed " + std::to_string(FLAGS_seed),
                  outputs.Path("filmstrip_png"));
  if (result.has_linear) {
    FilmstripOrExit(result, result.linear_motion, "Linear model synthesis", outputs.Path("linear_filmstrip_png"));
  }
  Motion training;
  const bool has_training_motion = ReadTrainingMotionOrExit(model, result, &outputs, &training);
  WriteComparisonFiguresOrExit(result, training, has_training_motion, &outputs);
  WriteFootPlotsOrExit(model, result, training, has_training_motion, &outputs);
  nlohmann::json summary = GaitSynthesisJson(options, result);
  summary["model"] = FLAGS_model;
  WriteSummaryOrExit(FLAGS_summary_json, summary);
  if (!result.root_warning.empty()) std::cerr << "warning: " << result.root_warning << "\n";
  if (!result.switch_timing_warning.empty()) std::cerr << "warning: " << result.switch_timing_warning << "\n";
  outputs.CommitOrExit();
  std::cout << result.BriefReport() << "\n" << RealismTableMarkdown(result);
  return 0;
}

}  // namespace
}  // namespace slds

int main(int argc, char** argv) {
  slds::ParseFlagsOrExit("Synthesizes gait from a switching model (AMC, BVH, filmstrip).",
                         &argc, &argv);
  return slds::Run();
}
