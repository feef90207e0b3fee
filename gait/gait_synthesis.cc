#include "slds/gait/gait_synthesis.h"

#include <fstream>
#include <iomanip>
#include <sstream>

#include <Eigen/QR>
#include <glog/logging.h>

#include "slds/models/switching_system.h"

namespace slds {
namespace {

bool Readable(const std::string& path) {
  std::ifstream file(path);
  return file.good();
}

// The path as given if it opens, else relative to model_dir (for relative paths).
std::string ResolveTrainingPath(const std::string& path, const std::string& model_dir) {
  if (Readable(path) || path.empty() || path[0] == '/' || model_dir.empty()) return path;
  const std::string joined = model_dir + "/" + path;
  return Readable(joined) ? joined : path;
}

nlohmann::json RealismJson(const RealismSummary& r) {
  return {{"skating_mean_mps", r.skating_mean_mps},
          {"skating_p95_mps", r.skating_p95_mps},
          {"penetration_mean_m", r.penetration_mean_m},
          {"penetration_max_m", r.penetration_max_m},
          {"contact_frames", r.contact_frames},
          {"frames", r.frames},
          {"floor", {r.floor[0], r.floor[1], r.floor[2]}}};
}

// a / b, null when b is 0 (a ratio to a perfect clip is undefined).
nlohmann::json Ratio(double a, double b) {
  return b > 0.0 ? nlohmann::json(a / b) : nlohmann::json(nullptr);
}

std::string Short(double value) {
  std::ostringstream text;
  text << std::setprecision(3) << value;
  return text.str();
}

}  // namespace

bool GaitSynthesisOptions::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  // Bounded work (docs/robustness.md): 1e5 frames (14 minutes at 120 Hz) synthesize
  // in a few seconds and about 200 MB; a million took 34 s and 1.9 GB.
  if (frames < 2 || frames > kMaxSynthesisFrames) {
    *error = "frames must be in [2, " + std::to_string(kMaxSynthesisFrames) + "], got " +
             std::to_string(frames);
    return false;
  }
  if (first_mode < 0) {
    *error = "first_mode must be >= 0, got " + std::to_string(first_mode);
    return false;
  }
  return realism.IsValid(error);
}

std::string GaitSynthesisResult::BriefReport() const {
  std::ostringstream text;
  text << motion.num_frames() << " frames, " << switches.size() << " switches; skating "
       << Short(realism.skating_mean_mps) << " m/s, penetration mean "
       << Short(realism.penetration_mean_m) << " m";
  if (has_training) {
    text << " (training clip: " << Short(training_realism.skating_mean_mps) << " m/s, "
         << Short(training_realism.penetration_mean_m) << " m)";
  }
  if (has_linear) {
    text << "; linear model: " << Short(linear_realism.skating_mean_mps) << " m/s, "
         << Short(linear_realism.penetration_mean_m) << " m";
  }
  text << "; floor " << floor_source << ", root " << root_source;
  return text.str();
}

static int ChannelRow(const std::vector<std::string>& names, const std::string& name) {
  for (size_t k = 0; k < names.size(); ++k) {
    if (names[k] == name) return static_cast<int>(k);
  }
  return -1;
}

static const char* const kRootChannels[6] = {"root.tx", "root.ty", "root.tz",
                                      "root.rx", "root.ry", "root.rz"};

