// Tests of gait/root_motion: Euler decomposition, root features and their integration,
// Otsu thresholds, and the stage on the shipped walks.
#include "slds/gait/root_motion.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "slds/mocap/kinematics.h"
#include "slds/mocap/motion.h"
#include "tests/testing/test_util.h"

namespace slds {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegrees = 180.0 / kPi;

TEST(EulerAnglesFromRotationTest, InvertsEulerRotationInEveryOrder) {
  std::mt19937_64 generator(7);
  std::uniform_real_distribution<double> angle(-3.0, 3.0), middle(-1.5, 1.5);
  for (const char* order : {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}) {
    for (int trial = 0; trial < 50; ++trial) {
      Eigen::Vector3d angles(angle(generator), angle(generator), angle(generator));
      angles[order[1] - 'X'] = middle(generator);
      const Eigen::Matrix3d R = EulerRotation(angles, order);
      const Eigen::Vector3d recovered = EulerAnglesFromRotation(R, order);
      EXPECT_LT((recovered - angles).cwiseAbs().maxCoeff(), 1e-10) << order;
      EXPECT_LT((EulerRotation(recovered, order) - R).cwiseAbs().maxCoeff(), 1e-12) << order;
    }
  }
}

TEST(OtsuThresholdTest, SplitsTwoClustersBetweenThem) {
  EXPECT_DOUBLE_EQ(OtsuThreshold({0.0, 0.0, 0.0, 1.0, 1.0, 1.0}), 0.5);
  // Clusters {1, 2, 3} and {10, 11}: the split maximizing w0 w1 (mu0 - mu1)^2 is between
  // 3 and 10 (w0 w1 (2 - 10.5)^2 = 0.24 * 72.25 beats every other split).
  EXPECT_DOUBLE_EQ(OtsuThreshold({11.0, 1.0, 10.0, 3.0, 2.0}), 6.5);
}

class RootMotionDataTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string asf, amc;
    const std::string missing = testing::MissingShippedClip("35_01", &asf, &amc);
    if (!missing.empty()) GTEST_SKIP() << missing;
    ASSERT_TRUE(ReadAsfAmc(asf, amc, &skeleton_, &motion_).ok());
  }
  int Row(const std::string& name) const {
    for (int c = 0; c < motion_.num_channels(); ++c) {
      if (motion_.channel_names[c] == name) return c;
    }
    return -1;
  }
  Skeleton skeleton_;
  Motion motion_;
};

TEST_F(RootMotionDataTest, IntegrationOfAConstantHeadingVelocityFollowsTheCircle) {
  const int T = 240;
  // The heading turns from -30 to 30 degrees: away from the gimbal lock of the XYZ root
  // angles at ry = 90, where rx and rz would change fast.
  const double v = 0.9, lateral = 0.1, omega = 0.25, psi0 = -30.0;
  Eigen::MatrixXd features(6, T);
  for (int t = 0; t < T; ++t) features.col(t) << v, lateral, 17.0, omega, 4.0, -2.0;
  Eigen::MatrixXd root;
  ASSERT_TRUE(IntegrateRootFeatures(skeleton_, features, Eigen::Vector3d(1.0, 0.0, -2.0), psi0, &root).ok());
  // p[t] = p[0] + sum_{k<t} v h(psi_k) + lateral h_perp(psi_k), psi_k = psi0 + k omega.
  double x = 1.0, z = -2.0;
  for (int t = 0; t < T; ++t) {
    EXPECT_NEAR(root(0, t), x, 1e-9);
    EXPECT_NEAR(root(2, t), z, 1e-9);
    EXPECT_DOUBLE_EQ(root(1, t), 17.0);
    const double psi = (psi0 + t * omega) / kDegrees;
    // The root rotation (order XYZ, axis 0) is Ry(psi) Rx(4 deg) Rz(-2 deg).
    const Eigen::Matrix3d R = EulerRotation(root.col(t).tail<3>() / kDegrees, "XYZ");
    const Eigen::Matrix3d expected = EulerRotation(Eigen::Vector3d(4.0 / kDegrees, psi, -2.0 / kDegrees), "ZXY");
    EXPECT_LT((R - expected).cwiseAbs().maxCoeff(), 1e-12) << t;
    if (t > 0) {
      // Continuous angles: no 360-degree jumps.
      EXPECT_LT((root.col(t).tail<3>() - root.col(t - 1).tail<3>()).cwiseAbs().maxCoeff(), 5.0);
    }
    x += v * std::sin(psi) + lateral * std::cos(psi);
    z += v * std::cos(psi) - lateral * std::sin(psi);
  }
  // Without turning the path is the line p[t] = t (v h(psi0) + lateral h_perp(psi0)).
  features.row(3).setZero();
  ASSERT_TRUE(IntegrateRootFeatures(skeleton_, features, Eigen::Vector3d::Zero(), psi0, &root).ok());
  const double h = psi0 / kDegrees;
  EXPECT_NEAR(root(0, T - 1), (T - 1) * (v * std::sin(h) + lateral * std::cos(h)), 1e-9);
  EXPECT_NEAR(root(2, T - 1), (T - 1) * (v * std::cos(h) - lateral * std::sin(h)), 1e-9);
}

TEST_F(RootMotionDataTest, FeaturesOfAClipIntegrateBackToItsRoot) {
  Eigen::MatrixXd features;
  Eigen::VectorXd heading;
  ASSERT_TRUE(ComputeRootFeatures(skeleton_, motion_, &features, &heading).ok());
  ASSERT_EQ(features.cols(), motion_.num_frames());
  const int tx = Row("root.tx"), ty = Row("root.ty"), tz = Row("root.tz");
  const Eigen::Vector3d start(motion_.values(tx, 0), motion_.values(ty, 0), motion_.values(tz, 0));
  Eigen::MatrixXd root;
  ASSERT_TRUE(IntegrateRootFeatures(skeleton_, features, start, heading[0], &root).ok());
  const int rx = Row("root.rx"), ry = Row("root.ry"), rz = Row("root.rz");
  for (int t = 0; t < motion_.num_frames(); ++t) {
    EXPECT_NEAR(root(0, t), motion_.values(tx, t), 1e-9);
    EXPECT_NEAR(root(1, t), motion_.values(ty, t), 1e-12);
    EXPECT_NEAR(root(2, t), motion_.values(tz, t), 1e-9);
    const Eigen::Vector3d given(motion_.values(rx, t), motion_.values(ry, t), motion_.values(rz, t));
    const Eigen::Matrix3d expected = EulerRotation(given / kDegrees, "XYZ");
    const Eigen::Matrix3d got = EulerRotation(root.col(t).tail<3>() / kDegrees, "XYZ");
    ASSERT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-9) << t;
  }
  // Walking straight: the forward step dominates the lateral one.
  EXPECT_GT(std::abs(features.row(0).mean()), 5.0 * std::abs(features.row(1).mean()));
}

TEST(PhaseBinTest, CoversTheSegmentEvenly) {
  EXPECT_EQ(PhaseBin(0, 60, 20), 0);
  EXPECT_EQ(PhaseBin(2, 60, 20), 0);
  EXPECT_EQ(PhaseBin(3, 60, 20), 1);
  EXPECT_EQ(PhaseBin(59, 60, 20), 19);
  EXPECT_EQ(PhaseBin(80, 60, 20), 19);  // past the mean length of a cut segment
}

}  // namespace
}  // namespace slds
