#include "slds/gait/gait_data.h"

#include <algorithm>

#include <gtest/gtest.h>

#include "tests/testing/test_util.h"

namespace slds {
namespace {

TEST(GaitDataTest, DataDirListsEveryTrialWithItsSubjectSkeleton) {
  std::vector<ClipSpec> specs;
  ASSERT_TRUE(ResolveClipSpecs("", "", testing::RepoCmuDir(), &specs).ok());
  ASSERT_EQ(specs.size(), 7u);
  EXPECT_EQ(specs[0].name, "35_01");
  EXPECT_EQ(specs[6].name, "35_19");
  EXPECT_NE(specs[3].asf_path.find("35.asf"), std::string::npos);
}

TEST(GaitDataTest, ShardsPartitionTheList) {
  std::vector<ClipSpec> specs;
  ASSERT_TRUE(ResolveClipSpecs("", "", testing::RepoCmuDir(), &specs).ok());
  size_t total = 0;
  for (int shard = 0; shard < 3; ++shard) total += SelectShard(specs, shard, 3).size();
  EXPECT_EQ(total, specs.size());
  EXPECT_EQ(SelectShard(specs, 1, 3)[0].name, specs[1].name);
  EXPECT_EQ(SelectShard(specs, 1, 3)[1].name, specs[4].name);
}

TEST(GaitDataTest, LoadsAClipWithItsAnglesAndReference) {
  std::vector<ClipSpec> specs;
  ASSERT_TRUE(ResolveClipSpecs(testing::RepoCmuDir() + "/35_01.amc", "", "", &specs).ok());
  GaitClip clip;
  const Status status = LoadGaitClip(specs[0], &clip);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(clip.num_frames(), 358);  // SOURCES.md
  EXPECT_EQ(clip.angle_names.size(), 56u);
  for (const std::string& name : clip.angle_names) EXPECT_NE(name.rfind("root.", 0), 0u);
  const Eigen::MatrixXd legs = DetectionChannels(clip);
  EXPECT_EQ(legs.rows(), 4);
  EXPECT_GE(ReferenceHeelStrikes(clip).size(), 4u);
}

TEST(GaitDataTest, BadFlagsAreReported) {
  std::vector<ClipSpec> specs;
  Status status = ResolveClipSpecs("a.amc", "", "dir", &specs);
  EXPECT_NE(status.message().find("not both"), std::string::npos);
  status = ResolveClipSpecs("", "", "", &specs);
  EXPECT_NE(status.message().find("no clips given"), std::string::npos);
  status = ResolveClipSpecs("/nonexistent/07_01.amc", "", "", &specs);
  EXPECT_NE(status.message().find("/nonexistent/07_01.amc: no such file"), std::string::npos);
  status = ResolveClipSpecs("", "", "/nonexistent_dir", &specs);
  EXPECT_NE(status.message().find("not a directory"), std::string::npos);
  const std::string lonely = testing::TempPath("99_01.amc");
  FILE* file = std::fopen(lonely.c_str(), "w");
  std::fclose(file);
  status = ResolveClipSpecs(lonely, "", "", &specs);
  EXPECT_NE(status.message().find("99.asf: no such file"), std::string::npos) << status.message();
}

TEST(GaitDataTest, FramesAtRateKeepsTheCmuCountsAt120Hz) {
  // CMU results stay bit for bit: every 120 Hz count is returned as it is.
  for (int frames : {0, 1, 3, 5, 8, 10, 360}) EXPECT_EQ(FramesAtRate(frames, 120.0, 0), frames);
  EXPECT_EQ(FramesAtRate(10, 30.0, 0), 3);   // 83 ms: 2.5 frames rounds up
  EXPECT_EQ(FramesAtRate(8, 30.0, 2), 2);
  EXPECT_EQ(FramesAtRate(3, 30.0, 1), 1);    // never below the minimum
  EXPECT_EQ(FramesAtRate(5, 60.0, 0), 3);
  EXPECT_EQ(CheckSameRate({"a.amc", "b.bvh"}, {120.0, 30.0}).message(),
            "b.bvh: 30 Hz, but a.amc is at 120 Hz (clips of one run must share a frame rate; "
            "resample them first)");
  EXPECT_TRUE(CheckSameRate({"a.amc", "b.amc"}, {120.0, 120.0}).ok());
}

TEST(GaitDataTest, BvhClipsLoadWithTheirSkeletonMapAndRate) {
  const std::string dir = testing::SharedBandaiDir();
  SLDS_SKIP_IF_EMPTY(dir, "../shared/data/bandai");
  std::vector<ClipSpec> specs;
  ASSERT_TRUE(ResolveClipSpecs("", "", dir, &specs).ok());
  ASSERT_EQ(specs.size(), 14u);  // SOURCES.md: 14 BVH files
  EXPECT_TRUE(specs[0].is_bvh());
  EXPECT_TRUE(specs[0].asf_path.empty());
  GaitClip clip;
  const Status status = LoadGaitClip(specs[0], &clip);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_EQ(clip.map.name, "bandai");
  EXPECT_EQ(clip.sample_rate_hz, 30.0);
  EXPECT_EQ(clip.angles.rows(), 60);  // 20 non-root joints x 3 rotations (Hips is root.*)
  EXPECT_GT(ReferenceHeelStrikes(clip).size(), 3u);
  const Eigen::MatrixXd legs = DetectionChannels(clip);
  ASSERT_EQ(legs.rows(), 4);
  const auto row = [&](const std::string& name) {
    return std::find(clip.angle_names.begin(), clip.angle_names.end(), name) - clip.angle_names.begin();
  };
  EXPECT_EQ(legs.row(2), clip.angles.row(row("LowerLeg_L.ry")));
  // --asf names the skeleton of .amc clips only.
  EXPECT_EQ(ResolveClipSpecs(dir + "/walk_normal_001.bvh", "", "", &specs, "map.json").ok(), true);
  EXPECT_EQ(specs[0].skeleton_map, "map.json");
}

}  // namespace
}  // namespace slds
