#include "slds/base/file_util.h"

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "slds/base/gnuplot.h"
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

// A fresh folder under build/test_tmp with the given files (name -> contents).
std::string Folder(const std::string& name, const std::map<std::string, std::string>& files) {
  const std::string dir = testing::TempPath(name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  for (const auto& [file, contents] : files) {
    std::filesystem::create_directories(std::filesystem::path(dir + "/" + file).parent_path());
    EXPECT_TRUE(WriteFileAtomically(dir + "/" + file, contents).ok());
  }
  return dir;
}

std::map<std::string, std::string> Contents(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    std::string contents;
    if (entry.is_regular_file()) EXPECT_TRUE(ReadFileToString(entry.path(), &contents).ok());
    files[std::filesystem::relative(entry.path(), dir).string()] = contents;
  }
  return files;
}

TEST(OutputTransactionTest, CommitMovesEveryOutputIntoPlace) {
  const std::string dir = Folder("transaction_commit", {{"a.txt", "old a"}});
  std::string a, b, d;
  {
    OutputTransaction outputs;
    ASSERT_TRUE(outputs.AddFile(dir + "/a.txt", &a).ok());
    ASSERT_TRUE(outputs.AddFile(dir + "/b.txt", &b).ok());
    ASSERT_TRUE(outputs.AddFolder(dir + "/new/deeper", &d).ok());
    EXPECT_NE(a, dir + "/a.txt");
    ASSERT_TRUE(WriteFileAtomically(a, "new a").ok());
    ASSERT_TRUE(WriteFileAtomically(b, "new b").ok());
    ASSERT_TRUE(WriteFileAtomically(d + "/c.csv", "c").ok());
    // Nothing is visible before the commit.
    std::string text;
    ASSERT_TRUE(ReadFileToString(dir + "/a.txt", &text).ok());
    EXPECT_EQ(text, "old a");
    EXPECT_FALSE(std::filesystem::exists(dir + "/b.txt"));
    EXPECT_EQ(outputs.FinalPath("see " + d + "/c.csv"), "see " + dir + "/new/deeper/c.csv");
    ASSERT_TRUE(outputs.Commit().ok());
  }
  const std::map<std::string, std::string> expected = {{"a.txt", "new a"},
                                                       {"b.txt", "new b"},
                                                       {"new", ""},
                                                       {"new/deeper", ""},
                                                       {"new/deeper/c.csv", "c"}};
  EXPECT_EQ(Contents(dir), expected);
}

TEST(OutputTransactionTest, WithoutCommitNothingChanges) {
  const std::string dir = Folder("transaction_abort", {{"a.txt", "old a"}, {"d/keep", "k"}});
  const auto before = Contents(dir);
  {
    OutputTransaction outputs;
    std::string a, d, n;
    ASSERT_TRUE(outputs.AddFile(dir + "/a.txt", &a).ok());
    ASSERT_TRUE(outputs.AddFolder(dir + "/d", &d).ok());
    ASSERT_TRUE(outputs.AddFolder(dir + "/n", &n).ok());
    ASSERT_TRUE(WriteFileAtomically(a, "new a").ok());
    ASSERT_TRUE(WriteFileAtomically(d + "/keep", "changed").ok());
    ASSERT_TRUE(WriteFileAtomically(n + "/x", "x").ok());
  }  // destroyed without Commit()
  EXPECT_EQ(Contents(dir), before);
}

TEST(OutputTransactionTest, RefusesInputsOtherOutputsAndMissingFolders) {
  const std::string dir = Folder("transaction_refuse", {{"in.amc", "data"}, {"sub/x", ""}});
  std::filesystem::create_hard_link(dir + "/in.amc", dir + "/link.amc");
  OutputTransaction outputs;
  outputs.AddInput(dir + "/in.amc");
  std::string staged;
  Status status = outputs.AddFile(dir + "/in.amc", &staged);
  EXPECT_NE(status.message().find("in.amc: is an input"), std::string::npos) << status;
  status = outputs.AddFile(dir + "/./sub/../link.amc", &staged);
  EXPECT_NE(status.message().find("is an input"), std::string::npos) << status;
  ASSERT_TRUE(outputs.AddFile(dir + "/out.json", &staged).ok());
  status = outputs.AddFile(dir + "/sub/../out.json", &staged);
  EXPECT_NE(status.message().find("is already another output"), std::string::npos) << status;
  status = outputs.AddFile(dir + "/missing/out.json", &staged);
  EXPECT_NE(status.message().find("does not exist"), std::string::npos) << status;
  status = outputs.AddFile(dir + "/sub", &staged);
  EXPECT_NE(status.message().find("is a folder"), std::string::npos) << status;
  status = outputs.AddFolder(dir + "/in.amc", &staged);
  EXPECT_NE(status.message().find("is not a folder"), std::string::npos) << status;
  status = outputs.AddFile("/dev/null", &staged);
  EXPECT_NE(status.message().find("not a regular file"), std::string::npos) << status;
}

