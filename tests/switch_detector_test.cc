#include "slds/detection/switch_detector.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "slds/mocap/bvh.h"
#include "slds/mocap/motion.h"
#include "slds/models/passive_walker.h"
#include "slds/models/sequence.h"
#include "tests/testing/switching_benchmark_data.h"

namespace slds {
namespace {

// The shared data folder: $SLDS_SHARED_DATA if set (a worktree whose ../shared is
// absent), else ../shared/data next to the source tree; empty if neither exists.
std::string SharedDataDir() {
  const char* override_dir = std::getenv("SLDS_SHARED_DATA");
  const std::string dir = override_dir != nullptr
                              ? std::string(override_dir)
                              : std::string(SLDS_SOURCE_DIR) + "/../shared/data";
  return std::filesystem::is_directory(dir) ? dir : std::string();
}

// The benchmark's data (benchmarks/detection_benchmark.cc) as a sequence.
Sequence BenchmarkData(int m, int T, unsigned seed) {
  std::srand(seed);
  Sequence sequence;
  sequence.samples = testing::SwitchingBenchmarkData(m, T);
  for (int c = 0; c < m; ++c) sequence.channel_names.push_back("y" + std::to_string(c));
  return sequence;
}

// Robust detection on the residual path, with the refits downdated (the default) and
// re-factored (max_downdate_share = 0, the former computation): the same switches, the
// same fallback, thresholds equal to rounding. Returns the refits that were downdated.
int ExpectSameSwitches(const Sequence& sequence, SwitchDetectorOptions options,
                       const std::string& what) {
  options.use_gait_cues = false;
  SwitchDetection downdated, refactored;
  EXPECT_TRUE(DetectSwitches(sequence, options, &downdated).ok()) << what;
  options.residual.max_downdate_share = 0.0;
  EXPECT_TRUE(DetectSwitches(sequence, options, &refactored).ok()) << what;
  EXPECT_EQ(downdated.switches, refactored.switches) << what;
  EXPECT_EQ(downdated.fell_back, refactored.fell_back) << what;
  EXPECT_NEAR(downdated.threshold, refactored.threshold, 1e-9 * refactored.threshold) << what;
  EXPECT_EQ(downdated.refits, refactored.refits) << what;
  EXPECT_EQ(refactored.refits_downdated, 0) << what;
  return downdated.refits_downdated;
}

TEST(SwitchDetectorTest, DowndatedRefitsGiveTheSameSwitchesOnBenchmarkData) {
  int downdated = 0;
  for (int m : {4, 8}) {
    for (int T : {1000, 20000, 100000, 1000000}) {
      if (m == 8 && T == 1000000) continue;  // the benchmark's size, once
      SwitchDetectorOptions options;
      downdated += ExpectSameSwitches(BenchmarkData(m, T, 7 + T + m), options,
                                      "m " + std::to_string(m) + " T " + std::to_string(T));
    }
  }
  EXPECT_GT(downdated, 0);  // the comparison is not between two re-factorings
}

TEST(SwitchDetectorTest, DowndatedRefitsGiveTheSameSwitchesOnThePassiveWalker) {
  int downdated = 0;
  for (bool linearized : {false, true}) {
    for (double snr_db : {std::numeric_limits<double>::infinity(), 60.0, 50.0, 40.0, 30.0}) {
      for (uint64_t seed = 1001; seed <= 1010; ++seed) {
        if (std::isinf(snr_db) && seed > 1001) break;
        PassiveWalkerOptions walker;
        walker.slope = 0.009;
        walker.steps = 20;
        walker.snr_db = snr_db;
        walker.seed = seed;
        PassiveWalkerData data;
        ASSERT_TRUE((linearized ? SimulateLinearizedWalker(walker, &data)
                                : SimulatePassiveWalker(walker, &data))
                        .ok());
        SwitchDetectorOptions options;
        options.residual.block_rows = linearized ? 4 : 3;
        downdated += ExpectSameSwitches(
            data.sequence, options,
            std::string(linearized ? "linearized" : "nonlinear") + " walker, " +
                std::to_string(snr_db) + " dB, seed " + std::to_string(seed));
      }
    }
  }
  EXPECT_GT(downdated, 0);
}

// The cadence chain's ends: with chain_end_slack each end's spacing to its neighbour is
// within that fraction of the median spacing; without it the 40 dB walker keeps ends
// that are not (chained noise near the record's ends), so the rule is what holds them.
TEST(SwitchDetectorTest, ChainEndsKeepTheCadence) {
  int loose_ends = 0;
  for (uint64_t seed = 1001; seed <= 1010; ++seed) {
    PassiveWalkerOptions walker;
    walker.steps = 20;
    walker.snr_db = 40.0;
    walker.seed = seed;
    PassiveWalkerData data;
    ASSERT_TRUE(SimulatePassiveWalker(walker, &data).ok());
    for (double slack : {0.2, 0.0}) {
      SwitchDetectorOptions options;
      options.chain_end_slack = slack;
      SwitchDetection detection;
      ASSERT_TRUE(DetectSwitches(data.sequence, options, &detection).ok());
      ASSERT_FALSE(detection.fell_back) << seed;
      const std::vector<int>& s = detection.switches;
      ASSERT_GE(s.size(), 3u) << seed;
      std::vector<double> spacings;
      for (size_t k = 1; k < s.size(); ++k) spacings.push_back(s[k] - s[k - 1]);
      std::sort(spacings.begin(), spacings.end());
      const double median = spacings.size() % 2 == 1
                                ? spacings[spacings.size() / 2]
                                : 0.5 * (spacings[spacings.size() / 2 - 1] +
                                         spacings[spacings.size() / 2]);
      const double front = std::abs(s[1] - s[0] - median);
      const double back = std::abs(s[s.size() - 1] - s[s.size() - 2] - median);
      if (slack > 0.0) {
        EXPECT_LE(front, slack * median + 1e-9) << seed;
        EXPECT_LE(back, slack * median + 1e-9) << seed;
      } else {
        loose_ends += (front > 0.2 * median) + (back > 0.2 * median);
      }
    }
  }
  EXPECT_GT(loose_ends, 0);
  SwitchDetectorOptions options;
  options.chain_end_slack = -0.1;
  std::string error;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("chain_end_slack"), std::string::npos) << error;
}

TEST(SwitchDetectorTest, DowndatedRefitsGiveTheSameSwitchesOnMotionCapture) {
  const std::string shared = SharedDataDir();
  if (shared.empty()) GTEST_SKIP() << "../shared/data (or $SLDS_SHARED_DATA) is absent";
  int clips = 0;
  // CMU: the four leg angles through the residual path (not the gait cues).
  for (const std::string folder : {"cmu", "cmu_more"}) {
    const std::string dir = shared + "/" + folder;
    if (!std::filesystem::is_directory(dir)) continue;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      if (entry.path().extension() != ".amc") continue;
      const std::string name = entry.path().stem().string();
      const std::string subject = name.substr(0, name.find('_'));
      Skeleton skeleton;
      Motion motion;
      ASSERT_TRUE(ReadAsfAmc(dir + "/" + subject + ".asf", entry.path().string(), &skeleton,
                             &motion)
                      .ok())
          << name;
      Sequence sequence;
      ASSERT_TRUE(MotionToSequence(skeleton, motion, &sequence).ok()) << name;
      for (int rank : {0, 8}) {
        SwitchDetectorOptions options;
        options.channels = options.gait_channels;
        options.residual.rank = rank;
        ExpectSameSwitches(sequence, options, name + " rank " + std::to_string(rank));
      }
      ++clips;
    }
  }
  // Bandai BVH: the three rotations of both thighs and shanks (m = 12).
  const std::string bandai = shared + "/bandai";
  if (std::filesystem::is_directory(bandai)) {
    for (const auto& entry : std::filesystem::directory_iterator(bandai)) {
      if (entry.path().extension() != ".bvh") continue;
      BvhMotion bvh;
      ASSERT_TRUE(ReadBvh(entry.path().string(), &bvh).ok()) << entry.path();
      Sequence sequence;
      sequence.sample_rate_hz = 1.0 / bvh.frame_time;
      int row = 0;
      std::vector<int> rows;
      for (const BvhJoint& joint : bvh.joints) {
        for (BvhChannel channel : joint.channels) {
          const bool leg = joint.name.rfind("UpperLeg", 0) == 0 ||
                           joint.name.rfind("LowerLeg", 0) == 0;
          if (leg && channel >= BvhChannel::kXrotation) {
            rows.push_back(row);
            sequence.channel_names.push_back(joint.name + "." + std::to_string(row));
          }
          ++row;
        }
      }
      ASSERT_EQ(rows.size(), 12u) << entry.path();
      sequence.samples.resize(12, bvh.num_frames());
      for (int k = 0; k < 12; ++k) sequence.samples.row(k) = bvh.values.row(rows[k]);
      ExpectSameSwitches(sequence, SwitchDetectorOptions(), entry.path().filename().string());
      ++clips;
    }
  }
  EXPECT_GT(clips, 0);
}

}  // namespace
}  // namespace slds
