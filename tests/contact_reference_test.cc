#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "slds/mocap/contact_reference.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

// CMU clip "07_01" with its subject's skeleton "07.asf".
Status LoadClip(const std::string& dir, const std::string& clip, Skeleton* skeleton,
                Motion* motion) {
  return ReadAsfAmc(dir + "/" + clip.substr(0, 2) + ".asf", dir + "/" + clip + ".amc", skeleton,
                    motion);
}

TEST(ContactReferenceTest, LocalMaximaNeedAWindowAndInteriorFrames) {
  Eigen::VectorXd signal(9);
  signal << 5, 1, 2, 1, 3, 1, 1, 4, 6;  // Frame 0 and 8 are edges, not maxima.
  EXPECT_EQ(LocalMaxima(signal, 1), (std::vector<int>{2, 4}));
  EXPECT_EQ(LocalMaxima(signal, 2), (std::vector<int>{4}));
}

TEST(ContactReferenceTest, TravelDirectionFollowsTheRoot) {
  Eigen::Matrix3Xd root(3, 5);
  for (int t = 0; t < 5; ++t) root.col(t) = Eigen::Vector3d(0, 1, -0.01 * t);
  const Eigen::Matrix2Xd d = TravelDirections(root, 120.0, 2, 0.2);
  EXPECT_LT((d.col(2) - Eigen::Vector2d(0, -1)).norm(), 1e-12);
  // 1.2 m/s is fast enough; with min 2 m/s there is no direction.
  EXPECT_EQ(TravelDirections(root, 120.0, 2, 2.0).col(2), Eigen::Vector2d::Zero());
}

TEST(ContactReferenceTest, OptionsAreValidated) {
  ContactReferenceOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  options.travel_window_seconds = 0.0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error, "travel_window_seconds must be > 0");
}

// Left and right heel strikes alternate, consecutive strikes are 0.4-0.8 s apart (one
// documented exception, see below), each strike is followed by exactly one toe-off of
// the other foot before the next strike, and the independent height-and-speed contact
// rule puts that foot on the ground 0-12 frames after its strike.
void ExpectAlternatingWalk(const std::string& dir, const std::string& clip) {
  SCOPED_TRACE(clip);
  Skeleton skeleton;
  Motion motion;
  ASSERT_TRUE(LoadClip(dir, clip, &skeleton, &motion).ok());
  ContactReference reference;
  const Status status =
      ComputeContactReference(skeleton, motion, ContactReferenceOptions(), &reference);
  ASSERT_TRUE(status.ok()) << status;
  std::vector<ContactEvent> strikes;
  for (const ContactEvent& e : reference.events) {
    if (e.kind == ContactKind::kHeelStrike) strikes.push_back(e);
  }
  // A 2.5 s walk holds at least 4 steps.
  ASSERT_GE(strikes.size(), 4u) << reference.BriefReport();
  for (size_t i = 1; i < strikes.size(); ++i) {
    EXPECT_NE(strikes[i].side, strikes[i - 1].side) << "strike " << i;
    const double step = (strikes[i].frame - strikes[i - 1].frame) / motion.sample_rate_hz;
    EXPECT_GE(step, 0.4) << "strike " << i;
    // The first step of the slow walk 07_05 is 0.84 s (frames 22 -> 123); the contact
    // intervals confirm it (left foot down at 28, right at 131), so it is the data.
    EXPECT_LE(step, clip == "07_05" && i == 1 ? 0.85 : 0.8) << "strike " << i;
    int toe_offs = 0;
    for (const ContactEvent& e : reference.events) {
      if (e.kind == ContactKind::kToeOff && e.frame > strikes[i - 1].frame &&
          e.frame < strikes[i].frame) {
        ++toe_offs;
        EXPECT_NE(e.side, strikes[i - 1].side);
      }
    }
    EXPECT_EQ(toe_offs, 1) << "between strikes " << i - 1 << " and " << i;
  }
  for (const ContactEvent& e : strikes) {
    if (e.frame + 12 >= reference.num_frames) continue;  // Too near the end to tell.
    bool found = false;
    for (const ContactInterval& c : reference.contacts) {
      found |= c.side == e.side && c.begin >= e.frame && c.begin <= e.frame + 12;
    }
    EXPECT_TRUE(found) << "no contact starting 0-12 frames after the strike at " << e.frame;
  }
}

