// Tests of experiments/common/gait_synthesis and build/bin/slds_synthesize on a gait
// model built by hand over the shipped skeleton data/cmu/35.asf (PCA of 35_01, two
// oscillating modes), so they need no learned model.
#include "slds/gait/gait_synthesis.h"

#include <cmath>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "slds/base/file_util.h"
#include "slds/estimation/pca.h"
#include "slds/gait/root_motion.h"
#include "slds/mocap/bvh.h"
#include "slds/mocap/motion.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string ReadText(const std::string& path) {
  std::string text;
  EXPECT_TRUE(ReadFileToString(path, &text).ok()) << path;
  return text;
}

// A 2-state oscillator of period `period` frames (slightly damped), mapped to the
// components by C.
AffineStateSpace Oscillator(double period, const Eigen::MatrixXd& C) {
  AffineStateSpace model(2, static_cast<int>(C.rows()));
  const double w = 2 * kPi / period;
  model.A << std::cos(w), -std::sin(w), std::sin(w), std::cos(w);
  model.A *= 0.999;
  model.C = C;
  return model;
}

class SldsSynthesizeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string missing = testing::MissingShippedClip("35_01", &asf_, &amc_);
    if (!missing.empty()) GTEST_SKIP() << missing;
    Skeleton skeleton;
    Motion motion;
    ASSERT_TRUE(ReadAsfAmc(asf_, amc_, &skeleton, &motion).ok());
    std::vector<int> rows;
    for (int c = 0; c < motion.num_channels(); ++c) {
      if (motion.channel_names[c].rfind("root.", 0) == 0) continue;
      model_.channels.push_back(motion.channel_names[c]);
      rows.push_back(c);
    }
    ASSERT_EQ(model_.channels.size(), 56u);
    Eigen::MatrixXd angles(rows.size(), motion.num_frames());
    for (size_t k = 0; k < rows.size(); ++k) angles.row(k) = motion.values.row(rows[k]);
    PcaOptions pca_options;
    pca_options.components = 3;
    Pca pca;
    ASSERT_TRUE(FitPca({angles}, pca_options, &pca).ok());
    model_.pca_mean = pca.mean;
    model_.pca_basis = pca.basis;
    // Components swing by about their standard deviation.
    Eigen::MatrixXd C = Eigen::MatrixXd::Zero(3, 2);
    for (int k = 0; k < 3; ++k) {
      const double sd = std::sqrt(pca.explained_variance[k]);
      C(k, 0) = sd * std::cos(k);
      C(k, 1) = sd * std::sin(k);
    }
    model_.switching.modes.resize(2);
    for (int l = 0; l < 2; ++l) {
      SwitchingMode& mode = model_.switching.modes[l];
      mode.model = Oscillator(135.0, l == 0 ? C : Eigen::MatrixXd(-C));
      mode.initial_states = {Eigen::Vector2d(1, 0), Eigen::Vector2d(0.9, 0.3)};
      mode.length_mean = 67.5;
      mode.length_stddev = 3.0;
    }
    model_.linear = Oscillator(135.0, C);
    model_.linear_x0 = Eigen::Vector2d(1, 0);
    std::mt19937_64 generator(3);
    model_.var = testing::RandomStableSystem(6, 3, &generator);
    model_.var_order = 2;
    model_.mode_events = {"heel_strike:left", "heel_strike:right"};
    model_.training_amc = {amc_};
    model_.training_asf = {asf_};
    model_.root_velocity = Eigen::Vector3d(0.1, 0.0, 0.05);
    model_.root_mean_position = Eigen::Vector3d(1.0, 17.0, -2.0);
    model_.root_mean_orientation = Eigen::Vector3d(-5.0, 30.0, 2.0);
    model_path_ = testing::TempPath("slds_synthesize_model.json");
    ASSERT_TRUE(WriteGaitModel(model_, model_path_).ok());
  }

  // Runs the program with the given seed, writing files with the given stem.
  int RunProgram(const std::string& stem, int seed, int frames, std::string* output) {
    return testing::RunCommand(
        testing::ProgramPath("slds_synthesize") + " --model=" + model_path_ +
            " --frames=" + std::to_string(frames) + " --seed=" + std::to_string(seed) +
            " --amc_out=" + testing::TempPath(stem + ".amc") +
            " --bvh_out=" + testing::TempPath(stem + ".bvh") +
            " --filmstrip_png=" + testing::TempPath(stem + ".png") +
            " --summary_json=" + testing::TempPath(stem + ".json"),
        output);
  }

  // Format version 2: every mode moves the root forward by kStep units per frame at a
  // 30-degree heading (C = 0, d constant) and stands on its own foot (mode 0 left).
  static constexpr double kStep = 0.4;
  void AddRootMotion(GaitModel* model) {
    GaitRootModel& root = model->root_motion;
    root.present = true;
    root.kind = "state";
    Eigen::VectorXd d(6);
    d << kStep, 0.0, 17.0, 0.0, 2.0, -1.0;
    RootOutputMap map;
    map.C = Eigen::MatrixXd::Zero(6, 2);
    map.d = d;
    map.phase_mean = d.replicate(1, 20);
    root.modes = {map, map};
    root.linear = map;
    root.linear.phase_mean.resize(0, 0);
    root.start_position = Eigen::Vector3d(1.0, 17.0, -2.0);
    root.start_heading_deg = 30.0;
    root.floor = Eigen::Vector3d(0.0, 0.0, 0.0);
    root.contact_height_m = 0.05;
    root.contact_speed_mps = 0.5;
    root.stance_height_m = Eigen::Vector2d(0.03, 0.03);
    root.contact_phase = {Eigen::MatrixXd::Zero(2, 20), Eigen::MatrixXd::Zero(2, 20)};
    root.contact_phase[0].row(0).setOnes();
    root.contact_phase[1].row(1).setOnes();
  }

  std::string asf_, amc_, model_path_;
  GaitModel model_;
};

