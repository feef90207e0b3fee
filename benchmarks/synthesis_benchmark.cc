// Speed of slds_synthesize's work (target: 600 frames in under 1 s on one core): read
// the gait model, synthesize the switching and linear models, integrate their modelled
// roots, plant their feet and score realism and gait statistics against every training
// clip (GaitSynthesisOptions defaults). The model is learned once, before timing, from
// the shipped walks 35_01-35_04 (data/cmu) with the default GaitLearnOptions.
// BM_PlantFeet times the planting of the switching synthesis alone.
//
//   build/bin/synthesis_benchmark --benchmark_filter=Synthesize
#include <fstream>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <glog/logging.h>

#include "slds/gait/foot_planting.h"
#include "slds/gait/gait_data.h"
#include "slds/gait/gait_model.h"
#include "slds/gait/gait_pipeline.h"
#include "slds/gait/gait_synthesis.h"

namespace slds {
namespace {

const std::string kData = std::string(SLDS_SOURCE_DIR) + "/data/cmu";

// The walk model file, learned once (empty path when the data are missing).
const std::string& ModelPath() {
  static const std::string* path = [] {
    auto* result = new std::string;
    std::string inputs;
    for (const char* clip : {"35_01", "35_02", "35_03", "35_04"}) {
      if (!std::ifstream(kData + "/" + clip + ".amc").good()) return result;
      inputs += (inputs.empty() ? "" : ",") + kData + "/" + clip + ".amc";
    }
    std::vector<ClipSpec> specs;
    std::vector<GaitClip> clips;
    CHECK(ResolveClipSpecs(inputs, kData + "/35.asf", "", &specs).ok());
    CHECK(LoadGaitClips(specs, &clips).ok());
    GaitModel model;
    GaitLearnSummary summary;
    const Status status = LearnGaitModel(clips, GaitLearnOptions(), &model, &summary);
    CHECK(status.ok()) << status.message();
    *result = "/tmp/slds_synthesis_benchmark_walk_model.json";
    CHECK(WriteGaitModel(model, *result).ok());
    return result;
  }();
  return *path;
}

void BM_Synthesize600Frames(benchmark::State& state) {
  if (ModelPath().empty()) {
    state.SkipWithError("data/cmu/35_01-35_04 missing");
    return;
  }
  GaitSynthesisOptions options;
  options.frames = 600;
  for (auto _ : state) {
    GaitModel model;
    CHECK(ReadGaitModel(ModelPath(), &model).ok());
    GaitSynthesisResult result;
    const Status status = SynthesizeGait(model, "", options, &result);
    CHECK(status.ok()) << status.message();
    benchmark::DoNotOptimize(result.motion.values.data());
  }
  state.counters["frames_per_second"] =
      benchmark::Counter(600.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Synthesize600Frames)->Unit(benchmark::kMillisecond);

void BM_PlantFeet(benchmark::State& state) {
  if (ModelPath().empty()) {
    state.SkipWithError("data/cmu/35_01-35_04 missing");
    return;
  }
  GaitModel model;
  CHECK(ReadGaitModel(ModelPath(), &model).ok());
  GaitSynthesisOptions options;
  options.frames = 600;
  options.plant_feet = false;
  options.compare_linear = false;
  options.compare_all_training = false;
  GaitSynthesisResult result;
  CHECK(SynthesizeGait(model, "", options, &result).ok());
  std::vector<int> starts = {0};
  for (int s : result.switches) starts.push_back(s);
  const ContactMask contacts = ScheduleContacts(model, starts, result.modes, 600);
  for (auto _ : state) {
    Motion planted;
    FootPlantingSummary summary;
    CHECK(PlantFeet(result.skeleton, result.raw_motion, contacts, model.root_motion.floor,
                    model.root_motion.stance_height_m, FootPlantingOptions(), &planted, &summary)
              .ok());
    benchmark::DoNotOptimize(planted.values.data());
  }
}
BENCHMARK(BM_PlantFeet)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace slds

BENCHMARK_MAIN();
