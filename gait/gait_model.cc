#include "slds/gait/gait_model.h"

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
  if (pca_residual_variance.size() != 0 &&
      (pca_residual_variance.size() != channel_count || !pca_residual_variance.allFinite() ||
       pca_residual_variance.minCoeff() < 0.0)) {
    *error = "gait model: pca_residual_variance must be empty or hold one finite value >= 0 "
             "per channel";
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

Status WriteGaitModel(const GaitModel& model, const std::string& path) {
  std::string error;
  if (!model.IsValid(&error)) return Status::Error(path + ": " + error);
  nlohmann::json json;
  json["format"] = kFormat;
  json["format_version"] = kModelFormatVersion;
  json["channels"] = model.channels;
  json["pca_mean"] = VectorToJson(model.pca_mean);
  json["pca_basis"] = MatrixToJson(model.pca_basis);
  if (model.pca_residual_variance.size() > 0) {
    json["pca_residual_variance"] = VectorToJson(model.pca_residual_variance);
  }
  json["switching"] = SwitchingSystemToJson(model.switching);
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
  return WriteFileAtomically(path, json.dump(1) + "\n");
}

Status ReadGaitModel(const std::string& path, GaitModel* model) {
  CHECK(model != nullptr);
  nlohmann::json json;
  SLDS_RETURN_IF_ERROR(ReadJsonFile(path, &json));
  auto fail = [&](const std::string& message) { return Status::Error(path + ": " + message); };
  if (!json.is_object() || !json.contains("format") || json["format"] != kFormat) {
    return fail(std::string("not a gait model (expected \"format\": \"") + kFormat + "\")");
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
  if (status.ok() && json.contains("pca_residual_variance")) {
    status = VectorFromJson(json["pca_residual_variance"], "pca_residual_variance",
                            &result.pca_residual_variance);
  }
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
