#include "slds/gait/phase_template.h"

#include <cmath>

#include <gtest/gtest.h>

namespace slds {
namespace {

constexpr int kStep = 50;  // frames per step; two modes alternate, cycle 100

// y[t] = f(phase of t in the gait cycle) + offset: a strictly periodic gait whose steps
// all start at the switches (every kStep frames from first_switch).
Eigen::MatrixXd PeriodicClip(int frames, int first_switch, const Eigen::Vector2d& offset,
                             std::vector<int>* switches, std::vector<int>* modes) {
  Eigen::MatrixXd y(2, frames);
  for (int t = 0; t < frames; ++t) {
    const double phase = 2.0 * M_PI * (t - first_switch) / (2.0 * kStep);
    y(0, t) = std::sin(phase) + 0.3 * std::cos(2.0 * phase) + offset(0);
    y(1, t) = std::cos(phase) + offset(1);
  }
  switches->clear();
  modes->assign(1, 1);  // the segment before the first switch
  int mode = 0;
  for (int s = first_switch; s < frames; s += kStep) {
    switches->push_back(s);
    modes->push_back(mode);
    mode = 1 - mode;
  }
  return y;
}

struct Data {
  std::vector<Eigen::MatrixXd> y;
  std::vector<std::vector<int>> switches, modes;
  void Add(int frames, int first_switch, const Eigen::Vector2d& offset) {
    std::vector<int> s, m;
    y.push_back(PeriodicClip(frames, first_switch, offset, &s, &m));
    switches.push_back(s);
    modes.push_back(m);
  }
};

TEST(PhaseTemplate, PeriodicGaitIsPredictedExactlyAtEveryHorizon) {
  Data data;
  data.Add(600, 20, Eigen::Vector2d::Zero());
  data.Add(450, 37, Eigen::Vector2d::Zero());
  PhaseTemplateOptions options;
  options.max_frames = 120;  // shorter than the horizons: the periodic extension is used
  PhaseTemplate phase;
  PhaseTemplateSummary summary;
  ASSERT_TRUE(FitPhaseTemplate(data.y, data.switches, data.modes, 2, 10, options, &phase, &summary).ok());
  EXPECT_EQ(phase.cycle_frames, 2 * kStep);
  EXPECT_EQ(phase.num_modes(), 2);
  EXPECT_GT(summary.contacts[0], 5);

  Data test;
  test.Add(400, 33, Eigen::Vector2d::Zero());
  const std::vector<int> horizons = {1, 10, 40, 120, 230};
  std::vector<Eigen::MatrixXd> fallback(horizons.size(), Eigen::MatrixXd::Constant(2, 400, 7.0));
  std::vector<Eigen::MatrixXd> predictions;
  ASSERT_TRUE(PredictAheadPhaseTemplate(phase, test.y[0], test.switches[0], test.modes[0], horizons, 10,
                                        fallback, &predictions).ok());
  for (size_t h = 0; h < horizons.size(); ++h) {
    for (int t = 0; t + horizons[h] < 400; ++t) {
      if (t < 33 + 10) {
        EXPECT_EQ(predictions[h](0, t), 7.0) << "before the first known contact: the fallback";
      } else {
        EXPECT_NEAR((predictions[h].col(t) - test.y[0].col(t + horizons[h])).norm(), 0.0, 1e-9)
            << "k=" << horizons[h] << " t=" << t;
      }
    }
    EXPECT_TRUE(std::isnan(predictions[h](0, 400 - horizons[h])));
  }
}

TEST(PhaseTemplate, PersistentOffsetsGiveUnitGainAndExactPredictions) {
  // Each clip has its own constant offset: the template holds their mean (the clips have
  // the same contact layout, so every template frame averages them equally) and the
  // deviation from it persists, so the least-squares gain is 1 at every horizon.
  Data data;
  data.Add(500, 20, Eigen::Vector2d(0.5, -0.2));
  data.Add(500, 20, Eigen::Vector2d(-0.5, 0.4));
  data.Add(500, 20, Eigen::Vector2d(0.1, 0.1));
  PhaseTemplate phase;
  PhaseTemplateSummary summary;
  ASSERT_TRUE(FitPhaseTemplate(data.y, data.switches, data.modes, 2, 10, PhaseTemplateOptions(), &phase,
                               &summary).ok());
  for (int k = 0; k < phase.deviation_gain.size(); ++k) EXPECT_NEAR(phase.deviation_gain(k), 1.0, 1e-9) << k;
  Data test;
  test.Add(300, 25, Eigen::Vector2d(0.8, -0.6));
  std::vector<Eigen::MatrixXd> fallback(1, Eigen::MatrixXd::Zero(2, 300));
  std::vector<Eigen::MatrixXd> predictions;
  ASSERT_TRUE(PredictAheadPhaseTemplate(phase, test.y[0], test.switches[0], test.modes[0], {40}, 10, fallback,
                                        &predictions).ok());
  for (int t = 35; t + 40 < 300; ++t) {
    EXPECT_NEAR((predictions[0].col(t) - test.y[0].col(t + 40)).norm(), 0.0, 1e-9) << t;
  }
}

TEST(PhaseTemplate, RoundTripsThroughJson) {
  Data data;
  data.Add(400, 20, Eigen::Vector2d::Zero());
  PhaseTemplate phase, back;
  PhaseTemplateSummary summary;
  ASSERT_TRUE(FitPhaseTemplate(data.y, data.switches, data.modes, 2, 10, PhaseTemplateOptions(), &phase,
                               &summary).ok());
  ASSERT_TRUE(PhaseTemplate::FromJson(phase.ToJson(), "phase_template", &back).ok());
  EXPECT_EQ(back.cycle_frames, phase.cycle_frames);
  ASSERT_EQ(back.num_modes(), 2);
  EXPECT_EQ(back.mean[1], phase.mean[1]);
  EXPECT_EQ(back.deviation_gain, phase.deviation_gain);

  nlohmann::json bad = phase.ToJson();
  bad["cycle_frames"] = 100000;
  const Status status = PhaseTemplate::FromJson(bad, "model.json: phase_template", &back);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("model.json: phase_template: cycle_frames"), std::string::npos)
      << status.message();
}

TEST(PhaseTemplate, BadInputsGiveStatuses) {
  Data data;
  data.Add(400, 20, Eigen::Vector2d::Zero());
  PhaseTemplate phase;
  PhaseTemplateSummary summary;
  PhaseTemplateOptions options;
  options.min_contacts = 0;
  EXPECT_FALSE(FitPhaseTemplate(data.y, data.switches, data.modes, 2, 10, options, &phase, &summary).ok());
  // A mode label outside [-1, num_modes).
  Data bad = data;
  bad.modes[0][2] = 5;
  Status status = FitPhaseTemplate(bad.y, bad.switches, bad.modes, 2, 10, PhaseTemplateOptions(), &phase, &summary);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("segment mode 5"), std::string::npos) << status.message();
  // Too few contacts for the averaging rule.
  options = PhaseTemplateOptions();
  options.min_contacts = 100;
  status = FitPhaseTemplate(data.y, data.switches, data.modes, 2, 10, options, &phase, &summary);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("fewer than min_contacts"), std::string::npos) << status.message();
  // Prediction with the wrong number of rows.
  ASSERT_TRUE(FitPhaseTemplate(data.y, data.switches, data.modes, 2, 10, PhaseTemplateOptions(), &phase,
                               &summary).ok());
  std::vector<Eigen::MatrixXd> predictions;
  status = PredictAheadPhaseTemplate(phase, Eigen::MatrixXd::Zero(3, 400), data.switches[0], data.modes[0], {1},
                                     10, {Eigen::MatrixXd::Zero(3, 400)}, &predictions);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("3 rows"), std::string::npos) << status.message();
}

}  // namespace
}  // namespace slds