int Row(const Motion& motion, const std::string& name) {
  for (int c = 0; c < motion.num_channels(); ++c) {
    if (motion.channel_names[c] == name) return c;
  }
  return -1;
}

TEST_F(SldsSynthesizeTest, ModelledRootIsIntegratedAndStanceFeetArePlanted) {
  AddRootMotion(&model_);
  std::string error;
  ASSERT_TRUE(model_.IsValid(&error)) << error;
  GaitSynthesisOptions options;
  options.frames = 201;
  options.seed = 5;
  GaitSynthesisResult result;
  const Status status = SynthesizeGait(model_, "", options, &result);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(result.root_source, "modelled");
  ASSERT_TRUE(result.planted);
  // Raw root: the straight line p[t] = p[0] + t kStep (sin 30, cos 30) at height 17.
  const double h = 30.0 * kPi / 180.0;
  const int tx = Row(result.raw_motion, "root.tx"), ty = Row(result.raw_motion, "root.ty"),
            tz = Row(result.raw_motion, "root.tz");
  for (int t = 0; t < 201; ++t) {
    EXPECT_NEAR(result.raw_motion.values(tx, t), 1.0 + t * kStep * std::sin(h), 1e-9);
    EXPECT_NEAR(result.raw_motion.values(tz, t), -2.0 + t * kStep * std::cos(h), 1e-9);
    EXPECT_DOUBLE_EQ(result.raw_motion.values(ty, t), 17.0);
  }
  // Each segment's stance foot (mode l: foot l) is planted for the whole segment, its
  // ball fixed to 1e-9 and at the stance height on the floor (y = 0).
  JointPositions joints;
  ASSERT_TRUE(ComputeJointPositions(result.skeleton, result.motion, &joints).ok());
  std::vector<int> starts = {0};
  for (int s : result.switches) starts.push_back(s);
  starts.push_back(201);
  const int balls[2] = {result.skeleton.BoneIndex("lfoot"), result.skeleton.BoneIndex("rfoot")};
  for (size_t s = 0; s + 1 < starts.size(); ++s) {
    const int foot = result.modes[s];
    const Eigen::Matrix3Xd& ball = joints.positions[balls[foot]];
    for (int t = starts[s]; t < starts[s + 1]; ++t) {
      EXPECT_TRUE(result.contacts(foot, t));
      EXPECT_FALSE(result.contacts(1 - foot, t));
      EXPECT_LT((ball.col(t) - ball.col(starts[s])).cwiseAbs().maxCoeff(), 1e-9) << t;
      EXPECT_NEAR(ball(1, t), 0.03, 1e-9);
    }
  }
  EXPECT_LT(result.planting.max_constraint_error_m, 1e-9);
  EXPECT_GT(result.planting.pose_change_rms_deg, 0.0);
  // The raw feet skate (the root slides at 0.4 units per frame); planted ones do not.
  EXPECT_LT(result.realism.skating_mean_mps, result.raw_realism.skating_mean_mps);
  EXPECT_TRUE(result.has_statistics);
}

