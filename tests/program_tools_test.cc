// Every program of build/bin behaves like a tool: --version prints "PROGRAM (slds)
// VERSION", --helpon=PROGRAM names the program and its flags, and a program run with no
// arguments either prints its usage and exits with code 2 or (walker_simulate only) runs
// a quick default; none writes a file into the working directory.
#include <algorithm>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "slds/models/version.h"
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

}  // namespace
}  // namespace slds
