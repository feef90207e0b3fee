// Replays the corpus of bad inputs in tests/adversarial/ against every program and holds
// each run to the contract of docs/robustness.md: exit code 2, exactly one line on
// stderr naming the file, line or flag, and nothing changed (every file of the run's
// folder byte-identical, no new file, no staging folder left).
//
// tests/adversarial/manifest.txt has one case per line:
//   name | program | text the stderr line must contain | arguments
// Arguments are separated by spaces and resolved in a fresh folder per case that holds
// a copy of tests/adversarial/files/, the shipped clip data/cmu/35_01.amc with 35.asf,
// and pre-existing outputs (old.json, old.csv, old.amc, old.bvh, old.png, and
// old_dir/keep.csv). A case whose expected text is "=0" is a valid run instead: exit
// code 0, and no NaN, Inf or null in any file it wrote.
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "slds/models/file_util.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

namespace fs = std::filesystem;

struct Case {
  std::string name;
  std::string program;
  std::string expected;  // substring of the one stderr line, or "=0"
  std::vector<std::string> arguments;
};

// ctest shows the case by its name.
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

std::string Trim(const std::string& text) {
  const size_t begin = text.find_first_not_of(" \t");
  if (begin == std::string::npos) return "";
  const size_t end = text.find_last_not_of(" \t\r");
  return text.substr(begin, end - begin + 1);
}

std::string CorpusDir() { return std::string(SLDS_SOURCE_DIR) + "/tests/adversarial"; }

std::vector<Case> ReadManifest() {
  std::vector<Case> cases;
  std::ifstream in(CorpusDir() + "/manifest.txt");
  std::string line;
  while (std::getline(in, line)) {
    line = Trim(line);
    if (line.empty() || line[0] == '#') continue;
    std::vector<std::string> fields;
    size_t start = 0;
    for (int k = 0; k < 3; ++k) {
      const size_t bar = line.find(" | ", start);
      if (bar == std::string::npos) break;
      fields.push_back(Trim(line.substr(start, bar - start)));
      start = bar + 3;
    }
    fields.push_back(Trim(line.substr(start)));
    if (fields.size() != 4) continue;  // the manifest test below reports it
    Case c{fields[0], fields[1], fields[2], {}};
    std::istringstream arguments(fields[3]);
    std::string argument;
    while (arguments >> argument) c.arguments.push_back(argument);
    cases.push_back(c);
  }
  return cases;
}

// Every regular file under root (relative path -> contents), the folders as "DIR/".
std::map<std::string, std::string> Snapshot(const std::string& root) {
  std::map<std::string, std::string> files;
  for (const fs::directory_entry& entry : fs::recursive_directory_iterator(root)) {
    const std::string relative = fs::relative(entry.path(), root).string();
    if (entry.is_directory()) {
      files[relative + "/"] = "";
    } else {
      std::string contents;
      EXPECT_TRUE(ReadFileToString(entry.path().string(), &contents).ok());
      files[relative] = contents;
    }
  }
  return files;
}