Status FitRootMap(const GaitModel& model, const Motion& training, RootMap* map) {
  CHECK(map != nullptr);
  const int T = training.num_frames();
  const int q = model.components();
  if (T < q + 3) {
    return Status::Error("root map: the training clip has " + std::to_string(T) +
                         " frames, fewer than components + 3");
  }
  Eigen::MatrixXd angles(model.channels.size(), T);
  for (size_t k = 0; k < model.channels.size(); ++k) {
    const int row = ChannelRow(training.channel_names, model.channels[k]);
    if (row < 0) return Status::Error("root map: training clip has no channel " + model.channels[k]);
    angles.row(k) = training.values.row(row);
  }
  Eigen::MatrixXd root(6, T);
  for (int a = 0; a < 6; ++a) {
    const int row = ChannelRow(training.channel_names, kRootChannels[a]);
    if (row < 0) return Status::Error(std::string("root map: training clip has no ") + kRootChannels[a]);
    root.row(a) = training.values.row(row);
  }
  // Regressors [y[t]; 1] and targets for t = 0 .. T - 2 (the step needs t + 1).
  Eigen::MatrixXd X(T - 1, q + 1);
  X.leftCols(q) = model.Project(angles).leftCols(T - 1).transpose();
  X.col(q).setOnes();
  Eigen::MatrixXd targets(T - 1, 6);
  for (int t = 0; t + 1 < T; ++t) {
    for (int a = 0; a < 6; ++a) targets(t, a) = root(a, t);
    targets(t, 0) = root(0, t + 1) - root(0, t);
    targets(t, 2) = root(2, t + 1) - root(2, t);
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(X);
  if (qr.rank() < q + 1) return Status::Error("root map: the training components are rank deficient");
  map->W = qr.solve(targets).transpose();
  return Status::Ok();
}

Status ComponentsToMotion(const GaitModel& model, const Skeleton& skeleton,
                          const Eigen::MatrixXd& components, const RootMap* root_map,
                          Motion* motion, int* missing_channels) {
  CHECK(motion != nullptr);
  if (components.rows() != model.components()) {
    return Status::Error("components have " + std::to_string(components.rows()) +
                         " rows, the model " + std::to_string(model.components()));
  }
  const Eigen::MatrixXd angles = model.Reconstruct(components);
  const int T = static_cast<int>(components.cols());
  Motion result;
  result.channel_names = skeleton.ChannelNames();
  result.values = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(result.channel_names.size()), T);
  result.sample_rate_hz = model.sample_rate_hz;
  int missing = 0;
  // Root channels (x, y, z translation; x, y, z rotation) per frame.
  Eigen::MatrixXd root(6, T);
  for (int t = 0; t < T; ++t) {
    root.col(t) << model.root_mean_position + model.root_velocity * t,
        model.root_mean_orientation;
  }
  if (root_map != nullptr) {
    CHECK_EQ(root_map->W.cols(), components.rows() + 1);
    Eigen::MatrixXd X(components.rows() + 1, T);
    X.topRows(components.rows()) = components;
    X.bottomRows(1).setOnes();
    const Eigen::MatrixXd r = root_map->W * X;
    root.row(1) = r.row(1);
    root.bottomRows(3) = r.bottomRows(3);
    for (int t = 1; t < T; ++t) {
      root(0, t) = root(0, t - 1) + r(0, t - 1);
      root(2, t) = root(2, t - 1) + r(2, t - 1);
    }
  }
  for (size_t c = 0; c < result.channel_names.size(); ++c) {
    const std::string& name = result.channel_names[c];
    if (name.rfind("root.", 0) == 0) {
      const std::string dof = name.substr(5);
      if (dof.size() != 2 || (dof[0] != 't' && dof[0] != 'r') || dof[1] < 'x' || dof[1] > 'z') {
        return Status::Error("unexpected root channel " + name);
      }
      const int axis = dof[1] - 'x';
      result.values.row(c) = root.row((dof[0] == 't' ? 0 : 3) + axis);
      continue;
    }
    int row = -1;
    for (size_t k = 0; k < model.channels.size(); ++k) {
      if (model.channels[k] == name) row = static_cast<int>(k);
    }
    if (row < 0) {
      ++missing;
      continue;
    }
    result.values.row(c) = angles.row(row);
  }
  *motion = std::move(result);
  if (missing_channels != nullptr) *missing_channels = missing;
  return Status::Ok();
}

