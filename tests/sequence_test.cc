#include "slds/models/sequence.h"

#include <gtest/gtest.h>

namespace slds {
namespace {

Sequence MakeSequence() {
  Sequence sequence;
  sequence.samples.resize(3, 10);
  for (int c = 0; c < 3; ++c)
    for (int t = 0; t < 10; ++t) sequence.samples(c, t) = 10 * c + t;
  sequence.channel_names = {"a.rx", "b.rx", "c.rz"};
  sequence.segment_starts = {0, 4, 7};
  sequence.mode_labels = {0, 1, 0};
  return sequence;
}

TEST(SequenceTest, SelectChannelsKeepsOrderAndSegments) {
  const Sequence sequence = MakeSequence();
  Sequence selected;
  ASSERT_TRUE(sequence.SelectChannels({"c.rz", "a.rx"}, &selected).ok());
  EXPECT_EQ(selected.channel_names, (std::vector<std::string>{"c.rz", "a.rx"}));
  EXPECT_EQ(selected.samples(0, 3), 23);
  EXPECT_EQ(selected.samples(1, 3), 3);
  EXPECT_EQ(selected.segment_starts, sequence.segment_starts);
}

TEST(SequenceTest, SelectUnknownChannelNamesIt) {
  Sequence selected;
  const Status status = MakeSequence().SelectChannels({"a.rx", "lfemur.rx"}, &selected);
  EXPECT_EQ(status.message(), "unknown channel 'lfemur.rx'");
}

TEST(SequenceTest, SliceClipsSegments) {
  const Sequence slice = MakeSequence().Slice(5, 9);
  EXPECT_EQ(slice.num_frames(), 4);
  EXPECT_EQ(slice.samples(0, 0), 5);
  EXPECT_EQ(slice.segment_starts, (std::vector<int>{0, 2}));
  EXPECT_EQ(slice.mode_labels, (std::vector<int>{1, 0}));
}

TEST(SequenceTest, ValidateNamesTheProblem) {
  Sequence sequence = MakeSequence();
  EXPECT_TRUE(sequence.Validate().ok());
  sequence.samples(1, 6) = NAN;
  EXPECT_EQ(sequence.Validate().message(),
            "sequence channel 'b.rx' frame 6 is not a finite number");
  sequence = MakeSequence();
  sequence.channel_names[2] = "a.rx";
  EXPECT_NE(sequence.Validate().message().find("'a.rx' twice"), std::string::npos);
  sequence = MakeSequence();
  sequence.channel_names.pop_back();
  EXPECT_NE(sequence.Validate().message().find("3 channels but 2 channel names"),
            std::string::npos);
  sequence = MakeSequence();
  sequence.segment_starts = {0, 7, 4};
  EXPECT_NE(sequence.Validate().message().find("increase strictly"), std::string::npos);
  sequence = MakeSequence();
  sequence.segment_starts = {1, 4};
  EXPECT_NE(sequence.Validate().message().find("begin at frame 0"), std::string::npos);
  sequence = MakeSequence();
  sequence.mode_labels = {0};
  EXPECT_NE(sequence.Validate().message().find("1 mode labels for 3 segments"),
            std::string::npos);
  sequence = MakeSequence();
  sequence.sample_rate_hz = 0;
  EXPECT_NE(sequence.Validate().message().find("sample rate"), std::string::npos);
  sequence = MakeSequence();
  sequence.channel_names[0] = "";
  EXPECT_NE(sequence.Validate().message().find("empty channel name"), std::string::npos);
}

}  // namespace
}  // namespace slds
