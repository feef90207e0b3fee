#include "slds/gait/held_out_blend.h"

#include <cmath>

#include <gtest/gtest.h>

namespace slds {
namespace {

// Strictly periodic clips (period 40, contacts every 20 frames, alternating modes): the
// phase template predicts them exactly once a contact is known, while a switching model
// that predicts zero is useless; the held-out weight of the switching prediction is 0 and
// the blend's held-out error vanishes.
TEST(HeldOutBlendTest, WeightGoesToThePredictorThatHoldsOutOfSample) {
  const int m = 2, P = 40, clips = 4, T = 12 * P;
  std::vector<Eigen::MatrixXd> y;
  std::vector<std::vector<int>> switches, modes;
  for (int c = 0; c < clips; ++c) {
    Eigen::MatrixXd clip(m, T);
    for (int t = 0; t < T; ++t) {
      const double phase = 2.0 * M_PI * (t + 5 * c) / P;
      clip(0, t) = 10.0 * std::sin(phase);
      clip(1, t) = 4.0 * std::cos(2.0 * phase) + 1.0;
    }
    y.push_back(clip);
    std::vector<int> s, md = {1};
    for (int f = P / 2 - 5 * c + P; f < T; f += P / 2) {  // contacts at the same phase in every clip
      s.push_back(f);
      md.push_back(static_cast<int>(s.size() + 1) % 2);
    }
    switches.push_back(s);
    modes.push_back(md);
  }
  const SwitchingFitter zero_model = [&](const std::vector<int>& training, SwitchingSystem* system) {
    EXPECT_EQ(training.size(), static_cast<size_t>(clips - 1));
    system->modes.assign(2, SwitchingMode());
    for (SwitchingMode& mode : system->modes) {
      mode.model = AffineStateSpace(m, m);
      mode.model.A.setZero();
      mode.model.C.setIdentity();
      mode.model.K.setZero();
      mode.initial_states = {Eigen::VectorXd::Zero(m)};
      mode.length_mean = P / 2;
      mode.length_stddev = 1.0;
    }
    return Status::Ok();
  };
  std::vector<std::vector<int>> folds;
  for (int c = 0; c < clips; ++c) folds.push_back({c});
  HeldOutBlendOptions options;
  options.horizons = {1, 10, 40};
  options.subspace_offset_cycles = 0.0;
  options.clock.switch_latency = 3;
  HorizonBlend blend;
  HeldOutBlendSummary summary;
  ASSERT_TRUE(FitHeldOutBlend(y, switches, modes, folds, zero_model, options, &blend, &summary).ok());
  EXPECT_EQ(summary.folds, clips);
  ASSERT_EQ(blend.weights.size(), 3u);
  for (size_t h = 0; h < 3; ++h) {
    EXPECT_LT(blend.weights[h], 1e-6) << "k=" << options.horizons[h];
    EXPECT_GT(summary.switching_sse[h], 1e3);
    EXPECT_LE(summary.blend_sse[h], summary.template_sse[h] + 1e-9);
    EXPECT_LE(summary.blend_sse[h], summary.switching_sse[h]);
  }
}

TEST(HeldOutBlendTest, BadInputIsAStatus) {
  HorizonBlend blend;
  const SwitchingFitter fitter = [](const std::vector<int>&, SwitchingSystem*) { return Status::Ok(); };
  HeldOutBlendOptions options;
  EXPECT_FALSE(FitHeldOutBlend({Eigen::MatrixXd::Zero(2, 50)}, {}, {}, {{0}}, fitter, options, &blend, nullptr).ok());
  EXPECT_FALSE(FitHeldOutBlend({Eigen::MatrixXd::Zero(2, 50)}, {{}}, {{0}}, {}, fitter, options, &blend, nullptr).ok());
  options.horizons = {10, 1};
  EXPECT_FALSE(FitHeldOutBlend({Eigen::MatrixXd::Zero(2, 50)}, {{}}, {{0}}, {{0}}, fitter, options, &blend, nullptr).ok());
}

TEST(HeldOutBlendTest, CausalCycleOffsetIsTheTrailingMean) {
  Eigen::MatrixXd y(1, 6);
  y << 1, 2, 3, 4, 5, 6;
  const Eigen::MatrixXd offset = CausalCycleOffset(y, 1.0, 3.0);
  EXPECT_EQ(offset(0, 1), 0.0);  // fewer than 3 frames seen
  EXPECT_DOUBLE_EQ(offset(0, 2), 2.0);
  EXPECT_DOUBLE_EQ(offset(0, 5), 5.0);
  EXPECT_EQ(CausalCycleOffset(y, 0.0, 3.0).norm(), 0.0);
}

}  // namespace
}  // namespace slds
