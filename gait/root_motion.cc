#include "slds/gait/root_motion.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/QR>
#include <glog/logging.h>

#include "slds/base/numerics.h"
#include "slds/base/option_checks.h"
#include "slds/base/string_printf.h"
#include "slds/estimation/initial_state.h"
#include "slds/mocap/kinematics.h"
#include "slds/mocap/realism.h"

namespace slds {
namespace {

constexpr double kDegrees = 180.0 / M_PI;
constexpr int kFeatures = 6;

// The root's rotation dofs: their order string ("XYZ" for rx ry rz) and channel rows.
struct RootDofs {
  std::string order;
  int rotation_row[3] = {-1, -1, -1};     // motion row of the rotation about x, y, z
  int translation_row[3] = {-1, -1, -1};
  Eigen::Matrix3d axis = Eigen::Matrix3d::Identity();  // C of the Acclaim convention
};

Status FindRootDofs(const Skeleton& skeleton, const std::vector<std::string>& channel_names,
                    RootDofs* dofs) {
  if (skeleton.bones.empty()) return Status::Error("root motion: the skeleton has no bones");
  const Bone& root = skeleton.bones[0];
  RootDofs result;
  for (const Dof dof : root.dofs) {
    if (IsRotation(dof)) result.order.push_back(static_cast<char>('X' + DofAxis(dof)));
  }
  if (result.order.size() != 3) {
    return Status::Error("root motion: the root needs rotations about x, y and z, it has " +
                         std::to_string(result.order.size()));
  }
  const char* const names[6] = {"root.tx", "root.ty", "root.tz", "root.rx", "root.ry", "root.rz"};
  for (int a = 0; a < 6; ++a) {
    const auto it = std::find(channel_names.begin(), channel_names.end(), names[a]);
    if (it == channel_names.end()) return Status::Error(std::string("root motion: no channel ") + names[a]);
    (a < 3 ? result.translation_row[a] : result.rotation_row[a - 3]) =
        static_cast<int>(it - channel_names.begin());
  }
  result.axis = EulerRotation(root.axis, root.axis_order);
  *dofs = result;
  return Status::Ok();
}

double Wrap180(double degrees) { return degrees - 360.0 * std::round(degrees / 360.0); }

// The angle equivalent to `angle` (mod 360) nearest `previous`.
double Nearest(double angle, double previous) { return previous + Wrap180(angle - previous); }

// Least squares X b = Y by column-pivoting QR (X rows are samples), with a tiny ridge
// (1e-8 of each column's own weight) so that nearly collinear states stay bounded: the
// state of switching VAR modes holds its own one-step prediction, a combination of the
// lags (exact until the stability projection contracts it).
Eigen::MatrixXd Solve(const Eigen::MatrixXd& X, const Eigen::MatrixXd& Y) {
  const Eigen::Index d = X.cols();
  Eigen::MatrixXd Xs(X.rows() + d, d);
  Eigen::MatrixXd Ys = Eigen::MatrixXd::Zero(Y.rows() + d, Y.cols());
  Xs.topRows(X.rows()) = X;
  Ys.topRows(Y.rows()) = Y;
  const Eigen::VectorXd weight = (1e-8 * X.colwise().squaredNorm().transpose()).cwiseSqrt();
  Xs.bottomRows(d) = weight.asDiagonal();
  return Eigen::ColPivHouseholderQR<Eigen::MatrixXd>(Xs).solve(Ys);
}

// Per-mode training data: regressors [x; 1] and features, with phase bins.
struct ModeSamples {
  std::vector<Eigen::VectorXd> regressors;
  std::vector<Eigen::VectorXd> features;
  std::vector<int> bins;     // -1: not an interior segment (no phase sample)
  std::vector<int> clip;
};

Eigen::MatrixXd Stack(const std::vector<Eigen::VectorXd>& columns, const std::vector<int>& keep) {
  Eigen::MatrixXd result(keep.size(), columns.empty() ? 0 : columns[0].size());
  for (size_t i = 0; i < keep.size(); ++i) result.row(i) = columns[keep[i]].transpose();
  return result;
}

// State map [C d] (6 x (n + 1)) from the samples in `keep`; zero rows without data.
Eigen::MatrixXd FitStateMap(const ModeSamples& samples, const std::vector<int>& keep, int n) {
  if (static_cast<int>(keep.size()) < n + 2) {
    Eigen::MatrixXd map = Eigen::MatrixXd::Zero(kFeatures, n + 1);
    for (int i : keep) map.col(n) += samples.features[i] / static_cast<double>(keep.size());
    return map;
  }
  return Solve(Stack(samples.regressors, keep), Stack(samples.features, keep)).transpose();
}

// Phase means (6 x B) from the interior samples in `keep`; an empty bin takes the mean
// of all kept samples.
Eigen::MatrixXd FitPhaseMap(const ModeSamples& samples, const std::vector<int>& keep, int bins) {
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(kFeatures, bins);
  Eigen::VectorXd count = Eigen::VectorXd::Zero(bins);
  Eigen::VectorXd all = Eigen::VectorXd::Zero(kFeatures);
  for (int i : keep) {
    all += samples.features[i];
    if (samples.bins[i] < 0) continue;
    sum.col(samples.bins[i]) += samples.features[i];
    count[samples.bins[i]] += 1.0;
  }
  if (!keep.empty()) all /= static_cast<double>(keep.size());
  for (int b = 0; b < bins; ++b) sum.col(b) = count[b] > 0 ? Eigen::VectorXd(sum.col(b) / count[b]) : all;
  return sum;
}

// The version-1 root fields: least-squares line of the first clip's root position
// (intercept at frame 0) and its mean angles.
void SetVersionOneRoot(const Motion& motion, const RootDofs& dofs, GaitModel* model) {
  const int T = motion.num_frames();
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(T, 0.0, T - 1.0);
  const Eigen::VectorXd centered = t.array() - t.mean();
  for (int a = 0; a < 3; ++a) {
    const Eigen::VectorXd v = motion.values.row(dofs.translation_row[a]).transpose();
    const double slope = centered.dot((v.array() - v.mean()).matrix()) / centered.squaredNorm();
    model->root_velocity(a) = slope;
    model->root_mean_position(a) = v.mean() - slope * t.mean();
    model->root_mean_orientation(a) = motion.values.row(dofs.rotation_row[a]).mean();
  }
}

}  // namespace

Eigen::Vector3d EulerAnglesFromRotation(const Eigen::Matrix3d& R, const std::string& order) {
  CHECK_EQ(order.size(), 3u);
  const int i = order[0] - 'X', j = order[1] - 'X', k = order[2] - 'X';
  CHECK(i >= 0 && i < 3 && j >= 0 && j < 3 && k >= 0 && k < 3 && i != j && j != k && i != k)
      << "bad rotation order " << order;
  // R = R_k(c) R_j(b) R_i(a); the sign of the permutation (i, j, k) flips the
  // off-diagonal terms.
  const double s = ((j - i + 3) % 3 == 1) ? 1.0 : -1.0;
  const double b = std::asin(std::clamp(-s * R(k, i), -1.0, 1.0));
  const double a = std::atan2(s * R(k, j), R(k, k));
  const double c = std::atan2(s * R(j, i), R(i, i));
  Eigen::Vector3d angles;
  angles[i] = a;
  angles[j] = b;
  angles[k] = c;
  return angles;
}

double OtsuThreshold(std::vector<double> values) {
  CHECK_GE(values.size(), 2u);
  std::sort(values.begin(), values.end());
  const int n = static_cast<int>(values.size());
  double total = 0.0;
  for (double v : values) total += v;
  double left = 0.0, best = -1.0;
  double threshold = 0.5 * (values[0] + values[n - 1]);
  for (int k = 1; k < n; ++k) {
    left += values[k - 1];
    if (values[k] == values[k - 1]) continue;
    const double w0 = static_cast<double>(k) / n, w1 = 1.0 - w0;
    const double gap = left / k - (total - left) / (n - k);
    const double between = w0 * w1 * gap * gap;
    if (between > best) {
      best = between;
      threshold = 0.5 * (values[k - 1] + values[k]);
    }
  }
  return threshold;
}

int PhaseBin(int k, double segment_length, int bins) {
  const double phase = (k + 0.5) / std::max(1.0, segment_length);
  return std::clamp(static_cast<int>(std::floor(phase * bins)), 0, bins - 1);
}

bool RootMotionOptions::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  if (phase_bins < 1 || phase_bins > 1000) {
    return InvalidOption(error,
                         "phase_bins must be in [1, 1000], got " + std::to_string(phase_bins));
  }
  if (kind != "auto" && kind != "state" && kind != "phase") {
    return InvalidOption(error, "kind must be auto, state or phase, got \"" + kind + "\"");
  }
  if (left_ball_bone.empty() || right_ball_bone.empty()) {
    return InvalidOption(error, "ball bone names must not be empty");
  }
  return true;
}

