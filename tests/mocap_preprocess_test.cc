#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "slds/mocap/motion.h"
#include "slds/mocap/preprocess.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

// A sequence whose root.tx is a + b t plus a residual orthogonal to [1 t].
Sequence TrendedSequence(int frames, double a, double b, Eigen::VectorXd* residual) {
  std::mt19937_64 generator(3);
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd basis(frames, 2);
  basis.col(0).setOnes();
  for (int t = 0; t < frames; ++t) basis(t, 1) = t;
  Eigen::VectorXd noise(frames);
  for (int t = 0; t < frames; ++t) noise[t] = normal(generator);
  // Remove the projection on span{1, t} (Gram-Schmidt on two columns).
  const Eigen::VectorXd e0 = basis.col(0).normalized();
  Eigen::VectorXd e1 = basis.col(1) - e0.dot(basis.col(1)) * e0;
  e1.normalize();
  *residual = noise - e0.dot(noise) * e0 - e1.dot(noise) * e1;
  Sequence sequence;
  sequence.channel_names = {"root.tx", "root.ty", "lfemur.rx"};
  sequence.samples.resize(3, frames);
  for (int t = 0; t < frames; ++t) {
    sequence.samples(0, t) = a + b * t + (*residual)[t];
    sequence.samples(1, t) = 15.0;
    sequence.samples(2, t) = std::sin(0.1 * t) * 30.0;
  }
  return sequence;
}

TEST(MocapPreprocessTest, LinearTrendIsTheLeastSquaresLineAndCanBeAddedBack) {
  Eigen::VectorXd residual;
  const Sequence sequence = TrendedSequence(50, 2.0, -0.25, &residual);
  Sequence detrended;
  LinearTrend trend;
  ASSERT_TRUE(RemoveLinearTrend(sequence, {"root.tx", "root.ty"}, &detrended, &trend).ok());
  EXPECT_NEAR(trend.offset[0], 2.0, 1e-12);
  EXPECT_NEAR(trend.slope[0], -0.25, 1e-13);
  EXPECT_NEAR(trend.offset[1], 15.0, 1e-12);
  EXPECT_NEAR(trend.slope[1], 0.0, 1e-13);
  EXPECT_LT((detrended.samples.row(0).transpose() - residual).norm(), 1e-11);
  EXPECT_LT(detrended.samples.row(1).norm(), 1e-11);
  EXPECT_EQ(detrended.samples.row(2), sequence.samples.row(2));  // Untouched.
  ASSERT_TRUE(AddLinearTrend(trend, &detrended).ok());
  EXPECT_LT((detrended.samples - sequence.samples).norm(), 1e-11);
}

TEST(MocapPreprocessTest, TrendErrorsNameTheChannel) {
  Eigen::VectorXd residual;
  Sequence sequence = TrendedSequence(10, 0.0, 1.0, &residual);
  Sequence detrended;
  LinearTrend trend;
  Status status = RemoveLinearTrend(sequence, {"root.tz"}, &detrended, &trend);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(), "linear trend: the sequence has no channel 'root.tz'");
  status = RemoveLinearTrend(sequence.Slice(0, 1), {"root.tx"}, &detrended, &trend);
  EXPECT_EQ(status.message(), "linear trend: expected at least 2 frames, found 1");
}

TEST(MocapPreprocessTest, ChannelPatterns) {
  const std::vector<std::string> available = {"root.tx", "root.rx", "lfemur.rx", "lfemur.ry",
                                              "ltibia.rx"};
  std::vector<std::string> names;
  ASSERT_TRUE(ExpandChannelPatterns(available, {"lfemur.*", "*.rx"}, &names).ok());
  EXPECT_EQ(names, (std::vector<std::string>{"lfemur.rx", "lfemur.ry", "root.rx", "ltibia.rx"}));
  ASSERT_TRUE(ExpandChannelPatterns(available, {"*"}, &names).ok());
  EXPECT_EQ(names, available);
  const Status status = ExpandChannelPatterns(available, {"rfemur.*"}, &names);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(),
            "channels: 'rfemur.*' matches no channel (expected bone.dof, bone.*, *.dof or *)");
}

