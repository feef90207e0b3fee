#include "slds/gait/gait_data.h"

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

}  // namespace
}  // namespace slds