std::string RootMotionSummary::BriefReport() const {
  return StringPrintf(
      "root motion from %d clips: %s map (held-out error state %.3f, phase %.3f); "
      "contact below %.3f m and %.3f m/s, stance height L %.3f R %.3f m, "
      "swing clearance %.3f m, contact in %.2f of training frames",
      clips, kind.c_str(), held_out_state_error, held_out_phase_error, contact_height_m,
      contact_speed_mps, stance_height_m[0], stance_height_m[1], swing_clearance_m,
      training_contact_fraction);
}

nlohmann::json RootMotionSummary::ToJson() const {
  auto vec = [](const Eigen::VectorXd& v) {
    return std::vector<double>(v.data(), v.data() + v.size());
  };
  auto number = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  return {{"kind", kind},
          {"held_out_state_error", number(held_out_state_error)},
          {"held_out_phase_error", number(held_out_phase_error)},
          {"state_error_per_feature", vec(state_error_per_feature)},
          {"phase_error_per_feature", vec(phase_error_per_feature)},
          {"contact_height_m", contact_height_m},
          {"contact_speed_mps", contact_speed_mps},
          {"stance_height_m", {stance_height_m[0], stance_height_m[1]}},
          {"training_contact_fraction", training_contact_fraction},
          {"swing_clearance_m", swing_clearance_m},
          {"clips", clips},
          {"frames", frames}};
}

