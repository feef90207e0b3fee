#include <cmath>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "slds/base/file_util.h"
#include "slds/mocap/skeleton.h"
#include "tests/mocap_test_edit.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

// A two-bone skeleton in ASF text; tests edit it to make broken files.
const char kTwoBoneAsf[] =
    "# two bones\n"
    ":version 1.10\n"
    ":name TEST\n"
    ":units\n"
    "  mass 1.0\n"
    "  length 0.45\n"
    "  angle deg\n"
    ":documentation\n"
    "  anything: goes here\n"
    ":root\n"
    "   order TX TY TZ RX RY RZ\n"
    "   axis XYZ\n"
    "   position 0 0 0\n"
    "   orientation 0 0 0\n"
    ":bonedata\n"
    "  begin\n"
    "    id 1\n"
    "    name thigh\n"
    "    direction 0 0 1\n"
    "    length 10\n"
    "    axis 0 0 90 XYZ\n"
    "    dof rx ry\n"
    "    limits (-160.0 20.0)\n"
    "           (-inf inf)\n"
    "  end\n"
    "  begin\n"
    "    id 2\n"
    "    name shin\n"
    "    direction 1 0 0\n"
    "    length 5\n"
    "    axis 0 0 0 XYZ\n"
    "    dof rz\n"
    "  end\n"
    ":hierarchy\n"
    "  begin\n"
    "    root thigh\n"
    "    thigh shin\n"
    "  end\n";

using testing::Replace;
using testing::ToCrlf;

// Parses text that must fail and returns the message; the skeleton must stay untouched.
std::string ParseError(const std::string& text) {
  Skeleton skeleton;
  skeleton.name = "untouched";
  const Status status = ParseAsf(text, "bad.asf", &skeleton);
  EXPECT_FALSE(status.ok());
  EXPECT_EQ(skeleton.name, "untouched");
  EXPECT_TRUE(skeleton.bones.empty());
  return status.message();
}

TEST(AsfTest, ParsesEveryFieldOfTheTwoBoneSkeleton) {
  Skeleton skeleton;
  const Status status = ParseAsf(kTwoBoneAsf, "two.asf", &skeleton);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(skeleton.name, "TEST");
  EXPECT_DOUBLE_EQ(skeleton.length_unit, 0.45);
  EXPECT_TRUE(skeleton.angles_in_degrees);
  EXPECT_DOUBLE_EQ(skeleton.MetresPerUnit(), 0.0254 / 0.45);
  ASSERT_EQ(skeleton.num_bones(), 3);
  EXPECT_EQ(skeleton.bones[0].name, "root");
  EXPECT_EQ(skeleton.bones[0].dofs.size(), 6u);
  const Bone& thigh = skeleton.bones[skeleton.BoneIndex("thigh")];
  EXPECT_EQ(thigh.id, 1);
  EXPECT_EQ(thigh.parent, 0);
  EXPECT_EQ(thigh.direction, Eigen::Vector3d(0, 0, 1));
  EXPECT_DOUBLE_EQ(thigh.length, 10.0);
  EXPECT_NEAR(thigh.axis[2], M_PI / 2, 1e-15);
  EXPECT_EQ(thigh.axis_order, "XYZ");
  ASSERT_EQ(thigh.dofs.size(), 2u);
  EXPECT_EQ(thigh.dofs[1], Dof::kRy);
  ASSERT_EQ(thigh.limits.size(), 2u);
  EXPECT_DOUBLE_EQ(thigh.limits[0].first, -160.0);
  EXPECT_TRUE(std::isinf(thigh.limits[1].second));
  EXPECT_EQ(skeleton.bones[skeleton.BoneIndex("shin")].parent, skeleton.BoneIndex("thigh"));
  const std::vector<std::string> expected = {"root.tx", "root.ty", "root.tz", "root.rx",
                                             "root.ry", "root.rz", "thigh.rx", "thigh.ry",
                                             "shin.rz"};
  EXPECT_EQ(skeleton.ChannelNames(), expected);
  EXPECT_EQ(skeleton.parents_first, (std::vector<int>{0, 1, 2}));
}

// Limits written (max min) are the same interval; a UTF-8 byte order mark is skipped.
TEST(AsfTest, ReversedLimitsAndByteOrderMarkAreRead) {
  Skeleton plain, other;
  ASSERT_TRUE(ParseAsf(kTwoBoneAsf, "two.asf", &plain).ok());
  const std::string reversed =
      "\xEF\xBB\xBF" + Replace(kTwoBoneAsf, "limits (-160.0 20.0)", "limits (20.0 -160.0)");
  const Status status = ParseAsf(reversed, "reversed.asf", &other);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(other.bones.size(), plain.bones.size());
  for (size_t b = 0; b < plain.bones.size(); ++b) {
    EXPECT_EQ(other.bones[b].limits, plain.bones[b].limits) << plain.bones[b].name;
  }
}

