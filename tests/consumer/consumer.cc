// A program outside the project that links the installed slds package and uses it as a
// researcher would, on the clips the repository ships (data/cmu, subject 35):
//   1. read 35_01.amc with 35.asf and detect its contacts (robust detector);
//   2. learn a small gait model (PCA 4, n = 6, few iterations) from 35_01 and 35_02;
//   3. predict 1, 10 and 40 frames ahead on 35_03 (held out);
//   4. synthesize 240 frames;
//   5. write the model file and read it back.
// Usage: consumer DATA_DIR WORK_DIR. Exit 0 when every check holds, 1 otherwise.
#include <cmath>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "slds/base/status.h"
#include "slds/base/version.h"
#include "slds/detection/switch_detector.h"
#include "slds/detection/switch_scoring.h"
#include "slds/gait/detection_input.h"
#include "slds/gait/gait_data.h"
#include "slds/gait/gait_model.h"
#include "slds/gait/gait_pipeline.h"
#include "slds/gait/gait_synthesis.h"

namespace {

int failures = 0;

void Check(bool condition, const std::string& what) {
  std::cout << (condition ? "ok     " : "FAILED ") << what << "\n";
  if (!condition) ++failures;
}

bool Ok(const slds::Status& status, const std::string& what) {
  Check(status.ok(), what + (status.ok() ? "" : ": " + status.message()));
  return status.ok();
}

std::string ReadFile(const std::string& path) {
  std::ifstream file(path);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: consumer DATA_DIR WORK_DIR\n";
    return 2;
  }
  const std::string data = argv[1], work = argv[2];
  std::cout << "slds " << slds::kVersion << "\n";

  // 1. Contacts of one clip. A walk of 358 frames (3 s) at about 0.55 s per step has
  // 4-7 heel strikes; the robust detector matches the kinematic reference within 4
  // frames (33 ms) on most of them.
  slds::DetectionInputOptions input_options;
  input_options.input = data + "/35_01.amc";
  input_options.asf = data + "/35.asf";
  slds::DetectionInput input;
  if (!Ok(slds::ReadDetectionInput(input_options, &input), "read 35_01.amc with 35.asf")) return 1;
  slds::SwitchDetectorOptions detector;
  detector.channels = input.default_channels;
  slds::SwitchDetection detection;
  if (!Ok(slds::DetectSwitches(input.sequence, detector, &detection), "detect contacts")) return 1;
  const int switches = static_cast<int>(detection.switches.size());
  Check(switches >= 3 && switches <= 10,
        "35_01 has " + std::to_string(switches) + " heel strikes (expected 3-10)");
  slds::SwitchScoreOptions score_options;
  score_options.tolerance = 4;
  slds::SwitchScore score;
  if (Ok(slds::ScoreSwitches(detection.switches, input.reference_heel_strikes, score_options,
                             &score),
         "score against the kinematic reference")) {
    Check(score.f1 >= 0.5, "detection F1 at +-4 frames " + std::to_string(score.f1) + " >= 0.5");
  }

  // 2. A small gait model from two walks.
  std::vector<slds::ClipSpec> specs;
  if (!Ok(slds::ResolveClipSpecs(data + "/35_01.amc," + data + "/35_02.amc," + data +
                                     "/35_03.amc",
                                 data + "/35.asf", "", &specs),
          "resolve clips")) {
    return 1;
  }
  std::vector<slds::GaitClip> clips;
  if (!Ok(slds::LoadGaitClips(specs, &clips), "load 35_01, 35_02, 35_03")) return 1;
  const std::vector<slds::GaitClip> training = {clips[0], clips[1]};
  slds::GaitLearnOptions learn;
  learn.pca_components = 4;
  learn.state_dim = 6;
  learn.max_iterations = 3;
  learn.switching_max_iterations = 1;
  slds::GaitModel model;
  slds::GaitLearnSummary learned;
  if (!Ok(slds::LearnGaitModel(training, learn, &model, &learned), "learn a gait model")) return 1;
  std::cout << learned.BriefReport() << "\n";
  Check(model.components() == 4 && model.switching.modes.size() == 2,
        "model has 4 components and 2 modes");

  // 3. k-step prediction on the held-out walk: finite, and at 40 frames (a third of a
  // second) better than repeating the last frame.
  slds::GaitEvaluateOptions evaluate;
  evaluate.horizons = {1, 10, 40};
  slds::PredictionErrors errors;
  if (Ok(slds::EvaluateGaitClip(model, clips[2], evaluate, &errors, nullptr),
         "predict 35_03")) {
    for (int k : evaluate.horizons) {
      const double switching = errors.Rms("switching", k, false);
      const double zero = errors.Rms("zero_velocity", k, false);
      std::cout << "k = " << k << ": switching " << switching << " deg, zero velocity " << zero
                << " deg\n";
      Check(std::isfinite(switching), "finite switching error at k = " + std::to_string(k));
    }
    Check(errors.Rms("switching", 40, false) < errors.Rms("zero_velocity", 40, false),
          "switching beats zero velocity at k = 40");
  }

  // 4. Synthesis: 240 frames on the training skeleton.
  slds::GaitSynthesisOptions synthesis;
  synthesis.frames = 240;
  synthesis.compare_linear = false;
  slds::GaitSynthesisResult synthesized;
  if (Ok(slds::SynthesizeGait(model, data, synthesis, &synthesized), "synthesize 240 frames")) {
    std::cout << synthesized.BriefReport() << "\n";
    Check(synthesized.motion.values.cols() == 240 && synthesized.motion.values.allFinite(),
          "240 finite frames");
    Check(!synthesized.switches.empty(), "synthesis switches at least once");
  }

  // 5. The model file: written, read back, written again byte for byte the same, and
  // the read model equal to the learned one.
  const std::string path = work + "/model.json", again = work + "/model_again.json";
  slds::GaitModel read;
  if (Ok(slds::WriteGaitModel(model, path), "write " + path) &&
      Ok(slds::ReadGaitModel(path, &read), "read " + path) &&
      Ok(slds::WriteGaitModel(read, again), "write " + again)) {
    Check(ReadFile(path) == ReadFile(again), "model file round trip is byte-identical");
    bool same = read.pca_basis == model.pca_basis && read.pca_mean == model.pca_mean &&
                read.switching.modes.size() == model.switching.modes.size();
    for (size_t l = 0; same && l < model.switching.modes.size(); ++l) {
      same = read.switching.modes[l].model.A == model.switching.modes[l].model.A &&
             read.switching.modes[l].model.K == model.switching.modes[l].model.K;
    }
    Check(same, "read model equals the learned one (PCA, A, K of every mode)");
  }
  std::cout << (failures == 0 ? "all checks passed\n" : "some checks failed\n");
  return failures == 0 ? 0 : 1;
}
