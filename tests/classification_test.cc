// Gait classification by likelihood: the scoring helpers exactly, the likelihood's
// pieces against their definitions, and slds_classify end to end on the shipped sample.
#include "slds/gait/classification.h"

#include <cmath>
#include <fstream>

#include <Eigen/LU>

#include <gtest/gtest.h>

#include "slds/gait/gait_pipeline.h"
#include "slds/models/switching_predictor.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

TEST(ClassificationTest, RocOfPerfectRandomAndInvertedScores) {
  // Perfect ranking: AUC 1; fully inverted: 0; one swap of four pairs: 3/4.
  EXPECT_DOUBLE_EQ(ComputeRoc({4, 3, 2, 1}, {true, true, false, false}).auc, 1.0);
  EXPECT_DOUBLE_EQ(ComputeRoc({1, 2, 3, 4}, {true, true, false, false}).auc, 0.0);
  EXPECT_DOUBLE_EQ(ComputeRoc({4, 2, 3, 1}, {true, true, false, false}).auc, 0.75);
  // Ties: one step of the curve, the trapezoid gives 1/2.
  const RocCurve tied = ComputeRoc({1, 1}, {true, false});
  EXPECT_DOUBLE_EQ(tied.auc, 0.5);
  EXPECT_EQ(tied.false_positive_rate.size(), 2u);
}

TEST(ClassificationTest, ConfusionCountsAndAccuracy) {
  const ConfusionMatrix c = ComputeConfusion({"run", "run", "walk", "walk", "walk"},
                                             {"run", "walk", "walk", "walk", "run"});
  ASSERT_EQ(c.classes, (std::vector<std::string>{"run", "walk"}));
  EXPECT_EQ(c.counts[0][0], 1);
  EXPECT_EQ(c.counts[0][1], 1);
  EXPECT_EQ(c.counts[1][0], 1);
  EXPECT_EQ(c.counts[1][1], 2);
  EXPECT_DOUBLE_EQ(c.accuracy, 0.6);
}

class ClassificationData : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::RepoCmuDir();
    SLDS_SKIP_IF_EMPTY(dir_, "data/cmu");
  }
  GaitClip Load(const std::string& name) {
    GaitClip clip;
    EXPECT_TRUE(LoadGaitClip({dir_ + "/35.asf", dir_ + "/" + name + ".amc", name}, &clip).ok());
    return clip;
  }
  GaitModel Learn(const std::vector<std::string>& names) {
    std::vector<GaitClip> clips;
    for (const std::string& n : names) clips.push_back(Load(n));
    GaitLearnOptions options;
    options.refine = false;
    GaitModel model;
    GaitLearnSummary summary;
    EXPECT_TRUE(LearnGaitModel(clips, options, &model, &summary).ok());
    return model;
  }
  std::string dir_;
};

// The likelihood is the Gaussian of the one-step innovations with each frame's mode R
// plus the profile term: recomputed here from the predictor and the definitions.
TEST_F(ClassificationData, LikelihoodEqualsItsDefinition) {
  const GaitModel model = Learn({"35_01", "35_02"});
  const GaitClip clip = Load("35_03");
  ClassificationOptions options;
  ClipLikelihood likelihood;
  ASSERT_TRUE(ComputeClipLikelihood(model, clip, options, &likelihood).ok());
  ClipSegmentation segmentation;
  ASSERT_TRUE(SegmentWithModel(model, clip, &segmentation).ok());
  const Eigen::MatrixXd y = model.Project(clip.angles);
  SwitchingPredictorOptions predictor;
  predictor.switch_latency = model.switch_latency;
  std::vector<Eigen::MatrixXd> p;
  ASSERT_TRUE(PredictAheadSwitching(model.switching, y, segmentation.switches,
                                    segmentation.segment_modes, {1}, predictor, &p).ok());
  const int T = clip.num_frames();
  const int q = model.components();
  const int d = static_cast<int>(model.channels.size()) - q;
  double sum = 0.0, residual = 0.0;
  for (int t = options.first_frame; t < T; ++t) {
    int segment = 0;
    while (segment < static_cast<int>(segmentation.switches.size()) &&
           segmentation.switches[segment] <= t) {
      ++segment;
    }
    const Eigen::MatrixXd& R = model.switching.modes[segmentation.segment_modes[segment]].model.R;
    const Eigen::VectorXd e = y.col(t) - p[0].col(t - 1);
    sum += -0.5 * (e.dot(R.inverse() * e) + std::log(R.determinant()) + q * std::log(2 * M_PI));
    const Eigen::VectorXd a = clip.angles.col(t) - model.pca_mean;
    residual += (a - model.pca_basis * (model.pca_basis.transpose() * a)).squaredNorm();
  }
  const int n = T - options.first_frame;
  EXPECT_EQ(likelihood.frames_scored, n);
  EXPECT_NEAR(likelihood.predicted_mean, sum / n, 1e-8 * std::abs(sum / n));
  const double s2 = residual / (static_cast<double>(n) * d);
  EXPECT_NEAR(likelihood.complement_mean, -0.5 * d * (std::log(2 * M_PI * s2) + 1.0), 1e-6);
  EXPECT_NEAR(likelihood.mean, likelihood.predicted_mean + likelihood.complement_mean, 1e-12);
}

