#include "slds/gait/gait_synthesis.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <sstream>

#include <Eigen/QR>
#include <glog/logging.h>

#include "slds/base/option_checks.h"
#include "slds/base/random.h"
#include "slds/base/string_printf.h"
#include "slds/gait/root_motion.h"
#include "slds/mocap/kinematics.h"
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

// The skeleton and motion of training clip i (an ASF/AMC pair, or a BVH with no ASF).
Status ReadTrainingClip(const GaitModel& model, int i, const std::string& model_dir,
                        Skeleton* skeleton, Motion* motion) {
  const std::string asf = model.training_asf[i].empty()
                              ? std::string()
                              : ResolveTrainingPath(model.training_asf[i], model_dir);
  return ReadClipFile(asf, ResolveTrainingPath(model.training_amc[i], model_dir), skeleton, motion);
}

// The contact reference options of a skeleton's built-in map.
Status MappedContactOptions(const Skeleton& skeleton, ContactReferenceOptions* options) {
  SkeletonMap map;
  SLDS_RETURN_IF_ERROR(FindSkeletonMap(skeleton, &map));
  ApplySkeletonMap(map, options);
  return Status::Ok();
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

// A landing height that does not exist (no heel strike) is left out, never null.
nlohmann::json RealismJson(const RealismSummary& r) {
  return DropMissing({{"skating_mean_mps", r.skating_mean_mps},
          {"skating_p95_mps", r.skating_p95_mps},
          {"penetration_mean_m", r.penetration_mean_m},
          {"penetration_max_m", r.penetration_max_m},
          {"contact_frames", r.contact_frames},
          {"frames", r.frames},
          {"contact_fraction", r.contact_fraction},
          {"skate_ratio", r.skate_ratio},
          {"foot_speed_p99_mps", r.foot_speed_p99_mps},
          {"foot_speed_max_mps", r.foot_speed_max_mps},
          {"heel_strikes", r.heel_strikes},
          {"landing_ankle_height_m", Finite(r.landing_ankle_height_m)},
          {"floor", {r.floor[0], r.floor[1], r.floor[2]}}});
}

// a / b, null when b is 0 (a ratio to a perfect clip is undefined).
// A quantity that does not exist (no heel strike in a short synthesis, a zero
// denominator) is NaN here and left out of the object by DropMissing: never null.
double Ratio(double a, double b) {
  return b > 0.0 ? a / b : std::numeric_limits<double>::quiet_NaN();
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

nlohmann::json StanceRootJson(const StanceRootSummary& s) {
  return {{"stances", s.stances},
          {"anchored_share", s.anchored_share},
          {"root_change_rms_m", s.root_change_rms_m},
          {"height_change_mean_m", s.height_change_mean_m},
          {"raw_speed_mps", s.raw_speed_mps},
          {"speed_mps", s.speed_mps},
          {"limited_steps", s.limited_steps}};
}

std::string Short(double value) {
  std::ostringstream text;
  text << std::setprecision(3) << value;
  return text.str();
}

}  // namespace

std::vector<RealismTableRow> RealismTable(const GaitSynthesisResult& result) {
  std::vector<RealismTableRow> rows;
  if (result.has_statistics) {
    rows.push_back({"training (mean of " + std::to_string(result.training_clips) + " clips)",
                    result.training_mean_realism});
  } else if (result.has_training) {
    rows.push_back({"training clip", result.training_realism});
  }
  rows.push_back({"switching, raw", result.raw_realism});
  if (result.anchored) rows.push_back({"switching, root anchored", result.anchored_realism});
  if (result.planted) rows.push_back({"switching, planted", result.realism});
  if (result.has_linear) {
    rows.push_back({"linear, raw", result.linear_raw_realism});
    if (result.anchored) rows.push_back({"linear, root anchored", result.linear_anchored_realism});
    if (result.planted) rows.push_back({"linear, planted", result.linear_realism});
  }
  return rows;
}

std::string RealismTableMarkdown(const GaitSynthesisResult& result) {
  std::ostringstream text;
  text << "| motion | skating (m/s) | penetration (mm) | contact fraction | foot speed p99 (m/s) | "
          "foot speed max (m/s) | landing ankle (cm) | skate ratio |\n"
       << "|---|---|---|---|---|---|---|---|\n";
  for (const RealismTableRow& row : RealismTable(result)) {
    const RealismSummary& r = row.realism;
    const std::string landing =
        std::isfinite(r.landing_ankle_height_m) ? Short(100.0 * r.landing_ankle_height_m) : "-";
    text << StringPrintf("| %s | %.3f | %.1f | %.2f | %.2f | %.2f | %s | %.3f |\n",
                         row.label.c_str(), r.skating_mean_mps, 1000.0 * r.penetration_mean_m,
                         r.contact_fraction, r.foot_speed_p99_mps, r.foot_speed_max_mps,
                         landing.c_str(), r.skate_ratio);
  }
  return text.str();
}

namespace {
nlohmann::json RealismTableJson(const GaitSynthesisResult& result) {
  nlohmann::json rows = nlohmann::json::array();
  for (const RealismTableRow& row : RealismTable(result)) {
    nlohmann::json item = RealismJson(row.realism);
    item["motion"] = row.label;
    rows.push_back(item);
  }
  return rows;
}
}  // namespace

bool GaitSynthesisOptions::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  // Bounded work (docs/robustness.md): 1e5 frames (14 minutes at 120 Hz) synthesize
  // in a few seconds and about 200 MB; a million took 34 s and 1.9 GB.
  if (frames < 2 || frames > kMaxSynthesisFrames) {
    return InvalidOption(error, "frames must be in [2, " + std::to_string(kMaxSynthesisFrames) +
                                    "], got " + std::to_string(frames));
  }
  if (first_mode < 0) {
    return InvalidOption(error, "first_mode must be >= 0, got " + std::to_string(first_mode));
  }
  if (switch_timing != "length" && switch_timing != "contact") {
    return InvalidOption(
        error, "switch_timing must be \"length\" or \"contact\", got \"" + switch_timing + "\"");
  }
  if (switch_blend_frames < 0 || switch_blend_frames > 1000) {
    *error = "switch_blend_frames must be in [0, 1000], got " + std::to_string(switch_blend_frames);
    return false;
  }
  if (!(contact_window_min > 0.0) || !(contact_window_max > contact_window_min) ||
      !(contact_window_max <= 10.0)) {
    return InvalidOption(error, "contact_window_min must be > 0 and < contact_window_max <= 10");
  }
  if (!planting.IsValid(error)) return InvalidOption(error, "planting: " + *error);
  if (!stance_root.IsValid(error)) return false;
  if (!(anchor_correction_fraction >= 0.0) || !std::isfinite(anchor_correction_fraction)) {
    return InvalidOption(error, "anchor_correction_fraction must be finite and >= 0");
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

double FloorAt(const Eigen::Vector3d& floor, const Eigen::Vector3d& p) {
  return floor[0] + floor[1] * p[0] + floor[2] * p[2];
}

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

// The foot that swings through a segment of mode l: the one with the lower mean share
// of contact over the mode's phase bins (a walk's left-stance mode swings the right
// foot, which lands at the next switch; a run's swings it through its flight too).
int SwingFoot(const GaitRootModel& root, int l) {
  const Eigen::MatrixXd& phase = root.contact_phase[l];
  return phase.row(1).mean() < phase.row(0).mean() ? 1 : 0;
}

// The paper's synthesis with the switch taken from the body (switch_timing "contact"):
// segment s of mode l runs from its drawn initial state; its candidate frames k in
// [contact_window_min mu_l, contact_window_max mu_l) are put on the body (angles, the
// modelled root) and the segment ends at the first k where the swing foot's ankle comes
// down to the training clips' landing height above the model's floor (above it at
// k - 1, at or below it at k). Without such a frame it ends at its drawn length (the
// length rule) and *fallbacks counts it. Same random draws, in the same order, as
// models/switching_system.h Synthesize.
Status SynthesizeByContact(const GaitModel& model, const Skeleton& skeleton,
                           const GaitSynthesisOptions& options, double landing_height_m,
                           SwitchingTrajectory* trajectory, int* fallbacks) {
  const SwitchingSystem& system = model.switching;
  const GaitRootModel& root = model.root_motion;
  const std::string* ankles[2] = {&options.realism.left_ankle_bone, &options.realism.right_ankle_bone};
  int ankle[2];
  for (int f = 0; f < 2; ++f) {
    ankle[f] = skeleton.BoneIndex(*ankles[f]);
    if (ankle[f] < 0) return Status::Error("contact timing: the skeleton has no bone '" + *ankles[f] + "'");
  }
  for (int l = 0; l < system.num_modes(); ++l) {
    if (system.modes[l].initial_states.empty() || !(system.modes[l].length_mean > 0.0)) {
      return Status::Error("synthesis: mode " + std::to_string(l) +
                           " has an empty initial-state bank or no positive mean length");
    }
  }
  std::mt19937_64 generator(options.seed);
  SwitchingTrajectory result;
  const int T = options.frames;
  result.outputs.resize(system.output_dim(), T);
  std::vector<Eigen::VectorXd> x0;
  int start = 0, mode = options.first_mode;
  *fallbacks = 0;
  while (start < T) {
    const SwitchingMode& current = system.modes[mode];
    const int bank_index = DrawIndex(static_cast<int>(current.initial_states.size()), &generator);
    const double drawn = current.length_mean + current.length_stddev * DrawStandardNormal(&generator);
    const int drawn_length = std::min(std::max(static_cast<int>(std::lround(drawn)), 2), T - start);
    const Eigen::VectorXd& x = current.initial_states[bank_index];
    const int candidates =
        std::min(T - start, static_cast<int>(std::ceil(options.contact_window_max * current.length_mean)));
    const int earliest = std::max(2, static_cast<int>(std::lround(options.contact_window_min * current.length_mean)));
    // The candidate frames on the body: everything so far plus this segment's frames.
    result.segment_starts.push_back(start);
    result.modes.push_back(mode);
    result.initial_state_indices.push_back(bank_index);
    x0.push_back(x);
    result.outputs.middleCols(start, candidates) = Simulate(current.model, x, candidates);
    const int end = start + candidates;
    const Eigen::MatrixXd features =
        SwitchingRootFeatures(model, result.segment_starts, result.modes, x0, end);
    Motion motion;
    SLDS_RETURN_IF_ERROR(ComponentsToMotion(model, skeleton, result.outputs.leftCols(end), nullptr,
                                            &motion, nullptr));
    SLDS_RETURN_IF_ERROR(ModelledRoot(model, skeleton, features, &motion));
    const int foot = SwingFoot(root, mode);
    // Forward kinematics of the candidate frames only (the ankle's height).
    JointPositions joints;
    SLDS_RETURN_IF_ERROR(ComputeJointPositions(skeleton, motion.values.middleCols(start, candidates), &joints));
    const Eigen::Matrix3Xd& p = joints.positions[ankle[foot]];
    auto height = [&](int k) { return p(1, k) - FloorAt(root.floor, p.col(k)); };
    int length = -1;
    for (int k = std::max(1, earliest); k < candidates && length < 0; ++k) {
      if (height(k - 1) > landing_height_m && height(k) <= landing_height_m) length = k;
    }
    if (length < 0) {
      if (end == T && drawn_length >= T - start) {
        length = T - start;  // the synthesis ends inside the segment
      } else {
        length = drawn_length;
        ++*fallbacks;
        if (length > candidates) {
          result.outputs.middleCols(start, length) = Simulate(current.model, x, length);
        }
      }
    }
    start += length;
    mode = (mode + 1) % system.num_modes();
  }
  *trajectory = std::move(result);
  return Status::Ok();
}

// Each segment starts from a drawn initial state, not where the previous one ended: the
// pose and the root features jump at every switch (a pop of every foot point). Over the
// first `blend` frames of segment s the outputs and root features become
//   (1 - w_k) z_prev[k] + w_k z[t_s + k],   w_k = smoothstep((k + 1) / (blend + 1)),
// z_prev the previous segment's deterministic run continued k frames past its end (its
// state map; a phase map holds its last bin).
void BlendSwitches(const GaitModel& model, const std::vector<int>& starts, const std::vector<int>& modes,
                   const std::vector<Eigen::VectorXd>& x0, int blend, Eigen::MatrixXd* components,
                   Eigen::MatrixXd* features) {
  const int T = static_cast<int>(components->cols());
  for (size_t s = 1; s < starts.size(); ++s) {
    const int begin = starts[s];
    const int end = s + 1 < starts.size() ? starts[s + 1] : T;
    const int K = std::min(blend, end - begin);
    if (K < 1) continue;
    const int l = modes[s - 1];
    const int previous = begin - starts[s - 1];
    Eigen::MatrixXd states;
    const Eigen::MatrixXd y = Simulate(model.switching.modes[l].model, x0[s - 1], previous + K,
                                       Eigen::MatrixXd(), &states);
    Eigen::MatrixXd r;
    if (features != nullptr) {
      const RootOutputMap& map = model.root_motion.modes[l];
      if (model.root_motion.kind == "phase") {
        r = map.phase_mean.col(map.phase_mean.cols() - 1).replicate(1, K);
      } else {
        r = (map.C * states.middleCols(previous, K)).colwise() + map.d;
      }
    }
    for (int k = 0; k < K; ++k) {
      double w = (k + 1.0) / (K + 1.0);
      w = w * w * (3.0 - 2.0 * w);
      components->col(begin + k) = (1.0 - w) * y.col(previous + k) + w * components->col(begin + k);
      if (features != nullptr) {
        features->col(begin + k) = (1.0 - w) * r.col(k) + w * features->col(begin + k);
      }
    }
  }
}

// Realism and gait statistics of every training clip read from the files (model files
// before version 3, which do not hold them).
Status TrainingMeans(const GaitModel& model, const std::string& model_dir,
                     const RealismOptions& options, GaitSynthesisResult* out) {
  std::vector<Skeleton> skeletons(model.training_amc.size());
  std::vector<Motion> motions(model.training_amc.size());
  for (size_t i = 0; i < model.training_amc.size(); ++i) {
    SLDS_RETURN_IF_ERROR(ReadTrainingClip(model, static_cast<int>(i), model_dir, &skeletons[i], &motions[i]));
    motions[i].sample_rate_hz = model.sample_rate_hz;
  }
  SynthesisReference reference;
  SLDS_RETURN_IF_ERROR(ComputeSynthesisReference(skeletons, motions, options, &reference));
  out->training_mean_realism = reference.mean;
  out->training_statistics = reference.statistics;
  out->training_clips = reference.clips;
  return Status::Ok();
}

// Realism (and statistics) of one synthesized motion on the given floor settings.
Status Score(const Skeleton& skeleton, const Motion& motion, const RealismOptions& realism,
             bool statistics, RealismSummary* summary, GaitStatistics* gait) {
  SLDS_RETURN_IF_ERROR(ComputeRealism(skeleton, motion, realism, summary));
  if (statistics) {
    ContactReferenceOptions contacts;
    SLDS_RETURN_IF_ERROR(MappedContactOptions(skeleton, &contacts));
    SLDS_RETURN_IF_ERROR(ComputeGaitStatistics(skeleton, motion, gait, contacts));
  }
  return Status::Ok();
}

// The planting options of a synthesis: the learned swing clearance and, with
// leave_own_plants, what the model's own motion must do for a plant to be left alone
// (below the learned contact height, no faster than the training feet skate).
GaitSynthesisOptions PlantingOptions(const GaitModel& model, const GaitSynthesisOptions& options) {
  GaitSynthesisOptions result = options;
  result.planting.swing_clearance_m = model.root_motion.swing_clearance_m;
  if (options.leave_own_plants && model.reference.present) {
    result.planting.own_plant_height_m = model.root_motion.contact_height_m;
    result.planting.own_plant_speed_mps = model.reference.mean.skating_mean_mps;
  }
  if (model.reference.present && std::isfinite(model.reference.statistics.speed_mps)) {
    result.stance_root.max_correction_mps =
        options.anchor_correction_fraction * model.reference.statistics.speed_mps;
  }
  // The stance root's frame counts are times at 120 Hz (gait/stance_root.h).
  const double rate = model.sample_rate_hz;
  result.stance_root.edge_frames = FramesAtRate(options.stance_root.edge_frames, rate, 1);
  result.stance_root.min_stance_frames = FramesAtRate(options.stance_root.min_stance_frames, rate, 1);
  if (rate > 0.0) result.stance_root.weight_smoothing_frames *= rate / 120.0;
  return result;
}

// From a raw motion and its contacts: the root anchored to the stance feet
// (anchor_root, gait/stance_root.h), then the feet planted (plant_feet), each if asked.
Status AnchorAndPlant(const GaitModel& model, const Skeleton& skeleton,
                      const GaitSynthesisOptions& options, const ContactMask& contacts,
                      const Motion& raw, Motion* anchored, StanceRootSummary* stance,
                      Motion* motion, FootPlantingSummary* planting) {
  const GaitRootModel& root = model.root_motion;
  *anchored = raw;
  if (options.anchor_root) {
    SLDS_RETURN_IF_ERROR(AnchorRootToStance(skeleton, raw, contacts, root.floor, root.stance_height_m,
                                            options.stance_root, anchored, stance));
  }
  *motion = *anchored;
  if (!options.plant_feet) return Status::Ok();
  return PlantFeet(skeleton, *anchored, contacts, root.floor, root.stance_height_m, options.planting,
                   motion, planting);
}

// The linear model's synthesis: raw, then anchored and planted where its feet are low
// and slow.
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
  if (out->planted || out->anchored) {
    SLDS_RETURN_IF_ERROR(LowAndSlowContacts(out->skeleton, out->linear_raw_motion, model.root_motion,
                                            options.planting, &out->linear_contacts));
    SLDS_RETURN_IF_ERROR(AnchorAndPlant(model, out->skeleton, options, out->linear_contacts,
                                        out->linear_raw_motion, &out->linear_anchored_motion,
                                        &out->linear_stance_root, &out->linear_motion,
                                        &out->linear_planting));
  }
  if (out->anchored) {
    SLDS_RETURN_IF_ERROR(Score(out->skeleton, out->linear_anchored_motion, realism, false,
                               &out->linear_anchored_realism, nullptr));
  }
  SLDS_RETURN_IF_ERROR(Score(out->skeleton, out->linear_motion, realism, out->has_statistics,
                             &out->linear_realism, &out->linear_statistics));
  SLDS_RETURN_IF_ERROR(Score(out->skeleton, out->linear_raw_motion, realism, out->has_statistics,
                             &out->linear_raw_realism, &out->linear_raw_statistics));
  out->has_linear = true;
  return Status::Ok();
}

// out->skeleton: the model's own, or the first training clip's (BVH: from the clip; ASF:
// its file); every model channel must be one of its channels (a channel the skeleton lacks
// would be synthesized and then silently dropped).
Status ReadSynthesisSkeleton(const GaitModel& model, const std::string& model_dir, GaitSynthesisResult* out) {
  if (model.has_skeleton) {
    out->skeleton = model.skeleton;
  } else if (model.training_asf[0].empty()) {  // A BVH clip: the skeleton is in the file.
    Motion unused;
    SLDS_RETURN_IF_ERROR(ReadTrainingClip(model, 0, model_dir, &out->skeleton, &unused));
  } else {
    SLDS_RETURN_IF_ERROR(
        ReadAsf(ResolveTrainingPath(model.training_asf[0], model_dir), &out->skeleton));
  }
  const std::vector<std::string> skeleton_channels = out->skeleton.ChannelNames();
  for (const std::string& channel : model.channels) {
    if (std::find(skeleton_channels.begin(), skeleton_channels.end(), channel) ==
        skeleton_channels.end()) {
      return Status::Error("channel '" + channel + "' is not a channel of the model's skeleton");
    }
  }
  return Status::Ok();
}

// The first training clip, read only where the model file lacks what is needed: the
// realism reference (files before version 3) or the old root map (version 1); false
// when it was not read.
Status ReadTrainingMotionIfNeeded(const GaitModel& model, const std::string& model_dir,
                                  const GaitSynthesisOptions& options, bool modelled,
                                  const GaitSynthesisResult& out, Motion* training, bool* has_training_motion) {
  *has_training_motion = false;
  if (((options.compare_training && !model.reference.present) || (options.regress_root && !modelled)) &&
      !model.training_amc.empty()) {
    if (model.training_asf[0].empty()) {
      Skeleton unused;
      SLDS_RETURN_IF_ERROR(ReadTrainingClip(model, 0, model_dir, &unused, training));
    } else {
      SLDS_RETURN_IF_ERROR(ReadAmc(out.training_amc, out.skeleton, training));
    }
    training->sample_rate_hz = model.sample_rate_hz;
    *has_training_motion = true;
  }
  return Status::Ok();
}

// The switching trajectory: switched at the landings of the modelled root (switch_timing
// contact, when the model has what it needs) or at drawn lengths (with a warning when
// contact was asked for).
Status DrawTrajectory(const GaitModel& model, const GaitSynthesisOptions& options, bool modelled,
                      GaitSynthesisResult* out, SwitchingTrajectory* trajectory) {
  out->switch_timing = options.switch_timing;
  const double landing = model.reference.present ? model.reference.mean.landing_ankle_height_m
                                                 : std::numeric_limits<double>::quiet_NaN();
  if (options.switch_timing == "contact" && modelled && std::isfinite(landing)) {
    return SynthesizeByContact(model, out->skeleton, options, landing, trajectory, &out->length_fallbacks);
  }
  if (options.switch_timing == "contact") {
    out->switch_timing = "length";
    out->switch_timing_warning =
        modelled ? "switch_timing contact needs the training landing height (a version-3 model "
                   "file); the drawn lengths were used"
                 : "switch_timing contact needs the modelled root (a version-2 model, "
                   "regress_root); the drawn lengths were used";
  }
  SynthesisOptions synthesis;
  synthesis.frames = options.frames;
  synthesis.seed = options.seed;
  synthesis.first_mode = options.first_mode;
  synthesis.add_innovations = options.add_innovations;
  return Synthesize(model.switching, synthesis, trajectory);
}

// The trajectory as motion: switches blended, the root modelled (or regressed from the
// training clip into *root_map, *root then pointing at it, or a line) and the feet
// planted; *planting_options: options with the model's planting settings.
Status TrajectoryToMotion(const GaitModel& model, const GaitSynthesisOptions& options, bool modelled,
                          const SwitchingTrajectory& trajectory, const Motion& training, bool has_training_motion,
                          GaitSynthesisResult* out, RootMap* root_map, const RootMap** root,
                          GaitSynthesisOptions* planting_options) {
  out->components = trajectory.outputs;
  out->switches = trajectory.Switches();
  out->modes = trajectory.modes;
  std::vector<Eigen::VectorXd> segment_x0;
  for (size_t s = 0; s < trajectory.modes.size(); ++s) {
    segment_x0.push_back(model.switching.modes[trajectory.modes[s]]
                             .initial_states[trajectory.initial_state_indices[s]]);
  }
  Eigen::MatrixXd features;
  if (modelled) {
    features = SwitchingRootFeatures(model, trajectory.segment_starts, trajectory.modes, segment_x0,
                                     options.frames);
  }
  BlendSwitches(model, trajectory.segment_starts, trajectory.modes, segment_x0, options.switch_blend_frames,
                &out->components, modelled ? &features : nullptr);
  *root = nullptr;
  out->root_source = modelled ? "modelled" : "line";
  if (options.regress_root && !modelled && has_training_motion) {
    SLDS_RETURN_IF_ERROR(FitRootMap(model, training, root_map));
    *root = root_map;
    out->root_source = "regressed";
  }
  SLDS_RETURN_IF_ERROR(ComponentsToMotion(model, out->skeleton, out->components, *root,
                                          &out->raw_motion, &out->missing_channels));
  if (modelled) SLDS_RETURN_IF_ERROR(ModelledRoot(model, out->skeleton, features, &out->raw_motion));
  out->motion = out->raw_motion;
  out->planted = options.plant_feet && model.root_motion.present;
  out->anchored = options.anchor_root && model.root_motion.present;
  *planting_options = PlantingOptions(model, options);
  if (out->planted || out->anchored) {
    out->contacts = ScheduleContacts(model, trajectory.segment_starts, trajectory.modes, options.frames);
    SLDS_RETURN_IF_ERROR(AnchorAndPlant(model, out->skeleton, *planting_options, out->contacts,
                                        out->raw_motion, &out->anchored_motion, &out->stance_root,
                                        &out->motion, &out->planting));
  }
  return Status::Ok();
}

// The training reference (from the model file, or the training clip when it lacks one) and
// the realism settings the syntheses are scored with: the training floor when there is a
// reference, else a fitted floor.
Status TrainingReference(const GaitModel& model, const std::string& model_dir, const GaitSynthesisOptions& options,
                         const Motion& training, bool has_training_motion, GaitSynthesisResult* out,
                         RealismOptions* realism) {
  const bool stored_reference = model.reference.present;
  *realism = options.realism;
  realism->fit_floor = true;
  out->floor_source = "fitted";
  if (!(options.compare_training && (stored_reference || has_training_motion))) return Status::Ok();
  if (stored_reference) {
    out->training_realism = model.reference.first_clip;
    out->training_mean_realism = model.reference.mean;
    out->training_statistics = model.reference.statistics;
    out->training_clips = model.reference.clips;
    out->reference_source = "model file";
  } else {
    SLDS_RETURN_IF_ERROR(ComputeRealism(out->skeleton, training, *realism, &out->training_realism));
    out->reference_source = "training files";
  }
  out->has_training = true;
  realism->fit_floor = false;
  realism->floor = out->training_realism.floor;
  out->floor_source = "training";
  if (options.compare_all_training) {
    if (!stored_reference) SLDS_RETURN_IF_ERROR(TrainingMeans(model, model_dir, options.realism, out));
    out->has_statistics = true;
  }
  return Status::Ok();
}

}  // namespace

