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
// old_dir/keep.csv), special files (FIFOs fifo.amc, fifo.asf, fifo.json, fifo.csv,
// fifo.dat, fifo.flags; links zero.amc -> /dev/zero, urandom.json -> /dev/urandom) and,
// when a case names them, JSON nested 200000 deep (deep_array.json, deep_object.json).
// In an argument, \n stands for a line break; an argument @env:NAME=VALUE sets an
// environment variable of the run instead. A case whose expected text is "=0" is a
// valid run instead: exit code 0, and no NaN, Inf or null in any file it wrote.
//
// Below the corpus: runs that one command line cannot express (20 runs ended by
// SIGTERM, two runs racing for one new output folder, a commit with an immutable
// target).
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <algorithm>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

extern char** environ;

#include "slds/base/file_util.h"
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
    while (arguments >> argument) {
      for (size_t at = argument.find("\\n"); at != std::string::npos;
           at = argument.find("\\n", at + 1)) {
        argument.replace(at, 2, "\n");
      }
      c.arguments.push_back(argument);
    }
    cases.push_back(c);
  }
  return cases;
}

// Every regular file under root (relative path -> contents), the folders as "DIR/".
std::map<std::string, std::string> Snapshot(const std::string& root) {
  std::map<std::string, std::string> files;
  for (const fs::directory_entry& entry : fs::recursive_directory_iterator(root)) {
    const std::string relative = fs::relative(entry.path(), root).string();
    if (entry.is_symlink() || (!entry.is_directory() && !entry.is_regular_file())) {
      files[relative] = "<special>";  // FIFOs and links to devices are never read
    } else if (entry.is_directory()) {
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
  for (const char* name : {"fifo.amc", "fifo.asf", "fifo.json", "fifo.csv", "fifo.dat",
                           "fifo.flags"}) {
    EXPECT_EQ(::mkfifo((dir + "/" + name).c_str(), 0644), 0) << name;
  }
  fs::create_symlink("/dev/zero", dir + "/zero.amc");
  fs::create_symlink("/dev/urandom", dir + "/urandom.json");
  bool deep = false;
  for (const std::string& argument : c.arguments) {
    deep = deep || argument.find("deep_") != std::string::npos;
  }
  if (deep) {
    constexpr int kDepth = 200000;
    EXPECT_TRUE(WriteFileAtomically(dir + "/deep_array.json",
                                    std::string(kDepth, '[') + std::string(kDepth, ']'))
                    .ok());
    std::string object;
    for (int k = 0; k < kDepth; ++k) object += "{\"a\":";
    object += "1" + std::string(kDepth, '}');
    EXPECT_TRUE(WriteFileAtomically(dir + "/deep_object.json", object).ok());
  }
  return dir;
}

class AdversarialTest : public ::testing::TestWithParam<Case> {};

TEST_P(AdversarialTest, RefusedCleanlyAndNothingChanged) {
  const Case& c = GetParam();
  const std::string dir = PrepareSandbox(c);
  const std::map<std::string, std::string> before = Snapshot(dir);
  std::string environment;
  std::string command_arguments;
  for (const std::string& argument : c.arguments) {
    if (argument.rfind("@env:", 0) == 0) {
      environment += " " + Quote(argument.substr(5));
    } else {
      command_arguments += " " + Quote(argument);
    }
  }
  std::string command = "cd " + Quote(dir) + " && " +
                        (environment.empty() ? "" : "env" + environment + " ") + "timeout 20 " +
                        Quote(testing::ProgramPath(c.program)) + command_arguments;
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

// Starts PROGRAM ARGS in dir (stdout and stderr to files beside it); returns the pid.
pid_t Spawn(const std::string& dir, const std::string& program,
            const std::vector<std::string>& arguments, const std::string& log) {
  std::string command = "cd " + Quote(dir) + " && exec " + Quote(testing::ProgramPath(program));
  for (const std::string& argument : arguments) command += " " + Quote(argument);
  command += " > " + Quote(log + ".stdout") + " 2> " + Quote(log + ".stderr");
  const char* argv[] = {"/bin/sh", "-c", command.c_str(), nullptr};
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ), 0);
  return pid;
}

// Waits up to seconds for pid; kills it (SIGKILL) and fails if it does not end (a
// deadlock). Returns the wait status.
int WaitOrKill(pid_t pid, double seconds, const std::string& what) {
  const auto start = std::chrono::steady_clock::now();
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >
        seconds) {
      ADD_FAILURE() << what << ": still running after " << seconds << " s (deadlock?)";
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return status;
    }
    usleep(10000);
  }
  return status;
}

// Names of staging folders and temporary files anywhere under root.
std::vector<std::string> Leftovers(const std::string& root) {
  std::vector<std::string> found;
  for (const fs::directory_entry& entry : fs::recursive_directory_iterator(root)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(".slds-", 0) == 0 || name.find(".tmp.") != std::string::npos) {
      found.push_back(fs::relative(entry.path(), root).string());
    }
  }
  return found;
}