Status ComputeRootFeatures(const Skeleton& skeleton, const Motion& motion,
                           Eigen::MatrixXd* features, Eigen::VectorXd* heading_deg) {
  CHECK(features != nullptr);
  RootDofs dofs;
  SLDS_RETURN_IF_ERROR(FindRootDofs(skeleton, motion.channel_names, &dofs));
  const int T = motion.num_frames();
  if (T < 2) return Status::Error("root motion: a clip needs at least 2 frames");
  Eigen::MatrixXd p(3, T), tilt(3, T);
  Eigen::VectorXd psi(T);
  for (int t = 0; t < T; ++t) {
    Eigen::Vector3d angles;
    for (int a = 0; a < 3; ++a) {
      p(a, t) = motion.values(dofs.translation_row[a], t);
      angles[a] = motion.values(dofs.rotation_row[a], t) / kDegrees;
    }
    const Eigen::Matrix3d R = dofs.axis * EulerRotation(angles, dofs.order) * dofs.axis.transpose();
    // R = Ry(psi) Rx(pitch) Rz(roll): order "ZXY" gives (pitch, psi, roll).
    tilt.col(t) = EulerAnglesFromRotation(R, "ZXY") * kDegrees;
    psi[t] = t == 0 ? tilt(1, t) : Nearest(tilt(1, t), psi[t - 1]);
  }
  Eigen::MatrixXd r(kFeatures, T);
  for (int t = 0; t < T; ++t) {
    const int a = std::min(t, T - 2);
    const double h = psi[a] / kDegrees;
    const double dx = p(0, a + 1) - p(0, a), dz = p(2, a + 1) - p(2, a);
    r(0, t) = dx * std::sin(h) + dz * std::cos(h);
    r(1, t) = dx * std::cos(h) - dz * std::sin(h);
    r(2, t) = p(1, t);
    r(3, t) = psi[a + 1] - psi[a];
    r(4, t) = tilt(0, t);
    r(5, t) = tilt(2, t);
  }
  *features = std::move(r);
  if (heading_deg != nullptr) *heading_deg = psi;
  return Status::Ok();
}

Status IntegrateRootFeatures(const Skeleton& skeleton, const Eigen::MatrixXd& features,
                             const Eigen::Vector3d& start_position, double start_heading_deg,
                             Eigen::MatrixXd* root) {
  CHECK(root != nullptr);
  if (features.rows() != kFeatures) {
    return Status::Error("root features: expected 6 rows, got " + std::to_string(features.rows()));
  }
  if (!features.allFinite()) return Status::Error("root features must be finite");
  RootDofs dofs;
  SLDS_RETURN_IF_ERROR(FindRootDofs(skeleton, skeleton.ChannelNames(), &dofs));
  const int T = static_cast<int>(features.cols());
  Eigen::MatrixXd result(6, T);
  double x = start_position[0], z = start_position[2], psi = start_heading_deg;
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  for (int t = 0; t < T; ++t) {
    const Eigen::Vector3d tilt(features(4, t) / kDegrees, psi / kDegrees, features(5, t) / kDegrees);
    const Eigen::Matrix3d R = EulerRotation(tilt, "ZXY");
    const Eigen::Matrix3d M = dofs.axis.transpose() * R * dofs.axis;
    Eigen::Vector3d angles = EulerAnglesFromRotation(M, dofs.order) * kDegrees;
    if (t > 0) {
      // Of the two Euler solutions (a, b, c) and (a + 180, 180 - b, c + 180) the one
      // nearer the previous frame, each angle unwrapped to it: no 360-degree jumps.
      const int j = dofs.order[1] - 'X';
      Eigen::Vector3d other = angles.array() + 180.0;
      other[j] = 180.0 - angles[j];
      for (int a = 0; a < 3; ++a) {
        angles[a] = Nearest(angles[a], previous[a]);
        other[a] = Nearest(other[a], previous[a]);
      }
      if ((other - previous).norm() < (angles - previous).norm()) angles = other;
    }
    previous = angles;
    result.col(t) << x, features(2, t), z, angles;
    const double h = psi / kDegrees;
    x += features(0, t) * std::sin(h) + features(1, t) * std::cos(h);
    z += features(0, t) * std::cos(h) - features(1, t) * std::sin(h);
    psi += features(3, t);
  }
  *root = std::move(result);
  return Status::Ok();
}

