// The programs on BVH clips (issue 22): slds_detect on the Bandai-Namco walks and runs,
// slds_learn + slds_synthesize writing a BVH on the Bandai skeleton (read back by the
// library and by an independent reader, tests/testing/bvh_check.py), mixed frame rates
// refused, and a quoted CSV header reading as the same channels.
#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "slds/base/file_util.h"
#include "slds/gait/detection_input.h"
#include "slds/mocap/bvh.h"
#include "slds/mocap/skeleton_map.h"
#include "slds/models/sequence_io.h"
#include "tests/mocap_test_edit.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

// Pooled F1 of slds_detect's heel strikes against the kinematic reference, at the given
// tolerance, over clips whose names start with prefix.
double PooledF1(const std::string& dir, const std::string& prefix, int tolerance) {
  double tp = 0, detected = 0, reference = 0;
  for (const char* style : {"normal_001", "normal_002", "normal_003", "youthful_001",
                            "youthful_002", "masculine_001", "masculine_002"}) {
    const std::string clip = dir + "/" + prefix + style + ".bvh";
    if (!std::filesystem::exists(clip)) continue;
    const std::string json = testing::TempPath("bandai_" + prefix + style + ".json");
    std::string output;
    EXPECT_EQ(testing::RunCommand(testing::ProgramPath("slds_detect") + " --input=" + clip +
                                      " --tolerance=" + std::to_string(tolerance) +
                                      " --summary_json=" + json,
                                  &output),
              0)
        << output;
    const nlohmann::json summary = testing::ReadJsonOrFail(json);
    EXPECT_EQ(summary["sample_rate_hz"].get<double>(), 30.0);
    const double n = summary["switches"].size(), r = summary["reference"].size();
    tp += summary["score"]["precision"].get<double>() * n;
    detected += n;
    reference += r;
  }
  const double precision = tp / detected, recall = tp / reference;
  return 2 * precision * recall / (precision + recall);
}

TEST(BvhProgramsTest, BandaiContactsMatchTheKinematicHeelStrikes) {
  const std::string dir = testing::SharedBandaiDir();
  SLDS_SKIP_IF_EMPTY(dir, "../shared/data/bandai");
  // Issue 22's targets, no per-file flags: walks at +-1 frame, runs at +-2 (measured
  // 0.974 and 0.989).
  EXPECT_GE(PooledF1(dir, "walk_", 1), 0.95);
  EXPECT_GE(PooledF1(dir, "run_", 2), 0.90);
}

TEST(BvhProgramsTest, SynthesisFromBandaiWalksWritesBvhOnTheirSkeleton) {
  const std::string dir = testing::SharedBandaiDir();
  SLDS_SKIP_IF_EMPTY(dir, "../shared/data/bandai");
  const std::string model = testing::TempPath("bandai_model.json");
  const std::string synth = testing::TempPath("bandai_synth.bvh");
  std::string output;
  ASSERT_EQ(testing::RunCommand(testing::ProgramPath("slds_learn") + " --inputs=" + dir +
                                    "/walk_normal_001.bvh," + dir + "/walk_normal_002.bvh," +
                                    dir + "/walk_youthful_001.bvh --model_out=" + model,
                                &output),
            0)
      << output;
  ASSERT_EQ(testing::RunCommand(testing::ProgramPath("slds_synthesize") + " --model=" + model +
                                    " --frames=300 --bvh_out=" + synth,
                                &output),
            0)
      << output;
  // The library's reader: 300 frames at 30 Hz on the training skeleton.
  BvhMotion bvh, source;
  ASSERT_TRUE(ReadBvh(synth, &bvh).ok());
  ASSERT_TRUE(ReadBvh(dir + "/walk_normal_001.bvh", &source).ok());
  EXPECT_EQ(bvh.num_frames(), 300);
  EXPECT_NEAR(bvh.frame_time, 1.0 / 30.0, 1e-9);
  ASSERT_EQ(bvh.joints.size() + 1, source.joints.size());  // joint_Root (identity) dropped
  for (size_t j = 0; j < bvh.joints.size(); ++j) {
    EXPECT_EQ(bvh.joints[j].name, source.joints[j + 1].name);
  }
  Skeleton skeleton;
  Motion motion;
  ASSERT_TRUE(ReadBvhClip(synth, BvhSkeletonOptions(), &skeleton, &motion, nullptr).ok());
  SkeletonMap map;
  ASSERT_TRUE(FindSkeletonMap(skeleton, &map).ok());
  EXPECT_EQ(map.name, "bandai");
  // An independent reader (python3, its own parser and forward kinematics).
  std::vector<Eigen::Matrix3Xd> joints, sites;
  ComputeBvhPositions(bvh, &joints, &sites);
  int foot = -1;
  for (size_t j = 0; j < bvh.joints.size(); ++j) {
    if (bvh.joints[j].name == "Foot_L") foot = static_cast<int>(j);
  }
  ASSERT_GE(foot, 0);
  const std::string checked = testing::TempPath("bandai_synth_check.json");
  if (testing::RunCommand("python3 -c 'import json, math'") != 0) GTEST_SKIP() << "no python3";
  ASSERT_EQ(testing::RunCommand("python3 " + std::string(SLDS_SOURCE_DIR) +
                                    "/tests/testing/bvh_check.py " + synth + " Foot_L 150 > " + checked,
                                &output),
            0)
      << output;
  const nlohmann::json outside = testing::ReadJsonOrFail(checked);
  EXPECT_EQ(outside["frames"].get<int>(), 300);
  EXPECT_NEAR(outside["frame_time"].get<double>(), 1.0 / 30.0, 1e-9);
  EXPECT_EQ(outside["joints"].size(), bvh.joints.size());
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(outside["position"][a].get<double>(), joints[foot](a, 150), 1e-6);
  }
  // AMC needs an ASF skeleton.
  EXPECT_EQ(testing::RunCommand(testing::ProgramPath("slds_synthesize") + " --model=" + model +
                                    " --frames=30 --amc_out=" + testing::TempPath("x.amc"),
                                &output),
            2);
  EXPECT_NE(output.find("--amc_out: the model's training skeleton is a BVH one"), std::string::npos)
      << output;
}

