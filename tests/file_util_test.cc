#include "slds/models/file_util.h"

#include <filesystem>

#include <gtest/gtest.h>

#include "slds/models/gnuplot.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

TEST(FileUtilTest, AtomicWriteLeavesNoTemporaryAndReplaces) {
  const std::string path = testing::TempPath("atomic.txt");
  ASSERT_TRUE(WriteFileAtomically(path, "first").ok());
  ASSERT_TRUE(WriteFileAtomically(path, "second").ok());
  std::string contents;
  ASSERT_TRUE(ReadFileToString(path, &contents).ok());
  EXPECT_EQ(contents, "second");
  for (const auto& entry :
       std::filesystem::directory_iterator(std::filesystem::path(path).parent_path())) {
    EXPECT_EQ(entry.path().string().find("atomic.txt.tmp"), std::string::npos);
  }
}

TEST(FileUtilTest, WriteIntoMissingDirectoryFailsCleanly) {
  const Status status = WriteFileAtomically("/nonexistent_dir/x.txt", "x");
  EXPECT_NE(status.message().find("/nonexistent_dir/x.txt: cannot open for writing"),
            std::string::npos);
}

TEST(FileUtilTest, StemAndDirectories) {
  EXPECT_EQ(FileStem("data/cmu/35_01.amc"), "35_01");
  const std::string dir = testing::TempPath("a/b/c");
  ASSERT_TRUE(MakeDirectories(dir).ok());
  EXPECT_TRUE(std::filesystem::is_directory(dir));
}

TEST(GnuplotTest, RendersAPngAndKeepsTheScript) {
  const std::string png = testing::TempPath("line.png");
  std::filesystem::remove(png);
  Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(10, 0, 1);
  const std::string script =
      GnuplotDataBlock("d", {x, x.array().square().matrix()}) + "plot $d with lines title 'x^2'\n";
  const Status status = RenderGnuplotPng(script, png);
  ASSERT_TRUE(status.ok()) << status.message();
  std::string bytes;
  ASSERT_TRUE(ReadFileToString(png, &bytes).ok());
  ASSERT_GT(bytes.size(), 8u);
  EXPECT_EQ(bytes.substr(1, 3), "PNG");
  EXPECT_TRUE(std::filesystem::exists(png + ".gp"));
}

TEST(GnuplotTest, ScriptErrorIsReportedAndNoPngLeft) {
  const std::string png = testing::TempPath("broken.png");
  std::filesystem::remove(png);
  const Status status = RenderGnuplotPng("plot $missing with lines\n", png);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("gnuplot failed"), std::string::npos) << status.message();
  EXPECT_FALSE(std::filesystem::exists(png));
}

TEST(GnuplotTest, QuotesSingleQuotes) { EXPECT_EQ(GnuplotQuote("it's"), "'it''s'"); }

}  // namespace
}  // namespace slds
