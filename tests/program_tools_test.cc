// Every program of build/bin behaves like a tool: --version prints "PROGRAM (slds)
// VERSION", --helpon=PROGRAM names the program and its flags, and a program run with no
// arguments either prints its usage and exits with code 2 or (walker_simulate only) runs
// a quick default; none writes a file into the working directory. Summaries carry the
// library version, and a PNG output that cannot be drawn (no gnuplot) is refused first.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "slds/base/version.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

namespace fs = std::filesystem;

// Programs are experiments/*.cc, one per file (experiments/CMakeLists.txt).
std::vector<std::string> Programs() {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(fs::path(SLDS_SOURCE_DIR) / "experiments")) {
    if (entry.path().extension() == ".cc") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// Programs whose no-argument run is a quick documented default (writes nothing).
const std::set<std::string>& QuickDefaults() {
  static const std::set<std::string> names = {"walker_simulate"};
  return names;
}

// An empty folder to run a program in; the test checks it stays empty.
std::string EmptyFolder(const std::string& name) {
  const std::string dir = testing::TempPath("program_tools/" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(ProgramToolsTest, EveryProgramIsFound) {
  const std::vector<std::string> names = Programs();
  EXPECT_GE(names.size(), 15u);
  for (const std::string& name : names) {
    EXPECT_TRUE(fs::exists(testing::ProgramPath(name))) << name;
  }
}

TEST(ProgramToolsTest, VersionNamesTheProgramAndTheLibraryVersion) {
  EXPECT_EQ(std::string(kVersion), std::to_string(SLDS_VERSION_MAJOR) + "." +
                                       std::to_string(SLDS_VERSION_MINOR) + "." +
                                       std::to_string(SLDS_VERSION_PATCH));
  for (const std::string& name : Programs()) {
    std::string output;
    EXPECT_EQ(testing::RunCommand(testing::ProgramPath(name) + " --version", &output), 0) << name;
    EXPECT_EQ(output, name + " (slds) " + kVersion + "\n");
  }
}

TEST(ProgramToolsTest, HelpNamesTheProgram) {
  for (const std::string& name : Programs()) {
    std::string output;
    testing::RunCommand(testing::ProgramPath(name) + " --helpon=" + name, &output);
    EXPECT_EQ(output.find("UNKNOWN"), std::string::npos) << name << ":\n" << output;
    EXPECT_EQ(output.rfind(name + ": ", 0), 0u) << name << ":\n" << output;
    // Its own flags are listed (every program takes --summary_json).
    EXPECT_NE(output.find("-summary_json"), std::string::npos) << name << ":\n" << output;
  }
}

TEST(ProgramToolsTest, NoArgumentsPrintUsageAndExitTwoOrRunAQuickDefault) {
  for (const std::string& name : Programs()) {
    const std::string dir = EmptyFolder(name);
    std::string output;
    const int code =
        testing::RunCommand("cd " + dir + " && " + testing::ProgramPath(name), &output);
    if (QuickDefaults().count(name)) {
      EXPECT_EQ(code, 0) << name << ":\n" << output;
    } else {
      EXPECT_EQ(code, 2) << name << ":\n" << output;
      EXPECT_EQ(output.rfind(name + ": ", 0), 0u) << name << ":\n" << output;
    }
    EXPECT_TRUE(fs::is_empty(dir)) << name << " wrote into its working directory";
  }
}

TEST(ProgramToolsTest, LongJobsNeedTheirOutputFolder) {
  // With other flags but no --output_dir: one line naming the flag, exit code 2.
  for (const std::string name : {"main_job", "walker_experiment", "detection_evaluation",
                                 "walker_detection_evaluation",
                                 "ablation_linear_vs_switching"}) {
    const std::string dir = EmptyFolder(name + std::string("_flags"));
    std::string output;
    EXPECT_EQ(testing::RunCommand("cd " + dir + " && " + testing::ProgramPath(name) +
                                      " --summary_json=",
                                  &output),
              2)
        << name;
    EXPECT_EQ(output, name + ": --output_dir: required (see --help)\n");
    EXPECT_TRUE(fs::is_empty(dir)) << name;
  }
}

TEST(ProgramToolsTest, SummariesCarryTheLibraryVersion) {
  const std::string dir = EmptyFolder("version_summary");
  const std::string summary = dir + "/summary.json";
  std::string output;
  ASSERT_EQ(testing::RunCommand(testing::ProgramPath("slds_detect") + " --input=" +
                                    testing::RepoCmuDir() + "/35_01.amc --asf=" +
                                    testing::RepoCmuDir() + "/35.asf --summary_json=" + summary,
                                &output),
            0)
      << output;
  std::ifstream file(summary);
  const nlohmann::json json = nlohmann::json::parse(file);
  EXPECT_EQ(json.at("slds_version").get<std::string>(), kVersion);
}

// Without gnuplot on PATH a PNG output is refused up front: exit 2, one line naming the
// flag, nothing written (not the summary either, which the program would write later).
TEST(ProgramToolsTest, APngThatCannotBeDrawnIsRefusedBeforeAnyWork) {
  const std::string cmu = testing::RepoCmuDir();
  const std::string no_gnuplot = EmptyFolder("no_gnuplot_bin");
  struct Case {
    std::string program, flags, flag;
  };
  const std::vector<Case> cases = {
      {"slds_detect", "--input=" + cmu + "/35_01.amc --asf=" + cmu + "/35.asf",
       "figure_png"},
      {"mocap_info", "--asf=" + cmu + "/35.asf --amc=" + cmu + "/35_01.amc", "filmstrip_png"},
  };
  for (const Case& c : cases) {
    const std::string dir = EmptyFolder("no_gnuplot_" + c.program);
    std::string output;
    const int code = testing::RunCommand(
        "cd " + dir + " && /usr/bin/env PATH=" + no_gnuplot + " " +
            testing::ProgramPath(c.program) + " " + c.flags + " --" + c.flag + "=" + dir +
            "/figure.png --summary_json=" + dir + "/summary.json",
        &output);
    EXPECT_EQ(code, 2) << c.program << ":\n" << output;
    EXPECT_EQ(output, c.program + ": --" + c.flag +
                          ": cannot draw this PNG: gnuplot is not on PATH (apt-get install "
                          "gnuplot-nox)\n")
        << c.program;
    EXPECT_TRUE(fs::is_empty(dir)) << c.program << " wrote before refusing";
  }
  // A folder of figures too (slds_evaluate --figures_out), before the model is read.
  const std::string dir = EmptyFolder("no_gnuplot_slds_evaluate");
  std::string output;
  EXPECT_EQ(testing::RunCommand("cd " + dir + " && /usr/bin/env PATH=" + no_gnuplot + " " +
                                    testing::ProgramPath("slds_evaluate") + " --model=" + dir +
                                    "/missing.json --inputs=" + cmu + "/35_01.amc --figures_out=" +
                                    dir + "/figures",
                                &output),
            2);
  EXPECT_EQ(output, "slds_evaluate: --figures_out: cannot draw its figures: gnuplot is not on "
                    "PATH (apt-get install gnuplot-nox)\n");
  EXPECT_TRUE(fs::is_empty(dir));
}

}  // namespace
}  // namespace slds
