#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "slds/base/file_util.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

std::string RunMocapInfo(const std::string& flags, int* code) {
  std::string output;
  *code = testing::RunCommand(testing::ProgramPath("mocap_info") + " " + flags, &output);
  return output;
}

TEST(MocapInfoTest, PrintsTheClipAndWritesJson) {
  const std::string dir = testing::RepoCmuDir();
  const std::string json_path = testing::TempPath("mocap_info_35_01.json");
  int code = 0;
  const std::string output = RunMocapInfo("--asf=" + dir + "/35.asf --amc=" + dir + "/35_01.amc" +
                                     " --summary_json=" + json_path,
                                 &code);
  ASSERT_EQ(code, 0) << output;
  EXPECT_NE(output.find("frames 358, bones 31 (29 with dofs), channels 62"), std::string::npos)
      << output;
  std::string text;
  ASSERT_TRUE(ReadFileToString(json_path, &text).ok());
  const nlohmann::json summary = nlohmann::json::parse(text);
  EXPECT_EQ(summary["frames"], 358);
  EXPECT_EQ(summary["channels"], 62);
  EXPECT_NEAR(summary["duration_s"].get<double>(), 358 / 120.0, 1e-12);
  EXPECT_NEAR(summary["speed_mps"].get<double>(), 1.29, 0.005);  // SOURCES.md
  EXPECT_EQ(summary["heel_strikes"], (std::vector<int>{7, 74, 143, 209, 277, 343}));
  ASSERT_FALSE(summary["events"].empty());
  EXPECT_EQ(summary["events"][0]["kind"], "heel_strike");
  EXPECT_EQ(summary["events"][0]["side"], "left");
  EXPECT_TRUE(summary["realism"].contains("skating_mean_mps"));
}

TEST(MocapInfoTest, BadInputIsOneLineAndExitCode2) {
  const std::string dir = testing::RepoCmuDir();
  const std::string broken = testing::TempPath("mocap_info_broken.amc");
  ASSERT_TRUE(WriteFileAtomically(broken, ":FULLY-SPECIFIED\n:DEGREES\n1\nroot 1 2 3\n").ok());
  int code = 0;
  std::string output = RunMocapInfo("--asf=" + dir + "/35.asf --amc=" + broken, &code);
  EXPECT_EQ(code, 2);
  EXPECT_EQ(output, "mocap_info: " + broken +
                        " line 4: bone 'root': expected 6 values, found 3\n");
  output = RunMocapInfo("--amc=" + broken, &code);
  EXPECT_EQ(code, 2);
  EXPECT_EQ(output, "mocap_info: --asf: required (an ASF skeleton), or --bvh\n");
  output = RunMocapInfo("--asf=" + dir + "/35.asf --amc=" + dir + "/35_01.amc --filmstrip_frames=0",
               &code);
  EXPECT_EQ(code, 2);
}

}  // namespace
}  // namespace slds
