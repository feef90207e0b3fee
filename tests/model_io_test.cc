#include "slds/models/model_io.h"

#include <random>

#include <gtest/gtest.h>

#include "slds/base/file_util.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

SwitchingSystem RandomSystem(int seed) {
  std::mt19937_64 generator(seed);
  SwitchingSystem system;
  for (int l = 0; l < 2; ++l) {
    SwitchingMode mode;
    mode.model = testing::RandomStableSystem(3 + l, 2, &generator);
    mode.initial_states = {Eigen::VectorXd::Random(3 + l), Eigen::VectorXd::Random(3 + l)};
    mode.length_mean = 67.5 + l / 3.0;
    mode.length_stddev = 2.3 / 7.0;
    system.modes.push_back(mode);
  }
  // Mode 0 carries a contact map into mode 1 (4 x 3).
  system.modes[0].reset_matrix = Eigen::MatrixXd::Random(4, 3);
  system.modes[0].reset_offset = Eigen::VectorXd::Random(4);
  return system;
}

TEST(ModelIoTest, AffineStateSpaceRoundTripIsExact) {
  std::mt19937_64 generator(3);
  AffineStateSpace model = testing::RandomStableSystem(5, 3, &generator);
  model.A(0, 0) = 1.0 / 3.0;
  model.b(1) = -1e-300;
  const std::string path = testing::TempPath("affine.json");
  ASSERT_TRUE(WriteAffineStateSpace(model, path).ok());
  AffineStateSpace loaded;
  const Status status = ReadAffineStateSpace(path, &loaded);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(loaded.A, model.A);
  EXPECT_EQ(loaded.b, model.b);
  EXPECT_EQ(loaded.C, model.C);
  EXPECT_EQ(loaded.K, model.K);
  EXPECT_EQ(loaded.R, model.R);
  EXPECT_EQ(loaded.B.rows(), 5);
  EXPECT_EQ(loaded.B.cols(), 0);
  EXPECT_EQ(loaded.D.rows(), 3);
}

TEST(ModelIoTest, ExogenousInputRoundTrip) {
  AffineStateSpace model(2, 1, 2);
  model.A << 0.5, 0.1, 0.0, 0.2;
  model.B << 1, 2, 3, 4;
  model.C << 1, 0;
  model.D << 0.25, -0.5;
  const std::string path = testing::TempPath("exogenous.json");
  ASSERT_TRUE(WriteAffineStateSpace(model, path).ok());
  AffineStateSpace loaded;
  ASSERT_TRUE(ReadAffineStateSpace(path, &loaded).ok());
  EXPECT_EQ(loaded.B, model.B);
  EXPECT_EQ(loaded.D, model.D);
}

TEST(ModelIoTest, SwitchingSystemRoundTripIsExact) {
  const SwitchingSystem system = RandomSystem(8);
  const std::string path = testing::TempPath("switching.json");
  ASSERT_TRUE(WriteSwitchingSystem(system, path).ok());
  SwitchingSystem loaded;
  const Status status = ReadSwitchingSystem(path, &loaded);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(loaded.num_modes(), 2);
  for (int l = 0; l < 2; ++l) {
    EXPECT_EQ(loaded.modes[l].model.A, system.modes[l].model.A);
    EXPECT_EQ(loaded.modes[l].model.C, system.modes[l].model.C);
    ASSERT_EQ(loaded.modes[l].initial_states.size(), 2u);
    EXPECT_EQ(loaded.modes[l].initial_states[1], system.modes[l].initial_states[1]);
    EXPECT_EQ(loaded.modes[l].length_mean, system.modes[l].length_mean);
    EXPECT_EQ(loaded.modes[l].length_stddev, system.modes[l].length_stddev);
    EXPECT_EQ(loaded.modes[l].reset_matrix, system.modes[l].reset_matrix);
    EXPECT_EQ(loaded.modes[l].reset_offset, system.modes[l].reset_offset);
  }
  EXPECT_TRUE(loaded.modes[0].has_reset_map());
  EXPECT_FALSE(loaded.modes[1].has_reset_map());
  // Writing the loaded model again gives the same bytes.
  const std::string again = testing::TempPath("switching_again.json");
  ASSERT_TRUE(WriteSwitchingSystem(loaded, again).ok());
  std::string first, second;
  ASSERT_TRUE(ReadFileToString(path, &first).ok());
  ASSERT_TRUE(ReadFileToString(again, &second).ok());
  EXPECT_EQ(first, second);
}

struct BadFile {
  std::string text;
  std::string expected;
};

