// The sysid program: the docs/design.md "Programs" contract on DaISy dryer and bad input.
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "slds/base/file_util.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

std::string Sysid() { return testing::ProgramPath("sysid"); }

// Issue 24: with the order chosen automatically, every bootstrap replicate used to pick
// its own order (3 vs 4) and abort on the eigenvalue count. Replicates are identified at
// the estimate's order; one that still fails counts as failed.
TEST(SysidProgramTest, BootstrapWithAutomaticOrderRuns) {
  const std::string dir = testing::SharedSysidDir();
  SLDS_SKIP_IF_EMPTY(dir, "DaISy data");
  const std::string summary_path = testing::TempPath("sysid_bootstrap_summary.json");
  std::string output;
  ASSERT_EQ(testing::RunCommand(Sysid() + " --input=" + dir +
                                    "/dryer.dat --u_cols=0 --y_cols=1 --pem "
                                    "--bootstrap_replicates=5 --summary_json=" + summary_path,
                                &output),
            0)
      << output;
  const nlohmann::json summary = testing::ReadJsonOrFail(summary_path);
  ASSERT_TRUE(summary.contains("bootstrap"));
  EXPECT_EQ(summary["bootstrap"]["replicates"].get<int>() + summary["bootstrap"]["failed"].get<int>(), 5);
  EXPECT_GE(summary["bootstrap"]["replicates"].get<int>(), 2);
}

TEST(SysidProgramTest, DryerProtocolFitsAndModelFile) {
  const std::string dir = testing::SharedSysidDir();
  SLDS_SKIP_IF_EMPTY(dir, "DaISy data");
  const std::string summary_path = testing::TempPath("sysid_dryer_summary.json");
  const std::string model_path = testing::TempPath("sysid_dryer_model.json");
  std::string output;
  const int code = testing::RunCommand(
      Sysid() + " --input=" + dir + "/dryer.dat --u_cols=0 --y_cols=1 --order=4 " +
          "--block_rows=15 --estimation_rows=0:600 --validation_rows=600:1000 --pem " +
          "--model_out=" + model_path + " --summary_json=" + summary_path,
      &output);
  ASSERT_EQ(code, 0) << output;
  std::string text;
  ASSERT_TRUE(ReadFileToString(summary_path, &text).ok());
  const nlohmann::json summary = nlohmann::json::parse(text);
  EXPECT_EQ(summary["order"], 4);
  EXPECT_GE(summary["subspace_fit_simulation"].get<double>(), 86.0);
  EXPECT_GE(summary["subspace_fit_one_step"].get<double>(), 94.9);
  // PEM lowers neither fit.
  EXPECT_GE(summary["fit_simulation"].get<double>(),
            summary["subspace_fit_simulation"].get<double>());
  EXPECT_GE(summary["fit_one_step"].get<double>(),
            summary["subspace_fit_one_step"].get<double>());
  EXPECT_TRUE(summary.contains("seconds"));
  ASSERT_TRUE(ReadFileToString(model_path, &text).ok());
  const nlohmann::json model = nlohmann::json::parse(text);
  EXPECT_EQ(model["A"].size(), 4u);
  EXPECT_EQ(model["A"][0].size(), 4u);
  EXPECT_EQ(model["B"].size(), 4u);
  EXPECT_EQ(model["B"][0].size(), 1u);
  EXPECT_EQ(model["C"].size(), 1u);
  EXPECT_EQ(model["D"].size(), 1u);
  EXPECT_EQ(model["K"].size(), 4u);
}

void ExpectOneLineExit2(const std::string& arguments, const std::string& expected) {
  std::string output;
  const int code = testing::RunCommand(Sysid() + " " + arguments, &output);
  EXPECT_EQ(code, 2) << output;
  EXPECT_NE(output.find(expected), std::string::npos) << output;
  EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << output;
}

TEST(SysidProgramTest, BadFlagsAndFilesExitWithCodeTwo) {
  const std::string data = testing::TempPath("sysid_small.dat");
  {
    std::ofstream file(data);
    for (int k = 0; k < 50; ++k) file << k % 7 << " " << (k * k) % 11 << "\n";
  }
  ExpectOneLineExit2("--y_cols=1", "--input: required");
  ExpectOneLineExit2("--input=" + data, "--y_cols: required");
  ExpectOneLineExit2("--input=/nonexistent/file.dat --y_cols=1", "/nonexistent/file.dat");
  ExpectOneLineExit2("--input=" + data + " --y_cols=5",
                     "--y_cols: column 5 is outside the file's 2 columns");
  ExpectOneLineExit2("--input=" + data + " --y_cols=1 --estimation_rows=0:80",
                     "--estimation_rows: rows 0:80 are not a non-empty range inside the "
                     "file's 50 rows");
  ExpectOneLineExit2("--input=" + data + " --y_cols=1 --estimation_rows=a:b",
                     "--estimation_rows: expected a:b, a: or :b with integers a < b, got 'a:b'");
  ExpectOneLineExit2("--input=" + data + " --y_cols=1 --weighting=foo",
                     "--weighting: expected n4sid, moesp or cva, got 'foo'");
  ExpectOneLineExit2("--input=" + data + " --y_cols=1 --u_cols=0 --order=30 --block_rows=10",
                     "order 30 is above block rows times outputs");
  ExpectOneLineExit2("--input=" + data + " --y_cols=1 --block_rows=1",
                     "--block_rows: expected an integer >= 2");
}

}  // namespace
}  // namespace slds