TEST(AsfTest, RadiansAndCrlfAreRead) {
  std::string text = Replace(kTwoBoneAsf, "angle deg", "angle rad");
  text = Replace(text, "axis 0 0 90 XYZ", "axis 0 0 1.5 XYZ");
  Skeleton skeleton;
  ASSERT_TRUE(ParseAsf(ToCrlf(text), "crlf.asf", &skeleton).ok());
  EXPECT_FALSE(skeleton.angles_in_degrees);
  EXPECT_DOUBLE_EQ(skeleton.bones[1].axis[2], 1.5);
}

TEST(AsfTest, EverySharedSkeletonLoadsWithCmuShape) {
  const std::string dir = testing::SharedCmuDir();
  SLDS_SKIP_IF_EMPTY(dir, "shared CMU data");
  for (const std::string subject : {"07", "09", "35"}) {
    Skeleton skeleton;
    const Status status = ReadAsf(dir + "/" + subject + ".asf", &skeleton);
    ASSERT_TRUE(status.ok()) << status;
    EXPECT_EQ(skeleton.num_bones(), 31) << subject;  // root + 30 bones (SOURCES.md).
    EXPECT_EQ(skeleton.NumChannels(), 62) << subject;
    EXPECT_DOUBLE_EQ(skeleton.length_unit, 0.45);
    int with_dofs = 0;
    for (const Bone& bone : skeleton.bones) with_dofs += bone.dofs.empty() ? 0 : 1;
    EXPECT_EQ(with_dofs, 29) << subject;  // The 29 bone lines of every AMC frame.
    const Bone& femur = skeleton.bones[skeleton.BoneIndex("lfemur")];
    EXPECT_EQ(skeleton.bones[femur.parent].name, "lhipjoint");
    EXPECT_EQ(femur.dofs.size(), 3u);
    EXPECT_EQ(femur.limits.size(), 3u);
    EXPECT_NEAR(femur.direction.norm(), 1.0, 1e-5);
    EXPECT_EQ(skeleton.bones[skeleton.BoneIndex("ltibia")].parent, skeleton.BoneIndex("lfemur"));
  }
  // 07.asf (LF) values as printed in the file.
  Skeleton s07;
  ASSERT_TRUE(ReadAsf(dir + "/07.asf", &s07).ok());
  const Bone& lfoot = s07.bones[s07.BoneIndex("lfoot")];
  EXPECT_DOUBLE_EQ(lfoot.length, 2.00008);
  EXPECT_NEAR(lfoot.axis[0], -M_PI / 2, 1e-15);
  EXPECT_EQ(lfoot.dofs, (std::vector<Dof>{Dof::kRx, Dof::kRz}));
  EXPECT_DOUBLE_EQ(lfoot.limits[1].first, -70.0);
}

TEST(AsfTest, SharedCrlfFileEqualsItsLfVersion) {
  const std::string dir = testing::SharedCmuDir();
  SLDS_SKIP_IF_EMPTY(dir, "shared CMU data");
  std::string crlf;
  ASSERT_TRUE(ReadFileToString(dir + "/35.asf", &crlf).ok());
  ASSERT_NE(crlf.find("\r\n"), std::string::npos);
  std::string lf;
  for (const char c : crlf) {
    if (c != '\r') lf += c;
  }
  Skeleton a, b;
  ASSERT_TRUE(ParseAsf(crlf, "35.asf", &a).ok());
  ASSERT_TRUE(ParseAsf(lf, "35_lf.asf", &b).ok());
  ASSERT_EQ(a.num_bones(), b.num_bones());
  for (int i = 0; i < a.num_bones(); ++i) {
    EXPECT_EQ(a.bones[i].name, b.bones[i].name);
    EXPECT_EQ(a.bones[i].direction, b.bones[i].direction);
    EXPECT_EQ(a.bones[i].axis, b.bones[i].axis);
  }
}

TEST(AsfTest, EmptyFileIsAnError) {
  EXPECT_EQ(ParseError(""), "bad.asf line 1: empty file (expected an ASF skeleton with :root, "
                            ":bonedata and :hierarchy)");
  // Comments and blank lines only: the message names the last line.
  EXPECT_EQ(ParseError("# only a comment\n\n"),
            "bad.asf line 2: empty file (expected an ASF skeleton with :root, :bonedata and "
            ":hierarchy)");
  EXPECT_EQ(ParseError("\r\n\r\n   \t\r\n"),
            "bad.asf line 3: empty file (expected an ASF skeleton with :root, :bonedata and "
            ":hierarchy)");
}

