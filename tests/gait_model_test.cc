#include "slds/gait/gait_model.h"

#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "slds/base/file_util.h"
#include "slds/models/model_io.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

GaitModel SmallModel() {
  std::mt19937_64 generator(1);
  GaitModel model;
  model.channels = {"a.rx", "b.rx", "c.rz"};
  model.pca_mean = Eigen::Vector3d(1, 2, 3);
  Eigen::MatrixXd basis = Eigen::MatrixXd::Zero(3, 2);
  basis(0, 0) = 1;
  basis(2, 1) = 1;
  model.pca_basis = basis;
  model.switching.modes.resize(2);
  for (int l = 0; l < 2; ++l) {
    model.switching.modes[l].model = testing::RandomStableSystem(3, 2, &generator);
    model.switching.modes[l].initial_states = {Eigen::Vector3d(l, 1, 2)};
    model.switching.modes[l].length_mean = 60 + l;
    model.switching.modes[l].length_stddev = 2;
  }
  model.linear = testing::RandomStableSystem(3, 2, &generator);
  model.linear_x0 = Eigen::Vector3d(0.5, 0, 0);
  model.var = testing::RandomStableSystem(4, 2, &generator);
  model.var_order = 2;
  model.mode_events = {"heel_strike:left", "heel_strike:right"};
  model.training_amc = {"x.amc"};
  model.training_asf = {"x.asf"};
  model.root_velocity = Eigen::Vector3d(0.1, 0, 0.2);
  return model;
}

// SmallModel with root outputs and a contact schedule (format version 2).
GaitModel SmallModelWithRoot() {
  GaitModel model = SmallModel();
  GaitRootModel& root = model.root_motion;
  root.present = true;
  root.kind = "phase";
  for (int l = 0; l < 2; ++l) {
    RootOutputMap map;
    map.C = Eigen::MatrixXd::Constant(6, 3, 0.1 * (l + 1));
    map.d = Eigen::VectorXd::LinSpaced(6, 1.0, 6.0);
    map.phase_mean = Eigen::MatrixXd::Constant(6, 4, l);
    root.modes.push_back(map);
    root.contact_phase.push_back(Eigen::MatrixXd::Constant(2, 4, 0.25 * (l + 1)));
  }
  root.linear.C = Eigen::MatrixXd::Constant(6, 3, -0.5);
  root.linear.d = Eigen::VectorXd::Constant(6, 2.0);
  root.start_position = Eigen::Vector3d(1, 2, 3);
  root.start_heading_deg = -170.0;
  root.floor = Eigen::Vector3d(0.01, 0.001, 0.0);
  root.contact_height_m = 0.04;
  root.contact_speed_mps = 0.45;
  root.stance_height_m = Eigen::Vector2d(0.03, 0.032);
  return model;
}

TEST(GaitModelTest, RootMotionRoundTripsAsVersionTwo) {
  const GaitModel model = SmallModelWithRoot();
  const std::string path = testing::TempPath("gait_model_v2.json");
  ASSERT_TRUE(WriteGaitModel(model, path).ok());
  nlohmann::json json;
  ASSERT_TRUE(ReadJsonFile(path, &json).ok());
  EXPECT_EQ(json["format_version"].get<int>(), 2);
  GaitModel loaded;
  const Status status = ReadGaitModel(path, &loaded);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_TRUE(loaded.root_warning.empty());
  const GaitRootModel& root = loaded.root_motion;
  ASSERT_TRUE(root.present);
  EXPECT_EQ(root.kind, "phase");
  EXPECT_EQ(root.modes[1].C, model.root_motion.modes[1].C);
  EXPECT_EQ(root.modes[0].phase_mean, model.root_motion.modes[0].phase_mean);
  EXPECT_EQ(root.linear.d, model.root_motion.linear.d);
  EXPECT_EQ(root.contact_phase[1], model.root_motion.contact_phase[1]);
  EXPECT_EQ(root.start_heading_deg, -170.0);
  EXPECT_EQ(root.stance_height_m, model.root_motion.stance_height_m);
  EXPECT_EQ(root.floor, model.root_motion.floor);

  // Bad root outputs name the field.
  json["root_motion"]["modes"][0]["C"] = {{1.0}};
  ASSERT_TRUE(WriteFileAtomically(path, json.dump()).ok());
  Status bad = ReadGaitModel(path, &loaded);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("root_motion.modes[0]"), std::string::npos) << bad.message();
  json["format_version"] = 7;
  ASSERT_TRUE(WriteFileAtomically(path, json.dump()).ok());
  bad = ReadGaitModel(path, &loaded);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("format_version: expected an integer from 1 to 3, found 7"), std::string::npos)
      << bad.message();
}