namespace {

int SegmentEnd(const ClipSegmentation& segmentation, int s, int T) {
  return s + 1 < static_cast<int>(segmentation.segment_modes.size()) ? segmentation.switches[s] : T;
}

int SegmentBegin(const ClipSegmentation& segmentation, int s) {
  return s == 0 ? 0 : segmentation.switches[s - 1];
}

// Ball-point contact data of one clip: height above its floor and horizontal speed.
struct FootTracks {
  Eigen::Matrix2Xd height;  // 2 x T (left, right), m
  Eigen::Matrix2Xd lowest;  // 2 x T, the lower of ball and toe tip above the floor, m
  Eigen::Matrix2Xd speed;   // 2 x T, m/s
  Eigen::Vector3d floor;
};

Status ComputeFootTracks(const GaitClip& clip, const RootMotionOptions& options, FootTracks* tracks) {
  JointPositions joints;
  SLDS_RETURN_IF_ERROR(ComputeJointPositions(clip.skeleton, clip.motion, &joints));
  RealismSummary realism;
  RealismOptions realism_options;
  ApplySkeletonMap(clip.map, &realism_options);  // CMU's map: the defaults
  SLDS_RETURN_IF_ERROR(ComputeRealism(clip.skeleton, joints, clip.sample_rate_hz, realism_options, &realism));
  const int T = joints.num_frames();
  tracks->floor = realism.floor;
  tracks->height.resize(2, T);
  tracks->lowest.resize(2, T);
  tracks->speed.resize(2, T);
  const std::string* bones[2] = {&options.left_ball_bone, &options.right_ball_bone};
  const std::string* toes[2] = {&options.left_toe_bone, &options.right_toe_bone};
  auto above = [&](const Eigen::Vector3d& q) {
    return q[1] - (realism.floor[0] + realism.floor[1] * q[0] + realism.floor[2] * q[2]);
  };
  for (int f = 0; f < 2; ++f) {
    const int b = clip.skeleton.BoneIndex(*bones[f]);
    const int toe = clip.skeleton.BoneIndex(*toes[f]);
    if (b < 0 || toe < 0) {
      return Status::Error("root motion: the skeleton has no bone '" + (b < 0 ? *bones[f] : *toes[f]) + "'");
    }
    const Eigen::Matrix3Xd& p = joints.positions[b];
    for (int t = 0; t < T; ++t) {
      const Eigen::Vector3d q = p.col(t);
      tracks->height(f, t) = above(q);
      tracks->lowest(f, t) = std::min(above(q), above(joints.positions[toe].col(t)));
      const int a = std::max(0, t - 1), c = std::min(T - 1, t + 1);
      const Eigen::Vector2d d(p(0, c) - p(0, a), p(2, c) - p(2, a));
      tracks->speed(f, t) = d.norm() * clip.sample_rate_hz / std::max(1, c - a);
    }
  }
  return Status::Ok();
}

// Median over the swings (runs of frames out of contact, not cut by a clip's ends) of
// a foot's lowest height while it moves faster than the contact speed.
double SwingClearance(const std::vector<FootTracks>& tracks, const GaitRootModel& root) {
  std::vector<double> minima;
  for (const FootTracks& track : tracks) {
    const int T = static_cast<int>(track.height.cols());
    for (int f = 0; f < 2; ++f) {
      auto contact = [&](int t) {
        return track.height(f, t) < root.contact_height_m && track.speed(f, t) < root.contact_speed_mps;
      };
      for (int t = 0; t < T;) {
        if (contact(t)) {
          ++t;
          continue;
        }
        int e = t;
        double lowest = std::numeric_limits<double>::infinity();
        for (; e < T && !contact(e); ++e) {
          // Only where the foot swings fast: lifting off and landing it is on the floor.
          if (track.speed(f, e) > root.contact_speed_mps) lowest = std::min(lowest, track.lowest(f, e));
        }
        if (t > 0 && e < T && std::isfinite(lowest)) minima.push_back(lowest);
        t = e;
      }
    }
  }
  if (minima.empty()) return 0.0;
  return std::max(0.0, UpperMedian(std::move(minima)));
}

// Contact thresholds, stance heights and per-mode phase schedule.
Status LearnContacts(const std::vector<GaitClip>& clips,
                     const std::vector<ClipSegmentation>& segmentations,
                     const RootMotionOptions& options, int num_modes, GaitRootModel* root,
                     RootMotionSummary* summary) {
  std::vector<FootTracks> tracks(clips.size());
  std::vector<double> heights;
  for (size_t c = 0; c < clips.size(); ++c) {
    SLDS_RETURN_IF_ERROR(ComputeFootTracks(clips[c], options, &tracks[c]).WithContext(clips[c].name()));
    for (int t = 0; t < tracks[c].height.cols(); ++t) {
      heights.push_back(tracks[c].height(0, t));
      heights.push_back(tracks[c].height(1, t));
    }
  }
  root->floor = tracks[0].floor;
  root->contact_height_m = OtsuThreshold(heights);
  std::vector<double> speeds;
  for (const FootTracks& track : tracks) {
    for (int t = 0; t < track.height.cols(); ++t) {
      for (int f = 0; f < 2; ++f) {
        if (track.height(f, t) < root->contact_height_m) speeds.push_back(track.speed(f, t));
      }
    }
  }
  if (speeds.size() < 2) return Status::Error("root motion: too few low foot frames to learn contacts");
  root->contact_speed_mps = OtsuThreshold(speeds);
  const int B = options.phase_bins;
  std::vector<Eigen::MatrixXd> in_contact(num_modes, Eigen::MatrixXd::Zero(2, B));
  std::vector<Eigen::MatrixXd> count(num_modes, Eigen::MatrixXd::Zero(2, B));
  std::vector<double> stance[2];
  int contact_frames = 0, frames = 0;
  for (size_t c = 0; c < clips.size(); ++c) {
    const FootTracks& track = tracks[c];
    const int T = static_cast<int>(track.height.cols());
    auto contact = [&](int f, int t) {
      return track.height(f, t) < root->contact_height_m && track.speed(f, t) < root->contact_speed_mps;
    };
    for (int t = 0; t < T; ++t) {
      for (int f = 0; f < 2; ++f) {
        if (contact(f, t)) stance[f].push_back(track.height(f, t));
      }
      contact_frames += (contact(0, t) || contact(1, t)) ? 1 : 0;
      ++frames;
    }
    const ClipSegmentation& seg = segmentations[c];
    const int count_segments = static_cast<int>(seg.segment_modes.size());
    for (int s = 1; s + 1 < count_segments; ++s) {
      const int begin = SegmentBegin(seg, s), end = SegmentEnd(seg, s, T);
      const int mode = seg.segment_modes[s];
      for (int t = begin; t < end; ++t) {
        const int bin = PhaseBin(t - begin, end - begin, B);
        for (int f = 0; f < 2; ++f) {
          count[mode](f, bin) += 1.0;
          in_contact[mode](f, bin) += contact(f, t) ? 1.0 : 0.0;
        }
      }
    }
  }
  root->contact_phase.assign(num_modes, Eigen::MatrixXd::Zero(2, B));
  for (int l = 0; l < num_modes; ++l) {
    for (int f = 0; f < 2; ++f) {
      for (int b = 0; b < B; ++b) {
        if (count[l](f, b) > 0) root->contact_phase[l](f, b) = in_contact[l](f, b) / count[l](f, b);
      }
    }
  }
  root->swing_clearance_m = SwingClearance(tracks, *root);
  summary->swing_clearance_m = root->swing_clearance_m;
  for (int f = 0; f < 2; ++f) {
    if (stance[f].empty()) return Status::Error("root motion: a foot is never in contact in the clips");
    root->stance_height_m[f] = UpperMedian(std::move(stance[f]));
  }
  summary->contact_height_m = root->contact_height_m;
  summary->contact_speed_mps = root->contact_speed_mps;
  summary->stance_height_m = root->stance_height_m;
  summary->training_contact_fraction = frames > 0 ? static_cast<double>(contact_frames) / frames : 0.0;
  return Status::Ok();
}

// Filtered states (n x T) of a record from its least-squares initial state.
Status FilteredStates(const AffineStateSpace& model, const Eigen::MatrixXd& y, Eigen::MatrixXd* states) {
  InitialStateResult fit;
  SLDS_RETURN_IF_ERROR(EstimateInitialState(model, y, Eigen::MatrixXd(), true, &fit));
  *states = Predict(model, y, fit.x0).states.leftCols(y.cols());
  return Status::Ok();
}

// Leave-one-clip-out error (per feature, MSE / variance) of the state and phase maps.
void HeldOutErrors(const std::vector<ModeSamples>& samples, const GaitModel& model, int bins,
                   int clips, Eigen::VectorXd* state_error, Eigen::VectorXd* phase_error) {
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(kFeatures), sum2 = Eigen::VectorXd::Zero(kFeatures);
  Eigen::VectorXd se_state = Eigen::VectorXd::Zero(kFeatures), se_phase = Eigen::VectorXd::Zero(kFeatures);
  double count = 0;
  for (size_t l = 0; l < samples.size(); ++l) {
    const int n = model.switching.modes[l].model.state_dim();
    for (int held = 0; held < clips; ++held) {
      std::vector<int> train, test;
      for (size_t i = 0; i < samples[l].clip.size(); ++i) {
        (samples[l].clip[i] == held ? test : train).push_back(static_cast<int>(i));
      }
      if (test.empty() || train.empty()) continue;
      const Eigen::MatrixXd map = FitStateMap(samples[l], train, n);
      const Eigen::MatrixXd phase = FitPhaseMap(samples[l], train, bins);
      for (int i : test) {
        // Scored on interior segments only, where both maps apply.
        if (samples[l].bins[i] < 0) continue;
        const Eigen::VectorXd& r = samples[l].features[i];
        se_state += (map * samples[l].regressors[i] - r).array().square().matrix();
        se_phase += (phase.col(samples[l].bins[i]) - r).array().square().matrix();
        sum += r;
        sum2 += r.array().square().matrix();
        count += 1;
      }
    }
  }
  const Eigen::VectorXd variance =
      (sum2 / count - (sum / count).array().square().matrix()).cwiseMax(1e-12);
  *state_error = (se_state / count).cwiseQuotient(variance);
  *phase_error = (se_phase / count).cwiseQuotient(variance);
}

}  // namespace