TEST(AsfTest, MissingFileIsAnError) {
  Skeleton skeleton;
  const Status status = ReadAsf(testing::TempPath("does_not_exist.asf"), &skeleton);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("does_not_exist.asf"), std::string::npos);
}

TEST(AsfTest, BinaryGarbageIsAnError) {
  std::string garbage = std::string(kTwoBoneAsf).substr(0, 40);
  garbage += std::string("\x00\x01\xff\x7f", 4);
  EXPECT_EQ(ParseError(garbage),
            "bad.asf line 4: unexpected byte 0x00 (expected ASCII text)");
}

TEST(AsfTest, CycleIsAnError) {
  const std::string text = Replace(kTwoBoneAsf, "    root thigh\n    thigh shin\n",
                                   "    thigh shin\n    shin thigh\n");
  EXPECT_EQ(ParseError(text),
            "bad.asf line 37: :hierarchy: cycle thigh -> shin -> thigh (expected a tree "
            "below root)");
}

TEST(AsfTest, MissingParentIsAnError) {
  const std::string text = Replace(kTwoBoneAsf, "    thigh shin\n", "");
  EXPECT_EQ(ParseError(text), "bad.asf line 26: bone 'shin' has no parent in :hierarchy");
}

TEST(AsfTest, UnknownBoneInHierarchyIsAnError) {
  const std::string text = Replace(kTwoBoneAsf, "    thigh shin\n", "    thigh shin foot\n");
  EXPECT_EQ(ParseError(text),
            "bad.asf line 37: :hierarchy: child 'foot' is not a bone defined in :bonedata");
  const std::string parent = Replace(kTwoBoneAsf, "    thigh shin\n", "    knee shin\n");
  EXPECT_EQ(ParseError(parent),
            "bad.asf line 37: :hierarchy: parent 'knee' is not a bone defined in :bonedata");
}

TEST(AsfTest, TwoParentsIsAnError) {
  const std::string text = Replace(kTwoBoneAsf, "    root thigh\n", "    root thigh shin\n");
  EXPECT_EQ(ParseError(text),
            "bad.asf line 37: :hierarchy: bone 'shin' already has a parent (line 36)");
}

TEST(AsfTest, BadNumbersAreErrors) {
  EXPECT_EQ(ParseError(Replace(kTwoBoneAsf, "length 10", "length ten")),
            "bad.asf line 20: length: expected a finite number, found 'ten'");
  EXPECT_EQ(ParseError(Replace(kTwoBoneAsf, "direction 0 0 1", "direction 0 nan 1")),
            "bad.asf line 19: direction: expected a finite number, found 'nan'");
  EXPECT_EQ(ParseError(Replace(kTwoBoneAsf, "direction 0 0 1", "direction 0 0")),
            "bad.asf line 19: direction: expected 3 numbers, found 2");
  EXPECT_EQ(ParseError(Replace(kTwoBoneAsf, "length 0.45", "length -1")),
            "bad.asf line 6: :units length: expected a positive number");
}

TEST(AsfTest, MalformedStructureIsAnError) {
  EXPECT_EQ(ParseError(Replace(kTwoBoneAsf, "    dof rz\n  end\n", "    dof rz\n")),
            "bad.asf line 33: bone starting at line 26 has no 'end' before ':hierarchy'");
  EXPECT_EQ(ParseError(Replace(kTwoBoneAsf, "    dof rz\n", "    dof rw\n")),
            "bad.asf line 32: dof: expected rx, ry or rz, found 'rw'");
  EXPECT_EQ(ParseError(Replace(kTwoBoneAsf, "           (-inf inf)\n", "")),
            "bad.asf line 24: limits: expected 1 more '(min max)' pairs for bone 'thigh'");
  EXPECT_EQ(ParseError(Replace(kTwoBoneAsf, "    name shin\n", "    name thigh\n")),
            "bad.asf line 28: bone 'thigh' is defined twice (first at line 16)");
  const std::string no_end = std::string(kTwoBoneAsf).substr(0, std::string(kTwoBoneAsf).size() - 6);
  EXPECT_EQ(ParseError(no_end), "bad.asf line 37: expected a ':hierarchy' section closed by "
                                "'end' (at end of file)");
  // A second dof line after the limits (would leave 2 limits for 1 dof).
  EXPECT_EQ(ParseError(Replace(kTwoBoneAsf, "           (-inf inf)\n",
                               "           (-inf inf)\n    dof rx\n")),
            "bad.asf line 25: dof: given twice for bone 'thigh' (first at line 22)");
  EXPECT_EQ(ParseError(Replace(kTwoBoneAsf, "    length 5\n", "")),
            "bad.asf line 32: bone 'shin' has no length");
}

}  // namespace
}  // namespace slds
