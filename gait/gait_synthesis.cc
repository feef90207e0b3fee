#include "slds/gait/gait_synthesis.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <sstream>

#include <Eigen/QR>
#include <glog/logging.h>

#include "slds/gait/root_motion.h"
#include "slds/models/switching_system.h"

namespace slds {
namespace {

// Exists (without opening: a FIFO would block); the reader refuses non-regular files.
bool Readable(const std::string& path) {
  std::error_code error;
  return std::filesystem::exists(path, error);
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
          {"contact_fraction", r.contact_fraction},
          {"skate_ratio", r.skate_ratio},
          {"floor", {r.floor[0], r.floor[1], r.floor[2]}}};
}

// a / b, null when b is 0 (a ratio to a perfect clip is undefined).
// A quantity that does not exist (no heel strike in a short synthesis, a zero
// denominator) is NaN here and left out of the object by DropMissing: never null.
double Ratio(double a, double b) {
  return b > 0.0 ? a / b : std::numeric_limits<double>::quiet_NaN();
}

double Finite(double value) {
  return std::isfinite(value) ? value : std::numeric_limits<double>::quiet_NaN();
}

nlohmann::json DropMissing(nlohmann::json json) {
  for (auto it = json.begin(); it != json.end();) {
    if (it->is_number_float() && !std::isfinite(it->get<double>())) {
      it = json.erase(it);
    } else {
      ++it;
    }
  }
  return json;
}

// Gait statistics, and against the training clips' means: step time, length and speed
// ratios, the mean absolute difference of the channel means and the mean ratio of the
// channel ranges.
nlohmann::json StatisticsJson(const GaitStatistics& g, const GaitStatistics& training) {
  nlohmann::json json = {{"heel_strikes", g.heel_strikes},
                         {"step_time_s", Finite(g.step_time_s)},
                         {"step_length_m", Finite(g.step_length_m)},
                         {"speed_mps", Finite(g.speed_mps)}};
  if (g.channel_mean.size() == training.channel_mean.size() && g.channel_mean.size() > 0) {
    json["channel_mean_difference_deg"] = (g.channel_mean - training.channel_mean).cwiseAbs().mean();
    double ratio = 0.0;
    int count = 0;
    for (Eigen::Index k = 0; k < g.channel_range.size(); ++k) {
      if (training.channel_range[k] > 0) {
        ratio += g.channel_range[k] / training.channel_range[k];
        ++count;
      }
    }
    json["channel_range_ratio"] =
        count > 0 ? ratio / count : std::numeric_limits<double>::quiet_NaN();
    json["step_time_ratio"] = Finite(g.step_time_s / training.step_time_s);
    json["step_length_ratio"] = Finite(g.step_length_m / training.step_length_m);
    json["speed_ratio"] = Finite(g.speed_mps / training.speed_mps);
  }
  return DropMissing(json);
}

nlohmann::json PlantingJson(const FootPlantingSummary& p) {
  return {{"plants", p.plants},
          {"planted_frames", p.planted_frames},
          {"pose_change_rms_deg", p.pose_change_rms_deg},
          {"pose_change_max_deg", p.pose_change_max_deg},
          {"root_change_rms_m", p.root_change_rms_m},
          {"max_constraint_error_m", p.max_constraint_error_m},
          {"unconverged_frames", p.unconverged_frames}};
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
  if (!planting.IsValid(error)) {
    *error = "planting: " + *error;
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
  if (planted) {
    text << "; raw synthesis " << Short(raw_realism.skating_mean_mps) << " m/s; planting "
         << Short(planting.pose_change_rms_deg) << " deg RMS";
  }
  text << "; floor " << floor_source << ", root " << root_source;
  if (!root_warning.empty()) text << " (" << root_warning << ")";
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

namespace {

// Root rows of a motion from a 6 x T block (tx, ty, tz, rx, ry, rz).
void SetRootChannels(const Eigen::MatrixXd& root, Motion* motion) {
  for (int a = 0; a < 6; ++a) {
    const int row = ChannelRow(motion->channel_names, kRootChannels[a]);
    if (row >= 0) motion->values.row(row) = root.row(a);
  }
}

// The modelled root (root_motion) of a synthesis from its root features.
Status ModelledRoot(const GaitModel& model, const Skeleton& skeleton,
                    const Eigen::MatrixXd& features, Motion* motion) {
  Eigen::MatrixXd root;
  SLDS_RETURN_IF_ERROR(IntegrateRootFeatures(skeleton, features, model.root_motion.start_position,
                                             model.root_motion.start_heading_deg, &root));
  SetRootChannels(root, motion);
  return Status::Ok();
}

// Realism and gait statistics averaged over every training clip.
Status TrainingMeans(const GaitModel& model, const std::string& model_dir,
                     const RealismOptions& options, GaitSynthesisResult* out) {
  RealismSummary mean;
  GaitStatistics statistics;
  const int count = static_cast<int>(model.training_amc.size());
  for (int i = 0; i < count; ++i) {
    Skeleton skeleton;
    Motion motion;
    SLDS_RETURN_IF_ERROR(ReadAsf(ResolveTrainingPath(model.training_asf[i], model_dir), &skeleton));
    SLDS_RETURN_IF_ERROR(ReadAmc(ResolveTrainingPath(model.training_amc[i], model_dir), skeleton, &motion));
    motion.sample_rate_hz = model.sample_rate_hz;
    RealismOptions own = options;
    own.fit_floor = true;
    RealismSummary r;
    SLDS_RETURN_IF_ERROR(ComputeRealism(skeleton, motion, own, &r));
    GaitStatistics g;
    SLDS_RETURN_IF_ERROR(ComputeGaitStatistics(skeleton, motion, &g));
    const double w = 1.0 / count;
    mean.frames += r.frames;
    mean.contact_frames += r.contact_frames;
    mean.skating_mean_mps += w * r.skating_mean_mps;
    mean.skating_p95_mps += w * r.skating_p95_mps;
    mean.penetration_mean_m += w * r.penetration_mean_m;
    mean.penetration_max_m = std::max(mean.penetration_max_m, r.penetration_max_m);
    mean.contact_fraction += w * r.contact_fraction;
    mean.skate_ratio += w * r.skate_ratio;
    if (i == 0) {
      statistics = g;
      statistics.step_time_s = statistics.step_length_m = statistics.speed_mps = 0.0;
      statistics.channel_mean.setZero();
      statistics.channel_range.setZero();
      statistics.heel_strikes = 0;
    }
    if (g.channel_mean.size() != statistics.channel_mean.size()) {
      return Status::Error(model.training_amc[i] + ": channels differ from the first training clip's");
    }
    statistics.heel_strikes += g.heel_strikes;
    statistics.step_time_s += w * g.step_time_s;
    statistics.step_length_m += w * g.step_length_m;
    statistics.speed_mps += w * g.speed_mps;
    statistics.channel_mean += w * g.channel_mean;
    statistics.channel_range += w * g.channel_range;
  }
  out->training_mean_realism = mean;
  out->training_statistics = statistics;
  out->training_clips = count;
  return Status::Ok();
}

// Realism (and statistics) of one synthesized motion on the given floor settings.
Status Score(const Skeleton& skeleton, const Motion& motion, const RealismOptions& realism,
             bool statistics, RealismSummary* summary, GaitStatistics* gait) {
  SLDS_RETURN_IF_ERROR(ComputeRealism(skeleton, motion, realism, summary));
  if (statistics) SLDS_RETURN_IF_ERROR(ComputeGaitStatistics(skeleton, motion, gait));
  return Status::Ok();
}

// The linear model's synthesis: raw, then planted where its feet are low and slow.
Status SynthesizeLinear(const GaitModel& model, const GaitSynthesisOptions& options,
                        const RootMap* root, const RealismOptions& realism,
                        GaitSynthesisResult* out) {
  if (model.linear_x0.size() != model.linear.state_dim()) {
    return Status::Error("gait model: linear_x0 has " + std::to_string(model.linear_x0.size()) +
                         " entries, the linear model's state " +
                         std::to_string(model.linear.state_dim()));
  }
  Eigen::MatrixXd states;
  const Eigen::MatrixXd linear =
      Simulate(model.linear, model.linear_x0, options.frames, Eigen::MatrixXd(), &states);
  SLDS_RETURN_IF_ERROR(
      ComponentsToMotion(model, out->skeleton, linear, root, &out->linear_raw_motion, nullptr));
  if (out->root_source == "modelled") {
    const RootOutputMap& map = model.root_motion.linear;
    const Eigen::MatrixXd features = (map.C * states).colwise() + map.d;
    SLDS_RETURN_IF_ERROR(ModelledRoot(model, out->skeleton, features, &out->linear_raw_motion));
  }
  out->linear_motion = out->linear_raw_motion;
  if (out->planted) {
    SLDS_RETURN_IF_ERROR(LowAndSlowContacts(out->skeleton, out->linear_raw_motion, model.root_motion,
                                            options.planting, &out->linear_contacts));
    SLDS_RETURN_IF_ERROR(PlantFeet(out->skeleton, out->linear_raw_motion, out->linear_contacts,
                                   model.root_motion.floor, model.root_motion.stance_height_m,
                                   options.planting, &out->linear_motion, &out->linear_planting));
  }
  SLDS_RETURN_IF_ERROR(Score(out->skeleton, out->linear_motion, realism, out->has_statistics,
                             &out->linear_realism, &out->linear_statistics));
  SLDS_RETURN_IF_ERROR(Score(out->skeleton, out->linear_raw_motion, realism, out->has_statistics,
                             &out->linear_raw_realism, &out->linear_raw_statistics));
  out->has_linear = true;
  return Status::Ok();
}

}  // namespace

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
  // Every model channel must be one of the skeleton's (a channel the skeleton lacks
  // would be synthesized and then silently dropped).
  const std::vector<std::string> skeleton_channels = out.skeleton.ChannelNames();
  for (const std::string& channel : model.channels) {
    if (std::find(skeleton_channels.begin(), skeleton_channels.end(), channel) ==
        skeleton_channels.end()) {
      return Status::Error("channel '" + channel + "' is not a channel of the skeleton " +
                           model.training_asf[0]);
    }
  }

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
  const bool modelled = model.root_motion.present && options.regress_root;
  out.root_warning = model.root_warning;
  Motion training;
  bool has_training_motion = false;
  if ((options.compare_training || (options.regress_root && !modelled)) &&
      !model.training_amc.empty()) {
    out.training_amc = ResolveTrainingPath(model.training_amc[0], model_dir);
    SLDS_RETURN_IF_ERROR(ReadAmc(out.training_amc, out.skeleton, &training));
    training.sample_rate_hz = model.sample_rate_hz;
    has_training_motion = true;
  }
  RootMap root_map;
  const RootMap* root = nullptr;
  out.root_source = modelled ? "modelled" : "line";
  if (options.regress_root && !modelled && has_training_motion) {
    SLDS_RETURN_IF_ERROR(FitRootMap(model, training, &root_map));
    root = &root_map;
    out.root_source = "regressed";
  }
  SLDS_RETURN_IF_ERROR(ComponentsToMotion(model, out.skeleton, out.components, root,
                                          &out.raw_motion, &out.missing_channels));
  if (modelled) {
    std::vector<Eigen::VectorXd> x0;
    for (size_t s = 0; s < trajectory.modes.size(); ++s) {
      x0.push_back(model.switching.modes[trajectory.modes[s]]
                       .initial_states[trajectory.initial_state_indices[s]]);
    }
    const Eigen::MatrixXd features = SwitchingRootFeatures(
        model, trajectory.segment_starts, trajectory.modes, x0, options.frames);
    SLDS_RETURN_IF_ERROR(ModelledRoot(model, out.skeleton, features, &out.raw_motion));
  }
  out.motion = out.raw_motion;
  out.planted = options.plant_feet && model.root_motion.present;
  GaitSynthesisOptions planting_options = options;
  planting_options.planting.swing_clearance_m = model.root_motion.swing_clearance_m;
  if (out.planted) {
    out.contacts = ScheduleContacts(model, trajectory.segment_starts, trajectory.modes, options.frames);
    SLDS_RETURN_IF_ERROR(PlantFeet(out.skeleton, out.raw_motion, out.contacts, model.root_motion.floor,
                                   model.root_motion.stance_height_m, planting_options.planting,
                                   &out.motion, &out.planting));
  }

  RealismOptions realism = options.realism;
  realism.fit_floor = true;
  out.floor_source = "fitted";
  if (options.compare_training && has_training_motion) {
    SLDS_RETURN_IF_ERROR(ComputeRealism(out.skeleton, training, realism, &out.training_realism));
    out.has_training = true;
    realism.fit_floor = false;
    realism.floor = out.training_realism.floor;
    out.floor_source = "training";
    if (options.compare_all_training) {
      SLDS_RETURN_IF_ERROR(TrainingMeans(model, model_dir, options.realism, &out));
      out.has_statistics = true;
    }
  }
  SLDS_RETURN_IF_ERROR(Score(out.skeleton, out.motion, realism, out.has_statistics, &out.realism,
                             &out.statistics));
  SLDS_RETURN_IF_ERROR(Score(out.skeleton, out.raw_motion, realism, out.has_statistics,
                             &out.raw_realism, &out.raw_statistics));
  if (options.compare_linear) {
    SLDS_RETURN_IF_ERROR(SynthesizeLinear(model, planting_options, root, realism, &out));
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
  realism["switching_raw"] = RealismJson(result.raw_realism);
  json["planted"] = result.planted;
  if (!result.root_warning.empty()) json["root_warning"] = result.root_warning;
  if (result.planted) {
    json["planting"] = {{"switching", PlantingJson(result.planting)}};
    if (result.has_linear) json["planting"]["linear"] = PlantingJson(result.linear_planting);
  }
  if (result.has_linear) {
    realism["linear"] = RealismJson(result.linear_realism);
    realism["linear_raw"] = RealismJson(result.linear_raw_realism);
  }
  if (result.has_statistics) {
    realism["training_mean"] = RealismJson(result.training_mean_realism);
    realism["training_mean"]["clips"] = result.training_clips;
    const GaitStatistics& t = result.training_statistics;
    nlohmann::json statistics = {{"training_mean", StatisticsJson(t, t)},
                                 {"switching", StatisticsJson(result.statistics, t)},
                                 {"switching_raw", StatisticsJson(result.raw_statistics, t)}};
    if (result.has_linear) {
      statistics["linear"] = StatisticsJson(result.linear_statistics, t);
      statistics["linear_raw"] = StatisticsJson(result.linear_raw_statistics, t);
    }
    json["gait_statistics"] = statistics;
  }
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
    json["ratios_to_training"] = DropMissing(ratios);
  }
  json["realism"] = realism;
  return json;
}

}  // namespace slds
