// Gait pipeline: segmentation from labelled events, learning on the shipped sample
// (data/cmu, subject 35), evaluation invariants, prediction files.
#include "slds/gait/gait_pipeline.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "slds/base/file_util.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

GaitEvent Event(int frame, EventKind kind, EventSide side) { return {frame, kind, side}; }

TEST(SegmentFromEvents, TwoModesFromHeelStrikes) {
  const std::vector<GaitEvent> events = {
      Event(30, EventKind::kHeelStrike, EventSide::kRight),
      Event(40, EventKind::kToeOff, EventSide::kLeft),
      Event(95, EventKind::kHeelStrike, EventSide::kLeft),
      Event(99, EventKind::kHeelStrike, EventSide::kRight),  // closer than 8 frames: dropped
      Event(160, EventKind::kHeelStrike, EventSide::kRight)};
  ClipSegmentation segmentation;
  ASSERT_TRUE(SegmentFromEvents(events, {"heel_strike:left", "heel_strike:right"}, 200, 8,
                                &segmentation).ok());
  EXPECT_EQ(segmentation.switches, (std::vector<int>{30, 95, 160}));
  // Segment 0 precedes a right strike: left stance (mode 0).
  EXPECT_EQ(segmentation.segment_modes, (std::vector<int>{0, 1, 0, 1}));
}

TEST(SegmentFromEvents, UnlabelledSwitchesAlternate) {
  ClipSegmentation segmentation;
  ASSERT_TRUE(SegmentFromEvents({Event(20, EventKind::kSwitch, EventSide::kUnknown),
                                 Event(50, EventKind::kSwitch, EventSide::kUnknown),
                                 Event(80, EventKind::kSwitch, EventSide::kUnknown)},
                                {"switch", "switch"}, 100, 8, &segmentation).ok());
  EXPECT_EQ(segmentation.switches, (std::vector<int>{20, 50, 80}));
  EXPECT_EQ(segmentation.segment_modes, (std::vector<int>{1, 0, 1, 0}));
}

TEST(ChooseModeEvents, FourModeOrderFollowsTheGait) {
  // Walk: left heel strike, then right toe-off (double support ends).
  std::vector<std::string> walk, run;
  ASSERT_TRUE(ChooseModeEvents(SegmentationSource::kReference, 4,
                               {{Event(10, EventKind::kHeelStrike, EventSide::kLeft),
                                 Event(22, EventKind::kToeOff, EventSide::kRight),
                                 Event(70, EventKind::kHeelStrike, EventSide::kRight),
                                 Event(82, EventKind::kToeOff, EventSide::kLeft)}},
                               &walk).ok());
  EXPECT_EQ(walk, (std::vector<std::string>{"heel_strike:left", "toe_off:right",
                                            "heel_strike:right", "toe_off:left"}));
  // Run: left heel strike, then left toe-off (flight).
  ASSERT_TRUE(ChooseModeEvents(SegmentationSource::kReference, 4,
                               {{Event(10, EventKind::kHeelStrike, EventSide::kLeft),
                                 Event(40, EventKind::kToeOff, EventSide::kLeft),
                                 Event(52, EventKind::kHeelStrike, EventSide::kRight),
                                 Event(80, EventKind::kToeOff, EventSide::kRight)}},
                               &run).ok());
  EXPECT_EQ(run, (std::vector<std::string>{"heel_strike:left", "toe_off:left",
                                           "heel_strike:right", "toe_off:right"}));
  std::vector<std::string> unlabelled;
  const Status status = ChooseModeEvents(SegmentationSource::kPaper, 4,
                                         {{Event(10, EventKind::kSwitch, EventSide::kUnknown)}},
                                         &unlabelled);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("labelled"), std::string::npos) << status.message();
}

TEST(GaitLearnOptions, RejectsBadValues) {
  GaitLearnOptions options;
  std::string error;
  options.num_modes = 3;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("modes"), std::string::npos);
  options = GaitLearnOptions();
  options.block_rows = 2;  // (2 - 1) * 8 < 12
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("block_rows"), std::string::npos);
  options = GaitLearnOptions();
  options.num_threads = 0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("num_threads"), std::string::npos) << error;
}