Status SynthesizeGait(const GaitModel& model, const std::string& model_dir,
                      const GaitSynthesisOptions& given_options, GaitSynthesisResult* result) {
  CHECK(result != nullptr);
  GaitSynthesisOptions options = given_options;
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (!model.IsValid(&error)) return Status::Error(error);
  if (!model.has_skeleton && model.training_asf.empty()) {
    return Status::Error("gait model has neither a skeleton nor training_asf: synthesis needs the skeleton");
  }
  if (options.first_mode >= model.switching.num_modes()) {
    return Status::Error("first_mode " + std::to_string(options.first_mode) +
                         " is not a mode of the model (" +
                         std::to_string(model.switching.num_modes()) + " modes)");
  }
  GaitSynthesisResult out;
  out.format_warning = model.format_warning;
  SLDS_RETURN_IF_ERROR(ReadSynthesisSkeleton(model, model_dir, &out));
  // The feet and legs of the training skeleton (CMU's names for a CMU skeleton).
  SkeletonMap skeleton_map;
  SLDS_RETURN_IF_ERROR(FindSkeletonMap(out.skeleton, &skeleton_map).WithContext("the model's skeleton"));
  ApplySkeletonMap(skeleton_map, &options.realism);
  ApplySkeletonMap(skeleton_map, &options.planting);
  ApplySkeletonMap(skeleton_map, &options.stance_root);
  const bool modelled = model.root_motion.present && options.regress_root;
  out.root_warning = model.root_warning;
  if (!model.training_amc.empty()) {
    out.training_amc = ResolveTrainingPath(model.training_amc[0], model_dir);
  }
  Motion training;
  bool has_training_motion = false;
  SLDS_RETURN_IF_ERROR(
      ReadTrainingMotionIfNeeded(model, model_dir, options, modelled, out, &training, &has_training_motion));
  SwitchingTrajectory trajectory;
  SLDS_RETURN_IF_ERROR(DrawTrajectory(model, options, modelled, &out, &trajectory));
  RootMap root_map;
  const RootMap* root = nullptr;
  GaitSynthesisOptions planting_options;
  SLDS_RETURN_IF_ERROR(TrajectoryToMotion(model, options, modelled, trajectory, training, has_training_motion,
                                          &out, &root_map, &root, &planting_options));
  RealismOptions realism;
  SLDS_RETURN_IF_ERROR(TrainingReference(model, model_dir, options, training, has_training_motion, &out, &realism));
  SLDS_RETURN_IF_ERROR(Score(out.skeleton, out.motion, realism, out.has_statistics, &out.realism,
                             &out.statistics));
  SLDS_RETURN_IF_ERROR(Score(out.skeleton, out.raw_motion, realism, out.has_statistics,
                             &out.raw_realism, &out.raw_statistics));
  if (out.anchored) {
    SLDS_RETURN_IF_ERROR(Score(out.skeleton, out.anchored_motion, realism, false, &out.anchored_realism, nullptr));
  }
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
  if (result.anchored) {
    realism["switching_anchored"] = RealismJson(result.anchored_realism);
    json["stance_root"] = {{"switching", StanceRootJson(result.stance_root)}};
  }
  json["planted"] = result.planted;
  json["switch_timing"] = result.switch_timing;
  json["length_fallbacks"] = result.length_fallbacks;
  if (!result.switch_timing_warning.empty()) json["switch_timing_warning"] = result.switch_timing_warning;
  if (!result.format_warning.empty()) json["format_warning"] = result.format_warning;
  if (!result.reference_source.empty()) json["reference_source"] = result.reference_source;
  json["realism_table"] = RealismTableJson(result);
  if (!result.root_warning.empty()) json["root_warning"] = result.root_warning;
  if (result.planted) {
    json["planting"] = {{"switching", PlantingJson(result.planting)}};
    if (result.has_linear) json["planting"]["linear"] = PlantingJson(result.linear_planting);
  }
  if (result.has_linear) {
    realism["linear"] = RealismJson(result.linear_realism);
    realism["linear_raw"] = RealismJson(result.linear_raw_realism);
    if (result.anchored) {
      realism["linear_anchored"] = RealismJson(result.linear_anchored_realism);
      json["stance_root"]["linear"] = StanceRootJson(result.linear_stance_root);
    }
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