// A root and three bones a, b, c carrying SmallModel's channels a.rx, b.rx, c.rz.
Skeleton SmallSkeleton() {
  Skeleton skeleton;
  skeleton.name = "small";
  skeleton.length_unit = 0.45;
  Bone root;
  root.name = "root";
  root.dofs = {Dof::kTx, Dof::kTy, Dof::kTz, Dof::kRx, Dof::kRy, Dof::kRz};
  skeleton.bones.push_back(root);
  const char* names[3] = {"a", "b", "c"};
  for (int b = 0; b < 3; ++b) {
    Bone bone;
    bone.name = names[b];
    bone.id = b + 1;
    bone.direction = Eigen::Vector3d(0, -1, 0);
    bone.length = 2.5 + b;
    bone.axis = Eigen::Vector3d(0.1 * b, 0, 0);
    bone.dofs = {b == 2 ? Dof::kRz : Dof::kRx};
    bone.limits = {{-90.0, b == 1 ? std::numeric_limits<double>::infinity() : 45.0}};
    bone.parent = b;
    skeleton.bones.push_back(bone);
    skeleton.bones[b].children.push_back(b + 1);
  }
  skeleton.parents_first = {0, 1, 2, 3};
  return skeleton;
}

TEST(GaitModelTest, SkeletonAndSynthesisReferenceMakeAVersionThreeFile) {
  GaitModel model = SmallModelWithRoot();
  model.skeleton = SmallSkeleton();
  model.has_skeleton = true;
  SynthesisReference& reference = model.reference;
  reference.present = true;
  reference.clips = 2;
  reference.first_clip.skating_mean_mps = 0.2;
  reference.first_clip.floor = Eigen::Vector3d(0.01, 0.0, 0.0);
  reference.first_clip.landing_ankle_height_m = 0.063;
  reference.first_clip.heel_strikes = 4;
  reference.mean = reference.first_clip;
  reference.mean.foot_speed_max_mps = 14.3;
  reference.mean.landing_ankle_height_m = std::numeric_limits<double>::quiet_NaN();
  reference.statistics.step_time_s = std::numeric_limits<double>::quiet_NaN();
  reference.statistics.speed_mps = 1.2;
  reference.statistics.channel_mean = Eigen::Vector3d(1, 2, 3);
  reference.statistics.channel_range = Eigen::Vector3d(4, 5, 6);
  const std::string path = testing::TempPath("gait_model_v3.json");
  ASSERT_TRUE(WriteGaitModel(model, path).ok());
  nlohmann::json json;
  ASSERT_TRUE(ReadJsonFile(path, &json).ok());
  EXPECT_EQ(json["format_version"].get<int>(), 3);
  GaitModel loaded;
  Status status = ReadGaitModel(path, &loaded);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_TRUE(loaded.format_warning.empty()) << loaded.format_warning;
  ASSERT_TRUE(loaded.has_skeleton);
  EXPECT_EQ(loaded.skeleton.ChannelNames(), model.skeleton.ChannelNames());
  EXPECT_EQ(loaded.skeleton.bones[2].limits, model.skeleton.bones[2].limits);
  EXPECT_EQ(loaded.skeleton.bones[3].axis, model.skeleton.bones[3].axis);
  ASSERT_TRUE(loaded.reference.present);
  EXPECT_EQ(loaded.reference.clips, 2);
  EXPECT_EQ(loaded.reference.first_clip.landing_ankle_height_m, 0.063);
  EXPECT_EQ(loaded.reference.mean.foot_speed_max_mps, 14.3);
  EXPECT_TRUE(std::isnan(loaded.reference.mean.landing_ankle_height_m));
  EXPECT_TRUE(std::isnan(loaded.reference.statistics.step_time_s));
  EXPECT_EQ(loaded.reference.statistics.channel_range, model.reference.statistics.channel_range);
  EXPECT_EQ(loaded.reference.first_clip.floor, model.reference.first_clip.floor);

  // A skeleton without the model's channels is refused, naming the channel.
  json["skeleton"]["bones"][3]["dofs"] = {"rx"};
  ASSERT_TRUE(WriteFileAtomically(path, json.dump()).ok());
  status = ReadGaitModel(path, &loaded);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("the skeleton has no channel c.rz"), std::string::npos) << status.message();

  // The version-2 file (no skeleton, no reference) reads with a warning saying so.
  const std::string old_path = testing::TempPath("gait_model_v2_warning.json");
  ASSERT_TRUE(WriteGaitModel(SmallModelWithRoot(), old_path).ok());
  ASSERT_TRUE(ReadGaitModel(old_path, &loaded).ok());
  EXPECT_EQ(loaded.format_warning,
            "format_version 2 model file without an embedded skeleton and the training clips' "
            "realism: synthesis reads the training files it names (training_asf, training_amc); "
            "relearn with slds_learn for a self-contained file");
}

