#include "slds/gait/gait_model.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include <glog/logging.h>
#include <nlohmann/json.hpp>

#include "slds/base/file_util.h"
#include "slds/base/option_checks.h"
#include "slds/mocap/skeleton_json.h"
#include "slds/models/model_io.h"

namespace slds {
namespace {

constexpr char kFormat[] = "slds.gait_model";
// Version 2 adds "root_motion" (root outputs of the modes, contact schedule), version 3
// "skeleton" and "synthesis_reference" (synthesis without the training files).
constexpr int kGaitModelFormatVersion = 3;

nlohmann::json NumberOrNull(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

nlohmann::json RealismToJson(const RealismSummary& r) {
  return {{"floor", {r.floor[0], r.floor[1], r.floor[2]}},
          {"frames", r.frames},
          {"contact_frames", r.contact_frames},
          {"skating_mean_mps", r.skating_mean_mps},
          {"skating_p95_mps", r.skating_p95_mps},
          {"penetration_mean_m", r.penetration_mean_m},
          {"penetration_max_m", r.penetration_max_m},
          {"contact_fraction", r.contact_fraction},
          {"skate_ratio", r.skate_ratio},
          {"foot_speed_p99_mps", r.foot_speed_p99_mps},
          {"foot_speed_max_mps", r.foot_speed_max_mps},
          {"heel_strikes", r.heel_strikes},
          {"landing_ankle_height_m", NumberOrNull(r.landing_ankle_height_m)}};
}

// A number that may be null (NaN: undefined, e.g. no heel strikes).
bool NumberOrNan(const nlohmann::json& json, double* value) {
  if (json.is_null()) {
    *value = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  if (!json.is_number() || !std::isfinite(json.get<double>())) return false;
  *value = json.get<double>();
  return true;
}

Status RealismFromJson(const nlohmann::json& json, const std::string& field, RealismSummary* r) {
  const char* numbers[] = {"skating_mean_mps", "skating_p95_mps", "penetration_mean_m",
                           "penetration_max_m", "contact_fraction", "skate_ratio",
                           "foot_speed_p99_mps", "foot_speed_max_mps"};
  double* targets[] = {&r->skating_mean_mps, &r->skating_p95_mps, &r->penetration_mean_m,
                       &r->penetration_max_m, &r->contact_fraction, &r->skate_ratio,
                       &r->foot_speed_p99_mps, &r->foot_speed_max_mps};
  if (!json.is_object()) return Status::Error("field " + field + ": expected an object");
  for (int i = 0; i < 8; ++i) {
    if (!json.contains(numbers[i]) || !json[numbers[i]].is_number() ||
        !std::isfinite(json[numbers[i]].get<double>())) {
      return Status::Error("field " + field + "." + numbers[i] + ": expected a finite number");
    }
    *targets[i] = json[numbers[i]].get<double>();
  }
  for (const char* key : {"frames", "contact_frames", "heel_strikes"}) {
    if (!json.contains(key) || !json[key].is_number_integer() || json[key].get<int64_t>() < 0 ||
        json[key].get<int64_t>() > 1000000000) {
      return Status::Error("field " + field + "." + key + ": expected a count");
    }
  }
  r->frames = json["frames"].get<int>();
  r->contact_frames = json["contact_frames"].get<int>();
  r->heel_strikes = json["heel_strikes"].get<int>();
  if (!json.contains("landing_ankle_height_m") ||
      !NumberOrNan(json["landing_ankle_height_m"], &r->landing_ankle_height_m)) {
    return Status::Error("field " + field + ".landing_ankle_height_m: expected a number or null");
  }
  Eigen::VectorXd floor;
  if (!json.contains("floor")) return Status::Error("field " + field + ".floor: missing");
  SLDS_RETURN_IF_ERROR(VectorFromJson(json["floor"], field + ".floor", &floor));
  if (floor.size() != 3) return Status::Error("field " + field + ".floor: expected 3 numbers");
  r->floor = floor;
  return Status::Ok();
}

nlohmann::json ReferenceToJson(const SynthesisReference& reference) {
  const GaitStatistics& g = reference.statistics;
  return {{"clips", reference.clips},
          {"first_clip", RealismToJson(reference.first_clip)},
          {"mean", RealismToJson(reference.mean)},
          {"statistics",
           {{"heel_strikes", g.heel_strikes},
            {"step_time_s", NumberOrNull(g.step_time_s)},
            {"step_length_m", NumberOrNull(g.step_length_m)},
            {"speed_mps", g.speed_mps},
            {"channel_mean", VectorToJson(g.channel_mean)},
            {"channel_range", VectorToJson(g.channel_range)}}}};
}

Status ReferenceFromJson(const nlohmann::json& json, SynthesisReference* reference) {
  const std::string field = "synthesis_reference";
  if (!json.is_object()) return Status::Error("field " + field + ": expected an object");
  for (const char* key : {"clips", "first_clip", "mean", "statistics"}) {
    if (!json.contains(key)) return Status::Error("field " + field + "." + key + ": missing");
  }
  SynthesisReference result;
  result.present = true;
  if (!json["clips"].is_number_integer() || json["clips"].get<int64_t>() < 1 ||
      json["clips"].get<int64_t>() > 1000000) {
    return Status::Error("field " + field + ".clips: expected a positive count");
  }
  result.clips = json["clips"].get<int>();
  SLDS_RETURN_IF_ERROR(RealismFromJson(json["first_clip"], field + ".first_clip", &result.first_clip));
  SLDS_RETURN_IF_ERROR(RealismFromJson(json["mean"], field + ".mean", &result.mean));
  const nlohmann::json& g = json["statistics"];
  GaitStatistics& s = result.statistics;
  if (!g.is_object() || !g.contains("heel_strikes") || !g["heel_strikes"].is_number_integer() ||
      !g.contains("step_time_s") || !NumberOrNan(g["step_time_s"], &s.step_time_s) ||
      !g.contains("step_length_m") || !NumberOrNan(g["step_length_m"], &s.step_length_m) ||
      !g.contains("speed_mps") || !NumberOrNan(g["speed_mps"], &s.speed_mps) ||
      !g.contains("channel_mean") || !g.contains("channel_range")) {
    return Status::Error("field " + field + ".statistics: expected heel_strikes, step_time_s, "
                         "step_length_m, speed_mps, channel_mean and channel_range");
  }
  s.heel_strikes = g["heel_strikes"].get<int>();
  SLDS_RETURN_IF_ERROR(VectorFromJson(g["channel_mean"], field + ".statistics.channel_mean", &s.channel_mean));
  SLDS_RETURN_IF_ERROR(VectorFromJson(g["channel_range"], field + ".statistics.channel_range", &s.channel_range));
  if (s.channel_mean.size() != s.channel_range.size()) {
    return Status::Error("field " + field + ".statistics: channel_mean and channel_range differ in size");
  }
  *reference = std::move(result);
  return Status::Ok();
}

Status ReadVector3(const nlohmann::json& json, const std::string& field, Eigen::Vector3d* out) {
  Eigen::VectorXd vector;
  SLDS_RETURN_IF_ERROR(VectorFromJson(json, field, &vector));
  if (vector.size() != 3) return Status::Error("field " + field + ": expected 3 numbers");
  *out = vector;
  return Status::Ok();
}

nlohmann::json RootOutputMapToJson(const RootOutputMap& map) {
  nlohmann::json json = {{"C", MatrixToJson(map.C)}, {"d", VectorToJson(map.d)}};
  if (map.phase_mean.size() > 0) json["phase_mean"] = MatrixToJson(map.phase_mean);
  return json;
}

Status RootOutputMapFromJson(const nlohmann::json& json, const std::string& field,
                             RootOutputMap* map) {
  if (!json.is_object() || !json.contains("C") || !json.contains("d")) {
    return Status::Error("field " + field + ": expected an object with C and d");
  }
  SLDS_RETURN_IF_ERROR(MatrixFromJson(json["C"], field + ".C", &map->C));
  SLDS_RETURN_IF_ERROR(VectorFromJson(json["d"], field + ".d", &map->d));
  if (json.contains("phase_mean")) {
    SLDS_RETURN_IF_ERROR(MatrixFromJson(json["phase_mean"], field + ".phase_mean", &map->phase_mean));
  }
  return Status::Ok();
}

nlohmann::json RootModelToJson(const GaitRootModel& root) {
  nlohmann::json modes = nlohmann::json::array(), phases = nlohmann::json::array();
  for (const RootOutputMap& map : root.modes) modes.push_back(RootOutputMapToJson(map));
  for (const Eigen::MatrixXd& phase : root.contact_phase) phases.push_back(MatrixToJson(phase));
  return {{"kind", root.kind},
          {"modes", modes},
          {"linear", RootOutputMapToJson(root.linear)},
          {"start_position", VectorToJson(root.start_position)},
          {"start_heading_deg", root.start_heading_deg},
          {"floor", VectorToJson(root.floor)},
          {"contact_height_m", root.contact_height_m},
          {"contact_speed_mps", root.contact_speed_mps},
          {"stance_height_m", VectorToJson(root.stance_height_m)},
          {"swing_clearance_m", root.swing_clearance_m},
          {"contact_phase", phases}};
}

Status RootModelFromJson(const nlohmann::json& json, GaitRootModel* root) {
  for (const char* key : {"kind", "modes", "linear", "start_position", "start_heading_deg",
                          "floor", "contact_height_m", "contact_speed_mps", "stance_height_m",
                          "swing_clearance_m", "contact_phase"}) {
    if (!json.contains(key)) return Status::Error(std::string("field root_motion.") + key + ": missing");
  }
  GaitRootModel result;
  result.present = true;
  try {
    result.kind = json["kind"].get<std::string>();
    result.start_heading_deg = json["start_heading_deg"].get<double>();
    result.contact_height_m = json["contact_height_m"].get<double>();
    result.contact_speed_mps = json["contact_speed_mps"].get<double>();
    result.swing_clearance_m = json["swing_clearance_m"].get<double>();
  } catch (const nlohmann::json::exception& e) {
    return Status::Error(std::string("root_motion: bad field type: ") + e.what());
  }
  if (!json["modes"].is_array() || !json["contact_phase"].is_array()) {
    return Status::Error("field root_motion.modes and .contact_phase: expected arrays");
  }
  for (size_t l = 0; l < json["modes"].size(); ++l) {
    RootOutputMap map;
    SLDS_RETURN_IF_ERROR(RootOutputMapFromJson(json["modes"][l],
                                               "root_motion.modes[" + std::to_string(l) + "]", &map));
    result.modes.push_back(std::move(map));
  }
  SLDS_RETURN_IF_ERROR(RootOutputMapFromJson(json["linear"], "root_motion.linear", &result.linear));
  for (size_t l = 0; l < json["contact_phase"].size(); ++l) {
    Eigen::MatrixXd phase;
    SLDS_RETURN_IF_ERROR(MatrixFromJson(json["contact_phase"][l],
                                        "root_motion.contact_phase[" + std::to_string(l) + "]", &phase));
    result.contact_phase.push_back(std::move(phase));
  }
  SLDS_RETURN_IF_ERROR(ReadVector3(json["start_position"], "root_motion.start_position", &result.start_position));
  SLDS_RETURN_IF_ERROR(ReadVector3(json["floor"], "root_motion.floor", &result.floor));
  Eigen::VectorXd stance;
  SLDS_RETURN_IF_ERROR(VectorFromJson(json["stance_height_m"], "root_motion.stance_height_m", &stance));
  if (stance.size() != 2) return Status::Error("field root_motion.stance_height_m: expected 2 numbers");
  result.stance_height_m = stance;
  *root = std::move(result);
  return Status::Ok();
}

bool RootOutputMapIsValid(const RootOutputMap& map, int n, bool needs_phase, std::string* error) {
  if (map.C.rows() != 6 || map.C.cols() != n || map.d.size() != 6 || !map.C.allFinite() ||
      !map.d.allFinite()) {
    return InvalidOption(error, "C must be 6 x " + std::to_string(n) + " and d 6 finite numbers");
  }
  if ((needs_phase && (map.phase_mean.rows() != 6 || map.phase_mean.cols() < 1)) ||
      !map.phase_mean.allFinite()) {
    return InvalidOption(error, "phase_mean must be 6 x bins (bins >= 1), finite");
  }
  return true;
}

bool RootModelIsValid(const GaitModel& model, std::string* error) {
  const GaitRootModel& root = model.root_motion;
  if (root.kind != "state" && root.kind != "phase") {
    return InvalidOption(
        error, "root_motion.kind must be \"state\" or \"phase\", got \"" + root.kind + "\"");
  }
  const int L = model.switching.num_modes();
  if (static_cast<int>(root.modes.size()) != L || static_cast<int>(root.contact_phase.size()) != L) {
    *error = "root_motion: modes and contact_phase need one entry per mode (" + std::to_string(L) + ")";
    return false;
  }
  for (int l = 0; l < L; ++l) {
    if (!RootOutputMapIsValid(root.modes[l], model.switching.modes[l].model.state_dim(), true, error)) {
      return InvalidOption(error, "root_motion.modes[" + std::to_string(l) + "]: " + *error);
    }
    const Eigen::MatrixXd& phase = root.contact_phase[l];
    if (phase.rows() != 2 || phase.cols() != root.phase_bins() || phase.cols() < 1 ||
        !phase.allFinite() || phase.minCoeff() < 0.0 || phase.maxCoeff() > 1.0) {
      return InvalidOption(
          error, "root_motion.contact_phase[" + std::to_string(l) +
                     "]: expected 2 x bins shares in [0, 1], the same bins in every mode");
    }
  }
  if (!RootOutputMapIsValid(root.linear, model.linear.state_dim(), false, error)) {
    return InvalidOption(error, "root_motion.linear: " + *error);
  }
  if (!root.start_position.allFinite() || !std::isfinite(root.start_heading_deg) ||
      !root.floor.allFinite() || !root.stance_height_m.allFinite() ||
      !std::isfinite(root.swing_clearance_m) ||
      !(root.contact_height_m > 0.0) || !(root.contact_speed_mps > 0.0)) {
    return InvalidOption(error,
                         "root_motion: start, floor and stance heights must be finite and contact "
                         "thresholds > 0");
  }
  return true;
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
    return InvalidOption(error, "gait model: channels, pca_mean and pca_basis rows must agree (" +
                                    std::to_string(channel_count) + " channels)");
  }
  if (pca_residual_variance.size() != 0 &&
      (pca_residual_variance.size() != channel_count || !pca_residual_variance.allFinite() ||
       pca_residual_variance.minCoeff() < 0.0)) {
    return InvalidOption(
        error,
        "gait model: pca_residual_variance must be empty or hold one finite value >= 0 "
        "per channel");
  }
  if (!interval_calibration.empty() && !interval_calibration.IsValid(error)) {
    return InvalidOption(error, "gait model: " + *error);
  }
  if (!switching.IsValid(error)) return InvalidOption(error, "gait model switching: " + *error);
  if (switching.output_dim() != pca_basis.cols()) {
    return InvalidOption(error, "gait model: switching outputs " +
                                    std::to_string(switching.output_dim()) + " != PCA components " +
                                    std::to_string(pca_basis.cols()));
  }
  if (!phase_template.empty() &&
      (phase_template.components() != pca_basis.cols() ||
       phase_template.num_modes() != switching.num_modes())) {
    return InvalidOption(
        error, "gait model: phase_template must have one template per mode of the PCA components");
  }
  if (!linear.IsValid(error)) return InvalidOption(error, "gait model linear: " + *error);
  if (linear.output_dim() != pca_basis.cols() || linear_x0.size() != linear.state_dim()) {
    return InvalidOption(error,
                         "gait model linear: outputs or linear_x0 size disagree with the PCA");
  }
  if (!var.IsValid(error)) return InvalidOption(error, "gait model var: " + *error);
  if (var_order < 1 || var.state_dim() != var_order * pca_basis.cols()) {
    return InvalidOption(error, "gait model var: state dimension must be var_order x components");
  }
  if (full_var.state_dim() > 0) {
    if (!full_var.IsValid(error)) return InvalidOption(error, "gait model full_var: " + *error);
    if (full_var.output_dim() != static_cast<int>(channels.size()) ||
        full_var.state_dim() != var_order * full_var.output_dim()) {
      return InvalidOption(error, "gait model full_var: must be a VAR(var_order) of every channel");
    }
  }
  if (mode_family != "var" && mode_family != "state_space") {
    *error = "gait model: mode_family must be \"var\" or \"state_space\", got \"" + mode_family + "\"";
    return false;
  }
  if (!mode_events.empty() && static_cast<int>(mode_events.size()) != switching.num_modes()) {
    return InvalidOption(error, "gait model: mode_events needs one entry per mode");
  }
  for (const std::string& event : mode_events) {
    static const char* const kEvents[] = {"switch", "heel_strike:left", "heel_strike:right",
                                          "toe_off:left", "toe_off:right"};
    if (std::find(std::begin(kEvents), std::end(kEvents), event) == std::end(kEvents)) {
      return InvalidOption(
          error, "gait model: mode_events: unknown event \"" + event +
                     "\" (expected switch, heel_strike:left/right or toe_off:left/right)");
    }
  }
  std::set<std::string> seen_channels;
  for (const std::string& channel : channels) {
    const size_t dot = channel.rfind('.');
    const std::string dof = dot == std::string::npos ? "" : channel.substr(dot + 1);
    if (dot == 0 || (dof != "tx" && dof != "ty" && dof != "tz" && dof != "rx" && dof != "ry" &&
                     dof != "rz")) {
      return InvalidOption(
          error, "gait model: channels: expected BONE.DOF (dof tx, ty, tz, rx, ry or rz), got \"" +
                     channel + "\"");
    }
    if (!seen_channels.insert(channel).second) {
      return InvalidOption(error, "gait model: channels: \"" + channel + "\" appears twice");
    }
  }
  if (training_amc.size() != training_asf.size()) {
    return InvalidOption(error, "gait model: training_amc and training_asf must pair up");
  }
  if (switch_latency < 0 || !(sample_rate_hz > 0)) {
    return InvalidOption(error, "gait model: switch_latency must be >= 0 and sample_rate_hz > 0");
  }
  if (root_motion.present && !RootModelIsValid(*this, error)) return false;
  if (has_skeleton) {
    const std::vector<std::string> names = skeleton.ChannelNames();
    for (const std::string& channel : channels) {
      if (std::find(names.begin(), names.end(), channel) == names.end()) {
        return InvalidOption(error, "gait model: the skeleton has no channel " + channel);
      }
    }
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
  // The version of what the model holds: 3 with root motion, skeleton and reference,
  // 2 with root motion only, 1 with neither (a reader of that version can read it).
  const bool self_contained = model.root_motion.present && model.has_skeleton && model.reference.present;
  json["format_version"] = self_contained ? kGaitModelFormatVersion : model.root_motion.present ? 2 : 1;
  json["channels"] = model.channels;
  json["pca_mean"] = VectorToJson(model.pca_mean);
  json["pca_basis"] = MatrixToJson(model.pca_basis);
  if (model.pca_residual_variance.size() > 0) {
    json["pca_residual_variance"] = VectorToJson(model.pca_residual_variance);
  }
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
  if (model.root_motion.present) json["root_motion"] = RootModelToJson(model.root_motion);
  if (!model.phase_template.empty()) json["phase_template"] = model.phase_template.ToJson();
  if (model.has_skeleton) json["skeleton"] = SkeletonToJson(model.skeleton);
  if (model.reference.present) json["synthesis_reference"] = ReferenceToJson(model.reference);
  if (model.full_var.state_dim() > 0) json["full_var"] = AffineStateSpaceToJson(model.full_var);
  if (!model.interval_calibration.empty()) json["interval_calibration"] = model.interval_calibration.ToJson();
  if (!model.phase_blend.empty()) json["phase_blend"] = model.phase_blend.ToJson();
  // (null stands for an undefined statistic, e.g. a step time without heel strikes)
  nlohmann::json checked = json;
  checked.erase("synthesis_reference");
  if (HasNonFiniteNumber(checked)) {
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
  SLDS_RETURN_IF_ERROR(CheckTopLevelFormatVersion(json, path, kGaitModelFormatVersion));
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
  int version = 1;
  if (status.ok() && json.contains("format_version")) {
    // Checked above (CheckTopLevelFormatVersion): an integer, possibly written as 2.0.
    {
      version = static_cast<int>(json["format_version"].get<double>());
      if (version < 1 || version > kGaitModelFormatVersion) {
        status = Status::Error("field format_version: " + std::to_string(version) +
                               " is not supported (1 to " +
                               std::to_string(kGaitModelFormatVersion) + ")");
      }
    }
  }
  if (status.ok() && json.contains("phase_template")) {
    status = PhaseTemplate::FromJson(json["phase_template"], "field phase_template", &result.phase_template);
  }
  if (status.ok() && json.contains("full_var")) {
    status = AffineStateSpaceFromJson(json["full_var"], "full_var", &result.full_var);
  }
  if (status.ok() && json.contains("phase_blend")) {
    status = HorizonBlend::FromJson(json["phase_blend"], "field phase_blend", &result.phase_blend);
  }
  if (status.ok() && json.contains("interval_calibration")) {
    status = IntervalCalibration::FromJson(json["interval_calibration"], "field interval_calibration",
                                           &result.interval_calibration);
  } else if (status.ok()) {
    result.interval_note = "model file without interval_calibration: the predictive intervals are "
                           "Gaussian (prediction +- z s), not calibrated on held-out clips; relearn "
                           "with slds_learn for calibrated ones";
  }
  if (status.ok() && json.contains("root_motion")) {
    status = RootModelFromJson(json["root_motion"], &result.root_motion);
  } else if (status.ok()) {
    result.root_warning = "format_version " + std::to_string(version) +
                          " model without root_motion: synthesis uses the old root rule "
                          "(root from the first training clip, no planted feet); "
                          "relearn with slds_learn for modelled root motion";
  }
  if (status.ok() && json.contains("skeleton")) {
    status = SkeletonFromJson(json["skeleton"], "field skeleton", &result.skeleton);
    result.has_skeleton = status.ok();
  }
  if (status.ok() && json.contains("synthesis_reference")) {
    status = ReferenceFromJson(json["synthesis_reference"], &result.reference);
  }
  if (status.ok() && (!result.has_skeleton || !result.reference.present)) {
    result.format_warning = "format_version " + std::to_string(version) +
                            " model file without " +
                            (result.has_skeleton ? "" : std::string("an embedded skeleton") +
                                                            (result.reference.present ? "" : " and ")) +
                            (result.reference.present ? "" : "the training clips' realism") +
                            ": synthesis reads the training files it names (training_asf, "
                            "training_amc); relearn with slds_learn for a self-contained file";
  }
  if (!status.ok()) return status.WithContext(path);
  std::string error;
  if (!result.IsValid(&error)) return fail(error);
  *model = std::move(result);
  return Status::Ok();
}

}  // namespace slds
