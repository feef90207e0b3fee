#include "tests/testing/test_util.h"

#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <Eigen/QR>
#include <gtest/gtest.h>

#include "slds/models/model_io.h"

namespace slds {
namespace testing {
namespace {

std::string ExistingDirOrEmpty(const std::string& path) {
  return std::filesystem::is_directory(path) ? path : std::string();
}

// ../shared/data next to the source tree, or $SLDS_SHARED_DATA when set (a git worktree
// elsewhere).
std::string SharedDataDir() {
  const char* env = std::getenv("SLDS_SHARED_DATA");
  return env != nullptr && *env != '\0' ? std::string(env)
                                        : std::string(SLDS_SOURCE_DIR) + "/../shared/data";
}

}  // namespace

nlohmann::json ReadJsonOrFail(const std::string& path) {
  nlohmann::json json = nlohmann::json::object();
  const Status status = ReadJsonFile(path, &json);
  EXPECT_TRUE(status.ok()) << path << ": " << status.message();
  return json;
}

std::string SharedCmuDir() { return ExistingDirOrEmpty(SharedDataDir() + "/cmu"); }
std::string SharedSysidDir() { return ExistingDirOrEmpty(SharedDataDir() + "/sysid"); }
std::string SharedBandaiDir() { return ExistingDirOrEmpty(SharedDataDir() + "/bandai"); }
std::string RepoCmuDir() { return std::string(SLDS_SOURCE_DIR) + "/data/cmu"; }

std::string MissingShippedClip(const std::string& clip, std::string* asf, std::string* amc) {
  *asf = RepoCmuDir() + "/35.asf";
  *amc = RepoCmuDir() + "/" + clip + ".amc";
  if (std::ifstream(*asf).good() && std::ifstream(*amc).good()) return "";
  return "data/cmu/35.asf or " + clip + ".amc missing from the repository";
}

std::string TempPath(const std::string& name) {
  const std::string dir = std::string(SLDS_BINARY_DIR) + "/test_tmp";
  std::filesystem::create_directories(dir);
  return dir + "/" + name;
}

std::string ProgramPath(const std::string& name) {
  return std::string(SLDS_BINARY_DIR) + "/bin/" + name;
}

int RunCommand(const std::string& command, std::string* output) {
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return -1;
  std::array<char, 4096> buffer;
  std::string text;
  size_t read;
  while ((read = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) {
    text.append(buffer.data(), read);
  }
  const int status = ::pclose(pipe);
  if (output != nullptr) *output = text;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

AffineStateSpace RandomStableSystem(int n, int m, std::mt19937_64* generator,
                                    double min_modulus, double max_modulus) {
  std::uniform_real_distribution<double> modulus(min_modulus, max_modulus);
  std::uniform_real_distribution<double> angle(0.1, 2.5);
  std::normal_distribution<double> normal(0.0, 1.0);
  // Block-diagonal real form, then a random orthogonal similarity.
  Eigen::MatrixXd block = Eigen::MatrixXd::Zero(n, n);
  int i = 0;
  while (i < n) {
    const double r = modulus(*generator);
    if (i + 1 < n) {
      const double theta = angle(*generator);
      block(i, i) = r * std::cos(theta);
      block(i, i + 1) = r * std::sin(theta);
      block(i + 1, i) = -r * std::sin(theta);
      block(i + 1, i + 1) = r * std::cos(theta);
      i += 2;
    } else {
      block(i, i) = (normal(*generator) > 0 ? 1.0 : -1.0) * r;
      i += 1;
    }
  }
  Eigen::MatrixXd random(n, n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) random(r, c) = normal(*generator);
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(random).householderQ();
  AffineStateSpace model(n, m);
  model.A = Q * block * Q.transpose();
  for (int r = 0; r < m; ++r)
    for (int c = 0; c < n; ++c) model.C(r, c) = normal(*generator);
  for (int r = 0; r < n; ++r) model.b(r) = normal(*generator);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < m; ++c) model.K(r, c) = 0.1 * normal(*generator);
  model.R = 0.01 * Eigen::MatrixXd::Identity(m, m);
  return model;
}

}  // namespace testing
}  // namespace slds
