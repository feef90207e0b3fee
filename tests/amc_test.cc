#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "slds/base/file_util.h"
#include "slds/mocap/motion.h"
#include "tests/mocap_test_edit.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

const char kAsf[] =
    ":units\n  length 0.45\n  angle deg\n"
    ":root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n  orientation 0 0 0\n"
    ":bonedata\n"
    "  begin\n    name hip\n    direction 1 0 0\n    length 2\n    axis 0 0 0 XYZ\n  end\n"
    "  begin\n    name thigh\n    direction 0 -1 0\n    length 10\n    axis 0 0 0 XYZ\n"
    "    dof rx ry rz\n  end\n"
    "  begin\n    name shin\n    direction 0 -1 0\n    length 10\n    axis 0 0 0 XYZ\n"
    "    dof rx\n  end\n"
    ":hierarchy\n  begin\n    root hip\n    hip thigh\n    thigh shin\n  end\n";

// Two frames; line 4 is the first frame number.
const char kAmc[] =
    "# comment\n"
    ":FULLY-SPECIFIED\n"
    ":DEGREES\n"
    "1\n"
    "root 1 2 3 4 5 6\n"
    "thigh 10 20 30\n"
    "shin 40\n"
    "2\n"
    "shin 41\n"
    "root 1.5 2.5 3.5 4.5 5.5 6.5\n"
    "thigh 11 21 31\n";

Skeleton TestSkeleton() {
  Skeleton skeleton;
  const Status status = ParseAsf(kAsf, "test.asf", &skeleton);
  EXPECT_TRUE(status.ok()) << status;
  return skeleton;
}

using testing::Replace;
using testing::ToCrlf;

std::string ParseError(const std::string& text) {
  Motion motion;
  motion.first_frame_number = -7;
  const Status status = ParseAmc(text, "bad.amc", TestSkeleton(), &motion);
  EXPECT_FALSE(status.ok());
  EXPECT_EQ(motion.first_frame_number, -7);  // Untouched: no partial motion.
  EXPECT_EQ(motion.num_frames(), 0);
  return status.message();
}

