// build/bin/main_job end to end on the shipped sample, small settings.
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "slds/models/model_io.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

TEST(MainJobTest, WritesTheReportWithEveryStage) {
  const std::string data = testing::RepoCmuDir();
  SLDS_SKIP_IF_EMPTY(data, "data/cmu");
  const std::string dir = testing::TempPath("main_job_results");
  std::string output;
  ASSERT_EQ(testing::RunCommand(testing::ProgramPath("main_job") + " --output_dir=" + dir +
                                    " --data_dir=" + data +
                                    " --variants=default --state_dim=4 --max_iterations=2 --threads=2",
                                &output),
            0)
      << output;
  EXPECT_NE(output.find("/walker_angles.png"), std::string::npos) << output;  // staged path
  for (const char* file : {"/walker_angles.png", "/models/walk.json", "/models/run.json", "/report.md",
                           "/ablation/ablation.md", "/ablation/figure5_walk.png",
                           "/ablation/ablation_horizons_run.png", "/walker/walker_figure1.png",
                           "/walker/walker_figure2.png", "/synthesis/walk.amc", "/synthesis/run.bvh",
                           "/synthesis/walk_switching_filmstrip.png",
                           "/synthesis/walk_comparison_filmstrip.png", "/synthesis/walk_training_feet.png",
                           "/synthesis/run_switching_feet.png", "/synthesis/walk_animation.gif",
                           "/synthesis/run_animation.gif"}) {
    EXPECT_TRUE(std::ifstream(dir + file).good()) << file;
  }
  nlohmann::json summary;
  ASSERT_TRUE(ReadJsonFile(dir + "/summary.json", &summary).ok());
  EXPECT_EQ(summary["walker"]["switches"].size(), 11u);
  // The sample has 4 walks and 3 runs of subject 35; each held out once.
  ASSERT_TRUE(summary["evaluation"].contains("walk"));
  ASSERT_TRUE(summary["evaluation"].contains("run"));
  EXPECT_EQ(summary["evaluation"]["walk"]["horizons"].size(), 6u);
  EXPECT_EQ(summary["ablation"]["training"].size(), 7u);
  EXPECT_EQ(summary["synthesis"]["walk"]["frames"].get<int>(), 600);
  EXPECT_TRUE(summary["synthesis"]["walk"].contains("switches"));
  // Version-2 models: the feet are planted and the pose change reported.
  EXPECT_TRUE(summary["synthesis"]["walk"]["planted"].get<bool>());
  EXPECT_TRUE(summary["synthesis"]["run"]["planting"]["switching"].contains("pose_change_rms_deg"));
  std::ifstream report(dir + "/report.md");
  std::stringstream text;
  text << report.rdbuf();
  EXPECT_NE(text.str().find("ablation/figure5_walk.png"), std::string::npos);
  // The animated comparison and the realism table (with the training row) per gait.
  EXPECT_NE(text.str().find("(synthesis/walk_animation.gif)"), std::string::npos);
  EXPECT_NE(text.str().find("(synthesis/run_animation.gif)"), std::string::npos);
  EXPECT_NE(text.str().find("| foot speed p99 (m/s) | foot speed max (m/s) | landing ankle (cm) |"),
            std::string::npos);
  EXPECT_NE(text.str().find("| training (mean of 4 clips) |"), std::string::npos);
  EXPECT_TRUE(summary["synthesis"]["walk"]["realism_table"].is_array());
}

}  // namespace
}  // namespace slds
