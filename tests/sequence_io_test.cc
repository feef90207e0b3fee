#include "slds/models/sequence_io.h"

#include <gtest/gtest.h>

#include "slds/base/file_util.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = testing::TempPath(name);
  EXPECT_TRUE(WriteFileAtomically(path, text).ok());
  return path;
}

TEST(SequenceIoTest, CsvRoundTripIsExact) {
  Sequence sequence;
  sequence.samples = Eigen::MatrixXd::Random(3, 50);
  sequence.samples(0, 0) = 1.0 / 3.0;
  sequence.channel_names = {"left", "right", "x"};
  const std::string path = testing::TempPath("roundtrip.csv");
  ASSERT_TRUE(WriteSequenceCsv(sequence, path).ok());
  Sequence loaded;
  ASSERT_TRUE(ReadSequenceCsv(path, &loaded).ok());
  EXPECT_EQ(loaded.samples, sequence.samples);
  EXPECT_EQ(loaded.channel_names, sequence.channel_names);
}

TEST(SequenceIoTest, CsvAcceptsCrlfAndBlankLines) {
  const std::string path = WriteTemp("crlf.csv", "a,b\r\n1,2\r\n\r\n3,4\r\n");
  Sequence loaded;
  ASSERT_TRUE(ReadSequenceCsv(path, &loaded).ok());
  EXPECT_EQ(loaded.num_frames(), 2);
  EXPECT_EQ(loaded.samples(1, 1), 4);
}

TEST(SequenceIoTest, CsvReadsQuotedHeadersAsTheSameChannels) {
  // R's write.csv: quoted names, a "" row-names column, quoted row names.
  const std::string r = WriteTemp("r.csv",
                                  "\"\",\"lfemur.rx\",\"a \"\"b\"\"\"\n\"1\",1.5,2\n\"2\",3,\"4\"\n");
  Sequence loaded;
  const Status status = ReadSequenceCsv(r, &loaded);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(loaded.channel_names, (std::vector<std::string>{"lfemur.rx", "a \"b\""}));
  ASSERT_EQ(loaded.num_frames(), 2);
  EXPECT_EQ(loaded.samples(0, 0), 1.5);
  EXPECT_EQ(loaded.samples(1, 1), 4.0);
  // write.csv(row.names = FALSE): quoted names only; same as the unquoted file.
  Sequence plain, quoted;
  ASSERT_TRUE(ReadSequenceCsv(WriteTemp("p.csv", "x,y\n1,2\n"), &plain).ok());
  ASSERT_TRUE(ReadSequenceCsv(WriteTemp("q.csv", "\"x\", \"y\"\n1,2\n"), &quoted).ok());
  EXPECT_EQ(quoted.channel_names, plain.channel_names);
  EXPECT_EQ(quoted.samples, plain.samples);
  EXPECT_EQ(ReadSequenceCsv(WriteTemp("u.csv", "\"x,y\n1,2\n"), &quoted).message(),
            testing::TempPath("u.csv") + " line 1: unterminated or misplaced '\"' in the header");
}

TEST(SequenceIoTest, CsvErrorsNameFileAndLine) {
  struct Case {
    std::string text, expected;
  } cases[] = {
      {"", "empty file, expected a header row"},
      {"a,b\n", "no data rows after the header"},
      {"1,2\n3,4\n", "line 1: expected a header row of channel names, found the number '1'"},
      {"a,b\n1,2\n3\n", "line 3: expected 2 values, found 1"},
      {"a,b\n1,2\n3,x\n", "line 3: column 'b': expected a finite number with |value| <= 1e12, found 'x'"},
      {"a,b\n1,nan\n", "line 2: column 'b': expected a finite number with |value| <= 1e12, found 'nan'"},
      {"a,b\n1,inf\n", "found 'inf'"},
      {"a,a\n1,2\n", "'a' twice"},
      {"a,,b\n1,2,3\n", "line 1: empty column name"},
      {"a,b\n1,,\n", "line 2: expected 2 values, found 3"},
  };
  for (size_t i = 0; i < sizeof(cases) / sizeof(cases[0]); ++i) {
    const std::string path = WriteTemp("bad" + std::to_string(i) + ".csv", cases[i].text);
    Sequence loaded;
    const Status status = ReadSequenceCsv(path, &loaded);
    ASSERT_FALSE(status.ok()) << cases[i].expected;
    EXPECT_NE(status.message().find(cases[i].expected), std::string::npos)
        << "message was: " << status.message();
    EXPECT_EQ(status.message().rfind(path, 0), 0u) << status.message();
  }
}