void ApplySkeletonMap(const SkeletonMap& map, RootMotionOptions* options) {
  options->left_ball_bone = map.left.ankle;
  options->right_ball_bone = map.right.ankle;
  options->left_toe_bone = map.left.toe;
  options->right_toe_bone = map.right.toe;
}

Status LearnRootMotion(const std::vector<GaitClip>& clips,
                       const std::vector<ClipSegmentation>& segmentations,
                       const RootMotionOptions& options, GaitModel* model,
                       RootMotionSummary* summary) {
  CHECK(model != nullptr && summary != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("RootMotionOptions: " + error);
  if (clips.empty() || clips.size() != segmentations.size()) {
    return Status::Error("root motion: expected one segmentation per clip (" +
                         std::to_string(clips.size()) + " clips, " +
                         std::to_string(segmentations.size()) + " segmentations)");
  }
  const int L = model->switching.num_modes();
  const int B = options.phase_bins;
  RootMotionSummary result;
  GaitRootModel root;
  std::vector<ModeSamples> samples(L);
  std::vector<Eigen::VectorXd> linear_regressors, linear_features;
  for (size_t c = 0; c < clips.size(); ++c) {
    const GaitClip& clip = clips[c];
    Eigen::MatrixXd r;
    Eigen::VectorXd heading;
    SLDS_RETURN_IF_ERROR(ComputeRootFeatures(clip.skeleton, clip.motion, &r, &heading).WithContext(clip.name()));
    if (c == 0) {
      RootDofs dofs;
      SLDS_RETURN_IF_ERROR(FindRootDofs(clip.skeleton, clip.motion.channel_names, &dofs));
      for (int a = 0; a < 3; ++a) root.start_position[a] = clip.motion.values(dofs.translation_row[a], 0);
      root.start_heading_deg = heading[0];
      SetVersionOneRoot(clip.motion, dofs, model);
    }
    const Eigen::MatrixXd y = model->Project(clip.angles);
    const int T = static_cast<int>(y.cols());
    // Features use frame t + 1: the last frame of a clip has no sample of its own.
    Eigen::MatrixXd states;
    SLDS_RETURN_IF_ERROR(FilteredStates(model->linear, y, &states).WithContext(clip.name() + " linear"));
    for (int t = 0; t + 1 < T; ++t) {
      Eigen::VectorXd x(states.rows() + 1);
      x << states.col(t), 1.0;
      linear_regressors.push_back(x);
      linear_features.push_back(r.col(t));
    }
    const ClipSegmentation& seg = segmentations[c];
    const int count = static_cast<int>(seg.segment_modes.size());
    for (int s = 0; s < count; ++s) {
      const int begin = SegmentBegin(seg, s), end = SegmentEnd(seg, s, T);
      const int mode = seg.segment_modes[s];
      if (mode < 0 || mode >= L || end <= begin) {
        return Status::Error(clip.name() + ": segment " + std::to_string(s) + " has mode " +
                             std::to_string(mode) + " or is empty");
      }
      SLDS_RETURN_IF_ERROR(FilteredStates(model->switching.modes[mode].model,
                                          y.middleCols(begin, end - begin), &states)
                               .WithContext(clip.name() + " segment " + std::to_string(s)));
      const bool interior = s > 0 && s + 1 < count;
      for (int t = begin; t < std::min(end, T - 1); ++t) {
        Eigen::VectorXd x(states.rows() + 1);
        x << states.col(t - begin), 1.0;
        samples[mode].regressors.push_back(x);
        samples[mode].features.push_back(r.col(t));
        samples[mode].bins.push_back(interior ? PhaseBin(t - begin, end - begin, B) : -1);
        samples[mode].clip.push_back(static_cast<int>(c));
      }
    }
    result.frames += T;
  }
  result.clips = static_cast<int>(clips.size());
  std::vector<int> all(linear_regressors.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  const int n_linear = model->linear.state_dim();
  const Eigen::MatrixXd linear_map =
      Solve(Stack(linear_regressors, all), Stack(linear_features, all)).transpose();
  root.linear.C = linear_map.leftCols(n_linear);
  root.linear.d = linear_map.col(n_linear);
  root.modes.resize(L);
  for (int l = 0; l < L; ++l) {
    if (samples[l].features.empty()) {
      return Status::Error("root motion: mode " + std::to_string(l) + " has no training frames");
    }
    std::vector<int> keep(samples[l].features.size());
    for (size_t i = 0; i < keep.size(); ++i) keep[i] = static_cast<int>(i);
    const int n = model->switching.modes[l].model.state_dim();
    const Eigen::MatrixXd map = FitStateMap(samples[l], keep, n);
    root.modes[l].C = map.leftCols(n);
    root.modes[l].d = map.col(n);
    root.modes[l].phase_mean = FitPhaseMap(samples[l], keep, B);
  }
  result.held_out_state_error = result.held_out_phase_error = std::numeric_limits<double>::quiet_NaN();
  if (clips.size() >= 2) {
    HeldOutErrors(samples, *model, B, result.clips, &result.state_error_per_feature,
                  &result.phase_error_per_feature);
    result.held_out_state_error = result.state_error_per_feature.sum();
    result.held_out_phase_error = result.phase_error_per_feature.sum();
  }
  root.kind = options.kind;
  if (options.kind == "auto") {
    root.kind = std::isfinite(result.held_out_phase_error) &&
                        result.held_out_phase_error < result.held_out_state_error
                    ? "phase"
                    : "state";
  }
  result.kind = root.kind;
  SLDS_RETURN_IF_ERROR(LearnContacts(clips, segmentations, options, L, &root, &result));
  root.present = true;
  model->root_motion = std::move(root);
  model->root_warning.clear();
  std::vector<Skeleton> skeletons;
  std::vector<Motion> motions;
  std::vector<SkeletonMap> maps;
  for (const GaitClip& clip : clips) {
    skeletons.push_back(clip.skeleton);
    motions.push_back(clip.motion);
    motions.back().sample_rate_hz = clip.sample_rate_hz;
    maps.push_back(clip.map);
  }
  SLDS_RETURN_IF_ERROR(
      ComputeSynthesisReference(skeletons, motions, RealismOptions(), &model->reference, &maps));
  model->skeleton = clips[0].skeleton;
  model->has_skeleton = true;
  model->format_warning.clear();
  *summary = std::move(result);
  return Status::Ok();
}

Status ComputeSynthesisReference(const std::vector<Skeleton>& skeletons,
                                 const std::vector<Motion>& motions,
                                 const RealismOptions& options, SynthesisReference* reference,
                                 const std::vector<SkeletonMap>* maps) {
  CHECK(reference != nullptr);
  if (skeletons.empty() || skeletons.size() != motions.size()) {
    return Status::Error("synthesis reference: expected one skeleton per motion, at least one");
  }
  CHECK(maps == nullptr || maps->size() == skeletons.size());
  SynthesisReference result;
  RealismSummary& mean = result.mean;
  GaitStatistics& statistics = result.statistics;
  const int count = static_cast<int>(motions.size());
  const double w = 1.0 / count;
  double landing = 0.0;
  for (int i = 0; i < count; ++i) {
    // The feet of each clip's own skeleton (CMU's names for a CMU skeleton, the defaults).
    SkeletonMap map;
    if (maps != nullptr) {
      map = (*maps)[i];
    } else {
      SLDS_RETURN_IF_ERROR(FindSkeletonMap(skeletons[i], &map).WithContext("synthesis reference"));
    }
    RealismOptions own = options;
    ApplySkeletonMap(map, &own);
    own.fit_floor = true;
    RealismSummary r;
    SLDS_RETURN_IF_ERROR(ComputeRealism(skeletons[i], motions[i], own, &r));
    ContactReferenceOptions contacts;
    ApplySkeletonMap(map, &contacts);
    GaitStatistics g;
    SLDS_RETURN_IF_ERROR(ComputeGaitStatistics(skeletons[i], motions[i], &g, contacts));
    if (i == 0) {
      result.first_clip = r;
      mean.floor = r.floor;
      statistics.channel_names = g.channel_names;
      statistics.channel_mean = Eigen::VectorXd::Zero(g.channel_mean.size());
      statistics.channel_range = Eigen::VectorXd::Zero(g.channel_range.size());
      statistics.step_time_s = statistics.step_length_m = statistics.speed_mps = 0.0;
    }
    if (g.channel_mean.size() != statistics.channel_mean.size()) {
      return Status::Error("synthesis reference: clip " + std::to_string(i) +
                           " has other channels than the first clip");
    }
    mean.frames += r.frames;
    mean.contact_frames += r.contact_frames;
    mean.heel_strikes += r.heel_strikes;
    mean.skating_mean_mps += w * r.skating_mean_mps;
    mean.skating_p95_mps += w * r.skating_p95_mps;
    mean.penetration_mean_m += w * r.penetration_mean_m;
    mean.penetration_max_m = std::max(mean.penetration_max_m, r.penetration_max_m);
    mean.contact_fraction += w * r.contact_fraction;
    mean.skate_ratio += w * r.skate_ratio;
    mean.foot_speed_p99_mps += w * r.foot_speed_p99_mps;
    mean.foot_speed_max_mps = std::max(mean.foot_speed_max_mps, r.foot_speed_max_mps);
    if (r.heel_strikes > 0) landing += r.landing_ankle_height_m * r.heel_strikes;
    statistics.heel_strikes += g.heel_strikes;
    statistics.step_time_s += w * g.step_time_s;
    statistics.step_length_m += w * g.step_length_m;
    statistics.speed_mps += w * g.speed_mps;
    statistics.channel_mean += w * g.channel_mean;
    statistics.channel_range += w * g.channel_range;
  }
  mean.landing_ankle_height_m = mean.heel_strikes > 0 ? landing / mean.heel_strikes
                                                      : std::numeric_limits<double>::quiet_NaN();
  result.clips = count;
  result.present = true;
  *reference = std::move(result);
  return Status::Ok();
}

Eigen::MatrixXd SwitchingRootFeatures(const GaitModel& model,
                                      const std::vector<int>& segment_starts,
                                      const std::vector<int>& modes,
                                      const std::vector<Eigen::VectorXd>& x0, int frames) {
  CHECK(model.root_motion.present);
  CHECK_EQ(segment_starts.size(), modes.size());
  CHECK_EQ(segment_starts.size(), x0.size());
  const GaitRootModel& root = model.root_motion;
  Eigen::MatrixXd r(kFeatures, frames);
  for (size_t s = 0; s < segment_starts.size(); ++s) {
    const int begin = segment_starts[s];
    const int end = s + 1 < segment_starts.size() ? segment_starts[s + 1] : frames;
    const int l = modes[s];
    const RootOutputMap& map = root.modes[l];
    if (root.kind == "phase") {
      // A segment cut by the end of the synthesis is as long as the mode's mean.
      double length = end - begin;
      if (s + 1 == segment_starts.size()) length = std::max(length, model.switching.modes[l].length_mean);
      for (int t = begin; t < end; ++t) {
        r.col(t) = map.phase_mean.col(PhaseBin(t - begin, length, static_cast<int>(map.phase_mean.cols())));
      }
    } else {
      Eigen::MatrixXd states;
      Simulate(model.switching.modes[l].model, x0[s], end - begin, Eigen::MatrixXd(), &states);
      r.middleCols(begin, end - begin) = (map.C * states).colwise() + map.d;
    }
  }
  return r;
}

}  // namespace slds
