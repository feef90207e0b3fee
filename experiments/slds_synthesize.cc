// slds_synthesize: new motion from a gait model (paper section 4): the switching
// model's seeded synthesis as AMC and BVH, a filmstrip PNG, and the realism metrics
// (foot skating, ground penetration) beside the training clip's and the linear
// model's (DESIGN.md section 3). Library: experiments/common/gait_synthesis.h.
//
//   build/bin/slds_synthesize --model=walk_model.json --frames=600 --seed=3 \
//       --amc_out=synth.amc --bvh_out=synth.bvh --filmstrip_png=synth.png \
//       --summary_json=synth.json
#include <iostream>
#include <string>

#include <gflags/gflags.h>

#include "slds/gait/gait_model.h"
#include "slds/gait/gait_synthesis.h"
#include "experiments/common/program.h"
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
DEFINE_string(amc_out, "", "Synthesized motion as AMC (on the training skeleton).");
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

int Run() {
  if (FLAGS_model.empty()) ExitWithFlagError("model", "a gait model JSON is required");
  if (FLAGS_filmstrip_frames < 1) {
    ExitWithFlagError("filmstrip_frames", "expected an integer >= 1");
  }
  if (FLAGS_filmstrip_step < 1) ExitWithFlagError("filmstrip_step", "expected an integer >= 1");
  GaitSynthesisOptions options;
  options.frames = FLAGS_frames;
  options.seed = FLAGS_seed;
  options.first_mode = FLAGS_first_mode;
  options.add_innovations = FLAGS_add_innovations;
  options.compare_linear = FLAGS_compare_linear;
  options.regress_root = FLAGS_regress_root;
  std::string error;
  if (!options.IsValid(&error)) {
    ExitWithFlagError(error.substr(0, error.find(' ')), error);
  }
  Outputs outputs;
  for (const char* flag : {"amc_out", "bvh_out", "linear_amc_out", "filmstrip_png",
                           "linear_filmstrip_png", "training_filmstrip_png", "summary_json"}) {
    outputs.Declare(flag, gflags::GetCommandLineFlagInfoOrDie(flag).current_value);
  }
  outputs.OpenOrExit();
  GaitModel model;
  ExitIfError(ReadGaitModel(FLAGS_model, &model));
  ExitIfError(CheckGaitModelForUse(model, FLAGS_allow_unstable).WithContext(FLAGS_model));

  GaitSynthesisResult result;
  const Status status = SynthesizeGait(model, DirectoryOf(FLAGS_model), options, &result);
  if (!status.ok()) ExitWithInputError(FLAGS_model + ": " + status.message());

  if (!FLAGS_amc_out.empty()) {
    ExitIfError(WriteAmc(outputs.Path("amc_out"), result.skeleton, result.motion));
  }
  if (!FLAGS_linear_amc_out.empty() && result.has_linear) {
    ExitIfError(WriteAmc(outputs.Path("linear_amc_out"), result.skeleton, result.linear_motion));
  }
  if (!FLAGS_bvh_out.empty()) {
    ExitIfError(WriteBvh(outputs.Path("bvh_out"), result.skeleton, result.motion));
  }
  const auto filmstrip = [&result](const Motion& motion, const std::string& title,
                                   const std::string& png) {
    if (png.empty()) return;
    FilmstripOptions options;
    for (int k = 0; k < FLAGS_filmstrip_frames; ++k) {
      const int frame = k * FLAGS_filmstrip_step;
      if (frame < motion.num_frames()) options.frames.push_back(frame);
    }
    options.title = title + " (every " + std::to_string(FLAGS_filmstrip_step) + " frames)";
    ExitIfError(RenderFilmstrip(result.skeleton, motion, options, png));
  };
  filmstrip(result.motion,
            "Switching model synthesis, seed " + std::to_string(FLAGS_seed),
            outputs.Path("filmstrip_png"));
  if (result.has_linear) {
    filmstrip(result.linear_motion, "Linear model synthesis", outputs.Path("linear_filmstrip_png"));
  }
  if (!FLAGS_training_filmstrip_png.empty() && result.has_training) {
    Motion training;
    ExitIfError(ReadAmc(result.training_amc, result.skeleton, &training));
    filmstrip(training, "Training clip " + result.training_amc,
              outputs.Path("training_filmstrip_png"));
  }
  nlohmann::json summary = GaitSynthesisJson(options, result);
  summary["model"] = FLAGS_model;
  WriteSummaryOrExit(FLAGS_summary_json, summary);
  outputs.CommitOrExit();
  std::cout << result.BriefReport() << "\n";
  return 0;
}

}  // namespace
}  // namespace slds

int main(int argc, char** argv) {
  slds::ParseFlagsOrExit("Synthesizes gait from a switching model (AMC, BVH, filmstrip).",
                         &argc, &argv);
  return slds::Run();
}