class GaitPipelineOnSample : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string dir = testing::RepoCmuDir();
    SLDS_SKIP_IF_EMPTY(dir, "data/cmu");
    std::vector<ClipSpec> specs;
    ASSERT_TRUE(ResolveClipSpecs(dir + "/35_01.amc," + dir + "/35_02.amc", dir + "/35.asf", "",
                                 &specs).ok());
    ASSERT_TRUE(LoadGaitClips(specs, &clips_).ok());
  }
  std::vector<GaitClip> clips_;
};

TEST_F(GaitPipelineOnSample, LearnsEvaluatesAndNeverBeatsThePcaFloor) {
  GaitLearnOptions options;
  options.segmentation = SegmentationSource::kReference;
  options.state_dim = 8;
  options.max_iterations = 5;
  GaitModel model;
  GaitLearnSummary summary;
  const std::vector<GaitClip> train = {clips_[0]};
  ASSERT_TRUE(LearnGaitModel(train, options, &model, &summary).ok());
  std::string error;
  EXPECT_TRUE(model.IsValid(&error)) << error;
  // Refinement only accepts decreases.
  EXPECT_LE(summary.cost_final, summary.cost_initial * (1 + 1e-12));
  EXPECT_LE(summary.linear_cost_final, summary.linear_cost_initial * (1 + 1e-12));
  // Reference segmentation: the switches are the reference heel strikes.
  std::vector<int> strikes = ReferenceHeelStrikes(clips_[0]);
  EXPECT_EQ(summary.segmentations[0].switches, strikes);

  GaitEvaluateOptions evaluate;
  PredictionErrors errors;
  ClipPredictions predictions;
  ASSERT_TRUE(EvaluateGaitClip(model, clips_[1], evaluate, &errors, &predictions).ok());
  GaitEvaluateOptions inside = evaluate;
  inside.residual_carry = ResidualCarry::kNone;
  PredictionErrors inside_errors;
  ASSERT_TRUE(EvaluateGaitClip(model, clips_[1], inside, &inside_errors, nullptr).ok());
  // Without the carried residual every prediction of an 8-component model lies in the
  // PCA subspace, so frame by frame its error is at least the reconstruction error
  // (orthogonal projection); with it, at least the floor plus the same residual. The
  // residual is orthogonal to the subspace, so carrying it changes every model
  // predictor's mean squared error by the same amount.
  for (int k : evaluate.horizons) {
    const double floor = inside_errors.Rms("pca_floor", k, false);
    const double carried_floor = errors.Rms("pca_floor_carried", k, false);
    ASSERT_TRUE(std::isfinite(floor));
    ASSERT_TRUE(std::isfinite(carried_floor));
    EXPECT_FALSE(std::isfinite(inside_errors.Rms("pca_floor_carried", k, false)));
    const double change = std::pow(errors.Rms("var", k, false), 2) - std::pow(inside_errors.Rms("var", k, false), 2);
    EXPECT_NEAR(change, std::pow(carried_floor, 2) - std::pow(floor, 2), 1e-9 * std::pow(floor, 2)) << k;
    for (const char* p : {"switching", "linear", "var", "phase_template"}) {
      EXPECT_GE(inside_errors.Rms(p, k, false), floor * (1 - 1e-12)) << p << " k=" << k;
      EXPECT_GE(errors.Rms(p, k, false), carried_floor * (1 - 1e-12)) << p << " k=" << k;
      EXPECT_NEAR(std::pow(errors.Rms(p, k, false), 2) - std::pow(inside_errors.Rms(p, k, false), 2), change,
                  1e-9 * std::pow(floor, 2)) << p << " k=" << k;
    }
    EXPECT_TRUE(std::isfinite(errors.Rms("zero_velocity", k, true)));
  }
  // The prediction files reproduce the errors.
  const std::string dir = testing::TempPath("gait_pipeline_predictions");
  ASSERT_TRUE(WritePredictionCsvs(clips_[1], predictions, evaluate.horizons, {"switching"}, dir).ok());
  std::ifstream in(dir + "/35_02_h10_switching.csv");
  ASSERT_TRUE(in.good());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line.rfind("start,", 0), 0u);
  double sum = 0, count = 0;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string cell;
    std::getline(row, cell, ',');
    const int t = std::stoi(cell);
    int c = 0;
    while (std::getline(row, cell, ',')) {
      if (t >= evaluate.first_frame) {
        const double e = std::stod(cell) - clips_[1].angles(c, t + 10);
        sum += e * e;
        ++count;
      }
      ++c;
    }
    EXPECT_EQ(c, 56);
  }
  EXPECT_NEAR(std::sqrt(sum / count), errors.Rms("switching", 10, false), 1e-6);
}

