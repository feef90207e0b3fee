// End-to-end tests of build/bin/walker_experiment and the library behind it.
#include "experiments/common/walker_experiment.h"

#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "slds/base/file_util.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

bool FileIsNonEmpty(const std::string& path) {
  std::ifstream file(path, std::ios::binary | std::ios::ate);
  return file.good() && file.tellg() > 0;
}

// The linearized walker's data are exactly 2-mode switching affine (n = 4), so the
// switching model at n = 4 reproduces them to rounding, while one affine model cannot
// follow the state resets at the strikes.
TEST(WalkerExperimentTest, LinearizedWalkerIsExactlySwitching) {
  WalkerExperimentOptions options;
  options.walker.steps = 6;
  options.linearized = true;
  WalkerExperimentSummary summary;
  nlohmann::json json;
  const std::string dir = testing::TempPath("walker_experiment_linearized");
  const Status status = RunWalkerExperiment(options, dir, &summary, &json);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(summary.switches.size(), 5u);
  EXPECT_LT(summary.switching.one_step_rms, 1e-6);
  EXPECT_LT(summary.switching.simulation_rms, 1e-6);
  EXPECT_GT(summary.linear.one_step_rms, 1e3 * summary.switching.one_step_rms);
  EXPECT_GT(summary.switching.fit_simulation_percent, 99.99);
  EXPECT_LT(summary.linear.fit_simulation_percent, summary.switching.fit_simulation_percent);
  // The exact switching data put the residual's largest column i samples before
  // every switch (paper Figure 2).
  EXPECT_EQ(summary.peaks_at_minus_i, static_cast<int>(summary.switches.size()));
  EXPECT_TRUE(FileIsNonEmpty(summary.figure1_png));
  EXPECT_TRUE(FileIsNonEmpty(summary.figure2_png));
  EXPECT_EQ(testing::ReadJsonOrFail(summary.summary_json), json);
  std::string markdown;
  ASSERT_TRUE(ReadFileToString(summary.markdown_path, &markdown).ok());
  EXPECT_NE(markdown.find("walker_figure1.png"), std::string::npos);
  EXPECT_NE(markdown.find("walker_figure2.png"), std::string::npos);
}

TEST(WalkerExperimentTest, ProgramOnTheNonlinearWalkerWritesTheContractKeys) {
  const std::string dir = testing::TempPath("walker_experiment_program");
  const std::string summary_path = testing::TempPath("walker_experiment_summary.json");
  std::string output;
  ASSERT_EQ(testing::RunCommand(testing::ProgramPath("walker_experiment") +
                                    " --steps=8 --output_dir=" + dir +
                                    " --summary_json=" + summary_path,
                                &output),
            0)
      << output;
  const nlohmann::json json = testing::ReadJsonOrFail(summary_path);
  for (const char* key : {"frames", "switches", "linear", "switching", "one_step_ratio",
                          "simulation_ratio", "detection", "figures", "markdown"}) {
    EXPECT_TRUE(json.contains(key)) << key;
  }
  for (const char* model : {"linear", "switching"}) {
    for (const char* key : {"one_step_rms", "simulation_rms", "fit_simulation_percent",
                            "fit_one_step_percent", "one_step_rms_near_switches"}) {
      EXPECT_TRUE(json[model].contains(key)) << model << "." << key;
    }
  }
  EXPECT_EQ(json["switches"].size(), 7u);
  EXPECT_EQ(json["detection"]["peak_offsets"].size(), 7u);
  EXPECT_TRUE(json["detection"]["paper"]["tolerance_1"].contains("f1"));
  // Between strikes the nonlinear walker is close to its linearization and the
  // switching model restarts each stance from its own state: it must beat one model.
  EXPECT_LT(json["switching"]["one_step_rms"].get<double>(),
            json["linear"]["one_step_rms"].get<double>());
  EXPECT_LT(json["switching"]["simulation_rms"].get<double>(),
            json["linear"]["simulation_rms"].get<double>());
  EXPECT_TRUE(FileIsNonEmpty(dir + "/walker_figure1.png"));
  EXPECT_TRUE(FileIsNonEmpty(dir + "/walker_figure2.png"));
  EXPECT_TRUE(FileIsNonEmpty(dir + "/walker_experiment.md"));
}

TEST(WalkerExperimentTest, BadFlagExitsWithTwo) {
  std::string output;
  EXPECT_EQ(testing::RunCommand(testing::ProgramPath("walker_experiment") +
                                    " --state_dim=0 --output_dir=" +
                                    testing::TempPath("walker_experiment_bad"),
                                &output),
            2)
      << output;
  EXPECT_NE(output.find("--state_dim"), std::string::npos) << output;
  EXPECT_EQ(testing::RunCommand(testing::ProgramPath("walker_experiment") +
                                    " --segmentation=guess --output_dir=" +
                                    testing::TempPath("walker_experiment_bad"),
                                &output),
            2)
      << output;
  EXPECT_NE(output.find("--segmentation"), std::string::npos) << output;
}

}  // namespace
}  // namespace slds
