// The sysid_accuracy program on a small configuration: summary keys, the noise-free
// exactness that the math predicts, monotone refinement, files, and bad flags.
#include <algorithm>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "slds/base/file_util.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

std::string Program() { return testing::ProgramPath("sysid_accuracy"); }

nlohmann::json ReadSummary(const std::string& path) {
  std::string text;
  EXPECT_TRUE(ReadFileToString(path, &text).ok()) << path;
  return nlohmann::json::parse(text);
}

TEST(SysidAccuracyProgramTest, SmallRunHasTheSummaryKeysAndExactNoiseFreeResults) {
  const std::string dir = testing::TempPath("sysid_accuracy_small");
  const std::string summary_path = dir + "/summary.json";
  std::string output;
  const int code = testing::RunCommand(
      Program() + " --sections=noise_free,noise,refinement,switching --draws=6 " +
          "--noise_segments=20,60 --noise_draws=1 --noise_states=3 --noise_outputs=2 " +
          "--noise_block_rows=4 --pem_max_segments=60 --switching_draws=1 --random_seed=3 " +
          "--output_dir=" + dir + " --summary_json=" + summary_path,
      &output);
  ASSERT_EQ(code, 0) << output;
  const nlohmann::json summary = ReadSummary(summary_path);
  for (const char* key : {"noise_free", "noise", "refinement", "switching", "seconds"}) {
    EXPECT_TRUE(summary.contains(key)) << key;
  }
  const nlohmann::json& noise_free = summary["noise_free"];
  EXPECT_EQ(noise_free["failures"], 0);
  EXPECT_EQ(noise_free["eigenvalue_error"]["count"], 6);
  // Noise-free data: subspace identification is exact up to rounding.
  EXPECT_LT(noise_free["max_eigenvalue_error"].get<double>(), 1e-6);
  EXPECT_LT(noise_free["max_markov_error"].get<double>(), 1e-6);
  EXPECT_EQ(summary["noise"]["curve_median"].size(), 2u);
  const nlohmann::json& refinement = summary["refinement"];
  EXPECT_EQ(refinement["runs"], 2);
  EXPECT_EQ(refinement["ended_above_start"], 0);
  // PEM minimizes the cost over a set that contains the truth (up to the local
  // minimum it finds), so it ends at or a little below the truth's cost.
  EXPECT_LT(refinement["max_final_over_truth"].get<double>(), 1.02);
  EXPECT_EQ(summary["switching"]["failures"], 0);
  EXPECT_EQ(summary["switching"]["ended_above_start"], 0);
  std::string text;
  EXPECT_TRUE(ReadFileToString(dir + "/noise_curve.csv", &text).ok());
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 3) << text;
  EXPECT_TRUE(ReadFileToString(dir + "/noise_curve.png", &text).ok());
}

TEST(SysidAccuracyProgramTest, DryerSection) {
  const std::string data = testing::SharedSysidDir();
  SLDS_SKIP_IF_EMPTY(data, "DaISy data");
  const std::string summary_path = testing::TempPath("sysid_accuracy_dryer.json");
  std::string output;
  const int code = testing::RunCommand(Program() + " --sections=daisy --daisy_sets=dryer " +
                                           "--data_dir=" + data + " --summary_json=" +
                                           summary_path,
                                       &output);
  ASSERT_EQ(code, 0) << output;
  const nlohmann::json summary = ReadSummary(summary_path);
  const nlohmann::json& dryer = summary["daisy"]["dryer"];
  EXPECT_GE(dryer["fit_simulation"].get<double>(), 86.0);
  EXPECT_GE(dryer["fit_one_step"].get<double>(), 94.9);
  EXPECT_EQ(summary["daisy"]["slicot_example"]["order"], 4);
  EXPECT_EQ(summary["daisy"]["sets"].size(), 2u);  // dryer at orders 4 and 5
}

TEST(SysidAccuracyProgramTest, BadFlagsExitWithCodeTwo) {
  std::string output;
  EXPECT_EQ(testing::RunCommand(Program() + " --sections=foo", &output), 2) << output;
  EXPECT_NE(output.find("--sections: unknown section 'foo'"), std::string::npos) << output;
  EXPECT_EQ(testing::RunCommand(Program() + " --sections=daisy", &output), 2) << output;
  EXPECT_NE(output.find("--data_dir: required"), std::string::npos) << output;
  EXPECT_EQ(testing::RunCommand(Program() + " --noise_segments=50,20", &output), 2) << output;
  EXPECT_NE(output.find("--noise_segments: expected increasing"), std::string::npos) << output;
  EXPECT_EQ(testing::RunCommand(Program() + " --sections=daisy --data_dir=/nonexistent", &output),
            2)
      << output;
  EXPECT_NE(output.find("/nonexistent/dryer.dat"), std::string::npos) << output;
}

}  // namespace
}  // namespace slds