TEST(ContactReferenceTest, StrikesAlternateOn0701) {
  const std::string dir = testing::SharedCmuDir();
  SLDS_SKIP_IF_EMPTY(dir, "shared CMU data");
  ExpectAlternatingWalk(dir, "07_01");
  Skeleton skeleton;
  Motion motion;
  ASSERT_TRUE(ReadAsfAmc(dir + "/07.asf", dir + "/07_01.amc", &skeleton, &motion).ok());
  ContactReference reference;
  ASSERT_TRUE(ComputeContactReference(skeleton, motion, ContactReferenceOptions(), &reference).ok());
  EXPECT_EQ(reference.Frames(ContactKind::kHeelStrike),
            (std::vector<int>{54, 120, 185, 249, 311}));
}

TEST(ContactReferenceTest, StrikesAlternateOnEverySharedWalk) {
  const std::string dir = testing::SharedCmuDir();
  SLDS_SKIP_IF_EMPTY(dir, "shared CMU data");
  for (const std::string clip : {"07_01", "07_02", "07_05", "07_09", "07_11", "35_01", "35_02",
                                 "35_03", "35_04"}) {
    ExpectAlternatingWalk(dir, clip);
  }
}

TEST(ContactReferenceTest, RunsAlternateToo) {
  const std::string dir = testing::SharedCmuDir();
  SLDS_SKIP_IF_EMPTY(dir, "shared CMU data");
  for (const std::string clip : {"09_01", "09_02", "09_04", "09_06", "09_08", "35_17", "35_18",
                                 "35_19", "35_21", "35_23"}) {
    SCOPED_TRACE(clip);
    Skeleton skeleton;
    Motion motion;
    ASSERT_TRUE(LoadClip(dir, clip, &skeleton, &motion).ok());
    ContactReference reference;
    ASSERT_TRUE(
        ComputeContactReference(skeleton, motion, ContactReferenceOptions(), &reference).ok());
    const std::vector<int> strikes = reference.Frames(ContactKind::kHeelStrike);
    ASSERT_GE(strikes.size(), 3u);
    for (size_t i = 1; i < strikes.size(); ++i) {
      // A running step is 0.3-0.45 s.
      const double step = (strikes[i] - strikes[i - 1]) / 120.0;
      EXPECT_GE(step, 0.3);
      EXPECT_LE(step, 0.45);
    }
  }
}

TEST(ContactReferenceTest, MissingBoneIsAnError) {
  const std::string dir = testing::RepoCmuDir();
  Skeleton skeleton;
  Motion motion;
  ASSERT_TRUE(ReadAsfAmc(dir + "/35.asf", dir + "/35_17.amc", &skeleton, &motion).ok());
  ContactReferenceOptions options;
  options.left_ankle_bone = "lankle";
  ContactReference reference;
  const Status status = ComputeContactReference(skeleton, motion, options, &reference);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(), "contact reference: the skeleton has no bone 'lankle'");
}

TEST(ContactReferenceTest, SecondsRoundToTheFormerFrameCountsAt120Hz) {
  const ContactReferenceOptions options;
  EXPECT_EQ(std::lround(options.min_gap_seconds * 120.0), 6);
  EXPECT_EQ(std::lround(options.min_contact_seconds * 120.0), 5);
  EXPECT_EQ(std::lround(options.min_gap_seconds * 30.0), 2);  // 1.5 rounds up
}

}  // namespace
}  // namespace slds