std::string Quote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::string PrepareSandbox(const Case& c) {
  const std::string dir = testing::TempPath("adversarial/" + c.name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  for (const fs::directory_entry& entry : fs::directory_iterator(CorpusDir() + "/files")) {
    fs::copy(entry.path(), dir + "/" + entry.path().filename().string(),
             fs::copy_options::recursive);
  }
  for (const char* name : {"35.asf", "35_01.amc"}) {
    fs::copy_file(testing::RepoCmuDir() + "/" + name, dir + "/" + name);
  }
  for (const char* name : {"old.json", "old.csv", "old.amc", "old.bvh", "old.png"}) {
    EXPECT_TRUE(WriteFileAtomically(dir + "/" + name, "old contents\n").ok());
  }
  fs::create_directories(dir + "/old_dir");
  EXPECT_TRUE(WriteFileAtomically(dir + "/old_dir/keep.csv", "old contents\n").ok());
  return dir;
}

class AdversarialTest : public ::testing::TestWithParam<Case> {};

TEST_P(AdversarialTest, RefusedCleanlyAndNothingChanged) {
  const Case& c = GetParam();
  const std::string dir = PrepareSandbox(c);
  const std::map<std::string, std::string> before = Snapshot(dir);
  std::string command = "cd " + Quote(dir) + " && timeout 20 " +
                        Quote(testing::ProgramPath(c.program));
  for (const std::string& argument : c.arguments) command += " " + Quote(argument);
  const std::string stdout_path = dir + "/../" + c.name + ".stdout";
  const std::string stderr_path = dir + "/../" + c.name + ".stderr";
  command += " > " + Quote(stdout_path) + " 2> " + Quote(stderr_path);
  const auto start = std::chrono::steady_clock::now();
  const int raw = std::system(command.c_str());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_TRUE(WIFEXITED(raw)) << command;
  const int code = WEXITSTATUS(raw);
  std::string err;
  ASSERT_TRUE(ReadFileToString(stderr_path, &err).ok());
  EXPECT_LT(seconds, 20.0) << c.name << " took " << seconds << " s";
  const std::map<std::string, std::string> after = Snapshot(dir);

  if (c.expected == "=0") {
    EXPECT_EQ(code, 0) << command << "\n" << err;
    for (const auto& [path, contents] : after) {
      if (before.count(path) && before.at(path) == contents) continue;
      const std::string extension = fs::path(path).extension().string();
      if (extension != ".json" && extension != ".csv" && extension != ".amc" &&
          extension != ".bvh") {
        continue;
      }
      static const std::regex kNonFinite(R"((^|[^A-Za-z_])(nan|-?inf|null)([^A-Za-z_]|$))",
                                         std::regex::icase);
      EXPECT_FALSE(std::regex_search(contents, kNonFinite))
          << c.name << ": " << path << " holds NaN, Inf or null";
    }
    return;
  }
  EXPECT_EQ(code, 2) << command << "\nstderr: " << err;
  const size_t newline = err.find('\n');
  EXPECT_TRUE(!err.empty() && newline == err.size() - 1)
      << c.name << ": expected exactly one stderr line, got:\n" << err;
  EXPECT_NE(err.find(c.expected), std::string::npos)
      << c.name << ": the stderr line does not name '" << c.expected << "':\n" << err;
  EXPECT_EQ(err.rfind(c.program + ": ", 0), 0u) << c.name << ": " << err;
  for (const auto& [path, contents] : before) {
    ASSERT_TRUE(after.count(path)) << c.name << ": " << path << " was removed";
    EXPECT_TRUE(after.at(path) == contents) << c.name << ": " << path << " was changed";
  }
  for (const auto& [path, contents] : after) {
    EXPECT_TRUE(before.count(path)) << c.name << ": new file " << path << " left behind";
  }
}

std::string CaseName(const ::testing::TestParamInfo<Case>& info) { return info.param.name; }

INSTANTIATE_TEST_SUITE_P(Corpus, AdversarialTest, ::testing::ValuesIn(ReadManifest()),
                         CaseName);

// Every program of experiments/ has cases, and every manifest line parses.
TEST(AdversarialManifestTest, CoversEveryProgram) {
  std::set<std::string> covered;
  for (const Case& c : ReadManifest()) covered.insert(c.program);
  for (const fs::directory_entry& entry :
       fs::directory_iterator(std::string(SLDS_SOURCE_DIR) + "/experiments")) {
    if (entry.path().extension() != ".cc") continue;
    const std::string program = entry.path().stem().string();
    EXPECT_TRUE(covered.count(program)) << program << " has no adversarial case";
  }
  std::ifstream in(CorpusDir() + "/manifest.txt");
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) {
    line = Trim(line);
    if (line.empty() || line[0] == '#') continue;
    ++lines;
  }
  EXPECT_EQ(lines, static_cast<int>(ReadManifest().size()));
  std::set<std::string> names;
  for (const Case& c : ReadManifest()) {
    EXPECT_TRUE(names.insert(c.name).second) << "case name twice: " << c.name;
    EXPECT_TRUE(std::regex_match(c.name, std::regex("[A-Za-z0-9_]+"))) << c.name;
  }
}

}  // namespace
}  // namespace slds
