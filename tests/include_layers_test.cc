// The library's layering (docs/design.md, "Layout"): arrows point down only,
//
//   gait -> estimation, detection, mocap -> models -> base
//
// base (status, files, random numbers, numerics, plotting through gnuplot, name tables,
// option checks) includes nothing of the library; every folder may include it.
// detection and estimation are siblings (neither includes the other), and a folder's
// internal headers (<folder>/internal/*.h, not installed) are included only by that
// folder's own files. This test reads every library source and fails on an include that
// points up a layer, sideways between siblings, into another folder's internals, or out
// of the library (experiments/, tests/, benchmarks/).
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;

const std::map<std::string, std::set<std::string>>& AllowedIncludes() {
  static const std::map<std::string, std::set<std::string>> allowed = {
      {"base", {"base"}},
      {"models", {"base", "models"}},
      {"mocap", {"base", "models", "mocap"}},
      {"detection", {"base", "models", "detection"}},
      {"estimation", {"base", "models", "estimation"}},
      {"gait", {"base", "models", "mocap", "detection", "estimation", "gait"}},
  };
  return allowed;
}

struct IncludeViolation {
  std::string file;
  int line = 0;
  std::string include;
};

// The project includes of one file ("slds/<folder>/..." or a relative project path).
std::vector<IncludeViolation> CheckFile(const fs::path& path, const std::string& folder) {
  std::vector<IncludeViolation> violations;
  std::ifstream in(path);
  const std::regex include_line(R"(^\s*#\s*include\s+"([^"]+)\")");
  const std::set<std::string>& allowed = AllowedIncludes().at(folder);
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    std::smatch match;
    if (!std::regex_search(line, match, include_line)) continue;
    const std::string target = match[1];
    bool ok = true;
    if (target.rfind("slds/", 0) == 0) {
      const std::string rest = target.substr(5);
      const std::string target_folder = rest.substr(0, rest.find('/'));
      ok = allowed.count(target_folder) > 0;
      // Internal headers stay inside their folder.
      if (rest.find("/internal/") != std::string::npos && target_folder != folder) ok = false;
    } else {
      // Only slds/-prefixed project headers (generated ones included); nothing from
      // experiments/, tests/ or benchmarks/ by a relative path.
      ok = target.rfind("experiments/", 0) != 0 && target.rfind("tests/", 0) != 0 &&
           target.rfind("benchmarks/", 0) != 0;
    }
    if (!ok) violations.push_back({path.string(), number, target});
  }
  return violations;
}

std::vector<IncludeViolation> CheckTree(const fs::path& root) {
  std::vector<IncludeViolation> all;
  for (const auto& [folder, allowed] : AllowedIncludes()) {
    const fs::path dir = root / folder;
    if (!fs::is_directory(dir)) continue;
    for (const fs::directory_entry& entry : fs::recursive_directory_iterator(dir)) {
      const std::string ext = entry.path().extension().string();
      if (!entry.is_regular_file() || (ext != ".h" && ext != ".cc")) continue;
      // Fuzzer programs (<folder>/fuzz/) are built by fuzz/ above the library.
      if (entry.path().string().find("/fuzz/") != std::string::npos) continue;
      for (IncludeViolation& v : CheckFile(entry.path(), folder)) all.push_back(std::move(v));
    }
  }
  return all;
}

std::string Describe(const std::vector<IncludeViolation>& violations) {
  std::string text;
  for (const IncludeViolation& v : violations) {
    text += v.file + ":" + std::to_string(v.line) + " includes \"" + v.include + "\"\n";
  }
  return text;
}

TEST(IncludeLayers, NoLibraryFileIncludesUpOrSideways) {
  const std::vector<IncludeViolation> violations = CheckTree(SLDS_SOURCE_DIR);
  EXPECT_TRUE(violations.empty()) << Describe(violations);
}

// The check itself: a tree with one file per kind of violation finds each, and a clean
// file passes.
TEST(IncludeLayers, CheckFindsEveryKindOfViolation) {
  const fs::path root = fs::temp_directory_path() / "slds_include_layers_test";
  fs::remove_all(root);
  for (const char* folder : {"models", "detection", "gait"}) fs::create_directories(root / folder);
  std::ofstream(root / "models" / "up.h") << "#include \"slds/gait/gait_model.h\"\n";
  std::ofstream(root / "detection" / "sideways.cc") << "#include \"slds/estimation/pca.h\"\n";
  std::ofstream(root / "gait" / "internals.cc") << "#include \"slds/mocap/internal/text_lines.h\"\n";
  std::ofstream(root / "gait" / "program.cc") << "#include \"experiments/common/program.h\"\n";
  std::ofstream(root / "gait" / "clean.cc")
      << "#include \"slds/base/status.h\"\n#include \"slds/gait/internal/x.h\"\n#include <vector>\n";
  const std::vector<IncludeViolation> violations = CheckTree(root);
  std::set<std::string> files;
  for (const IncludeViolation& v : violations) files.insert(fs::path(v.file).filename().string());
  EXPECT_EQ(violations.size(), 4u) << Describe(violations);
  EXPECT_EQ(files, (std::set<std::string>{"up.h", "sideways.cc", "internals.cc", "program.cc"}));
  fs::remove_all(root);
}

// The build tree's include prefix reaches the library folders only.
TEST(IncludeLayers, BuildIncludePrefixHoldsOnlyLibraryFolders) {
  const fs::path prefix = fs::path(SLDS_BINARY_DIR) / "include" / "slds";
  ASSERT_TRUE(fs::is_directory(prefix)) << prefix;
  EXPECT_FALSE(fs::is_symlink(prefix)) << prefix << " links the whole source tree";
  std::set<std::string> names;
  for (const fs::directory_entry& entry : fs::directory_iterator(prefix)) {
    names.insert(entry.path().filename().string());
  }
  EXPECT_EQ(names, (std::set<std::string>{"base", "models", "mocap", "detection", "estimation",
                                           "gait"}));
  EXPECT_FALSE(fs::exists(prefix / "experiments" / "common" / "program.h"));
}

}  // namespace
