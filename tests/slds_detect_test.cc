#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "slds/models/sequence.h"
#include "slds/models/sequence_io.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

std::string WriteStepCsv() {
  // Two first-order segments: one switch at sample 60.
  Sequence sequence;
  sequence.samples.resize(1, 120);
  for (int t = 0; t < 60; ++t) sequence.samples(0, t) = 2.0 * std::pow(0.9, t) + 1.0;
  for (int t = 60; t < 120; ++t) sequence.samples(0, t) = -3.0 * std::pow(0.7, t - 60) + 0.5;
  sequence.channel_names = {"y"};
  const std::string path = testing::TempPath("slds_detect_step.csv");
  EXPECT_TRUE(WriteSequenceCsv(sequence, path).ok());
  return path;
}

TEST(SldsDetectTest, CsvSummaryHasTheContractKeys) {
  const std::string csv = WriteStepCsv();
  const std::string json = testing::TempPath("slds_detect_step.json");
  const std::string residual = testing::TempPath("slds_detect_step_residual.csv");
  std::string output;
  const int rc = testing::RunCommand(testing::ProgramPath("slds_detect") + " --input=" + csv +
                                         " --block_rows=3 --summary_json=" + json +
                                         " --residual_csv=" + residual,
                                     &output);
  ASSERT_EQ(rc, 0) << output;
  std::ifstream in(json);
  const nlohmann::json summary = nlohmann::json::parse(in);
  for (const char* key : {"switches", "events", "block_rows", "frames", "threshold"}) {
    EXPECT_TRUE(summary.contains(key)) << key;
  }
  EXPECT_EQ(summary["switches"], nlohmann::json::array({60}));
  EXPECT_EQ(summary["events"][0]["frame"], 60);
  EXPECT_EQ(summary["events"][0]["kind"], "switch");
  EXPECT_EQ(summary["block_rows"], 3);
  EXPECT_EQ(summary["frames"], 120);
  std::ifstream residual_in(residual);
  std::string header;
  std::getline(residual_in, header);
  EXPECT_EQ(header, "sample,residual");
}

TEST(SldsDetectTest, BadFlagsExitWithCode2) {
  const std::string csv = WriteStepCsv();
  const std::string program = testing::ProgramPath("slds_detect");
  std::string output;
  EXPECT_EQ(testing::RunCommand(program + " --input=" + csv + " --method=magic", &output), 2);
  EXPECT_NE(output.find("--method: expected robust, paper or hip_extremum"), std::string::npos);
  EXPECT_EQ(testing::RunCommand(program + " --input=" + csv + " --block_rows=0", &output), 2);
  EXPECT_NE(output.find("--block_rows: expected an integer >= 1"), std::string::npos);
  EXPECT_EQ(testing::RunCommand(program + " --input=" + csv + " --threshold=abc", &output), 2);
  EXPECT_NE(output.find("--threshold: expected a number >= 0 or auto"), std::string::npos);
  EXPECT_EQ(testing::RunCommand(program + " --input=" + csv + " --window=4", &output), 2);
  EXPECT_EQ(testing::RunCommand(program + " --input=" + csv + " --channels=nope", &output), 2);
  EXPECT_NE(output.find("unknown channel 'nope'"), std::string::npos);
  EXPECT_EQ(testing::RunCommand(program + " --input=x.bin", &output), 2);
  EXPECT_NE(output.find("expected a .amc, .bvh, .csv, .tsv or .txt file"), std::string::npos);
  EXPECT_EQ(testing::RunCommand(program + " --input=a.amc", &output), 2);
  EXPECT_NE(output.find("--asf: an .amc input needs its skeleton"), std::string::npos);
  EXPECT_EQ(testing::RunCommand(program + " --input=" + csv + " --block_rows=40", &output), 2);
  EXPECT_NE(output.find("need at least"), std::string::npos);
}