TEST(GaitModelTest, VersionOneFileIsReadWithTheOldRootRuleAndAWarning) {
  const GaitModel model = SmallModel();
  const std::string path = testing::TempPath("gait_model_v1.json");
  ASSERT_TRUE(WriteGaitModel(model, path).ok());
  nlohmann::json json;
  ASSERT_TRUE(ReadJsonFile(path, &json).ok());
  EXPECT_EQ(json["format_version"].get<int>(), 1);
  GaitModel loaded;
  ASSERT_TRUE(ReadGaitModel(path, &loaded).ok());
  EXPECT_FALSE(loaded.root_motion.present);
  EXPECT_NE(loaded.root_warning.find("old root rule"), std::string::npos) << loaded.root_warning;
}

TEST(GaitModelTest, IntervalCalibrationRoundTripsAndItsAbsenceIsNoted) {
  GaitModel model = SmallModel();
  const std::string plain = testing::TempPath("gait_model_gaussian.json");
  ASSERT_TRUE(WriteGaitModel(model, plain).ok());
  GaitModel loaded;
  ASSERT_TRUE(ReadGaitModel(plain, &loaded).ok());
  EXPECT_TRUE(loaded.interval_calibration.empty());
  EXPECT_NE(loaded.interval_note.find("Gaussian"), std::string::npos) << loaded.interval_note;
  std::vector<std::vector<double>> abs_z = {{0.1, 0.2, 0.3, 0.4}, {1.0, 2.0, 3.0, 4.0}};
  ASSERT_TRUE(FitIntervalCalibration({1, 10}, abs_z, &model.interval_calibration).ok());
  model.interval_calibration.folds = "clip";
  model.interval_calibration.fold_count = 3;
  const std::string path = testing::TempPath("gait_model_calibrated.json");
  ASSERT_TRUE(WriteGaitModel(model, path).ok());
  ASSERT_TRUE(ReadGaitModel(path, &loaded).ok());
  EXPECT_TRUE(loaded.interval_note.empty());
  EXPECT_EQ(loaded.interval_calibration.horizons, model.interval_calibration.horizons);
  EXPECT_EQ(loaded.interval_calibration.half_widths, model.interval_calibration.half_widths);
  EXPECT_EQ(loaded.interval_calibration.folds, "clip");
  EXPECT_EQ(loaded.interval_calibration.fold_count, 3);
  // A half-width row of the wrong length is refused naming the field.
  nlohmann::json json;
  ASSERT_TRUE(ReadJsonFile(path, &json).ok());
  json["interval_calibration"]["half_widths"][0] = {1.0};
  ASSERT_TRUE(WriteFileAtomically(path, json.dump()).ok());
  const Status bad = ReadGaitModel(path, &loaded);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("interval_calibration"), std::string::npos) << bad.message();
}