TEST(BvhProgramsTest, ClipsOfDifferentRatesAreRefused) {
  const std::string dir = testing::SharedBandaiDir();
  SLDS_SKIP_IF_EMPTY(dir, "../shared/data/bandai");
  std::string text;
  ASSERT_TRUE(ReadFileToString(dir + "/walk_normal_002.bvh", &text).ok());
  const std::string fast = testing::TempPath("walk_60hz.bvh");
  ASSERT_TRUE(WriteFileAtomically(fast, testing::Replace(text, "Frame Time:\t0.0333333",
                                                         "Frame Time:\t0.0166667"))
                  .ok());
  std::string output;
  EXPECT_EQ(testing::RunCommand(testing::ProgramPath("slds_learn") + " --inputs=" + dir +
                                    "/walk_normal_001.bvh," + fast + " --model_out=" +
                                    testing::TempPath("mixed.json"),
                                &output),
            2);
  EXPECT_NE(output.find(fast + ": 60 Hz, but " + dir +
                        "/walk_normal_001.bvh is at 30 Hz (clips of one run must share a frame "
                        "rate; resample them first)"),
            std::string::npos)
      << output;
}

TEST(BvhProgramsTest, QuotedCsvHeaderKeepsTheGaitCues) {
  // R's write.csv of 35_01's four leg angles: the same heel strikes as the plain CSV
  // (before, the quoted names turned the gait cues off: 14 switches instead of 6).
  DetectionInputOptions options;
  options.input = testing::RepoCmuDir() + "/35_01.amc";
  options.asf = testing::RepoCmuDir() + "/35.asf";
  DetectionInput input;
  ASSERT_TRUE(ReadDetectionInput(options, &input).ok());
  Sequence legs;
  ASSERT_TRUE(input.sequence.SelectChannels(input.gait_channels, &legs).ok());
  const std::string plain = testing::TempPath("35_01_legs.csv");
  ASSERT_TRUE(WriteSequenceCsv(legs, plain).ok());
  std::string text;
  ASSERT_TRUE(ReadFileToString(plain, &text).ok());
  std::string quoted_text = "\"\",\"lfemur.rx\",\"rfemur.rx\",\"ltibia.rx\",\"rtibia.rx\"\n";
  std::string body = text.substr(text.find('\n') + 1);
  for (size_t line = 0, start = 0; start < body.size(); ++line) {
    const size_t end = body.find('\n', start);
    quoted_text += "\"" + std::to_string(line + 1) + "\"," + body.substr(start, end - start) + "\n";
    start = end + 1;
  }
  const std::string quoted = testing::TempPath("35_01_legs_r.csv");
  ASSERT_TRUE(WriteFileAtomically(quoted, quoted_text).ok());
  nlohmann::json summaries[2];
  const std::string paths[2] = {plain, quoted};
  for (int i = 0; i < 2; ++i) {
    const std::string json = testing::TempPath("35_01_legs_" + std::to_string(i) + ".json");
    std::string output;
    ASSERT_EQ(testing::RunCommand(testing::ProgramPath("slds_detect") + " --input=" + paths[i] +
                                      " --summary_json=" + json,
                                  &output),
              0)
        << output;
    summaries[i] = testing::ReadJsonOrFail(json);
  }
  EXPECT_TRUE(summaries[1]["used_gait_cues"].get<bool>());
  EXPECT_EQ(summaries[1]["switches"], summaries[0]["switches"]);
  EXPECT_EQ(summaries[0]["switches"].size(), 6u);
}

}  // namespace
}  // namespace slds
