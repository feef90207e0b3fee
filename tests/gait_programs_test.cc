// slds_learn, slds_evaluate (with shards merged by slds_merge) and
// ablation_linear_vs_switching end to end on the shipped sample (data/cmu).
#include <cmath>
#include <fstream>
#include <iterator>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "slds/gait/gait_pipeline.h"
#include "slds/gait/prediction_metrics.h"
#include "slds/models/model_io.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

class GaitPrograms : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::RepoCmuDir();
    SLDS_SKIP_IF_EMPTY(dir_, "data/cmu");
  }
  std::string Clip(const std::string& name) const { return dir_ + "/" + name + ".amc"; }
  std::string dir_;
};

TEST_F(GaitPrograms, LearnThenEvaluateWithShardsMergedExactly) {
  const std::string model = testing::TempPath("programs_walk_model.json");
  const std::string learn_json = testing::TempPath("programs_learn.json");
  std::string output;
  ASSERT_EQ(testing::RunCommand(testing::ProgramPath("slds_learn") + " --inputs=" + Clip("35_01") +
                                    " --asf=" + dir_ + "/35.asf --state_dim=8 --max_iterations=5" +
                                    " --model_out=" + model + " --summary_json=" + learn_json,
                                &output),
            0)
      << output;
  const nlohmann::json learned = testing::ReadJsonOrFail(learn_json);
  for (const char* key : {"switches", "cost_initial", "cost_final", "seconds"}) {
    EXPECT_TRUE(learned.contains(key)) << key;
  }
  EXPECT_TRUE(learned["switches"].contains("35_01"));
  EXPECT_GE(learned["switches"]["35_01"].size(), 4u);
  EXPECT_LE(learned["cost_final"].get<double>(), learned["cost_initial"].get<double>());
  // The program's defaults are the library's (a flag default once lagged a changed one).
  EXPECT_EQ(testing::ReadJsonOrFail(model)["tie_weight"].get<double>(), GaitLearnOptions().tie_weight);

  const std::string inputs = " --inputs=" + Clip("35_02") + "," + Clip("35_03") + " --asf=" + dir_ + "/35.asf";
  const std::string evaluate = testing::ProgramPath("slds_evaluate") + " --model=" + model + inputs;
  const std::string single = testing::TempPath("programs_eval_single.json");
  const std::string predictions = testing::TempPath("programs_predictions");
  ASSERT_EQ(testing::RunCommand(evaluate + " --predictions_out=" + predictions + " --summary_json=" + single,
                                &output), 0) << output;
  const nlohmann::json all = testing::ReadJsonOrFail(single);
  ASSERT_TRUE(all["horizons"].is_array());
  ASSERT_EQ(all["horizons"].size(), 6u);
  for (const nlohmann::json& row : all["horizons"]) {
    for (const char* key : {"frames", "switching", "linear", "zero_velocity"}) EXPECT_TRUE(row.contains(key)) << key;
  }
  ASSERT_EQ(all["horizons_near_switches"].size(), 6u);
  EXPECT_TRUE(std::ifstream(predictions + "/35_03_h120_linear.csv").good());

  std::vector<std::string> shards;
  for (int s = 0; s < 2; ++s) {
    shards.push_back(testing::TempPath("programs_eval_shard" + std::to_string(s) + ".json"));
    ASSERT_EQ(testing::RunCommand(evaluate + " --shard_index=" + std::to_string(s) +
                                      " --num_shards=2 --summary_json=" + shards.back(), &output), 0)
        << output;
  }
  const std::string merged_path = testing::TempPath("programs_eval_merged.json");
  ASSERT_EQ(testing::RunCommand(testing::ProgramPath("slds_merge") + " --inputs=" + shards[0] + "," +
                                    shards[1] + " --summary_json=" + merged_path, &output), 0)
      << output;
  const nlohmann::json merged = testing::ReadJsonOrFail(merged_path);
  for (const char* list : {"horizons", "horizons_near_switches"}) {
    ASSERT_EQ(merged[list].size(), all[list].size());
    for (size_t h = 0; h < all[list].size(); ++h) {
      for (const auto& item : all[list][h].items()) {
        // Numbers, and the uncertainty columns: {"switching": x, ...} and [lo, hi].
        nlohmann::json expected = item.value(), got = merged[list][h][item.key()];
        if (expected.is_number()) expected = {expected}, got = {got};
        ASSERT_EQ(got.size(), expected.size()) << list << " " << h << " " << item.key();
        for (auto e = expected.begin(), g = got.begin(); e != expected.end(); ++e, ++g) {
          EXPECT_NEAR(g->get<double>(), e->get<double>(), 1e-9 * std::abs(e->get<double>()))
              << list << " " << h << " " << item.key();
        }
      }
    }
  }
}