TEST(ModelIoTest, BadFilesNameTheField) {
  nlohmann::json good = SwitchingSystemToJson(RandomSystem(2));
  std::vector<BadFile> cases;
  {
    nlohmann::json j = good;
    j["modes"][1]["model"]["A"][2] = {1.0, 2.0};
    cases.push_back({j.dump(), "modes[1].model.A row 2: expected 4 numbers, found 2"});
  }
  {
    nlohmann::json j = good;
    j["modes"][0]["model"]["C"][0][1] = "x";
    cases.push_back({j.dump(), "modes[0].model.C row 0 column 1: expected a number, found string"});
  }
  {
    nlohmann::json j = good;
    j["modes"][0].erase("length_mean");
    cases.push_back({j.dump(), "modes[0].length_mean: missing"});
  }
  {
    nlohmann::json j = good;
    j["modes"][1]["model"].erase("K");
    cases.push_back({j.dump(), "modes[1].model.K: missing"});
  }
  {
    nlohmann::json j = good;
    j["modes"][0]["initial_states"][1] = {1.0};
    cases.push_back({j.dump(), "mode 0: initial state 1 has size 1, expected 3"});
  }
  {
    nlohmann::json j = good;
    j["format_version"] = 99;
    cases.push_back({j.dump(), "format_version: expected an integer from 1 to 1"});
  }
  {
    nlohmann::json j = good;
    j["format"] = "something.else";
    cases.push_back({j.dump(), "field format: expected \"slds.switching_system\""});
  }
  {
    nlohmann::json j = good;
    j["modes"][0]["model"]["b"] = {1.0, nullptr, 3.0};
    cases.push_back({j.dump(), "modes[0].model.b[1]: expected a number, found null"});
  }
  {
    nlohmann::json j = good;
    j["modes"] = 3;
    cases.push_back({j.dump(), "field modes: expected an array of modes"});
  }
  {
    nlohmann::json j = good;
    j["modes"][0]["reset_matrix"] = {{1.0, 2.0, 3.0}};
    cases.push_back({j.dump(), "mode 0: reset map must be 4 x 3 with an offset of size 4"});
  }
  {
    nlohmann::json j = good;
    j["modes"][0].erase("reset_offset");
    cases.push_back({j.dump(), "reset_matrix and reset_offset go together"});
  }
  {
    nlohmann::json j = good;
    j.erase("format_version");
    cases.push_back({j.dump(), "field format_version: missing"});
  }
  {
    nlohmann::json j = good;
    j["modes"][0]["model"]["A"][0][0] = 2e12;
    cases.push_back({j.dump(), "modes[0].model.A row 0 column 0: out of range"});
  }
  {
    // nlohmann reports numbers beyond the double range as out_of_range, not parse_error.
    std::string text = good.dump();
    text.replace(text.find("\"length_mean\":") + 14, 0, "1e999,\"x\":");
    cases.push_back({text, "not valid JSON"});
  }
  cases.push_back({"{\"modes\": [", "not valid JSON"});
  cases.push_back({"", "not valid JSON"});
  cases.push_back({"[1, 2]", "expected a JSON object"});
  for (size_t i = 0; i < cases.size(); ++i) {
    const std::string path = testing::TempPath("bad_model_" + std::to_string(i) + ".json");
    ASSERT_TRUE(WriteFileAtomically(path, cases[i].text).ok());
    SwitchingSystem system;
    const Status status = ReadSwitchingSystem(path, &system);
    ASSERT_FALSE(status.ok()) << cases[i].expected;
    EXPECT_NE(status.message().find(cases[i].expected), std::string::npos)
        << "message was: " << status.message();
    EXPECT_NE(status.message().find(path), std::string::npos) << status.message();
  }
}

// Nesting is bounded before the parser runs (no recursion on a file nested 1e6 deep).
TEST(ModelIoTest, DeepJsonIsRefusedBeforeParsing) {
  nlohmann::json json;
  const std::string deep = std::string(1000000, '[') + std::string(1000000, ']');
  Status status = ParseJson(deep, "deep.json", &json);
  EXPECT_EQ(status.message(), "deep.json line 1: JSON nested deeper than 64 levels");
  // Brackets inside strings do not count; 64 levels are fine.
  ASSERT_TRUE(ParseJson("{\"a\": \"[[[[[[\"}", "s.json", &json).ok());
  ASSERT_TRUE(ParseJson(std::string(64, '[') + std::string(64, ']'), "ok.json", &json).ok());
}

TEST(ModelIoTest, FormatVersionMayBeWrittenAsAFloat) {
  nlohmann::json json = {{"format_version", 2.0}};
  EXPECT_TRUE(CheckTopLevelFormatVersion(json, "m.json", 2).ok());
  json["format_version"] = 2.5;
  EXPECT_FALSE(CheckTopLevelFormatVersion(json, "m.json", 2).ok());
}

TEST(ModelIoTest, MissingFileIsAnError) {
  SwitchingSystem system;
  const Status status = ReadSwitchingSystem("/nonexistent/model.json", &system);
  EXPECT_NE(status.message().find("/nonexistent/model.json: cannot open"), std::string::npos);
}

}  // namespace
}  // namespace slds