TEST(SequenceIoTest, NumericMatrixReadsWhitespaceCommasAndComments) {
  const std::string path =
      WriteTemp("matrix.dat", "% comment\n 1  2.5\t-3\n# more\n4,5,6e-1\n");
  Eigen::MatrixXd matrix;
  ASSERT_TRUE(ReadNumericMatrix(path, &matrix).ok());
  ASSERT_EQ(matrix.rows(), 2);
  ASSERT_EQ(matrix.cols(), 3);
  EXPECT_EQ(matrix(0, 1), 2.5);
  EXPECT_EQ(matrix(1, 2), 0.6);
}

TEST(SequenceIoTest, NumericMatrixErrorsNameTheLine) {
  Eigen::MatrixXd matrix;
  Status status = ReadNumericMatrix(WriteTemp("m1.dat", "1 2\n3\n"), &matrix);
  EXPECT_NE(status.message().find("line 2: expected 2 numbers, found 1"), std::string::npos);
  status = ReadNumericMatrix(WriteTemp("m2.dat", "1 2\n3 abc\n"), &matrix);
  EXPECT_NE(status.message().find("line 2: expected a finite number with |value| <= 1e12, found 'abc'"),
            std::string::npos);
  status = ReadNumericMatrix(WriteTemp("m3.dat", "# nothing\n"), &matrix);
  EXPECT_NE(status.message().find("no numeric rows"), std::string::npos);
  status = ReadNumericMatrix("/nonexistent.dat", &matrix);
  EXPECT_NE(status.message().find("cannot open"), std::string::npos);
}

// What other tools write: Fortran D exponents (the DaISy files), a header row of
// names, a UTF-8 byte order mark and CR-only line ends read as the plain numbers.
TEST(SequenceIoTest, NumericMatrixAcceptsDExponentsHeaderBomAndCr) {
  Eigen::MatrixXd plain, other;
  ASSERT_TRUE(ReadNumericMatrix(WriteTemp("p.dat", "1.5E-03 2\n-4E+02 5\n"), &plain).ok());
  for (const std::string& text :
       {std::string("1.5D-03 2\n-4d+02 5\n"), std::string("u y\n1.5E-03 2\n-4E+02 5\n"),
        std::string("\xEF\xBB\xBF" "1.5E-03 2\r-4E+02 5\r")}) {
    const Status status = ReadNumericMatrix(WriteTemp("o.dat", text), &other);
    ASSERT_TRUE(status.ok()) << status.message();
    EXPECT_EQ(other, plain);
  }
  // A D that is not an exponent is still an error, and a header only on the first row.
  EXPECT_FALSE(ReadNumericMatrix(WriteTemp("d.dat", "1D 2\n"), &other).ok());
  EXPECT_FALSE(ReadNumericMatrix(WriteTemp("h.dat", "1 2\nu y\n"), &other).ok());
}

TEST(SequenceIoTest, CsvMayBeTabSeparated) {
  Sequence comma, tab;
  ASSERT_TRUE(ReadSequenceCsv(WriteTemp("c.csv", "a,b\n1,2\n3,4\n"), &comma).ok());
  ASSERT_TRUE(ReadSequenceCsv(WriteTemp("t.csv", "a\tb\n1\t2\n3\t4\n"), &tab).ok());
  EXPECT_EQ(tab.channel_names, comma.channel_names);
  EXPECT_EQ(tab.samples, comma.samples);
}

TEST(SequenceIoTest, ReadsTheDryerBenchmark) {
  const std::string dir = testing::SharedSysidDir();
  SLDS_SKIP_IF_EMPTY(dir, "shared DaISy data");
  Eigen::MatrixXd matrix;
  ASSERT_TRUE(ReadNumericMatrix(dir + "/dryer.dat", &matrix).ok());
  EXPECT_EQ(matrix.rows(), 1000);
  EXPECT_EQ(matrix.cols(), 2);
}

}  // namespace
}  // namespace slds