TEST(GaitModelTest, ProjectAndReconstructInvertOnTheBasis) {
  const GaitModel model = SmallModel();
  Eigen::MatrixXd angles(3, 2);
  angles << 2, 5, 2, 2, 4, 1;  // channel b equals its mean: inside the span
  const Eigen::MatrixXd y = model.Project(angles);
  EXPECT_DOUBLE_EQ(y(0, 1), 4.0);
  EXPECT_DOUBLE_EQ(y(1, 1), -2.0);
  EXPECT_LT((model.Reconstruct(y) - angles).norm(), 1e-12);
}

TEST(GaitModelTest, RoundTripIsExact) {
  const GaitModel model = SmallModel();
  const std::string path = testing::TempPath("gait_model.json");
  ASSERT_TRUE(WriteGaitModel(model, path).ok());
  GaitModel loaded;
  const Status status = ReadGaitModel(path, &loaded);
  ASSERT_TRUE(status.ok()) << status.message();
  EXPECT_EQ(loaded.channels, model.channels);
  EXPECT_EQ(loaded.pca_basis, model.pca_basis);
  EXPECT_EQ(loaded.switching.modes[1].model.A, model.switching.modes[1].model.A);
  EXPECT_EQ(loaded.linear_x0, model.linear_x0);
  EXPECT_EQ(loaded.var.A, model.var.A);
  EXPECT_EQ(loaded.mode_events, model.mode_events);
  EXPECT_EQ(loaded.training_amc, model.training_amc);
  EXPECT_EQ(loaded.root_velocity, model.root_velocity);
}

TEST(GaitModelTest, BadFilesAreReportedWithTheField) {
  const GaitModel model = SmallModel();
  const std::string path = testing::TempPath("gait_model_bad.json");
  ASSERT_TRUE(WriteGaitModel(model, path).ok());
  nlohmann::json json;
  ASSERT_TRUE(ReadJsonFile(path, &json).ok());
  struct Case {
    std::function<void(nlohmann::json*)> corrupt;
    std::string expected;
  } cases[] = {
      {[](nlohmann::json* j) { j->erase("pca_basis"); }, "field pca_basis: missing"},
      {[](nlohmann::json* j) { (*j)["format"] = "slds.switching_system"; }, "not a gait model"},
      {[](nlohmann::json* j) { (*j)["switching"]["modes"][0]["model"]["A"][2] = {1.0}; },
       "switching.modes[0].model.A row 2: expected 3 numbers, found 1"},
      {[](nlohmann::json* j) { (*j)["var_order"] = 3; }, "var: state dimension"},
      {[](nlohmann::json* j) { (*j)["channels"] = {"a.rx"}; }, "channels, pca_mean"},
      {[](nlohmann::json* j) { (*j)["root"].erase("velocity"); }, "root.velocity: missing"},
  };
  for (const Case& test_case : cases) {
    nlohmann::json corrupted = json;
    test_case.corrupt(&corrupted);
    ASSERT_TRUE(WriteFileAtomically(path, corrupted.dump()).ok());
    GaitModel loaded;
    const Status status = ReadGaitModel(path, &loaded);
    ASSERT_FALSE(status.ok()) << test_case.expected;
    EXPECT_NE(status.message().find(test_case.expected), std::string::npos) << status.message();
  }
}

}  // namespace
}  // namespace slds