TEST(SldsDetectTest, AmcInputWritesEventsAndFigure) {
  const std::string dir = testing::RepoCmuDir();
  const std::string json = testing::TempPath("slds_detect_35_01.json");
  const std::string png = testing::TempPath("slds_detect_35_01.png");
  std::string output;
  const int rc = testing::RunCommand(testing::ProgramPath("slds_detect") + " --input=" + dir +
                                         "/35_01.amc --asf=" + dir + "/35.asf --summary_json=" +
                                         json + " --figure_png=" + png,
                                     &output);
  ASSERT_EQ(rc, 0) << output;
  std::ifstream in(json);
  const nlohmann::json summary = nlohmann::json::parse(in);
  EXPECT_EQ(summary["gait"], "walk");
  EXPECT_GE(summary["score"]["f1"].get<double>(), 0.9);
  bool has_toe_off = false;
  for (const auto& event : summary["events"]) has_toe_off |= event["kind"] == "toe_off";
  EXPECT_TRUE(has_toe_off);
  std::ifstream figure(png);
  EXPECT_TRUE(figure.good());
}

TEST(SldsDetectTest, OnlineSummaryReportsEveryEventWithinTheLatency) {
  const std::string dir = testing::RepoCmuDir();
  const std::string json = testing::TempPath("slds_detect_online_35_01.json");
  std::string output;
  const int rc = testing::RunCommand(testing::ProgramPath("slds_detect") + " --input=" + dir +
                                         "/35_01.amc --asf=" + dir + "/35.asf --online --latency=10" +
                                         " --summary_json=" + json,
                                     &output);
  ASSERT_EQ(rc, 0) << output;
  const nlohmann::json summary = testing::ReadJsonOrFail(json);
  for (const char* key : {"switches", "events", "block_rows", "frames", "threshold", "latency",
                          "gait", "gait_decisions"}) {
    EXPECT_TRUE(summary.contains(key)) << key;
  }
  EXPECT_EQ(summary["latency"], 10);
  EXPECT_EQ(summary["gait"], "walk");
  ASSERT_GE(summary["events"].size(), 8u);
  for (const auto& event : summary["events"]) {
    EXPECT_LE(event["reported_at"].get<int>(), event["frame"].get<int>() + 10);
  }
  EXPECT_GE(summary["score"]["f1"].get<double>(), 0.9);
}

TEST(SldsDetectTest, OnlineBadInputExitsWithCode2) {
  const std::string program = testing::ProgramPath("slds_detect");
  const std::string csv = WriteStepCsv();
  std::string output;
  // Channels missing: a CSV without the four leg angles.
  EXPECT_EQ(testing::RunCommand(program + " --input=" + csv + " --online", &output), 2);
  EXPECT_NE(output.find("--online needs the gait channels"), std::string::npos) << output;
  EXPECT_EQ(testing::RunCommand(program + " --input=" + csv + " --online --latency=0", &output), 2);
  EXPECT_NE(output.find("--latency: expected an integer in [1, 100000]"), std::string::npos) << output;
  EXPECT_EQ(testing::RunCommand(program + " --input=" + csv + " --online --method=paper", &output), 2);
  // Shorter than the warm-up: 40 frames of the four channels.
  Sequence short_clip;
  short_clip.samples = Eigen::MatrixXd::Zero(4, 40);
  short_clip.channel_names = {"lfemur.rx", "rfemur.rx", "ltibia.rx", "rtibia.rx"};
  const std::string short_csv = testing::TempPath("slds_detect_short.csv");
  ASSERT_TRUE(WriteSequenceCsv(short_clip, short_csv).ok());
  EXPECT_EQ(testing::RunCommand(program + " --input=" + short_csv + " --online", &output), 2);
  EXPECT_NE(output.find(short_csv + ": 40 frames; the online detector needs at least 77 (its warm-up)"),
            std::string::npos) << output;
}

}  // namespace
}  // namespace slds