TEST_F(ClassificationData, HeldOutWalkAndRunGetTheirLabel) {
  const std::vector<GaitModel> models = {Learn({"35_01", "35_02"}), Learn({"35_17", "35_18"})};
  for (const auto& [name, truth] : {std::make_pair("35_03", "walk"), std::make_pair("35_19", "run")}) {
    ClipClassification result;
    ASSERT_TRUE(ClassifyClip(models, {"walk", "run"}, Load(name), ClassificationOptions(), &result).ok());
    EXPECT_EQ(result.label, truth) << name;
    EXPECT_GT(result.margin, 0.0);
    EXPECT_NEAR(result.margin, std::abs(result.log_likelihood["walk"] - result.log_likelihood["run"]), 1e-12);
  }
}

TEST_F(ClassificationData, MismatchedModelSetAndClipAreRefused) {
  GaitModel walk = Learn({"35_01"});
  GaitModel other = walk;
  other.channels.back() = "nope.rz";
  EXPECT_EQ(CheckModelSet({walk, other}, {"a", "b"}).message(),
            "classification: model 1 (b) has 56 channels that differ from model 0 (a, 56): "
            "every model must use the same channels");
  EXPECT_EQ(CheckModelSet({walk, walk}, {"a", "a"}).message(),
            "classification: needs models of at least two distinct labels");
  EXPECT_EQ(CheckModelSet({walk}, {"a", "b"}).message(),
            "classification: 1 models but 2 labels (one label per model)");
  ClipLikelihood likelihood;
  EXPECT_EQ(ComputeClipLikelihood(other, Load("35_02"), ClassificationOptions(), &likelihood).message(),
            dir_ + "/35_02.amc: channel 55 is " + walk.channels.back() +
                ", the model's is nope.rz (the model needs the same skeleton channels)");
}

TEST_F(ClassificationData, ProgramWritesTheContractAndExitsWith2OnBadInput) {
  const std::string learn = testing::ProgramPath("slds_learn") + " --refine=false --asf=" + dir_ + "/35.asf";
  const std::string walk = testing::TempPath("classify_walk.json");
  const std::string run = testing::TempPath("classify_run.json");
  std::string output;
  ASSERT_EQ(testing::RunCommand(learn + " --inputs=" + dir_ + "/35_01.amc," + dir_ +
                                "/35_02.amc --model_out=" + walk, &output), 0) << output;
  ASSERT_EQ(testing::RunCommand(learn + " --inputs=" + dir_ + "/35_17.amc," + dir_ +
                                "/35_18.amc --model_out=" + run, &output), 0) << output;
  const std::string program = testing::ProgramPath("slds_classify");
  const std::string inputs = " --inputs=" + dir_ + "/35_03.amc," + dir_ + "/35_19.amc --asf=" + dir_ + "/35.asf";
  const std::string summary = testing::TempPath("classify_summary.json");
  const std::string figure = testing::TempPath("classify_scores.png");
  ASSERT_EQ(testing::RunCommand(program + " --models=" + walk + "," + run + " --labels=walk,run" + inputs +
                                " --truth=walk,run --figure_png=" + figure + " --summary_json=" + summary,
                                &output), 0) << output;
  const nlohmann::json json = testing::ReadJsonOrFail(summary);
  ASSERT_EQ(json["clips"].size(), 2u);
  EXPECT_EQ(json["clips"][0]["clip"], "35_03");
  EXPECT_EQ(json["clips"][0]["label"], "walk");
  EXPECT_EQ(json["clips"][1]["label"], "run");
  for (const nlohmann::json& clip : json["clips"]) {
    const double w = clip["log_likelihood"]["walk"].get<double>();
    const double r = clip["log_likelihood"]["run"].get<double>();
    EXPECT_NEAR(clip["margin"].get<double>(), std::abs(w - r), 1e-9);
  }
  EXPECT_DOUBLE_EQ(json["accuracy"].get<double>(), 1.0);
  EXPECT_EQ(json["confusion"]["counts"], nlohmann::json::parse("[[1,0],[0,1]]"));
  EXPECT_TRUE(std::ifstream(figure).good());

  // Bad input: exit code 2, one line.
  EXPECT_EQ(testing::RunCommand(program + " --models=" + walk + "," + run + " --labels=walk" + inputs,
                                &output), 2);
  EXPECT_NE(output.find("--labels: expected 2 labels (one per model), got 1"), std::string::npos) << output;
  EXPECT_EQ(testing::RunCommand(program + " --models=" + walk + "," + run + " --labels=walk,run" + inputs +
                                " --truth=walk", &output), 2);
  EXPECT_NE(output.find("--truth: expected 2 labels"), std::string::npos) << output;
  // A model set with mismatched channels.
  nlohmann::json other = testing::ReadJsonOrFail(run);
  other["channels"][0] = "nope.rx";
  const std::string mismatched = testing::TempPath("classify_mismatched.json");
  std::ofstream(mismatched) << other.dump();
  EXPECT_EQ(testing::RunCommand(program + " --models=" + walk + "," + mismatched +
                                " --labels=walk,run" + inputs, &output), 2);
  // Refused when the model is read (version-3 files check their channels against the
  // skeleton they carry), or when the models are compared.
  EXPECT_TRUE(output.find("channels that differ from model 0") != std::string::npos ||
              output.find("has no channel nope.rx") != std::string::npos)
      << output;
  EXPECT_EQ(testing::RunCommand(program + " --models=" + walk + " --labels=walk" + inputs, &output), 2);
  EXPECT_NE(output.find("at least two distinct labels"), std::string::npos) << output;
}

}  // namespace
}  // namespace slds