// docs/robustness.md: a run ended by SIGTERM at any moment leaves every pre-existing
// output as it was, no staging folder and no temporary file, and ends promptly (the
// handler only records; the cleanup runs in a thread of its own).
TEST(AdversarialSignalTest, TwentyTerminatedRunsLeaveNothing) {
  Case c{"sigterm", "slds_synthesize", "", {}};
  const std::string dir = PrepareSandbox(c);
  const std::vector<std::string> arguments = {
      "--model=model_valid.json", "--frames=6000",     "--amc_out=old.amc",
      "--bvh_out=old.bvh",        "--summary_json=old.json", "--raw_amc_out=new/raw.amc"};
  fs::create_directories(dir + "/new");
  const std::map<std::string, std::string> before = Snapshot(dir);
  int terminated = 0;
  for (int run = 0; run < 20; ++run) {
    const pid_t pid = Spawn(dir, c.program, arguments, dir + "/../sigterm");
    usleep(20000 + 15000 * run);  // 20 ms to 305 ms: from startup into the writing
    kill(pid, SIGTERM);
    const int status = WaitOrKill(pid, 15.0, "run " + std::to_string(run));
    std::error_code error;
    const std::vector<std::string> left = Leftovers(dir);
    EXPECT_TRUE(left.empty()) << "run " << run << " left " << left.front();
    if (WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) {
      ++terminated;
      const std::map<std::string, std::string> after = Snapshot(dir);
      EXPECT_TRUE(after == before) << "run " << run << " changed the folder";
    } else {
      // Finished before the signal: then it committed every output.
      EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "run " << run;
      EXPECT_TRUE(fs::exists(dir + "/new/raw.amc"));
      fs::remove(dir + "/new/raw.amc");
      for (const char* name : {"old.amc", "old.bvh", "old.json"}) {
        EXPECT_TRUE(WriteFileAtomically(dir + "/" + name, "old contents\n").ok());
      }
    }
  }
  EXPECT_GE(terminated, 10) << "too few runs were still running at the signal";
}

// Two runs creating the same new output folder: one wins whole, the other fails at its
// commit (exit 2) and leaves nothing; never a mix of both runs' files.
TEST(AdversarialConcurrencyTest, TwoRunsOnOneNewFolderLeaveOneCompleteOutput) {
  Case c{"concurrent", "slds_evaluate", "", {}};
  const std::string dir = PrepareSandbox(c);
  const std::vector<std::string> first = {"--model=model_valid.json", "--inputs=35_81.amc",
                                          "--asf=35.asf", "--horizons=1,10",
                                          "--predictions_out=p"};
  const std::vector<std::string> second = {"--model=model_valid.json", "--inputs=35_01.amc",
                                           "--asf=35.asf", "--horizons=1,20",
                                           "--predictions_out=p"};
  // What each run writes alone.
  std::set<std::string> alone[2];
  for (int k = 0; k < 2; ++k) {
    const pid_t pid = Spawn(dir, c.program, k == 0 ? first : second, dir + "/../alone");
    const int status = WaitOrKill(pid, 60.0, "alone");
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
    for (const fs::directory_entry& entry : fs::directory_iterator(dir + "/p")) {
      alone[k].insert(entry.path().filename().string());
    }
    fs::remove_all(dir + "/p");
  }
  ASSERT_NE(alone[0], alone[1]);
  for (int trial = 0; trial < 4; ++trial) {
    const pid_t a = Spawn(dir, c.program, first, dir + "/../race_a");
    const pid_t b = Spawn(dir, c.program, second, dir + "/../race_b");
    const int status_a = WaitOrKill(a, 60.0, "race a");
    const int status_b = WaitOrKill(b, 60.0, "race b");
    const int code_a = WIFEXITED(status_a) ? WEXITSTATUS(status_a) : -1;
    const int code_b = WIFEXITED(status_b) ? WEXITSTATUS(status_b) : -1;
    std::set<std::string> files;
    for (const fs::directory_entry& entry : fs::directory_iterator(dir + "/p")) {
      files.insert(entry.path().filename().string());
    }
    // Both runs open (and find p new) long before either commits: one wins whole,
    // the other fails at its commit and moves nothing.
    EXPECT_TRUE((code_a == 0 && code_b == 2) || (code_a == 2 && code_b == 0))
        << "trial " << trial << ": exit codes " << code_a << " and " << code_b;
    EXPECT_EQ(files, code_a == 0 ? alone[0] : alone[1]) << "trial " << trial;
    EXPECT_TRUE(Leftovers(dir).empty()) << "trial " << trial;
    fs::remove_all(dir + "/p");
  }
}

// A commit whose last target cannot be replaced (chattr +i) replaces none: the check
// comes before the first rename.
TEST(AdversarialCommitTest, ImmutableTargetMovesNothing) {
  Case c{"immutable", "walker_simulate", "", {}};
  const std::string dir = PrepareSandbox(c);
  fs::create_directories(dir + "/a");
  fs::create_directories(dir + "/b");
  ASSERT_TRUE(WriteFileAtomically(dir + "/a/w.csv", "old contents\n").ok());
  ASSERT_TRUE(WriteFileAtomically(dir + "/b/w.json", "old contents\n").ok());
  if (std::system(("chattr +i " + Quote(dir + "/b/w.json") + " 2> /dev/null").c_str()) != 0) {
    GTEST_SKIP() << "chattr +i is not permitted here (needs CAP_LINUX_IMMUTABLE)";
  }
  const pid_t pid = Spawn(dir, c.program, {"--steps=4", "--csv_out=a/w.csv",
                                           "--summary_json=b/w.json"},
                          dir + "/../immutable");
  const int status = WaitOrKill(pid, 30.0, "immutable");
  std::system(("chattr -i " + Quote(dir + "/b/w.json")).c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2);
  std::string csv, err;
  ASSERT_TRUE(ReadFileToString(dir + "/a/w.csv", &csv).ok());
  EXPECT_EQ(csv, "old contents\n");
  ASSERT_TRUE(ReadFileToString(dir + "/../immutable.stderr", &err).ok());
  EXPECT_NE(err.find("b/w.json"), std::string::npos) << err;
  EXPECT_TRUE(Leftovers(dir).empty());
}

}  // namespace
}  // namespace slds