TEST_F(GaitPipelineOnSample, SubspaceOffsetIsCausalAndStartsAfterOneCycle) {
  GaitLearnOptions options;
  options.segmentation = SegmentationSource::kReference;
  options.max_iterations = 2;
  GaitModel model;
  GaitLearnSummary summary;
  ASSERT_TRUE(LearnGaitModel({clips_[0]}, options, &model, &summary).ok());
  double cycle = 0.0;
  for (const SwitchingMode& mode : model.switching.modes) cycle += mode.length_mean;
  const int window = static_cast<int>(std::lround(cycle));
  ASSERT_GT(window, 20);
  GaitEvaluateOptions plain;
  plain.subspace_offset_cycles = 0.0;
  GaitEvaluateOptions offset = plain;
  offset.subspace_offset_cycles = 1.0;
  PredictionErrors errors;
  ClipPredictions a, b;
  ASSERT_TRUE(EvaluateGaitClip(model, clips_[1], plain, &errors, &a).ok());
  ASSERT_TRUE(EvaluateGaitClip(model, clips_[1], offset, &errors, &b).ok());
  // The offset is zero until a whole cycle has been seen and every predictor is causal,
  // so predictions made before frame window - 1 are the same; after it they differ.
  for (const char* p : {"switching", "linear", "var"}) {
    for (size_t h = 0; h < plain.horizons.size(); ++h) {
      const Eigen::MatrixXd& x = a.at(p)[h];
      const Eigen::MatrixXd& y = b.at(p)[h];
      const int before = std::min<int>(window - 1, static_cast<int>(x.cols()) - plain.horizons[h]);
      EXPECT_EQ(x.leftCols(before), y.leftCols(before)) << p << " k=" << plain.horizons[h];
      const int t = window + 20;
      if (t + plain.horizons[h] < x.cols()) {
        EXPECT_GT((x.col(t) - y.col(t)).norm(), 1e-6) << p << " k=" << plain.horizons[h];
      }
    }
  }
}

TEST_F(GaitPipelineOnSample, TrainingResidualsCoverEveryFrame) {
  GaitLearnOptions options;
  options.segmentation = SegmentationSource::kReference;
  options.state_dim = 8;
  options.refine = false;
  GaitModel model;
  GaitLearnSummary summary;
  ASSERT_TRUE(LearnGaitModel(clips_, options, &model, &summary).ok());
  TrainingResiduals residuals;
  ASSERT_TRUE(ComputeTrainingResiduals(model, clips_[0], summary.segmentations[0], 5, &residuals).ok());
  EXPECT_EQ(residuals.switching.cols(), clips_[0].num_frames());
  EXPECT_TRUE(residuals.switching.allFinite());
  EXPECT_TRUE(residuals.linear.allFinite());
  EXPECT_GT(residuals.linear_rms, 0.0);
}

// The model file of a learning run (doubles written to round-trip precision, so equal
// files mean bit-identical parameters).
std::string LearnedModelFile(const std::vector<GaitClip>& clips, const GaitLearnOptions& options,
                             const std::string& name, GaitLearnSummary* summary,
                             LinearModelCache* cache = nullptr) {
  GaitModel model;
  const Status status = LearnGaitModel(clips, options, &model, summary, cache);
  EXPECT_TRUE(status.ok()) << status.message();
  const std::string path = testing::TempPath(name);
  EXPECT_TRUE(WriteGaitModel(model, path).ok());
  std::string contents;
  EXPECT_TRUE(ReadFileToString(path, &contents).ok());
  return contents;
}

// Both refinements (the linear model's and the joint switching one) see the options'
// threads and Jacobian method.
GaitLearnOptions StateSpaceOptions() {
  GaitLearnOptions options;
  options.segmentation = SegmentationSource::kReference;
  options.mode_family = ModeFamily::kStateSpace;
  options.state_dim = 8;
  options.max_iterations = 5;
  options.switching_max_iterations = 2;
  return options;
}