Status SynthesizeGait(const GaitModel& model, const std::string& model_dir,
                      const GaitSynthesisOptions& options, GaitSynthesisResult* result) {
  CHECK(result != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (!model.IsValid(&error)) return Status::Error(error);
  if (model.training_asf.empty()) {
    return Status::Error("gait model has no training_asf: synthesis needs the skeleton");
  }
  if (options.first_mode >= model.switching.num_modes()) {
    return Status::Error("first_mode " + std::to_string(options.first_mode) +
                         " is not a mode of the model (" +
                         std::to_string(model.switching.num_modes()) + " modes)");
  }
  GaitSynthesisResult out;
  SLDS_RETURN_IF_ERROR(
      ReadAsf(ResolveTrainingPath(model.training_asf[0], model_dir), &out.skeleton));

  SynthesisOptions synthesis;
  synthesis.frames = options.frames;
  synthesis.seed = options.seed;
  synthesis.first_mode = options.first_mode;
  synthesis.add_innovations = options.add_innovations;
  SwitchingTrajectory trajectory;
  SLDS_RETURN_IF_ERROR(Synthesize(model.switching, synthesis, &trajectory));
  out.components = trajectory.outputs;
  out.switches = trajectory.Switches();
  out.modes = trajectory.modes;
  Motion training;
  bool has_training_motion = false;
  if ((options.compare_training || options.regress_root) && !model.training_amc.empty()) {
    out.training_amc = ResolveTrainingPath(model.training_amc[0], model_dir);
    SLDS_RETURN_IF_ERROR(ReadAmc(out.training_amc, out.skeleton, &training));
    training.sample_rate_hz = model.sample_rate_hz;
    has_training_motion = true;
  }
  RootMap root_map;
  const RootMap* root = nullptr;
  out.root_source = "line";
  if (options.regress_root && has_training_motion) {
    SLDS_RETURN_IF_ERROR(FitRootMap(model, training, &root_map));
    root = &root_map;
    out.root_source = "regressed";
  }
  SLDS_RETURN_IF_ERROR(ComponentsToMotion(model, out.skeleton, out.components, root,
                                          &out.motion, &out.missing_channels));

  RealismOptions realism = options.realism;
  realism.fit_floor = true;
  out.floor_source = "fitted";
  if (options.compare_training && has_training_motion) {
    SLDS_RETURN_IF_ERROR(ComputeRealism(out.skeleton, training, realism, &out.training_realism));
    out.has_training = true;
    realism.fit_floor = false;
    realism.floor = out.training_realism.floor;
    out.floor_source = "training";
  }
  SLDS_RETURN_IF_ERROR(ComputeRealism(out.skeleton, out.motion, realism, &out.realism));
  if (options.compare_linear) {
    if (model.linear_x0.size() != model.linear.state_dim()) {
      return Status::Error("gait model: linear_x0 has " + std::to_string(model.linear_x0.size()) +
                           " entries, the linear model's state " +
                           std::to_string(model.linear.state_dim()));
    }
    const Eigen::MatrixXd linear = Simulate(model.linear, model.linear_x0, options.frames);
    SLDS_RETURN_IF_ERROR(
        ComponentsToMotion(model, out.skeleton, linear, root, &out.linear_motion, nullptr));
    SLDS_RETURN_IF_ERROR(
        ComputeRealism(out.skeleton, out.linear_motion, realism, &out.linear_realism));
    out.has_linear = true;
  }
  *result = std::move(out);
  return Status::Ok();
}

nlohmann::json GaitSynthesisJson(const GaitSynthesisOptions& options,
                                 const GaitSynthesisResult& result) {
  nlohmann::json realism = {{"switching", RealismJson(result.realism)}};
  nlohmann::json json = {{"frames", result.motion.num_frames()},
                         {"switches", result.switches},
                         {"modes", result.modes},
                         {"seed", options.seed},
                         {"add_innovations", options.add_innovations},
                         {"missing_channels", result.missing_channels},
                         {"floor_source", result.floor_source},
                         {"root_source", result.root_source},
                         {"skating_mean_mps", result.realism.skating_mean_mps},
                         {"penetration_mean_m", result.realism.penetration_mean_m},
                         {"penetration_max_m", result.realism.penetration_max_m}};
  if (result.has_linear) realism["linear"] = RealismJson(result.linear_realism);
  if (result.has_training) {
    realism["training"] = RealismJson(result.training_realism);
    json["training_amc"] = result.training_amc;
    const RealismSummary& t = result.training_realism;
    nlohmann::json ratios = {
        {"switching_skating", Ratio(result.realism.skating_mean_mps, t.skating_mean_mps)},
        {"switching_penetration",
         Ratio(result.realism.penetration_mean_m, t.penetration_mean_m)}};
    if (result.has_linear) {
      ratios["linear_skating"] = Ratio(result.linear_realism.skating_mean_mps, t.skating_mean_mps);
      ratios["linear_penetration"] =
          Ratio(result.linear_realism.penetration_mean_m, t.penetration_mean_m);
    }
    json["ratios_to_training"] = ratios;
  }
  json["realism"] = realism;
  return json;
}

}  // namespace slds
