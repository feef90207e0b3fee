// Every usage example in the public headers is compiled: the build extracts the examples
// that tests/header_examples/examples.txt lists, unchanged, from the headers
// (tests/header_examples/extract_examples.cc) and compiles them into this test; an
// example that stops compiling, or whose first line leaves its header, fails the build.
// The test below fails when a header has an example that is neither compiled nor listed
// in kNotYetCompiled (a ratchet of examples still to be listed: it may only shrink).
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "header_examples.inc"

namespace {

namespace fs = std::filesystem;

// Headers whose examples are not compiled yet: status.h's example returns an exit code from
// main, which a Status-returning example body cannot.
const char* const kNotYetCompiled[] = {
    "base/status.h",
};

// The header's opening comment (the lines before its first non-comment line) has an
// example: a code line ("//   " and three spaces) that calls into the library.
bool HasExample(const fs::path& path) {
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("//", 0) != 0) return false;
    if (line.rfind("//   ", 0) == 0 &&
        (line.find("slds::") != std::string::npos || line.find("SLDS_RETURN_IF_ERROR") != std::string::npos)) {
      return true;
    }
  }
  return false;
}

TEST(HeaderExamples, EveryExampleIsCompiledOrListed) {
  const fs::path root = SLDS_SOURCE_DIR;
  const std::set<std::string> compiled(std::begin(header_examples::kCompiledHeaders),
                                       std::end(header_examples::kCompiledHeaders));
  const std::set<std::string> listed(std::begin(kNotYetCompiled), std::end(kNotYetCompiled));
  std::ostringstream report;
  int headers_with_examples = 0;
  for (const char* folder : {"base", "models", "mocap", "detection", "estimation", "gait"}) {
    for (const fs::directory_entry& entry : fs::directory_iterator(root / folder)) {
      if (!entry.is_regular_file() || entry.path().extension() != ".h") continue;
      const std::string header = std::string(folder) + "/" + entry.path().filename().string();
      const bool example = HasExample(entry.path());
      headers_with_examples += example ? 1 : 0;
      if (example && !compiled.count(header) && !listed.count(header)) {
        report << header << ": its example is not compiled (list it in tests/header_examples/examples.txt)\n";
      }
      if (listed.count(header) && compiled.count(header)) {
        report << header << ": compiled now; remove it from kNotYetCompiled\n";
      }
      if (listed.count(header) && !example) report << header << ": has no example; remove it from kNotYetCompiled\n";
    }
  }
  EXPECT_TRUE(report.str().empty()) << report.str();
  // The compiled examples cover every header with an example but the listed ones.
  EXPECT_EQ(static_cast<int>(compiled.size() + listed.size()), headers_with_examples);
}

}  // namespace
