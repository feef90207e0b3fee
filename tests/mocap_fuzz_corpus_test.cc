// The fuzz seed corpus (mocap/fuzz/corpus) and every input a fuzzer once broke the
// readers with, run through the same contracts the fuzzers check
// (mocap/fuzz/reader_contracts.h), so that a fixed finding stays fixed without clang.
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "slds/base/file_util.h"
#include "slds/mocap/fuzz/reader_contracts.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

std::vector<std::string> CorpusFiles(const std::string& kind) {
  std::vector<std::string> files;
  const std::string dir = std::string(SLDS_SOURCE_DIR) + "/mocap/fuzz/corpus/" + kind;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.is_regular_file()) files.push_back(entry.path().string());
  }
  return files;
}

Skeleton FuzzSkeleton() {
  Skeleton skeleton;
  EXPECT_TRUE(ReadAsf(testing::RepoCmuDir() + "/35.asf", &skeleton).ok());
  return skeleton;
}

TEST(MocapFuzzCorpusTest, AsfCorpusMeetsTheReaderContract) {
  const std::vector<std::string> files = CorpusFiles("asf");
  ASSERT_GE(files.size(), 3u);
  for (const std::string& file : files) {
    std::string contents;
    ASSERT_TRUE(ReadFileToString(file, &contents).ok());
    EXPECT_EQ(fuzz::CheckAsfContract(contents, "fuzz.asf"), "") << file;
  }
}

TEST(MocapFuzzCorpusTest, AmcCorpusMeetsTheReaderContract) {
  const std::vector<std::string> files = CorpusFiles("amc");
  ASSERT_GE(files.size(), 3u);
  const Skeleton skeleton = FuzzSkeleton();
  for (const std::string& file : files) {
    std::string contents;
    ASSERT_TRUE(ReadFileToString(file, &contents).ok());
    EXPECT_EQ(fuzz::CheckAmcContract(contents, "fuzz.amc", skeleton), "") << file;
  }
}

TEST(MocapFuzzCorpusTest, ContractCheckRejectsMessagesWithoutFileAndLine) {
  EXPECT_EQ(fuzz::CheckNamesFileAndLine("a.asf line 3: bad", "a.asf"), "");
  EXPECT_NE(fuzz::CheckNamesFileAndLine("a.asf: bad", "a.asf"), "");
  EXPECT_NE(fuzz::CheckNamesFileAndLine("a.asf line 0: bad", "a.asf"), "");
  EXPECT_NE(fuzz::CheckNamesFileAndLine("a.asf line : bad", "a.asf"), "");
  EXPECT_NE(fuzz::CheckNamesFileAndLine("b.asf line 3: bad", "a.asf"), "");
}

}  // namespace
}  // namespace slds
