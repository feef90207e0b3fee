#include <gtest/gtest.h>

#include "slds/base/file_util.h"
#include "slds/mocap/figures.h"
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

// One animation frame per frame_step frames of the longest panel, a shorter panel
// holding its last frame: gnuplot's gif terminal writes one graphic control extension
// (21 F9 04) per frame.
TEST(MocapFiguresTest, AnimationIsAGifWithOneFramePerStep) {
  Skeleton skeleton;
  Motion run, walk;
  ASSERT_TRUE(ReadAsfAmc(testing::RepoCmuDir() + "/35.asf", testing::RepoCmuDir() + "/35_17.amc",
                         &skeleton, &run)
                  .ok());
  ASSERT_TRUE(ReadAmc(testing::RepoCmuDir() + "/35_01.amc", skeleton, &walk).ok());
  ASSERT_GT(walk.num_frames(), run.num_frames());
  const std::string gif = testing::TempPath("35_animation.gif");
  std::remove(gif.c_str());
  AnimationOptions options;
  options.frame_step = 40;
  options.title = "run and walk";
  const Eigen::Vector3d floor = Eigen::Vector3d::Zero();
  Status status = RenderAnimation({{&skeleton, &run, floor, "run"}, {&skeleton, &walk, floor, "walk"}},
                                  options, gif);
  ASSERT_TRUE(status.ok()) << status;
  std::string contents;
  ASSERT_TRUE(ReadFileToString(gif, &contents).ok());
  ASSERT_EQ(contents.rfind("GIF89a", 0), 0u);
  // Walk the GIF's blocks (header, screen descriptor, colour table, then extensions and
  // images of length-prefixed sub-blocks up to the trailer 0x3B), counting images.
  const auto byte = [&contents](size_t i) { return static_cast<unsigned char>(contents.at(i)); };
  size_t at = 13 + ((byte(10) & 0x80) ? 3u << ((byte(10) & 7) + 1) : 0u);
  const auto skip_sub_blocks = [&](size_t i) {
    while (byte(i) != 0) i += byte(i) + 1;
    return i + 1;
  };
  int frames = 0;
  while (byte(at) != 0x3B) {
    if (byte(at) == 0x21) {
      at = skip_sub_blocks(at + 2);
    } else {
      ASSERT_EQ(byte(at), 0x2C) << "unexpected block at byte " << at;
      const unsigned char flags = byte(at + 9);
      at += 10 + ((flags & 0x80) ? 3u << ((flags & 7) + 1) : 0u) + 1;  // + LZW code size
      at = skip_sub_blocks(at);
      ++frames;
    }
  }
  EXPECT_EQ(frames, (walk.num_frames() + 39) / 40);
  options.frame_step = 0;
  EXPECT_FALSE(RenderAnimation({{&skeleton, &run, floor, "run"}}, options, gif).ok());
  EXPECT_FALSE(RenderAnimation({}, AnimationOptions(), gif).ok());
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
