#include "slds/detection/switch_scoring.h"

#include <gtest/gtest.h>

namespace slds {
namespace {

// Scores with options the test knows to be valid.
SwitchScore Score(const std::vector<int>& detected, const std::vector<int>& reference,
                  const SwitchScoreOptions& options) {
  SwitchScore score;
  const Status status = ScoreSwitches(detected, reference, options, &score);
  EXPECT_TRUE(status.ok()) << status;
  return score;
}

TEST(SwitchScoringTest, OneToOneNearestFirst) {
  SwitchScoreOptions options;
  options.tolerance = 4;
  // 52 and 49 both lie within 4 of 50; the nearer (49) takes it, 52 is a false alarm.
  const SwitchScore score = Score({10, 52, 49, 90}, {11, 50}, options);
  EXPECT_EQ(score.true_positives, 2);
  EXPECT_EQ(score.false_positives, 2);
  EXPECT_EQ(score.false_negatives, 0);
  EXPECT_DOUBLE_EQ(score.precision, 0.5);
  EXPECT_DOUBLE_EQ(score.recall, 1.0);
  EXPECT_DOUBLE_EQ(score.f1, 4.0 / 6.0);
  ASSERT_EQ(score.matches.size(), 2u);
  EXPECT_EQ(score.matches[1], std::make_pair(49, 50));
  EXPECT_DOUBLE_EQ(score.offset_mean, -1.0);  // (10-11 + 49-50) / 2
  EXPECT_DOUBLE_EQ(score.offset_sd, 0.0);
}

TEST(SwitchScoringTest, ToleranceZeroAndEmptyInputs) {
  SwitchScoreOptions options;
  EXPECT_DOUBLE_EQ(Score({5, 7}, {5, 8}, options).f1, 0.5);
  EXPECT_DOUBLE_EQ(Score({}, {}, options).f1, 1.0);
  const SwitchScore none = Score({}, {3}, options);
  EXPECT_DOUBLE_EQ(none.f1, 0.0);
  EXPECT_DOUBLE_EQ(none.recall, 0.0);
  EXPECT_EQ(none.false_negatives, 1);
}

TEST(SwitchScoringTest, UnmatchedEventsOutsideTheRangeAreIgnored) {
  SwitchScoreOptions options;
  options.tolerance = 2;
  options.begin = 5;
  options.end = 100;
  // 2 (unmatched detection) and 101 (unmatched reference) are outside: ignored;
  // 99 ~ 100 is a matched pair across the end: counted.
  const SwitchScore score = Score({2, 50, 99}, {50, 100, 101}, options);
  EXPECT_EQ(score.true_positives, 2);
  EXPECT_EQ(score.false_positives, 0);
  EXPECT_EQ(score.false_negatives, 0);
  EXPECT_DOUBLE_EQ(score.f1, 1.0);
}

TEST(SwitchScoringTest, OptionsValidation) {
  SwitchScoreOptions options;
  options.tolerance = -1;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_EQ(error, "tolerance must be >= 0 frames, got -1");
}

TEST(SwitchScoringTest, InvalidOptionsAreAnErrorNotAnAbort) {
  SwitchScoreOptions options;
  options.begin = 10;
  options.end = 5;
  SwitchScore score;
  score.true_positives = 7;  // must stay untouched
  const Status status = ScoreSwitches({1}, {1}, options, &score);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(), "switch scoring options: scoring range must have begin <= end");
  EXPECT_EQ(score.true_positives, 7);
}

}  // namespace
}  // namespace slds
