// End-to-end tests of build/bin/walker_simulate.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "slds/base/file_util.h"
#include "slds/models/passive_walker.h"
#include "slds/models/sequence_io.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

TEST(WalkerSimulateTest, TwelveStepsWriteElevenSwitchesAndOneRowPerSample) {
  const std::string summary = testing::TempPath("walker_simulate_s.json");
  const std::string csv = testing::TempPath("walker_simulate_w.csv");
  std::string output;
  ASSERT_EQ(testing::RunCommand(testing::ProgramPath("walker_simulate") +
                                    " --steps=12 --summary_json=" + summary +
                                    " --csv_out=" + csv,
                                &output),
            0)
      << output;
  const nlohmann::json json = testing::ReadJsonOrFail(summary);
  ASSERT_EQ(json["switches"].size(), 11u);
  Sequence table;
  ASSERT_TRUE(ReadSequenceCsv(csv, &table).ok());
  EXPECT_EQ(json["frames"].get<int>(), table.num_frames());
  EXPECT_EQ(table.channel_names, (std::vector<std::string>{"left_leg", "right_leg"}));
  // The same walk as the library call.
  PassiveWalkerData data;
  ASSERT_TRUE(SimulatePassiveWalker(PassiveWalkerOptions(), &data).ok());
  EXPECT_EQ(json["switches"].get<std::vector<int>>(), data.switches);
  EXPECT_LT((table.samples - data.sequence.samples).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NEAR(json["fixed_point"]["step_time"].get<double>(), 3.88246, 1e-4);
  EXPECT_FALSE(json.contains("snr_db"));  // no noise: left out, JSON has no infinity
}

TEST(WalkerSimulateTest, LinearizedNoisyRunWithStates) {
  const std::string summary = testing::TempPath("walker_simulate_lin.json");
  const std::string csv = testing::TempPath("walker_simulate_lin.csv");
  std::string output;
  ASSERT_EQ(testing::RunCommand(testing::ProgramPath("walker_simulate") +
                                    " --steps=5 --linearized --csv_states --snr_db=30"
                                    " --seed=4 --dt=0.05 --summary_json=" + summary +
                                    " --csv_out=" + csv,
                                &output),
            0)
      << output;
  const nlohmann::json json = testing::ReadJsonOrFail(summary);
  EXPECT_TRUE(json["linearized"].get<bool>());
  EXPECT_EQ(json["switches"].size(), 4u);
  EXPECT_DOUBLE_EQ(json["snr_db"].get<double>(), 30.0);
  Sequence table;
  ASSERT_TRUE(ReadSequenceCsv(csv, &table).ok());
  EXPECT_EQ(table.num_channels(), 10);
  EXPECT_EQ(table.channel_names[3], "stance");
  // The stance column switches at the reported indices.
  const std::vector<int> switches = json["switches"].get<std::vector<int>>();
  for (int k : switches) EXPECT_NE(table.samples(3, k), table.samples(3, k - 1));
}

TEST(WalkerSimulateTest, BadFlagsExitWithCodeTwoAndOneLine) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--dt=0", "--dt: sample_step must be in (0, 1]"},
      {"--dt=-1", "--dt: sample_step must be in (0, 1]"},
      {"--slope=nan", "--slope: slope must be in [0.001, 0.015]"},
      {"--slope=0.1", "--slope: slope must be in [0.001, 0.015]"},
      {"--steps=0", "--steps: expected an integer in [1, 100000]"},
      {"--slope_jitter=-1", "--slope_jitter: slope_jitter must be in [0, 0.005]"},
      {"--snr_db=nan", "--snr_db: snr_db must be a number"},
      {"--bogus=1", "--bogus: unknown flag"},
  };
  for (const auto& [flags, message] : cases) {
    const std::string summary = testing::TempPath("walker_simulate_bad.json");
    std::remove(summary.c_str());
    std::string output;
    EXPECT_EQ(testing::RunCommand(testing::ProgramPath("walker_simulate") + " " + flags +
                                      " --summary_json=" + summary,
                                  &output),
              2)
        << flags;
    EXPECT_NE(output.find(message), std::string::npos) << flags << ": " << output;
    EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << output;
    EXPECT_FALSE(std::ifstream(summary).good()) << "no summary on failure";
  }
}

TEST(WalkerSimulateTest, FallingWalkerExitsWithCodeTwo) {
  std::string output;
  EXPECT_EQ(testing::RunCommand(testing::ProgramPath("walker_simulate") +
                                    " --steps=300 --slope_jitter=0.003 --seed=1",
                                &output),
            2);
  EXPECT_NE(output.find("the walker fell"), std::string::npos) << output;
}

}  // namespace
}  // namespace slds
