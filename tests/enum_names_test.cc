// base/enum_names.h: one table gives both directions, and the library's tables
// round-trip every enumerator.
#include "slds/base/enum_names.h"

#include <string>

#include <gtest/gtest.h>

#include "slds/detection/gait_events.h"
#include "slds/gait/classification.h"
#include "slds/gait/gait_segmentation.h"
#include "slds/mocap/contact_reference.h"
#include "slds/mocap/skeleton.h"

namespace slds {
namespace {

enum class Color { kRed, kGreen, kBlue, kUnlisted };
constexpr EnumName<Color> kColorNames[] = {
    {Color::kRed, "red"}, {Color::kGreen, "green"}, {Color::kBlue, "blue"}};

TEST(EnumNamesTest, NameOfFindsTheEntryAndFallsBackOutsideTheTable) {
  EXPECT_STREQ(NameOf(kColorNames, Color::kGreen), "green");
  EXPECT_STREQ(NameOf(kColorNames, Color::kUnlisted), "unknown");
  EXPECT_STREQ(NameOf(kColorNames, Color::kUnlisted, "?"), "?");
}

TEST(EnumNamesTest, ParseNameIsExactAndLeavesTheValueOnFailure) {
  Color color = Color::kUnlisted;
  EXPECT_TRUE(ParseName(kColorNames, "blue", &color));
  EXPECT_EQ(color, Color::kBlue);
  EXPECT_FALSE(ParseName(kColorNames, "Blue", &color));
  EXPECT_FALSE(ParseName(kColorNames, "", &color));
  EXPECT_EQ(color, Color::kBlue);
}

TEST(EnumNamesTest, NameListJoinsWithCommasAndOr) {
  EXPECT_EQ(NameList(kColorNames), "red, green or blue");
  constexpr EnumName<int> kTwo[] = {{0, "a"}, {1, "b"}};
  EXPECT_EQ(NameList(kTwo), "a or b");
  constexpr EnumName<int> kOne[] = {{0, "only"}};
  EXPECT_EQ(NameList(kOne), "only");
}

TEST(EnumNamesTest, LibraryEnumsRoundTripThroughTheirNames) {
  for (SegmentationSource source :
       {SegmentationSource::kRobust, SegmentationSource::kPaper,
        SegmentationSource::kHipExtremum, SegmentationSource::kReference}) {
    SegmentationSource parsed = SegmentationSource::kRobust;
    ASSERT_TRUE(ParseSegmentationSource(SegmentationSourceName(source), &parsed));
    EXPECT_EQ(parsed, source);
  }
  for (ComplementTerm term : {ComplementTerm::kProfile, ComplementTerm::kNone}) {
    ComplementTerm parsed = ComplementTerm::kNone;
    ASSERT_TRUE(ParseComplementTerm(ComplementTermName(term), &parsed));
    EXPECT_EQ(parsed, term);
  }
  for (Dof dof : {Dof::kTx, Dof::kTy, Dof::kTz, Dof::kRx, Dof::kRy, Dof::kRz}) {
    Dof parsed = Dof::kTx;
    ASSERT_TRUE(ParseDof(DofName(dof), &parsed));
    EXPECT_EQ(parsed, dof);
  }
  Dof upper = Dof::kTx;
  EXPECT_TRUE(ParseDof("RZ", &upper));  // ASF and BVH files spell dofs in either case
  EXPECT_EQ(upper, Dof::kRz);
  EXPECT_STREQ(EventKindName(EventKind::kToeOff), "toe_off");
  EXPECT_STREQ(EventSideName(EventSide::kUnknown), "unknown");
  EXPECT_STREQ(GaitName(Gait::kWalk), "walk");
  EXPECT_STREQ(GaitName(Gait::kRun), "run");
  EXPECT_STREQ(GaitCueName(kCueToeOffHip), "hip_extension_max");
  EXPECT_STREQ(GaitCueName(-1), "unknown");
  EXPECT_STREQ(GaitFeatureName(kFeatureStepSeconds), "step_seconds");
  EXPECT_STREQ(ContactKindName(ContactKind::kHeelStrike), "heel_strike");
  EXPECT_STREQ(SideName(Side::kLeft), "left");
}

}  // namespace
}  // namespace slds