TEST_F(GaitPrograms, BadFlagsExitWithTwo) {
  std::string output;
  EXPECT_EQ(testing::RunCommand(testing::ProgramPath("slds_learn") + " --inputs=" + Clip("35_01") +
                                    " --modes=3 --model_out=" + testing::TempPath("x.json"), &output), 2);
  EXPECT_NE(output.find("modes"), std::string::npos) << output;
  EXPECT_EQ(testing::RunCommand(testing::ProgramPath("slds_learn") + " --inputs=" + Clip("35_01") +
                                    " --segmentation=magic --model_out=" + testing::TempPath("x.json"), &output), 2);
  EXPECT_NE(output.find("--segmentation"), std::string::npos) << output;
  const std::string broken = testing::TempPath("broken_model.json");
  std::ofstream(broken) << "{\"format\": \"slds.gait_model\"";
  EXPECT_EQ(testing::RunCommand(testing::ProgramPath("slds_evaluate") + " --model=" + broken +
                                    " --inputs=" + Clip("35_01"), &output), 2);
  EXPECT_NE(output.find("broken_model.json"), std::string::npos) << output;
}

TEST_F(GaitPrograms, AblationShardsGiveTheSingleRunReport) {
  const std::string common = testing::ProgramPath("ablation_linear_vs_switching") + " --inputs=" +
                             Clip("35_01") + "," + Clip("35_02") + " --asf=" + dir_ +
                             "/35.asf --variants=default,no_refine --state_dim=6 --max_iterations=3" +
                             " --horizons=1,10";
  std::string output;
  const std::string single_dir = testing::TempPath("ablation_single");
  const std::string single = testing::TempPath("ablation_single.json");
  ASSERT_EQ(testing::RunCommand(common + " --output_dir=" + single_dir + " --summary_json=" + single, &output), 0)
      << output;
  EXPECT_TRUE(std::ifstream(single_dir + "/ablation.md").good());
  EXPECT_TRUE(std::ifstream(single_dir + "/figure5_walk.png").good());
  // The held-out Figure 5 and the horizon plot with bands are PNGs, embedded in the report.
  for (const std::string figure : {"figure5_held_out_walk.png", "ablation_bands_walk.png"}) {
    std::ifstream png(single_dir + "/" + figure, std::ios::binary);
    char signature[8] = {};
    png.read(signature, 8);
    EXPECT_EQ(std::string(signature, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << figure;
    std::ifstream report(single_dir + "/ablation.md");
    const std::string text((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("](" + figure + ")"), std::string::npos) << figure;
  }
  std::string shards;
  for (int s = 0; s < 2; ++s) {
    const std::string path = testing::TempPath("ablation_shard" + std::to_string(s) + ".json");
    ASSERT_EQ(testing::RunCommand(common + " --shard_index=" + std::to_string(s) + " --num_shards=2 --summary_json=" +
                                      path, &output), 0) << output;
    shards += (s ? "," : "") + path;
  }
  const std::string merged = testing::TempPath("ablation_merged.json");
  ASSERT_EQ(testing::RunCommand(common + " --report_from=" + shards + " --output_dir=" +
                                    testing::TempPath("ablation_merged") + " --summary_json=" + merged, &output), 0)
      << output;
  PredictionErrors a, b;
  ASSERT_TRUE(PredictionErrors::FromJson(testing::ReadJsonOrFail(single)["errors"], &a).ok());
  {
    // The data behind the figures: each band's centre is the pooled held-out RMS inside its
    // interval, and the held-out trace's mean squared error is the clip's RMS squared.
    const nlohmann::json summary = testing::ReadJsonOrFail(single);
    ASSERT_FALSE(summary["horizon_bands"].empty());
    for (const nlohmann::json& band : summary["horizon_bands"]) {
      const double rms = band["rms"];
      EXPECT_NEAR(rms, a.Rms("default|walk|" + band["predictor"].get<std::string>(), band["frames"], false),
                  1e-9 * rms);
      EXPECT_LE(band["ci"][0].get<double>(), rms + 1e-12);
      EXPECT_GE(band["ci"][1].get<double>(), rms - 1e-12);
    }
    ASSERT_EQ(summary["held_out_traces"].size(), 1u);
    const nlohmann::json& trace = summary["held_out_traces"][0];
    EXPECT_EQ(trace["horizons"], nlohmann::json({10}));
    for (const std::string p : {std::string("switching"), trace["comparison"].get<std::string>()}) {
      const std::vector<double> e = trace[p][0];
      double mean = 0.0;
      for (double v : e) mean += v * v / e.size();
      const double rms = a.Rms("default|walk|" + p + "|" + trace["clip"].get<std::string>(), 10, false);
      EXPECT_NEAR(std::sqrt(mean), rms, 1e-9 * rms) << p;
    }
  }
  ASSERT_TRUE(PredictionErrors::FromJson(testing::ReadJsonOrFail(merged)["errors"], &b).ok());
  ASSERT_EQ(a.Predictors(), b.Predictors());
  ASSERT_FALSE(a.Predictors().empty());
  for (const std::string& p : a.Predictors()) {
    for (int k : a.Horizons()) {
      const double x = a.Rms(p, k, false), y = b.Rms(p, k, false);
      if (std::isnan(x)) {
        EXPECT_TRUE(std::isnan(y));
      } else {
        EXPECT_NEAR(x, y, 1e-12 * x) << p << " " << k;
      }
    }
  }
}

}  // namespace
}  // namespace slds
