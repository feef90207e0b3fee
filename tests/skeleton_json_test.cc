#include "slds/mocap/skeleton_json.h"

#include <cmath>
#include <fstream>
#include <limits>

#include <gtest/gtest.h>

#include "slds/mocap/kinematics.h"
#include "slds/mocap/motion.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

void ExpectSameSkeleton(const Skeleton& a, const Skeleton& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.mass_unit, b.mass_unit);
  EXPECT_EQ(a.length_unit, b.length_unit);
  EXPECT_EQ(a.angles_in_degrees, b.angles_in_degrees);
  EXPECT_EQ(a.root_position, b.root_position);
  EXPECT_EQ(a.parents_first, b.parents_first);
  ASSERT_EQ(a.num_bones(), b.num_bones());
  for (int i = 0; i < a.num_bones(); ++i) {
    const Bone &x = a.bones[i], &y = b.bones[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.direction, y.direction) << x.name;
    EXPECT_EQ(x.length, y.length) << x.name;
    EXPECT_EQ(x.axis, y.axis) << x.name;
    EXPECT_EQ(x.axis_order, y.axis_order);
    EXPECT_EQ(x.dofs, y.dofs);
    EXPECT_EQ(x.limits, y.limits) << x.name;
    EXPECT_EQ(x.parent, y.parent);
    EXPECT_EQ(x.children, y.children);
  }
}

TEST(SkeletonJsonTest, TheShippedSkeletonRoundTripsExactly) {
  const std::string asf = testing::RepoCmuDir() + "/35.asf";
  if (!std::ifstream(asf).good()) GTEST_SKIP() << "data/cmu/35.asf missing from the repository";
  Skeleton skeleton;
  ASSERT_TRUE(ReadAsf(asf, &skeleton).ok());
  // An unbounded limit (JSON has no infinity) survives as "inf".
  skeleton.bones[2].limits[0].second = std::numeric_limits<double>::infinity();
  // Through text, as in a model file (nlohmann prints doubles exactly).
  const nlohmann::json json = nlohmann::json::parse(SkeletonToJson(skeleton).dump());
  Skeleton copy;
  const Status status = SkeletonFromJson(json, "test", &copy);
  ASSERT_TRUE(status.ok()) << status.message();
  ExpectSameSkeleton(skeleton, copy);
  EXPECT_EQ(copy.ChannelNames(), skeleton.ChannelNames());
}

// A BVH-derived skeleton keeps its source and root joint name (synthesis writes BVH on
// it and finds its skeleton map by the joint names); files without the fields read as ASF.
TEST(SkeletonJsonTest, BvhSourceAndRootNameRoundTrip) {
  const std::string asf = testing::RepoCmuDir() + "/35.asf";
  if (!std::ifstream(asf).good()) GTEST_SKIP() << "data/cmu/35.asf missing from the repository";
  Skeleton skeleton;
  ASSERT_TRUE(ReadAsf(asf, &skeleton).ok());
  skeleton.source = SkeletonSource::kBvh;
  skeleton.root_name = "Hips";
  Skeleton copy;
  ASSERT_TRUE(SkeletonFromJson(nlohmann::json::parse(SkeletonToJson(skeleton).dump()), "test", &copy).ok());
  EXPECT_EQ(copy.source, SkeletonSource::kBvh);
  EXPECT_EQ(copy.root_name, "Hips");
  EXPECT_EQ(copy.BoneIndex("Hips"), 0);
  nlohmann::json old = SkeletonToJson(skeleton);
  old.erase("source");
  old.erase("root_name");
  ASSERT_TRUE(SkeletonFromJson(old, "test", &copy).ok());
  EXPECT_EQ(copy.source, SkeletonSource::kAsf);
  EXPECT_EQ(copy.root_name, "root");
  old["source"] = "fbx";
  EXPECT_FALSE(SkeletonFromJson(old, "test", &copy).ok());
}

TEST(SkeletonJsonTest, BadFieldsAreNamed) {
  const std::string asf = testing::RepoCmuDir() + "/35.asf";
  if (!std::ifstream(asf).good()) GTEST_SKIP() << "data/cmu/35.asf missing from the repository";
  Skeleton skeleton;
  ASSERT_TRUE(ReadAsf(asf, &skeleton).ok());
  const nlohmann::json good = SkeletonToJson(skeleton);
  Skeleton copy;
  nlohmann::json bad = good;
  bad["bones"][3]["dofs"][0] = "rw";
  Status status = SkeletonFromJson(bad, "m.json: skeleton", &copy);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("m.json: skeleton: field bones[3].dofs"), std::string::npos) << status.message();
  bad = good;
  bad["bones"][4]["parent"] = 400;
  status = SkeletonFromJson(bad, "m.json: skeleton", &copy);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("bones[4].parent"), std::string::npos) << status.message();
  bad = good;
  bad["bones"][1]["name"] = bad["bones"][2]["name"];  // two bones of one name
  status = SkeletonFromJson(bad, "m.json: skeleton", &copy);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("repeated name"), std::string::npos) << status.message();
  bad = good;
  bad.erase("length_unit");
  status = SkeletonFromJson(bad, "m.json: skeleton", &copy);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("field length_unit: missing"), std::string::npos) << status.message();
}

}  // namespace
}  // namespace slds