TEST(AmcTest, ReadsFramesWithBonesInAnyOrder) {
  const Skeleton skeleton = TestSkeleton();
  Motion motion;
  const Status status = ParseAmc(kAmc, "test.amc", skeleton, &motion);
  ASSERT_TRUE(status.ok()) << status;
  ASSERT_EQ(motion.num_frames(), 2);
  ASSERT_EQ(motion.num_channels(), 10);
  EXPECT_EQ(motion.channel_names[6], "thigh.rx");
  EXPECT_EQ(motion.channel_names[9], "shin.rx");
  EXPECT_EQ(motion.first_frame_number, 1);
  EXPECT_DOUBLE_EQ(motion.values(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(motion.values(9, 0), 40.0);
  EXPECT_DOUBLE_EQ(motion.values(9, 1), 41.0);
  EXPECT_DOUBLE_EQ(motion.values(5, 1), 6.5);
  EXPECT_DOUBLE_EQ(motion.values(8, 1), 31.0);
}

TEST(AmcTest, RadiansAreConvertedToDegreesButTranslationsAreNot) {
  const std::string text = Replace(kAmc, ":DEGREES", ":RADIANS");
  Motion motion;
  ASSERT_TRUE(ParseAmc(text, "rad.amc", TestSkeleton(), &motion).ok());
  EXPECT_DOUBLE_EQ(motion.values(0, 0), 1.0);  // root.tx
  EXPECT_NEAR(motion.values(3, 0), 4.0 * 180.0 / M_PI, 1e-12);
  EXPECT_NEAR(motion.values(9, 1), 41.0 * 180.0 / M_PI, 1e-12);
}

TEST(AmcTest, CrlfAndLfGiveTheSameMotion) {
  Motion a, b;
  ASSERT_TRUE(ParseAmc(kAmc, "lf.amc", TestSkeleton(), &a).ok());
  ASSERT_TRUE(ParseAmc(ToCrlf(kAmc), "crlf.amc", TestSkeleton(), &b).ok());
  EXPECT_EQ(a.values, b.values);
}

TEST(AmcTest, WriteThenReadGivesThePrintedNumbers) {
  const Skeleton skeleton = TestSkeleton();
  Motion motion;
  motion.channel_names = skeleton.ChannelNames();
  std::mt19937_64 generator(5);
  std::uniform_real_distribution<double> uniform(-180.0, 180.0);
  motion.values.resize(10, 7);
  for (int i = 0; i < motion.values.size(); ++i) motion.values(i) = uniform(generator);
  motion.first_frame_number = 3;
  for (const bool radians : {false, true}) {
    for (const bool crlf : {false, true}) {
      AmcWriteOptions options;
      options.radians = radians;
      options.crlf = crlf;
      options.precision = 9;
      const std::string path = testing::TempPath("roundtrip.amc");
      ASSERT_TRUE(WriteAmc(path, skeleton, motion, options).ok());
      Motion back;
      const Status status = ReadAmc(path, skeleton, &back);
      ASSERT_TRUE(status.ok()) << status;
      EXPECT_EQ(back.first_frame_number, 3);
      // 9 significant digits of numbers up to 180 (or pi): relative 5e-9.
      EXPECT_LT((back.values - motion.values).cwiseAbs().maxCoeff(), 180.0 * 5e-9)
          << radians << crlf;
      // Printing what was read prints the same text.
      std::string first, second;
      ASSERT_TRUE(ReadFileToString(path, &first).ok());
      ASSERT_TRUE(FormatAmc(skeleton, back, options, &second).ok());
      if (!radians) EXPECT_EQ(first, second);
    }
  }
}

TEST(AmcTest, MotionToSequenceAndBack) {
  const Skeleton skeleton = TestSkeleton();
  Motion motion;
  ASSERT_TRUE(ParseAmc(kAmc, "test.amc", skeleton, &motion).ok());
  Sequence sequence;
  ASSERT_TRUE(MotionToSequence(skeleton, motion, &sequence).ok());
  EXPECT_EQ(sequence.sample_rate_hz, 120.0);
  EXPECT_EQ(sequence.channel_names, skeleton.ChannelNames());
  EXPECT_TRUE(sequence.Validate().ok());
  // Reorder the channels: SequenceToMotion picks them by name.
  Sequence shuffled;
  std::vector<std::string> names = sequence.channel_names;
  std::reverse(names.begin(), names.end());
  ASSERT_TRUE(sequence.SelectChannels(names, &shuffled).ok());
  Motion back;
  ASSERT_TRUE(SequenceToMotion(skeleton, shuffled, &back).ok());
  EXPECT_EQ(back.values, motion.values);
  Sequence missing;
  names.erase(names.begin() + 2);
  ASSERT_TRUE(sequence.SelectChannels(names, &missing).ok());
  const Status status = SequenceToMotion(skeleton, missing, &back);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(),
            "sequence: missing channel 'thigh.ry' (expected every skeleton channel)");
}

TEST(AmcTest, EmptyFileIsAnError) {
  EXPECT_EQ(ParseError(""),
            "bad.amc line 1: empty file (expected an AMC motion: header and frames)");
  EXPECT_EQ(ParseError("# comment\r\n\r\n"),
            "bad.amc line 2: empty file (expected an AMC motion: header and frames)");
  EXPECT_EQ(ParseError(":FULLY-SPECIFIED\n:DEGREES\n"),
            "bad.amc line 2: no frames (expected a frame number after the header)");
}

TEST(AmcTest, BinaryGarbageIsAnError) {
  const std::string text = std::string(kAmc) + std::string("\x89PNG\r\n\x1a\n\x00", 9);
  EXPECT_EQ(ParseError(text), "bad.amc line 13: unexpected byte 0x1a (expected ASCII text)");
}

TEST(AmcTest, TruncatedLastFrameIsAnError) {
  const std::string text = Replace(kAmc, "thigh 11 21 31\n", "");
  EXPECT_EQ(ParseError(text), "bad.amc line 8: truncated last frame 2: missing bone 'thigh' "
                              "(expected all 3 bones with dofs)");
}

TEST(AmcTest, TruncatedLastLineIsAnError) {
  const std::string text = Replace(kAmc, "thigh 11 21 31\n", "thigh 11 2");
  EXPECT_EQ(ParseError(text), "bad.amc line 11: bone 'thigh': expected 3 values, found 2");
}

TEST(AmcTest, MissingBoneIsAnError) {
  const std::string text = Replace(kAmc, "shin 40\n", "");
  EXPECT_EQ(ParseError(text), "bad.amc line 4: frame 1: missing bone 'shin' "
                              "(expected all 3 bones with dofs)");
}

TEST(AmcTest, WrongNumberOfValuesIsAnError) {
  EXPECT_EQ(ParseError(Replace(kAmc, "shin 40\n", "shin 40 50\n")),
            "bad.amc line 7: bone 'shin': expected 1 values, found 2");
  EXPECT_EQ(ParseError(Replace(kAmc, "root 1 2 3 4 5 6\n", "root 1 2 3 4 5\n")),
            "bad.amc line 5: bone 'root': expected 6 values, found 5");
}

TEST(AmcTest, NonNumericAndNanTokensAreErrors) {
  EXPECT_EQ(ParseError(Replace(kAmc, "thigh 10 20 30", "thigh 10 abc 30")),
            "bad.amc line 6: bone 'thigh' value 2: expected a finite number, found 'abc'");
  EXPECT_EQ(ParseError(Replace(kAmc, "thigh 10 20 30", "thigh 10 20 nan")),
            "bad.amc line 6: bone 'thigh' value 3: expected a finite number, found 'nan'");
  EXPECT_EQ(ParseError(Replace(kAmc, "shin 41", "shin -inf")),
            "bad.amc line 9: bone 'shin' value 1: expected a finite number, found '-inf'");
  EXPECT_EQ(ParseError(Replace(kAmc, "shin 41", "shin 1e999")),
            "bad.amc line 9: bone 'shin' value 1: expected a finite number, found '1e999'");
}

TEST(AmcTest, UnknownBoneIsAnError) {
  EXPECT_EQ(ParseError(Replace(kAmc, "shin 40\n", "shin 40\nfoot 3\n")),
            "bad.amc line 8: unknown bone 'foot' (not in the ASF skeleton)");
}

TEST(AmcTest, RepeatedBoneInAFrameIsAnError) {
  EXPECT_EQ(ParseError(Replace(kAmc, "shin 40\n", "shin 40\nshin 40\n")),
            "bad.amc line 8: bone 'shin' appears twice in frame 1 (first at line 7)");
}

TEST(AmcTest, DuplicateFrameNumberIsAnError) {
  EXPECT_EQ(ParseError(Replace(kAmc, "2\n", "1\n")),
            "bad.amc line 8: duplicate frame number 1 (first at line 4)");
  EXPECT_EQ(ParseError(Replace(kAmc, "2\n", "5\n")),
            "bad.amc line 8: expected frame number 2, found 5 (3 frames missing; refusing, not "
            "filling: AMC frames must be consecutive)");
}

// Valid input other tools write: a UTF-8 byte order mark and CR-only line ends read as
// the plain file does.
TEST(AmcTest, ByteOrderMarkAndCarriageReturnLineEndsAreRead) {
  Skeleton skeleton;
  ASSERT_TRUE(ParseAsf(kAsf, "test.asf", &skeleton).ok());
  Motion plain, bom, cr;
  ASSERT_TRUE(ParseAmc(kAmc, "plain.amc", skeleton, &plain).ok());
  ASSERT_TRUE(ParseAmc("\xEF\xBB\xBF" + std::string(kAmc), "bom.amc", skeleton, &bom).ok());
  std::string cr_only = kAmc;
  std::replace(cr_only.begin(), cr_only.end(), '\n', '\r');
  ASSERT_TRUE(ParseAmc(cr_only, "cr.amc", skeleton, &cr).ok());
  EXPECT_EQ(bom.values, plain.values);
  EXPECT_EQ(cr.values, plain.values);
}

TEST(AmcTest, FrameNumberAfterIntMaxIsAnErrorNotAnOverflow) {
  const std::string text = Replace(Replace(kAmc, "1\n", "2147483647\n"), "2\n", "-2147483648\n");
  EXPECT_EQ(ParseError(text), "bad.amc line 8: expected frame number 2147483648, found "
                              "-2147483648");
  // A single frame numbered INT_MAX is fine and is written back with its number.
  Motion motion;
  const std::string one = std::string(kAmc).substr(0, std::string(kAmc).find("2\n"));
  ASSERT_TRUE(ParseAmc(Replace(one, "1\n", "2147483647\n"), "max.amc", TestSkeleton(), &motion)
                  .ok());
  EXPECT_EQ(motion.first_frame_number, 2147483647);
}

TEST(AmcTest, RadiansThatOverflowInDegreesAreAnError) {
  const std::string text = Replace(Replace(kAmc, ":DEGREES", ":RADIANS"), "shin 41", "shin 1e307");
  EXPECT_EQ(ParseError(text), "bad.amc line 9: bone 'shin' value 1: '1e307' radians overflows "
                              "in degrees (expected an angle)");
}

TEST(AmcTest, HeaderErrors) {
  EXPECT_EQ(ParseError(Replace(kAmc, ":DEGREES", ":DEGREEZ")),
            "bad.amc line 3: unknown keyword ':DEGREEZ' (expected :FULLY-SPECIFIED, "
            ":DEGREES or :RADIANS)");
  EXPECT_EQ(ParseError(Replace(kAmc, "1\nroot", "root")),
            "bad.amc line 4: expected a frame number, found 'root'");
}

// Frame counts of SOURCES.md.
const std::map<std::string, int> kFrames = {
    {"07_01", 316}, {"07_02", 329}, {"07_05", 517}, {"07_09", 306}, {"07_11", 315},
    {"09_01", 148}, {"09_02", 130}, {"09_04", 137}, {"09_06", 141}, {"09_08", 128},
    {"35_01", 358}, {"35_02", 406}, {"35_03", 427}, {"35_04", 433}, {"35_17", 167},
    {"35_18", 175}, {"35_19", 160}, {"35_21", 161}, {"35_23", 162}};

TEST(AmcTest, EverySharedClipLoadsWithTheDocumentedFrameCount) {
  const std::string dir = testing::SharedCmuDir();
  SLDS_SKIP_IF_EMPTY(dir, "shared CMU data");
  std::map<std::string, Skeleton> skeletons;
  for (const std::string subject : {"07", "09", "35"}) {
    ASSERT_TRUE(ReadAsf(dir + "/" + subject + ".asf", &skeletons[subject]).ok());
  }
  for (const auto& [clip, frames] : kFrames) {
    Motion motion;
    const Status status = ReadAmc(dir + "/" + clip + ".amc", skeletons[clip.substr(0, 2)],
                                  &motion);
    ASSERT_TRUE(status.ok()) << status;
    EXPECT_EQ(motion.num_frames(), frames) << clip;
    EXPECT_EQ(motion.num_channels(), 62) << clip;
  }
}

TEST(AmcTest, SharedClipRoundTripsExactlyAtSixDigits) {
  const std::string dir = testing::SharedCmuDir();
  SLDS_SKIP_IF_EMPTY(dir, "shared CMU data");
  Skeleton skeleton;
  Motion motion;
  ASSERT_TRUE(ReadAsf(dir + "/07.asf", &skeleton).ok());
  ASSERT_TRUE(ReadAmc(dir + "/07_01.amc", skeleton, &motion).ok());
  EXPECT_DOUBLE_EQ(motion.values(skeleton.ChannelOffsets()[0], 0), 8.87208);  // root.tx
  AmcWriteOptions options;
  options.precision = 6;  // As CMU printed them.
  options.crlf = true;
  const std::string path = testing::TempPath("07_01_copy.amc");
  ASSERT_TRUE(WriteAmc(path, skeleton, motion, options).ok());
  Motion back;
  ASSERT_TRUE(ReadAmc(path, skeleton, &back).ok());
  EXPECT_EQ(back.values, motion.values);  // Bit for bit: every CMU number has 6 digits.
}

}  // namespace
}  // namespace slds
