#include "slds/gait/gait_model.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>
#include <vector>

#include <glog/logging.h>
#include <nlohmann/json.hpp>

#include "slds/models/file_util.h"
#include "slds/models/model_io.h"

namespace slds {
namespace {

constexpr char kFormat[] = "slds.gait_model";

Status ReadVector3(const nlohmann::json& json, const std::string& field, Eigen::Vector3d* out) {
  Eigen::VectorXd vector;
  SLDS_RETURN_IF_ERROR(VectorFromJson(json, field, &vector));
  if (vector.size() != 3) return Status::Error("field " + field + ": expected 3 numbers");
  *out = vector;
  return Status::Ok();
}

}  // namespace

Eigen::MatrixXd GaitModel::Project(const Eigen::MatrixXd& angles) const {
  CHECK_EQ(angles.rows(), pca_mean.size());
  return pca_basis.transpose() * (angles.colwise() - pca_mean);
}

Eigen::MatrixXd GaitModel::Reconstruct(const Eigen::MatrixXd& components) const {
  CHECK_EQ(components.rows(), pca_basis.cols());
  return (pca_basis * components).colwise() + pca_mean;
}

bool GaitModel::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  const Eigen::Index channel_count = static_cast<Eigen::Index>(channels.size());
  if (channel_count == 0 || pca_mean.size() != channel_count ||
      pca_basis.rows() != channel_count || pca_basis.cols() < 1) {
    *error = "gait model: channels, pca_mean and pca_basis rows must agree (" +
             std::to_string(channel_count) + " channels)";
    return false;
  }
  if (!switching.IsValid(error)) {
    *error = "gait model switching: " + *error;
    return false;
  }
  if (switching.output_dim() != pca_basis.cols()) {
    *error = "gait model: switching outputs " + std::to_string(switching.output_dim()) +
             " != PCA components " + std::to_string(pca_basis.cols());
    return false;
  }
  if (!linear.IsValid(error)) {
    *error = "gait model linear: " + *error;
    return false;
  }
  if (linear.output_dim() != pca_basis.cols() || linear_x0.size() != linear.state_dim()) {
    *error = "gait model linear: outputs or linear_x0 size disagree with the PCA";
    return false;
  }
  if (!var.IsValid(error)) {
    *error = "gait model var: " + *error;
    return false;
  }
  if (var_order < 1 || var.state_dim() != var_order * pca_basis.cols()) {
    *error = "gait model var: state dimension must be var_order x components";
    return false;
  }
  if (mode_family != "var" && mode_family != "state_space") {
    *error = "gait model: mode_family must be \"var\" or \"state_space\", got \"" + mode_family + "\"";
    return false;
  }
  if (!mode_events.empty() && static_cast<int>(mode_events.size()) != switching.num_modes()) {
    *error = "gait model: mode_events needs one entry per mode";
    return false;
  }
  if (training_amc.size() != training_asf.size()) {
    *error = "gait model: training_amc and training_asf must pair up";
    return false;
  }
  if (switch_latency < 0 || !(sample_rate_hz > 0)) {
    *error = "gait model: switch_latency must be >= 0 and sample_rate_hz > 0";
    return false;
  }
  return true;
}

namespace {

bool HasNonFiniteNumber(const nlohmann::json& json) {
  if (json.is_null()) return true;
  if (json.is_number_float()) return !std::isfinite(json.get<double>());
  if (json.is_array() || json.is_object()) {
    for (const nlohmann::json& item : json) {
      if (HasNonFiniteNumber(item)) return true;
    }
  }
  return false;
}

}  // namespace

nlohmann::json GaitModelStability::ToJson() const {
  return {{"switching_mode_radius", switching.mode_radius},
          {"switching_cycle_radius", switching.cycle_radius},
          {"switching_worst_cycle_radius", switching.worst_cycle_radius},
          {"cycle_frames", switching.cycle_frames},
          {"linear_radius", linear_radius},
          {"linear_cycle_radius", linear_cycle_radius},
          {"var_radius", var_radius},
          {"var_cycle_radius", var_cycle_radius}};
}