TEST_F(SldsSynthesizeTest, ProgramWritesThePlantedMotionAndItsFigures) {
  AddRootMotion(&model_);
  const std::string path = testing::TempPath("slds_synthesize_model_v2.json");
  ASSERT_TRUE(WriteGaitModel(model_, path).ok());
  const std::string stem = testing::TempPath("synth_v2");
  const std::string command = testing::ProgramPath("slds_synthesize") + " --model=" + path +
                              " --frames=180 --seed=2 --amc_out=" + stem + ".amc --raw_amc_out=" +
                              stem + "_raw.amc --comparison_filmstrip_png=" + stem +
                              "_compare.png --foot_plot_png=" + stem + "_feet.png" +
                              " --training_foot_plot_png=" + stem + "_training_feet.png" +
                              " --summary_json=" + stem + ".json";
  std::string output;
  ASSERT_EQ(testing::RunCommand(command, &output), 0) << output;
  GaitSynthesisOptions options;
  options.frames = 180;
  options.seed = 2;
  GaitSynthesisResult result;
  ASSERT_TRUE(SynthesizeGait(model_, "", options, &result).ok());
  Motion planted, raw;
  ASSERT_TRUE(ReadAmc(stem + ".amc", result.skeleton, &planted).ok());
  ASSERT_TRUE(ReadAmc(stem + "_raw.amc", result.skeleton, &raw).ok());
  EXPECT_LT((planted.values - result.motion.values).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_LT((raw.values - result.raw_motion.values).cwiseAbs().maxCoeff(), 1e-4);
  EXPECT_GT((planted.values - raw.values).cwiseAbs().maxCoeff(), 1e-3);
  for (const char* png : {"_compare.png", "_feet.png", "_training_feet.png"}) {
    std::ifstream file(stem + png, std::ios::binary | std::ios::ate);
    EXPECT_GT(static_cast<long>(file.tellg()), 0) << png;
  }
  const nlohmann::json json = testing::ReadJsonOrFail(stem + ".json");
  EXPECT_TRUE(json["planted"].get<bool>());
  EXPECT_NEAR(json["planting"]["switching"]["pose_change_rms_deg"].get<double>(),
              result.planting.pose_change_rms_deg, 1e-12);
  for (const char* which : {"switching", "switching_raw", "linear", "linear_raw", "training_mean"}) {
    ASSERT_TRUE(json["realism"].contains(which)) << which;
    EXPECT_TRUE(json["realism"][which].contains("skate_ratio")) << which;
    EXPECT_TRUE(json["realism"][which].contains("contact_fraction")) << which;
  }
  EXPECT_TRUE(json["gait_statistics"]["switching"].contains("step_time_s"));
  // --write_raw writes the raw motion to --amc_out.
  ASSERT_EQ(testing::RunCommand(testing::ProgramPath("slds_synthesize") + " --model=" + path +
                                    " --frames=180 --seed=2 --write_raw --amc_out=" + stem +
                                    "_written_raw.amc",
                                &output),
            0)
      << output;
  EXPECT_EQ(ReadText(stem + "_written_raw.amc"), ReadText(stem + "_raw.amc"));
}

TEST_F(SldsSynthesizeTest, VersionOneModelUsesTheOldRootRuleAndSaysSo) {
  std::string output;
  ASSERT_EQ(RunProgram("synth_v1", 3, 120, &output), 0) << output;
  EXPECT_NE(output.find("old root rule"), std::string::npos) << output;
  const nlohmann::json json = testing::ReadJsonOrFail(testing::TempPath("synth_v1.json"));
  EXPECT_FALSE(json["planted"].get<bool>());
  EXPECT_NE(json["root_warning"].get<std::string>().find("format_version 1"), std::string::npos);
  EXPECT_EQ(json["root_source"], "regressed");
}

TEST_F(SldsSynthesizeTest, MotionIsThePcaReconstructionOnTheRootPath) {
  GaitSynthesisOptions options;
  options.frames = 201;
  options.seed = 5;
  options.regress_root = false;
  GaitSynthesisResult result;
  const Status status = SynthesizeGait(model_, "", options, &result);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(result.motion.num_frames(), 201);
  EXPECT_EQ(result.missing_channels, 0);
  EXPECT_TRUE(result.motion.Validate(result.skeleton).ok());
  const Eigen::MatrixXd angles = model_.Reconstruct(result.components);
  for (size_t k = 0; k < model_.channels.size(); ++k) {
    int row = -1;
    for (int c = 0; c < result.motion.num_channels(); ++c) {
      if (result.motion.channel_names[c] == model_.channels[k]) row = c;
    }
    ASSERT_GE(row, 0) << model_.channels[k];
    EXPECT_LT((result.motion.values.row(row) - angles.row(k)).cwiseAbs().maxCoeff(), 1e-12);
  }
  // Root: the constant-velocity line from the frame-0 intercept, constant orientation.
  const char* const kRoot[6] = {"root.tx", "root.ty", "root.tz", "root.rx", "root.ry", "root.rz"};
  for (int a = 0; a < 6; ++a) {
    int row = -1;
    for (int c = 0; c < result.motion.num_channels(); ++c) {
      if (result.motion.channel_names[c] == kRoot[a]) row = c;
    }
    ASSERT_GE(row, 0);
    if (a < 3) {
      EXPECT_NEAR(result.motion.values(row, 0), model_.root_mean_position[a], 1e-12);
      EXPECT_NEAR(result.motion.values(row, 200) - result.motion.values(row, 0),
                  200 * model_.root_velocity[a], 1e-9);
    } else {
      EXPECT_NEAR(result.motion.values(row, 37), model_.root_mean_orientation[a - 3], 1e-12);
    }
  }
  // Segments of about 67.5 frames: two or three switches in 201 frames.
  EXPECT_GE(result.switches.size(), 2u);
  EXPECT_LE(result.switches.size(), 3u);
  ASSERT_TRUE(result.has_training);
  ASSERT_TRUE(result.has_linear);
  EXPECT_EQ(result.floor_source, "training");
  EXPECT_EQ(result.realism.floor, result.training_realism.floor);
  EXPECT_GT(result.training_realism.contact_frames, 0);
}

// The root map is a least-squares fit with an intercept on the training clip, so on
// that clip's own components it is at least as close to the true root height and
// orientation as their means are (equality only if the pose explains nothing).
TEST_F(SldsSynthesizeTest, RootMapFitsTheTrainingRootBetterThanItsMean) {
  Skeleton skeleton;
  Motion training;
  ASSERT_TRUE(ReadAsfAmc(asf_, amc_, &skeleton, &training).ok());
  RootMap map;
  ASSERT_TRUE(FitRootMap(model_, training, &map).ok());
  ASSERT_EQ(map.W.rows(), 6);
  ASSERT_EQ(map.W.cols(), model_.components() + 1);
  Eigen::MatrixXd angles(model_.channels.size(), training.num_frames());
  for (size_t k = 0; k < model_.channels.size(); ++k) {
    for (int c = 0; c < training.num_channels(); ++c) {
      if (training.channel_names[c] == model_.channels[k]) angles.row(k) = training.values.row(c);
    }
  }
  Motion rebuilt;
  ASSERT_TRUE(ComponentsToMotion(model_, skeleton, model_.Project(angles), &map, &rebuilt,
                                 nullptr)
                  .ok());
  const int T = training.num_frames();
  for (const char* channel : {"root.ty", "root.rx", "root.ry", "root.rz"}) {
    int row = -1;
    for (int c = 0; c < training.num_channels(); ++c) {
      if (training.channel_names[c] == channel) row = c;
    }
    ASSERT_GE(row, 0);
    // The fit used frames 0 .. T - 2 (the steps need t + 1).
    const Eigen::VectorXd truth = training.values.row(row).head(T - 1).transpose();
    const Eigen::VectorXd fitted = rebuilt.values.row(row).head(T - 1).transpose();
    const double fit_error = (fitted - truth).norm();
    const double mean_error = (truth.array() - truth.mean()).matrix().norm();
    EXPECT_LE(fit_error, mean_error * (1 + 1e-12)) << channel;
  }
  // Horizontal path: starts at the model's frame-0 position.
  EXPECT_NEAR(rebuilt.values(0, 0), model_.root_mean_position[0], 1e-12);
}

TEST_F(SldsSynthesizeTest, ProgramWritesReadableFilesAndIsSeeded) {
  std::string output;
  ASSERT_EQ(RunProgram("synth_a", 7, 240, &output), 0) << output;
  Skeleton skeleton;
  ASSERT_TRUE(ReadAsf(asf_, &skeleton).ok());
  Motion motion;
  const Status status = ReadAmc(testing::TempPath("synth_a.amc"), skeleton, &motion);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(motion.num_frames(), 240);
  BvhMotion bvh;
  ASSERT_TRUE(ReadBvh(testing::TempPath("synth_a.bvh"), &bvh).ok());
  EXPECT_EQ(bvh.num_frames(), 240);
  std::ifstream png(testing::TempPath("synth_a.png"), std::ios::binary | std::ios::ate);
  EXPECT_GT(static_cast<long>(png.tellg()), 0);
  const nlohmann::json json = testing::ReadJsonOrFail(testing::TempPath("synth_a.json"));
  EXPECT_EQ(json["frames"].get<int>(), 240);
  ASSERT_TRUE(json.contains("switches"));
  for (const char* which : {"switching", "linear", "training"}) {
    ASSERT_TRUE(json["realism"].contains(which)) << which;
    EXPECT_TRUE(json["realism"][which].contains("skating_mean_mps"));
    EXPECT_TRUE(json["realism"][which].contains("penetration_mean_m"));
  }
  EXPECT_TRUE(json["ratios_to_training"].contains("switching_skating"));

  // Same seed, same bytes; another seed, another motion.
  ASSERT_EQ(RunProgram("synth_b", 7, 240, &output), 0) << output;
  EXPECT_EQ(ReadText(testing::TempPath("synth_a.amc")), ReadText(testing::TempPath("synth_b.amc")));
  EXPECT_EQ(ReadText(testing::TempPath("synth_a.json")),
            ReadText(testing::TempPath("synth_b.json")));
  ASSERT_EQ(RunProgram("synth_c", 8, 240, &output), 0) << output;
  EXPECT_NE(ReadText(testing::TempPath("synth_a.amc")), ReadText(testing::TempPath("synth_c.amc")));
}

// The cross-fade at the switches: identical outside the first switch_blend_frames of
// each segment, and there (1 - w) times the previous segment continued plus w times the
// new one, so the jump from a segment's last frame into the next shrinks.
TEST_F(SldsSynthesizeTest, SwitchesCrossFadeFromThePreviousSegmentContinued) {
  AddRootMotion(&model_);
  GaitSynthesisOptions options;
  options.frames = 300;
  options.seed = 3;
  options.switch_blend_frames = 0;
  GaitSynthesisResult sharp, blended;
  ASSERT_TRUE(SynthesizeGait(model_, "", options, &sharp).ok());
  options.switch_blend_frames = 12;
  ASSERT_TRUE(SynthesizeGait(model_, "", options, &blended).ok());
  ASSERT_EQ(sharp.switches, blended.switches);
  ASSERT_GE(sharp.switches.size(), 3u);
  std::vector<int> starts = {0};
  for (int t : sharp.switches) starts.push_back(t);
  for (size_t s = 1; s < starts.size(); ++s) {
    const int t0 = starts[s];
    const int previous = t0 - starts[s - 1];
    // The previous segment's own run (the bank state that reproduces it), continued.
    const SwitchingMode& mode = model_.switching.modes[sharp.modes[s - 1]];
    Eigen::MatrixXd continued;
    for (const Eigen::VectorXd& x0 : mode.initial_states) {
      const Eigen::MatrixXd run = Simulate(mode.model, x0, previous + 12);
      if ((run.leftCols(previous) - sharp.components.middleCols(starts[s - 1], previous)).norm() < 1e-9) {
        continued = run;
      }
    }
    ASSERT_EQ(continued.cols(), previous + 12) << "no bank state reproduces segment " << s - 1;
    for (int k = 0; k < 12 && t0 + k < 300; ++k) {
      const double v = (k + 1.0) / 13.0, w = v * v * (3 - 2 * v);
      const Eigen::VectorXd expected = (1 - w) * continued.col(previous + k) + w * sharp.components.col(t0 + k);
      EXPECT_LT((blended.components.col(t0 + k) - expected).cwiseAbs().maxCoeff(), 1e-9) << t0 + k;
    }
    if (s + 1 < starts.size() && starts[s + 1] - t0 > 12) {
      for (int t = t0 + 12; t < starts[s + 1]; ++t) {
        EXPECT_EQ(blended.components.col(t), sharp.components.col(t)) << t;
      }
    }
    const double jump_sharp = (sharp.components.col(t0) - sharp.components.col(t0 - 1)).norm();
    const double jump_blended = (blended.components.col(t0) - blended.components.col(t0 - 1)).norm();
    EXPECT_LT(jump_blended, jump_sharp) << t0;
  }
}

// A version-3 model is enough: with its training files deleted the program still
// synthesizes and scores against the training realism stored in it, while the same
// model without skeleton and reference (a version-2 file) cannot.
TEST_F(SldsSynthesizeTest, RunsFromTheModelFileAloneWithTheTrainingFilesDeleted) {
  AddRootMotion(&model_);
  const std::string asf = testing::TempPath("deleted_35.asf"), amc = testing::TempPath("deleted_35_01.amc");
  ASSERT_TRUE(WriteFileAtomically(asf, ReadText(asf_)).ok());
  ASSERT_TRUE(WriteFileAtomically(amc, ReadText(amc_)).ok());
  model_.training_asf = {asf};
  model_.training_amc = {amc};
  const std::string old_path = testing::TempPath("deleted_model_v2.json");
  ASSERT_TRUE(WriteGaitModel(model_, old_path).ok());
  Skeleton skeleton;
  Motion motion;
  ASSERT_TRUE(ReadAsfAmc(asf, amc, &skeleton, &motion).ok());
  ASSERT_TRUE(ComputeSynthesisReference({skeleton}, {motion}, RealismOptions(), &model_.reference).ok());
  model_.skeleton = skeleton;
  model_.has_skeleton = true;
  const std::string path = testing::TempPath("deleted_model_v3.json");
  ASSERT_TRUE(WriteGaitModel(model_, path).ok());
  // With the files: the reference scores are those of the clip itself.
  std::string output;
  const std::string stem = testing::TempPath("deleted_synth");
  const std::string flags = " --frames=150 --seed=4 --amc_out=" + stem + ".amc --bvh_out=" + stem +
                            ".bvh --summary_json=" + stem + ".json";
  ASSERT_EQ(testing::RunCommand(testing::ProgramPath("slds_synthesize") + " --model=" + path + flags, &output), 0)
      << output;
  const std::string with_files = ReadText(stem + ".amc");
  std::remove(asf.c_str());
  std::remove(amc.c_str());
  ASSERT_FALSE(std::ifstream(amc).good());
  ASSERT_EQ(testing::RunCommand(testing::ProgramPath("slds_synthesize") + " --model=" + path + flags, &output), 0)
      << output;
  EXPECT_EQ(ReadText(stem + ".amc"), with_files);
  const nlohmann::json json = testing::ReadJsonOrFail(stem + ".json");
  EXPECT_EQ(json["reference_source"], "model file");
  EXPECT_FALSE(json.contains("format_warning"));
  ASSERT_TRUE(json["realism"].contains("training"));
  EXPECT_EQ(json["realism"]["training"]["skating_mean_mps"].get<double>(),
            model_.reference.first_clip.skating_mean_mps);
  ASSERT_GE(json["realism_table"].size(), 5u);
  EXPECT_EQ(json["realism_table"][0]["motion"], "training (mean of 1 clips)");
  EXPECT_TRUE(json["realism_table"][1].contains("foot_speed_p99_mps"));
  EXPECT_TRUE(json["realism_table"][1].contains("landing_ankle_height_m"));
  EXPECT_NE(output.find("| motion | skating (m/s)"), std::string::npos) << output;
  // A training figure needs the training file: refused, naming the flag.
  EXPECT_EQ(testing::RunCommand(testing::ProgramPath("slds_synthesize") + " --model=" + path + flags +
                                    " --comparison_filmstrip_png=" + stem + ".png",
                                &output),
            2);
  EXPECT_NE(output.find("--comparison_filmstrip_png"), std::string::npos) << output;
  // The version-2 file warns and then cannot find its skeleton.
  EXPECT_EQ(testing::RunCommand(testing::ProgramPath("slds_synthesize") + " --model=" + old_path + flags, &output), 2);
  EXPECT_NE(output.find("format_version 2 model file without an embedded skeleton"), std::string::npos) << output;
  EXPECT_NE(output.find("deleted_35.asf"), std::string::npos) << output;
}

TEST_F(SldsSynthesizeTest, BadModelFileIsOneLineAndExitTwo) {
  const std::string bad = testing::TempPath("slds_synthesize_bad_model.json");
  ASSERT_TRUE(WriteFileAtomically(bad, "{\"format\": \"slds.gait_model\", \"channels\": 3}\n").ok());
  const std::string amc = testing::TempPath("synth_bad.amc");
  std::remove(amc.c_str());
  std::string output;
  EXPECT_EQ(testing::RunCommand(testing::ProgramPath("slds_synthesize") + " --model=" + bad +
                                    " --amc_out=" + amc,
                                &output),
            2);
  EXPECT_NE(output.find(bad), std::string::npos) << output;
  EXPECT_EQ(std::count(output.begin(), output.end(), '\n'), 1) << output;
  EXPECT_FALSE(std::ifstream(amc).good());
  EXPECT_EQ(testing::RunCommand(testing::ProgramPath("slds_synthesize") +
                                    " --model=/nonexistent/model.json",
                                &output),
            2);
  EXPECT_EQ(testing::RunCommand(testing::ProgramPath("slds_synthesize") + " --model=" +
                                    model_path_ + " --frames=1",
                                &output),
            2);
  EXPECT_NE(output.find("--frames"), std::string::npos) << output;
}

}  // namespace
}  // namespace slds
