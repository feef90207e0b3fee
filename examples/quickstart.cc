// Learn a gait model from two walks of CMU subject 35 and predict a third one.
//   c++ -std=c++17 quickstart.cc $(pkg-config --cflags --libs slds) -o quickstart
//   ./quickstart data/cmu
#include <iostream>
#include <string>
#include <vector>

#include "slds/slds.h"

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : "data/cmu";
  std::vector<slds::ClipSpec> specs;  // 35_0N.amc with 35.asf beside it
  std::vector<slds::GaitClip> clips;
  slds::Status status = slds::ResolveClipSpecs(
      dir + "/35_01.amc," + dir + "/35_02.amc," + dir + "/35_03.amc", "", "", &specs);
  if (status.ok()) status = slds::LoadGaitClips(specs, &clips);
  slds::GaitLearnOptions learn;  // the defaults, with a small PCA
  learn.pca_components = 4;
  slds::GaitModel model;
  slds::GaitLearnSummary summary;
  if (status.ok()) status = slds::LearnGaitModel({clips[0], clips[1]}, learn, &model, &summary);
  slds::GaitEvaluateOptions evaluate;
  evaluate.horizons = {1, 10, 40};
  slds::PredictionErrors errors;
  if (status.ok()) status = slds::EvaluateGaitClip(model, clips[2], evaluate, &errors, nullptr);
  if (!status.ok()) {
    std::cerr << status << "\n";  // one line naming the file and what was expected
    return 2;
  }
  std::cout << "slds " << slds::kVersion << ", " << summary.BriefReport() << "\n";
  for (int k : evaluate.horizons) {
    std::cout << "35_03, " << k << " frames ahead: switching "
              << errors.Rms("switching", k, false) << " deg, zero velocity "
              << errors.Rms("zero_velocity", k, false) << " deg\n";
  }
  return 0;
}
