// gait/held_out_intervals.h: the folds, which clips each fold's fitter sees, and that the
// half-widths are the held-out quantiles (scoring the same held-out predictions with them
// covers each level's share, to one term per level of ties and rounding).
#include "slds/gait/held_out_intervals.h"

#include <vector>

#include <gtest/gtest.h>

#include "slds/gait/gait_pipeline.h"
#include "slds/gait/predictive_intervals.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

TEST(HeldOutIntervals, ClipFoldsDealClipsModuloTheFoldCount) {
  EXPECT_EQ(ClipFolds(7, 5), (std::vector<std::vector<int>>{{0, 5}, {1, 6}, {2}, {3}, {4}}));
  EXPECT_EQ(ClipFolds(3, 5), (std::vector<std::vector<int>>{{0}, {1}, {2}}));
  EXPECT_TRUE(ClipFolds(1, 5).empty());
}

TEST(HeldOutIntervals, HalfWidthsAreTheHeldOutQuantilesOfTheFolds) {
  const std::string dir = testing::RepoCmuDir();
  SLDS_SKIP_IF_EMPTY(dir, "data/cmu");
  std::vector<ClipSpec> specs;
  ASSERT_TRUE(ResolveClipSpecs(dir + "/35_01.amc," + dir + "/35_02.amc," + dir + "/35_03.amc", dir + "/35.asf", "",
                               &specs).ok());
  std::vector<GaitClip> clips;
  ASSERT_TRUE(LoadGaitClips(specs, &clips).ok());
  GaitLearnOptions options;
  options.state_dim = 6;
  options.max_iterations = 2;
  GaitModel model;
  GaitLearnSummary summary;
  ASSERT_TRUE(LearnGaitModel(clips, options, &model, &summary).ok());
  // The learner calibrated on leave-one-clip-out folds at its cv horizons.
  EXPECT_EQ(summary.interval_folds, "clip");
  EXPECT_EQ(summary.interval_fold_count, 3);
  EXPECT_EQ(model.interval_calibration.horizons, options.cv_horizons);
  EXPECT_GT(summary.interval_seconds, 0.0);

  // A fitter that records what it sees and returns the model's own modes: every fold's
  // predictions are then those of one model, which the test can score itself.
  std::vector<std::vector<int>> seen;
  const SwitchingFitter fitter = [&](const std::vector<int>& training, SwitchingSystem* system) {
    seen.push_back(training);
    *system = model.switching;
    return Status::Ok();
  };
  const std::vector<int> horizons = {1, 10, 40};
  IntervalCalibration calibration;
  ASSERT_TRUE(CalibrateIntervalsOnHeldOutClips(model, clips, ClipFolds(3, 2), fitter, GaitEvaluateOptions(),
                                               horizons, &calibration).ok());
  EXPECT_EQ(seen, (std::vector<std::vector<int>>{{1}, {0, 2}}));  // folds {0, 2} and {1}
  GaitEvaluateOptions evaluate;
  evaluate.horizons = horizons;
  evaluate.predictive_sds = true;
  GaitModel scored = model;
  scored.full_var = AffineStateSpace();
  IntervalScores scores;
  for (const GaitClip& clip : clips) {
    PredictionErrors errors;
    ClipPredictions predictions;
    ASSERT_TRUE(EvaluateGaitClip(scored, clip, evaluate, &errors, &predictions).ok());
    for (size_t h = 0; h < horizons.size(); ++h) {
      scores.Add("switching", horizons[h], predictions["switching"][h], predictions["switching_sd"][h], clip.angles,
                 evaluate.first_frame, calibration.HalfWidths(horizons[h]));
    }
  }
  for (size_t h = 0; h < horizons.size(); ++h) {
    const double n = calibration.terms[h];
    ASSERT_GT(n, 1000.0);
    for (double level : IntervalLevels()) {
      const double coverage = scores.Coverage("switching", horizons[h], level);
      EXPECT_GE(coverage, level - 1e-12) << horizons[h] << " " << level;
      EXPECT_LE(coverage, level + 2.0 / n) << horizons[h] << " " << level;
    }
  }
}

}  // namespace
}  // namespace slds