TEST(MocapPreprocessTest, UnitConversionScalesAnglesAndLengthsOnly) {
  Sequence sequence;
  sequence.channel_names = {"root.tx", "lfemur.rx", "other"};
  sequence.samples.resize(3, 2);
  sequence.samples << 1, 2, 180, 90, 5, 6;
  Sequence converted;
  ASSERT_TRUE(ConvertUnits(sequence, AngleUnit::kDegrees, AngleUnit::kRadians, 0.5, &converted).ok());
  EXPECT_DOUBLE_EQ(converted.samples(0, 1), 1.0);
  EXPECT_DOUBLE_EQ(converted.samples(1, 0), M_PI);
  EXPECT_DOUBLE_EQ(converted.samples(1, 1), M_PI / 2);
  EXPECT_EQ(converted.samples.row(2), sequence.samples.row(2));
  Sequence back;
  ASSERT_TRUE(ConvertUnits(converted, AngleUnit::kRadians, AngleUnit::kDegrees, 2.0, &back).ok());
  EXPECT_LT((back.samples - sequence.samples).norm(), 1e-12);
}

TEST(MocapPreprocessTest, StackKeepsClipBoundariesAndTrends) {
  Eigen::VectorXd r1, r2;
  const Sequence a = TrendedSequence(20, 1.0, 0.5, &r1);
  const Sequence b = TrendedSequence(30, -4.0, 0.1, &r2);
  StackOptions options;
  options.channels = {"root.tx", "lfemur.*"};
  StackedClips stacked;
  const Status status = StackClips({a, b}, options, &stacked);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(stacked.sequence.channel_names, (std::vector<std::string>{"root.tx", "lfemur.rx"}));
  EXPECT_EQ(stacked.sequence.segment_starts, (std::vector<int>{0, 20}));
  EXPECT_EQ(stacked.clip_frames, (std::vector<int>{20, 30}));
  EXPECT_EQ(stacked.sequence.num_frames(), 50);
  ASSERT_EQ(stacked.trends.size(), 2u);
  EXPECT_NEAR(stacked.trends[1].offset[0], -4.0, 1e-12);
  EXPECT_LT((stacked.sequence.samples.block(0, 20, 1, 30).transpose() - r2).norm(), 1e-11);
  EXPECT_EQ(stacked.sequence.samples(1, 25), b.samples(2, 5));
  EXPECT_EQ(stacked.BriefReport(), "2 clips, 50 frames, 2 channels");

  Sequence slower = b;
  slower.sample_rate_hz = 60.0;
  const Status rate = StackClips({a, slower}, options, &stacked);
  ASSERT_FALSE(rate.ok());
  EXPECT_EQ(rate.message(), "stack: clip 1 has sample rate 60.000000 Hz (expected 120.000000)");
}

TEST(MocapPreprocessTest, SharedWalksStackToTheScoredAngles) {
  const std::string dir = testing::RepoCmuDir();
  Skeleton skeleton;
  std::vector<Sequence> clips;
  for (const std::string clip : {"35_01", "35_02"}) {
    Motion motion;
    ASSERT_TRUE(ReadAsfAmc(dir + "/35.asf", dir + "/" + clip + ".amc", &skeleton, &motion).ok());
    clips.emplace_back();
    ASSERT_TRUE(MotionToSequence(skeleton, motion, &clips.back()).ok());
  }
  StackOptions options;
  options.channels = NonRootChannels(skeleton);
  EXPECT_EQ(options.channels.size(), 56u);  // The angles DESIGN.md scores.
  StackedClips stacked;
  ASSERT_TRUE(StackClips(clips, options, &stacked).ok());
  EXPECT_EQ(stacked.sequence.num_frames(), 358 + 406);
  EXPECT_EQ(stacked.sequence.segment_starts, (std::vector<int>{0, 358}));
  // No root channel is kept, so nothing was detrended.
  EXPECT_TRUE(stacked.trends[0].channels.empty());
}

}  // namespace
}  // namespace slds
