#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/testing/test_util.h"

namespace slds {
namespace {

TEST(SldsScoreSwitchesTest, CommaListsGiveTheLibraryScore) {
  // Detected 10, 52, 90 against reference 11, 50 at +-2: 10-11 (offset -1) and
  // 52-50 (offset +2) match, 90 is a false alarm: P = 2/3, R = 1, F1 = 0.8.
  const std::string json = testing::TempPath("score_lists.json");
  std::string output;
  ASSERT_EQ(testing::RunCommand(testing::ProgramPath("slds_score_switches") +
                                    " --detected=10,52,90 --reference=11,50 --tolerance=2"
                                    " --summary_json=" + json,
                                &output),
            0)
      << output;
  const nlohmann::json s = testing::ReadJsonOrFail(json);
  EXPECT_EQ(s["true_positives"], 2);
  EXPECT_EQ(s["false_positives"], 1);
  EXPECT_EQ(s["false_negatives"], 0);
  EXPECT_NEAR(s["f1"].get<double>(), 0.8, 1e-12);
  EXPECT_NEAR(s["precision"].get<double>(), 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(s["offset_mean"].get<double>(), 0.5, 1e-12);
  EXPECT_NEAR(s["offset_sd"].get<double>(), 1.5, 1e-12);
  // At +-1 only 10-11 matches.
  ASSERT_EQ(testing::RunCommand(testing::ProgramPath("slds_score_switches") +
                                    " --detected=10,52,90 --reference=11,50 --tolerance=1"
                                    " --summary_json=" + json,
                                &output),
            0);
  EXPECT_NEAR(testing::ReadJsonOrFail(json)["f1"].get<double>(), 0.4, 1e-12);
}

TEST(SldsScoreSwitchesTest, ReadsSwitchesFromJsonSummaries) {
  const std::string detected = testing::TempPath("score_detected.json");
  const std::string reference = testing::TempPath("score_reference.json");
  std::ofstream(detected) << R"({"switches": [40, 80, 121], "frames": 200})";
  std::ofstream(reference) << R"({"switches": [40, 81, 120, 160]})";
  const std::string json = testing::TempPath("score_files.json");
  std::string output;
  ASSERT_EQ(testing::RunCommand(testing::ProgramPath("slds_score_switches") + " --detected=" +
                                    detected + " --reference=" + reference +
                                    " --tolerance=1 --summary_json=" + json,
                                &output),
            0)
      << output;
  const nlohmann::json s = testing::ReadJsonOrFail(json);
  EXPECT_EQ(s["true_positives"], 3);
  EXPECT_EQ(s["false_negatives"], 1);
  EXPECT_NEAR(s["recall"].get<double>(), 0.75, 1e-12);
}

TEST(SldsScoreSwitchesTest, BadInputExitsWithCode2) {
  const std::string program = testing::ProgramPath("slds_score_switches");
  std::string output;
  EXPECT_EQ(testing::RunCommand(program + " --detected=1,x --reference=2", &output), 2);
  EXPECT_NE(output.find("--detected"), std::string::npos) << output;
  EXPECT_EQ(testing::RunCommand(program + " --detected=1 --reference=2 --tolerance=-1", &output),
            2);
  EXPECT_NE(output.find("--tolerance: expected an integer in [0, 1000000]"), std::string::npos);
  EXPECT_EQ(testing::RunCommand(program + " --reference=2", &output), 2);
  EXPECT_NE(output.find("--detected: expected a comma list"), std::string::npos);
  const std::string bad = testing::TempPath("score_bad.json");
  std::ofstream(bad) << R"({"frames": 10})";
  EXPECT_EQ(testing::RunCommand(program + " --detected=" + bad + " --reference=2", &output), 2);
  EXPECT_NE(output.find("no array \"switches\""), std::string::npos) << output;
}

}  // namespace
}  // namespace slds