TEST(OutputTransactionTest, CommitThatWouldReplaceAnInputMovesNothing) {
  const std::string dir = Folder("transaction_late_input", {{"d/in.csv", "input"}});
  const auto before = Contents(dir);
  OutputTransaction outputs;
  outputs.AddInput(dir + "/d/in.csv");
  std::string d, a;
  ASSERT_TRUE(outputs.AddFile(dir + "/a.txt", &a).ok());
  ASSERT_TRUE(outputs.AddFolder(dir + "/d", &d).ok());
  ASSERT_TRUE(WriteFileAtomically(a, "a").ok());
  ASSERT_TRUE(WriteFileAtomically(d + "/in.csv", "overwritten").ok());
  const Status status = outputs.Commit();
  EXPECT_NE(status.message().find("in.csv: is an input"), std::string::npos) << status;
  EXPECT_EQ(Contents(dir), before);
}

TEST(FileUtilTest, PrintableExcerptEscapesAndTruncates) {
  EXPECT_EQ(PrintableExcerpt(std::string("a\0b\xff", 4)), "a\\x00b\\xff");
  EXPECT_EQ(PrintableExcerpt(std::string(50, 'x'), 10), "xxxxxxxxxx...");
}

TEST(FileUtilTest, FolderGivenAsFileSaysSo) {
  std::string contents;
  const Status status = ReadFileToString(testing::TempPath(""), &contents);
  EXPECT_NE(status.message().find("is a folder, expected a file"), std::string::npos) << status;
}

// Only regular files are read, without blocking on a FIFO or reading a device.
TEST(FileUtilTest, SpecialFilesAreRefusedWithoutReading) {
  const std::string fifo = testing::TempPath("special.fifo");
  std::filesystem::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  std::string contents;
  Status status = ReadFileToString(fifo, &contents);
  EXPECT_EQ(status.message(), fifo + ": is a pipe, expected a regular file");
  status = ReadFileToString("/dev/zero", &contents);
  EXPECT_EQ(status.message(), "/dev/zero: is a character device, expected a regular file");
  const std::string big = testing::TempPath("big.txt");
  ASSERT_TRUE(WriteFileAtomically(big, std::string(2000, 'x')).ok());
  status = ReadFileToString(big, 1000, &contents);
  EXPECT_NE(status.message().find("2000 bytes, above the 1000-byte limit"), std::string::npos);
  ASSERT_TRUE(ReadFileToString(big, 2000, &contents).ok());
  EXPECT_EQ(contents.size(), 2000u);
}

TEST(FileUtilTest, NormalizeTextDropsByteOrderMarkAndCarriageReturns) {
  std::string text = "\xEF\xBB\xBF" "a\r\nb\rc\n";
  NormalizeText(&text);
  EXPECT_EQ(text, "a\nb\nc\n");
}

// An output folder equal to or inside an input folder is refused.
TEST(OutputTransactionTest, RefusesOutputFolderInsideAnInputFolder) {
  const std::string data = testing::TempPath("input_folder");
  std::filesystem::create_directories(data + "/sub");
  OutputTransaction transaction;
  transaction.AddInputFolder(data);
  std::string staged;
  EXPECT_NE(transaction.AddFolder(data, &staged).message().find("is an input folder"),
            std::string::npos);
  EXPECT_NE(transaction.AddFolder(data + "/sub/reports", &staged)
                .message()
                .find("is inside the input folder"),
            std::string::npos);
}

// The second of two transactions creating the same new folder fails at its commit and
// moves nothing; the first's files stay whole.
TEST(OutputTransactionTest, SecondCreatorOfANewFolderFails) {
  const std::string root = testing::TempPath("race");
  std::filesystem::remove_all(root);
  std::filesystem::create_directories(root);
  OutputTransaction first, second;
  std::string a, b;
  ASSERT_TRUE(first.AddFolder(root + "/new", &a).ok());
  ASSERT_TRUE(WriteFileAtomically(a + "/one.csv", "1").ok());
  // Both staged in the same ancestor by this one process: give the second its own.
  std::filesystem::rename(root + "/.slds-staging." + std::to_string(::getpid()),
                          root + "/held");
  ASSERT_TRUE(second.AddFolder(root + "/new", &b).ok());
  ASSERT_TRUE(WriteFileAtomically(b + "/two.csv", "2").ok());
  ASSERT_TRUE(second.Commit().ok());
  std::filesystem::rename(root + "/held", root + "/.slds-staging." + std::to_string(::getpid()));
  const Status status = first.Commit();
  EXPECT_NE(status.message().find("was created by another run meanwhile"), std::string::npos)
      << status.message();
  EXPECT_TRUE(std::filesystem::exists(root + "/new/two.csv"));
  EXPECT_FALSE(std::filesystem::exists(root + "/new/one.csv"));
}

// A staging folder whose process is gone (SIGKILL) is swept by the next run there.
TEST(OutputTransactionTest, StaleStagingIsSwept) {
  const std::string root = testing::TempPath("sweep");
  std::filesystem::remove_all(root);
  std::filesystem::create_directories(root + "/.slds-staging.999999999/x");
  OutputTransaction transaction;
  std::string staged;
  ASSERT_TRUE(transaction.AddFile(root + "/out.csv", &staged).ok());
  EXPECT_FALSE(std::filesystem::exists(root + "/.slds-staging.999999999"));
}

TEST(GnuplotTest, QuotesSingleQuotes) { EXPECT_EQ(GnuplotQuote("it's"), "'it''s'"); }

}  // namespace
}  // namespace slds