Status AnalyzeGaitModelStability(const GaitModel& model, GaitModelStability* stability) {
  CHECK(stability != nullptr);
  GaitModelStability result;
  SLDS_RETURN_IF_ERROR(AnalyzeCycleStability(model.switching, &result.switching));
  const int frames = result.switching.cycle_frames;
  result.linear_radius = model.linear.SpectralRadius();
  result.linear_cycle_radius = LinearCycleRadius(model.linear, frames);
  result.var_radius = model.var.SpectralRadius();
  result.var_cycle_radius = LinearCycleRadius(model.var, frames);
  *stability = result;
  return Status::Ok();
}

Status CheckGaitModelStability(const GaitModel& model) {
  GaitModelStability stability;
  SLDS_RETURN_IF_ERROR(AnalyzeGaitModelStability(model, &stability));
  constexpr double kTolerance = 1e-9;
  if (stability.switching.worst_cycle_radius > 1.0 + kTolerance) {
    return Status::Error("the switching model is unstable over its gait cycle (cycle map spectral radius " +
                         std::to_string(stability.switching.worst_cycle_radius) +
                         " > 1): long predictions and synthesis diverge");
  }
  if (stability.linear_radius > 1.0 + kTolerance) {
    return Status::Error("the linear model is unstable (spectral radius of A " +
                         std::to_string(stability.linear_radius) + " > 1)");
  }
  return Status::Ok();
}

Status WriteGaitModel(const GaitModel& model, const std::string& path) {
  std::string error;
  if (!model.IsValid(&error)) return Status::Error(path + ": " + error);
  nlohmann::json json;
  json["format"] = kFormat;
  json["format_version"] = kModelFormatVersion;
  json["channels"] = model.channels;
  json["pca_mean"] = VectorToJson(model.pca_mean);
  json["pca_basis"] = MatrixToJson(model.pca_basis);
  json["switching"] = SwitchingSystemToJson(model.switching);
  json["mode_family"] = model.mode_family;
  // Infinity (the shared VAR in every mode) is written as the largest number a model file
  // may hold.
  json["tie_weight"] = std::min(model.tie_weight, 1e12);
  GaitModelStability stability;
  if (AnalyzeGaitModelStability(model, &stability).ok()) json["stability"] = stability.ToJson();
  json["linear"] = AffineStateSpaceToJson(model.linear);
  json["linear_x0"] = VectorToJson(model.linear_x0);
  json["var"] = AffineStateSpaceToJson(model.var);
  json["var_order"] = model.var_order;
  json["segmentation"] = model.segmentation;
  json["mode_events"] = model.mode_events;
  json["switch_latency"] = model.switch_latency;
  json["sample_rate_hz"] = model.sample_rate_hz;
  json["training_amc"] = model.training_amc;
  json["training_asf"] = model.training_asf;
  json["root"] = {{"velocity", VectorToJson(model.root_velocity)},
                  {"mean_position", VectorToJson(model.root_mean_position)},
                  {"mean_orientation", VectorToJson(model.root_mean_orientation)}};
  if (HasNonFiniteNumber(json)) {
    return Status::Error(path + ": the learned model holds a non-finite number (the "
                                "training data are out of range); nothing written");
  }
  return WriteFileAtomically(path, json.dump(1) + "\n");
}

Status CheckGaitModelForUse(const GaitModel& model, bool allow_unstable) {
  if (allow_unstable) return Status::Ok();
  // The switching model's modes may be unstable one by one (the paper's point); what must
  // be stable is the cycle, and the linear model.
  const Status stable = CheckGaitModelStability(model);
  if (!stable.ok()) return Status::Error(stable.message() + " (pass --allow_unstable to use it anyway)");
  const double radius = model.var.SpectralRadius();
  if (!(radius <= kMaxSpectralRadius)) {
    std::ostringstream message;
    message << "var model is unstable: spectral radius of A " << radius << " > " << kMaxSpectralRadius
            << " (its predictions grow without bound; pass --allow_unstable to use it anyway)";
    return Status::Error(message.str());
  }
  return Status::Ok();
}

Status ReadGaitModel(const std::string& path, GaitModel* model) {
  CHECK(model != nullptr);
  nlohmann::json json;
  SLDS_RETURN_IF_ERROR(ReadJsonFile(path, &json));
  return GaitModelFromJson(json, path, model);
}

