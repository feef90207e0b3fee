#include <gtest/gtest.h>

#include "slds/mocap/figures.h"
#include "slds/models/file_util.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

bool IsPng(const std::string& path) {
  std::string contents;
  return ReadFileToString(path, &contents).ok() && contents.rfind("\x89PNG", 0) == 0;
}

TEST(MocapFiguresTest, FilmstripAndChannelPlotArePngs) {
  Skeleton skeleton;
  Motion motion;
  ASSERT_TRUE(ReadAsfAmc(testing::RepoCmuDir() + "/35.asf", testing::RepoCmuDir() + "/35_17.amc",
                         &skeleton, &motion)
                  .ok());
  const std::string strip = testing::TempPath("35_17_strip.png");
  std::remove(strip.c_str());
  FilmstripOptions film;
  film.num_frames = 5;
  Status status = RenderFilmstrip(skeleton, motion, film, strip);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_TRUE(IsPng(strip));
  ContactReference reference;
  ASSERT_TRUE(ComputeContactReference(skeleton, motion, ContactReferenceOptions(), &reference).ok());
  Sequence sequence;
  ASSERT_TRUE(MotionToSequence(skeleton, motion, &sequence).ok());
  const std::string plot = testing::TempPath("35_17_plot.png");
  std::remove(plot.c_str());
  status = RenderChannelPlot(sequence, reference, ChannelPlotOptions(), plot);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_TRUE(IsPng(plot));
}

TEST(MocapFiguresTest, BadRequestsAreErrors) {
  Skeleton skeleton;
  Motion motion;
  ASSERT_TRUE(ReadAsfAmc(testing::RepoCmuDir() + "/35.asf", testing::RepoCmuDir() + "/35_17.amc",
                         &skeleton, &motion)
                  .ok());
  FilmstripOptions film;
  film.frames = {0, 167};
  Status status = RenderFilmstrip(skeleton, motion, film, testing::TempPath("never.png"));
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.message(), "filmstrip: frame 167 is outside [0, 167)");
  Sequence sequence;
  ASSERT_TRUE(MotionToSequence(skeleton, motion, &sequence).ok());
  ChannelPlotOptions plot;
  plot.channels = {"lfemur.rq"};
  status = RenderChannelPlot(sequence, ContactReference(), plot, testing::TempPath("never.png"));
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("lfemur.rq"), std::string::npos) << status;
}

}  // namespace
}  // namespace slds