TEST_F(GaitPipelineOnSample, TwoThreadsLearnBitIdenticalModels) {
  GaitLearnOptions options = StateSpaceOptions();
  options.num_threads = 2;
  GaitLearnSummary first, second;
  const std::string a = LearnedModelFile(clips_, options, "threads_a.json", &first);
  const std::string b = LearnedModelFile(clips_, options, "threads_b.json", &second);
  ASSERT_FALSE(a.empty());
  EXPECT_TRUE(a == b) << "two learning runs with num_threads = 2 differ";
  // The thread count does not change the bits either (estimation/prediction_error.h).
  options.num_threads = 1;
  GaitLearnSummary single;
  EXPECT_TRUE(LearnedModelFile(clips_, options, "threads_1.json", &single) == a)
      << "num_threads = 1 and 2 learn different models";
  EXPECT_EQ(first.linear_cost_final, second.linear_cost_final);
  EXPECT_EQ(first.cost_final, second.cost_final);
  EXPECT_GT(first.ceres_iterations, 0);
}

TEST_F(GaitPipelineOnSample, AnalyticJacobiansLearnAutodiffsCosts) {
  GaitLearnOptions options = StateSpaceOptions();
  GaitLearnSummary autodiff;
  LearnedModelFile(clips_, options, "jacobian_autodiff.json", &autodiff);
  for (JacobianMethod method : {JacobianMethod::kAnalytic, JacobianMethod::kAnalyticCompressed}) {
    options.jacobian = method;
    GaitLearnSummary analytic;
    LearnedModelFile(clips_, options, "jacobian_analytic.json", &analytic);
    EXPECT_EQ(analytic.ceres_iterations, autodiff.ceres_iterations);
    EXPECT_NEAR(analytic.linear_cost_final, autodiff.linear_cost_final,
                1e-6 * autodiff.linear_cost_final);
    EXPECT_NEAR(analytic.cost_final, autodiff.cost_final, 1e-6 * autodiff.cost_final);
    EXPECT_LT(autodiff.linear_cost_final, autodiff.linear_cost_initial);
  }
}

// Learnings that differ only after stage 3 reuse its linear model and learn the same
// files as without the cache; other data or stage-3 options miss.
TEST_F(GaitPipelineOnSample, LinearModelCacheLearnsTheSameModels) {
  LinearModelCache cache;
  GaitLearnOptions options;
  options.state_dim = 8;
  std::vector<GaitLearnOptions> variants = {options, options};
  variants[1].tie_weight = 1.0;          // only the switching modes differ
  variants[1].max_cycle_radius = 0.9;    // and the contraction after stage 3
  for (size_t v = 0; v < variants.size(); ++v) {
    GaitLearnSummary alone, cached;
    const std::string expected = LearnedModelFile(clips_, variants[v], "cache_alone.json", &alone);
    const std::string got = LearnedModelFile(clips_, variants[v], "cache_used.json", &cached, &cache);
    ASSERT_FALSE(expected.empty());
    EXPECT_TRUE(got == expected) << "variant " << v << ": the cache changed the model";
    EXPECT_EQ(cached.linear_model_cached, v > 0) << v;
    EXPECT_FALSE(alone.linear_model_cached);
    EXPECT_EQ(cached.linear_cost_final, alone.linear_cost_final);
    EXPECT_EQ(cached.ceres_iterations, alone.ceres_iterations);
  }
  EXPECT_EQ(cache.misses(), 1);
  EXPECT_EQ(cache.hits(), 1);
  // A stage-3 option and other clips are other entries.
  GaitLearnSummary summary;
  GaitLearnOptions iterations = options;
  iterations.max_iterations = 3;
  LearnedModelFile(clips_, iterations, "cache_iterations.json", &summary, &cache);
  EXPECT_FALSE(summary.linear_model_cached);
  LearnedModelFile({clips_[0]}, options, "cache_one_clip.json", &summary, &cache);
  EXPECT_FALSE(summary.linear_model_cached);
  EXPECT_EQ(cache.misses(), 3);
  EXPECT_EQ(cache.hits(), 1);
}

}  // namespace
}  // namespace slds