Status GaitModelFromJson(const nlohmann::json& input, const std::string& path,
                         GaitModel* model) {
  CHECK(model != nullptr);
  nlohmann::json json = input;  // non-const operator[] never asserts on a missing key
  auto fail = [&](const std::string& message) { return Status::Error(path + ": " + message); };
  if (!json.is_object() || !json.contains("format") || json["format"] != kFormat) {
    return fail(std::string("not a gait model (expected \"format\": \"") + kFormat + "\")");
  }
  SLDS_RETURN_IF_ERROR(CheckTopLevelFormatVersion(json, path));
  for (const char* key : {"var_order", "switch_latency"}) {
    if (json.contains(key) && (!json[key].is_number_integer() || json[key].get<int64_t>() < 0 ||
                               json[key].get<int64_t>() > 100000)) {
      return fail(std::string("field ") + key + ": expected an integer from 0 to 100000");
    }
  }
  if (json.contains("sample_rate_hz") &&
      (!json["sample_rate_hz"].is_number() || !(json["sample_rate_hz"].get<double>() > 0.0) ||
       !(json["sample_rate_hz"].get<double>() <= 1e5))) {
    return fail("field sample_rate_hz: expected a number in (0, 1e5]");
  }
  for (const char* key : {"channels", "pca_mean", "pca_basis", "switching", "linear",
                          "linear_x0", "var", "var_order", "segmentation", "mode_events",
                          "switch_latency", "sample_rate_hz", "root"}) {
    if (!json.contains(key)) return fail(std::string("field ") + key + ": missing");
  }
  GaitModel result;
  try {
    result.channels = json["channels"].get<std::vector<std::string>>();
    result.segmentation = json["segmentation"].get<std::string>();
    result.mode_events = json["mode_events"].get<std::vector<std::string>>();
    result.var_order = json["var_order"].get<int>();
    result.switch_latency = json["switch_latency"].get<int>();
    result.sample_rate_hz = json["sample_rate_hz"].get<double>();
    if (json.contains("mode_family")) result.mode_family = json["mode_family"].get<std::string>();
    if (json.contains("tie_weight")) result.tie_weight = json["tie_weight"].get<double>();
    if (json.contains("training_amc")) {
      result.training_amc = json["training_amc"].get<std::vector<std::string>>();
    }
    if (json.contains("training_asf")) {
      result.training_asf = json["training_asf"].get<std::vector<std::string>>();
    }
  } catch (const nlohmann::json::exception& e) {
    return fail(std::string("bad field type: ") + e.what());
  }
  Status status = VectorFromJson(json["pca_mean"], "pca_mean", &result.pca_mean);
  if (status.ok()) status = MatrixFromJson(json["pca_basis"], "pca_basis", &result.pca_basis);
  if (status.ok()) status = SwitchingSystemFromJson(json["switching"], "switching", &result.switching);
  if (status.ok()) status = AffineStateSpaceFromJson(json["linear"], "linear", &result.linear);
  if (status.ok()) status = VectorFromJson(json["linear_x0"], "linear_x0", &result.linear_x0);
  if (status.ok()) status = AffineStateSpaceFromJson(json["var"], "var", &result.var);
  if (status.ok() && json["root"].is_object()) {
    for (const char* key : {"velocity", "mean_position", "mean_orientation"}) {
      if (!json["root"].contains(key)) {
        status = Status::Error(std::string("field root.") + key + ": missing");
        break;
      }
    }
    if (status.ok()) status = ReadVector3(json["root"]["velocity"], "root.velocity", &result.root_velocity);
    if (status.ok()) status = ReadVector3(json["root"]["mean_position"], "root.mean_position", &result.root_mean_position);
    if (status.ok()) status = ReadVector3(json["root"]["mean_orientation"], "root.mean_orientation", &result.root_mean_orientation);
  } else if (status.ok()) {
    status = Status::Error("field root: expected an object");
  }
  if (!status.ok()) return status.WithContext(path);
  std::string error;
  if (!result.IsValid(&error)) return fail(error);
  *model = std::move(result);
  return Status::Ok();
}

}  // namespace slds
