// The house rules on size (docs/design.md, "Code style"): outside tests/, no source file
// over 1000 lines and no function over 150. A function is counted from the first line of
// its signature (a line at column 0 that starts a declaration and does not end in ';')
// to the closing brace at column 0 that ends its body; namespaces, classes, structs and
// enums are containers, not functions. The counting is checked on a small file first.
// There are no exceptions (the ratchet of known long functions emptied by issue 23).
#include <cctype>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;

constexpr int kMaxFileLines = 1000;
constexpr int kMaxFunctionLines = 150;

struct LongFunction {
  int lines = 0;
  int first_line = 0;  // 1-based
  std::string signature;
};

bool EndsWith(const std::string& line, char c) {
  const size_t last = line.find_last_not_of(" \t\r");
  return last != std::string::npos && line[last] == c;
}

std::vector<LongFunction> LongFunctions(const std::vector<std::string>& lines, int limit) {
  static const std::regex container(
      R"(^(namespace|struct|class|enum|union|extern|using|typedef|template\s*<[^>]*>\s*(struct|class))\b)");
  std::vector<LongFunction> found;
  enum { kOutside, kSignature, kBody } state = kOutside;
  int start = 0;
  for (int i = 0; i < static_cast<int>(lines.size()); ++i) {
    const std::string& line = lines[i];
    if (state == kOutside) {
      const bool starts = !line.empty() && (std::isalpha(static_cast<unsigned char>(line[0])) || line[0] == '_');
      if (!starts || std::regex_search(line, container) || EndsWith(line, ';')) continue;
      start = i;
      state = EndsWith(line, '{') ? kBody : EndsWith(line, '}') ? kOutside : kSignature;
    } else if (state == kSignature) {
      if (!line.empty() && line[0] == '}') {
        state = kOutside;
      } else if (EndsWith(line, '{')) {
        state = kBody;
      } else if (EndsWith(line, ';') && !line.empty() && line[0] != ' ') {
        state = kOutside;
      }
    } else if (!line.empty() && line[0] == '}') {
      const int length = i - start + 1;
      if (length > limit) found.push_back({length, start + 1, lines[start]});
      state = kOutside;
    }
  }
  return found;
}

std::vector<std::string> ReadLines(const fs::path& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) lines.push_back(line);
  return lines;
}

TEST(SourceSize, CountsFunctionsAndSkipsContainers) {
  std::vector<std::string> lines = {"namespace slds {", "struct Options {", "  int a = 0;", "};",
                                    "int Short(int x) {", "  return x;", "}",
                                    "Status Long(const std::vector<int>& a,", "            int b) {"};
  for (int k = 0; k < 150; ++k) lines.push_back("  ++b;");
  lines.push_back("}");
  lines.push_back("}  // namespace slds");
  const std::vector<LongFunction> found = LongFunctions(lines, kMaxFunctionLines);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].first_line, 8);
  EXPECT_EQ(found[0].lines, 153);  // signature (2) + body (150) + closing brace
  EXPECT_TRUE(LongFunctions(lines, 153).empty());
}

TEST(SourceSize, NoLongFilesOrFunctionsOutsideTests) {
  std::ostringstream report;
  int problems = 0;
  const fs::path root = SLDS_SOURCE_DIR;
  for (const char* folder : {"base", "models", "mocap", "detection", "estimation", "gait",
                             "experiments", "benchmarks", "python", "fuzz"}) {
    if (!fs::is_directory(root / folder)) continue;
    for (const fs::directory_entry& entry : fs::recursive_directory_iterator(root / folder)) {
      const std::string ext = entry.path().extension().string();
      if (!entry.is_regular_file() || (ext != ".cc" && ext != ".h")) continue;
      const std::vector<std::string> lines = ReadLines(entry.path());
      if (static_cast<int>(lines.size()) > kMaxFileLines) {
        report << entry.path().string() << ": " << lines.size() << " lines (at most " << kMaxFileLines << ")\n";
        ++problems;
      }
      for (const LongFunction& f : LongFunctions(lines, kMaxFunctionLines)) {
        report << entry.path().string() << ":" << f.first_line << ": function of " << f.lines
               << " lines (at most " << kMaxFunctionLines << "): " << f.signature << "\n";
        ++problems;
      }
    }
  }
  EXPECT_EQ(problems, 0) << report.str();
}

}  // namespace
