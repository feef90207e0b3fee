// libFuzzer target for the model-file readers (gait/gait_model.h, models/model_io.h):
// every input, parsed as JSON and read as a gait model, a switching system and an
// affine state space, must either fail with one line that starts with the file name,
// or give a model that is valid (IsValid), holds only finite numbers within the
// documented bound (docs/robustness.md) and survives the stability check without
// crashing. Address and undefined-behaviour sanitizers turn memory errors and UB into
// findings.
//
//   build-fuzz/bin/model_fuzzer -max_total_time=300 /tmp/model_corpus gait/fuzz/corpus/model
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "slds/gait/gait_model.h"
#include "slds/models/model_io.h"

namespace {

constexpr char kPath[] = "fuzz.json";

void Fail(const std::string& what) {
  std::fprintf(stderr, "model_fuzzer: %s\n", what.c_str());
  std::abort();
}

void CheckError(const slds::Status& status) {
  const std::string& message = status.message();
  if (message.rfind(kPath, 0) != 0) Fail("error does not name the file: " + message);
  if (message.find('\n') != std::string::npos) Fail("error is not one line: " + message);
}

bool Bounded(const Eigen::MatrixXd& matrix) {
  return matrix.allFinite() && (matrix.size() == 0 || matrix.cwiseAbs().maxCoeff() <= 1e12);
}

void CheckModel(const slds::AffineStateSpace& model) {
  std::string error;
  if (!model.IsValid(&error)) Fail("read model is not valid: " + error);
  for (const Eigen::MatrixXd* m : {&model.A, &model.B, &model.C, &model.D, &model.K, &model.R}) {
    if (!Bounded(*m)) Fail("read model holds a number beyond the bound");
  }
  if (!Bounded(model.b)) Fail("read model offset beyond the bound");
  const double radius = model.SpectralRadius();
  if (!std::isfinite(radius)) Fail("spectral radius of a read model is not finite");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  nlohmann::json json;
  const slds::Status parsed = slds::ParseJson(text, kPath, &json);
  if (!parsed.ok()) {
    CheckError(parsed);
    return 0;
  }
  slds::GaitModel model;
  const slds::Status read = slds::GaitModelFromJson(json, kPath, &model);
  if (!read.ok()) {
    CheckError(read);
  } else {
    std::string error;
    if (!model.IsValid(&error)) Fail("read gait model is not valid: " + error);
    for (const auto& mode : model.switching.modes) CheckModel(mode.model);
    CheckModel(model.linear);
    CheckModel(model.var);
    if (!Bounded(model.pca_basis) || !Bounded(model.pca_mean)) Fail("PCA beyond the bound");
    const slds::Status use = slds::CheckGaitModelForUse(model, false);
    if (!use.ok() && use.message().find('\n') != std::string::npos) Fail("two-line message");
  }
  // The same JSON as the other model formats (sysid's model files).
  slds::AffineStateSpace affine;
  slds::Status status = slds::CheckTopLevelFormatVersion(json, kPath);
  if (status.ok()) status = slds::AffineStateSpaceFromJson(json, "", &affine).WithContext(kPath);
  if (status.ok()) {
    CheckModel(affine);
  } else {
    CheckError(status);
  }
  slds::SwitchingSystem system;
  status = slds::CheckTopLevelFormatVersion(json, kPath);
  if (status.ok()) status = slds::SwitchingSystemFromJson(json, "", &system).WithContext(kPath);
  if (status.ok()) {
    for (const auto& mode : system.modes) CheckModel(mode.model);
  } else {
    CheckError(status);
  }
  return 0;
}
