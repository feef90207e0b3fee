#include "slds/gait/stance_root.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include <glog/logging.h>

#include "slds/base/option_checks.h"
#include "slds/base/string_printf.h"
#include "slds/mocap/kinematics.h"

namespace slds {
namespace {

double SmoothStep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

struct Stance {
  int begin = 0, end = 0;
};

std::vector<Stance> Stances(const ContactMask& mask, int row, int min_length) {
  std::vector<Stance> runs;
  for (const std::pair<int, int>& run : ContactRuns(mask, row, min_length)) runs.push_back({run.first, run.second});
  return runs;
}

// The stance of `others` holding frame t (index), or -1.
int Holding(const std::vector<Stance>& others, int t) {
  for (size_t i = 0; i < others.size(); ++i) {
    if (others[i].begin <= t && t < others[i].end) return static_cast<int>(i);
  }
  return -1;
}

// Weights w_f(t) (2 x T) of the header, normalized where they sum above 1.
Eigen::MatrixXd StanceWeights(const ContactMask& contacts, const StanceRootOptions& options,
                              int* count) {
  const int T = static_cast<int>(contacts.cols());
  std::vector<Stance> stances[2];
  for (int f = 0; f < 2; ++f) stances[f] = Stances(contacts, f, options.min_stance_frames);
  *count = static_cast<int>(stances[0].size() + stances[1].size());
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(2, T);
  for (int f = 0; f < 2; ++f) {
    const std::vector<Stance>& other = stances[1 - f];
    for (const Stance& s : stances[f]) {
      const int length = s.end - s.begin;
      const int edge = std::max(1, std::min(options.edge_frames, length / 2));
      const int in = Holding(other, s.begin), out = Holding(other, s.end - 1);
      // Double support: the ramp spans the overlap with the other foot's stance.
      double ramp_in = in >= 0 && in != out ? std::min(other[in].end, s.end) - s.begin : edge;
      double ramp_out = out >= 0 && out != in ? s.end - std::max(other[out].begin, s.begin) : edge;
      // A stance inside one of the other foot's (both edges held by the same one): ramps.
      if (in >= 0 && in == out) ramp_in = ramp_out = edge;
      ramp_in = std::max(1.0, ramp_in);
      ramp_out = std::max(1.0, ramp_out);
      for (int t = s.begin; t < s.end; ++t) {
        w(f, t) = std::min(SmoothStep((t - s.begin + 0.5) / ramp_in),
                           SmoothStep((s.end - t - 0.5) / ramp_out));
      }
    }
  }
  for (int t = 0; t < T; ++t) {
    const double total = w.col(t).sum();
    if (total > 1.0) w.col(t) /= total;
  }
  return w;
}

// Root translation channels (x, y, z) of the skeleton's root bone.
Status RootTranslationChannels(const Skeleton& skeleton, int channels[3]) {
  const Bone& root = skeleton.bones[0];
  for (int axis = 0; axis < 3; ++axis) {
    channels[axis] = -1;
    for (size_t i = 0; i < root.dofs.size(); ++i) {
      if (!IsRotation(root.dofs[i]) && DofAxis(root.dofs[i]) == axis) channels[axis] = static_cast<int>(i);
    }
    if (channels[axis] < 0) return Status::Error("stance root: the root needs tx, ty and tz");
  }
  return Status::Ok();
}

// Horizontal root steps (2 x T - 1, metres) of the anchored root; pivot_steps[f] the
// step that keeps foot f's pivot where it is.
Eigen::MatrixXd AnchoredSteps(const Eigen::Matrix2Xd pivot_steps[2], const Eigen::MatrixXd& w,
                              const Eigen::Matrix2Xd& raw_steps) {
  const int steps = static_cast<int>(raw_steps.cols());
  Eigen::Matrix2Xd anchored = Eigen::Matrix2Xd::Zero(2, steps);
  std::vector<int> full;
  Eigen::VectorXd weight(steps);
  for (int t = 0; t < steps; ++t) {
    weight[t] = w.col(t).sum();
    for (int f = 0; f < 2; ++f) anchored.col(t) += w(f, t) * pivot_steps[f].col(t);
    if (weight[t] > 1.0 - 1e-9) full.push_back(t);
  }
  // The free step: the anchored step interpolated between the nearest full-weight
  // frames a <= t <= b (one side alone where the other does not exist; raw without either).
  Eigen::Matrix2Xd result(2, steps);
  size_t next = 0;  // first full-weight frame >= t
  for (int t = 0; t < steps; ++t) {
    while (next < full.size() && full[next] < t) ++next;
    const int b = next < full.size() ? full[next] : -1;
    const int a = b == t ? t : (next > 0 ? full[next - 1] : -1);
    Eigen::Vector2d free = raw_steps.col(t);
    if (a >= 0 && b > a) {
      const double u = static_cast<double>(t - a) / (b - a);
      free = (1.0 - u) * anchored.col(a) + u * anchored.col(b);
    } else if (a >= 0) {
      free = anchored.col(a);
    } else if (b >= 0) {
      free = anchored.col(b);
    }
    result.col(t) = anchored.col(t) + (1.0 - weight[t]) * free;
  }
  return result;
}

}  // namespace

bool StanceRootOptions::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  if (left_ball_bone.empty() || right_ball_bone.empty()) {
    return InvalidOption(error, "stance root: ball bones must be named");
  }
  if (edge_frames < 1 || min_stance_frames < 1) {
    return InvalidOption(error, "stance root: edge_frames and min_stance_frames must be >= 1");
  }
  if (!(height_smoothing_s > 0.0) || !(max_correction_mps >= 0.0) || !std::isfinite(max_correction_mps)) {
    *error = "stance root: height_smoothing_s must be > 0 and max_correction_mps finite and >= 0";
    return false;
  }
  if (height_target != "ball" && height_target != "support") {
    return InvalidOption(
        error, "stance root: height_target must be ball or support, got \"" + height_target + "\"");
  }
  if (stance_source != "schedule" && stance_source != "kinematic") {
    *error = "stance root: stance_source must be schedule or kinematic, got \"" + stance_source + "\"";
    return false;
  }
  if (!(ground_blend_m > 0.0) || !std::isfinite(ground_height_m) || !(weight_smoothing_frames >= 0.0)) {
    *error = "stance root: ground_blend_m must be > 0, ground_height_m finite, weight_smoothing_frames >= 0";
    return false;
  }
  if (left_toe_bone.empty() || right_toe_bone.empty() || !(pivot_blend_m > 0.0) ||
      !(release_height_m >= 0.0) || !(max_release_s >= 0.0) || !std::isfinite(release_height_m) ||
      !std::isfinite(max_release_s)) {
    return InvalidOption(
        error,
        "stance root: toe bones must be named, pivot_blend_m > 0, release_height_m and "
        "max_release_s finite and >= 0");
  }
  return true;
}

std::string StanceRootSummary::BriefReport() const {
  return StringPrintf(
      "%d stances (anchored %.2f of frames); root %.3f m RMS horizontally, lifted %.3f m; "
      "speed %.2f -> %.2f m/s",
      stances, anchored_share, root_change_rms_m, height_change_mean_m, raw_speed_mps, speed_mps);
}

void ApplySkeletonMap(const SkeletonMap& map, StanceRootOptions* options) {
  options->left_ball_bone = map.left.ankle;
  options->right_ball_bone = map.right.ankle;
  options->left_toe_bone = map.left.toe;
  options->right_toe_bone = map.right.toe;
}

namespace {

// The feet's points (metres, 3 x T): ball and toe tip of each foot.
struct FootPoints {
  const Eigen::Matrix3Xd* ball[2];
  const Eigen::Matrix3Xd* toe[2];
};

double Height(const Eigen::Vector3d& floor, const Eigen::Matrix3Xd& p, int t) {
  return p(1, t) - (floor[0] + floor[1] * p(0, t) + floor[2] * p(2, t));
}

// The lift c(t) of the header (metres), from the balls' depths below their stance height
// (or, support_target, the lowest foot point's depth below the floor at frames where
// some foot stands).
Eigen::VectorXd HeightCorrection(const FootPoints& feet, const Eigen::MatrixXd& w,
                                 const Eigen::Vector3d& floor, const Eigen::Vector2d& stance_height_m,
                                 double sigma, bool support_target) {
  const int T = static_cast<int>(w.cols());
  Eigen::VectorXd lift = Eigen::VectorXd::Zero(T), weight = Eigen::VectorXd::Zero(T);
  for (int t = 0; t < T; ++t) {
    if (support_target) {
      const double W = std::min(1.0, w.col(t).sum());
      double lowest = std::numeric_limits<double>::infinity();
      for (int f = 0; f < 2; ++f) {
        lowest = std::min({lowest, Height(floor, *feet.ball[f], t), Height(floor, *feet.toe[f], t)});
      }
      lift[t] = -W * lowest;
      weight[t] = W;
      continue;
    }
    for (int f = 0; f < 2; ++f) {
      if (w(f, t) <= 0.0) continue;
      lift[t] += w(f, t) * (stance_height_m[f] - Height(floor, *feet.ball[f], t));
      weight[t] += w(f, t);
    }
  }
  Eigen::VectorXd correction = Eigen::VectorXd::Zero(T);
  const int reach = static_cast<int>(std::ceil(3.0 * sigma));
  for (int t = 0; t < T; ++t) {
    double num = 0.0, den = 0.0;
    for (int k = std::max(0, t - reach); k <= std::min(T - 1, t + reach); ++k) {
      const double g = std::exp(-0.5 * (t - k) * (t - k) / (sigma * sigma));
      num += g * lift[k];
      den += g * weight[k];
    }
    correction[t] = den > 1e-9 ? num / den : 0.0;
  }
  return correction;
}

// The pivot's height above the floor after the lift: the lower of ball and toe tip.
double PivotHeight(const FootPoints& feet, const Eigen::Vector3d& floor,
                   const Eigen::VectorXd& lift, int f, int t) {
  return std::min(Height(floor, *feet.ball[f], t), Height(floor, *feet.toe[f], t)) + lift[t];
}

// Each stance continued past its end while its foot's pivot stays below release_height_m
// (the toe-off: the foot turns about its toe tip after the schedule let go), at most
// max_release frames and not into the foot's next stance.
ContactMask ExtendStances(const ContactMask& contacts, const FootPoints& feet,
                          const Eigen::Vector3d& floor, const Eigen::VectorXd& lift,
                          double release_height_m, int max_release) {
  ContactMask extended = contacts;
  const int T = static_cast<int>(contacts.cols());
  for (int f = 0; f < 2; ++f) {
    for (int t = 1; t < T; ++t) {
      if (!contacts(f, t - 1) || contacts(f, t)) continue;
      for (int k = t; k < std::min(T, t + max_release) && !contacts(f, k); ++k) {
        if (PivotHeight(feet, floor, lift, f, k) >= release_height_m) break;
        extended(f, k) = true;
      }
    }
  }
  return extended;
}

// Per foot, the root step t -> t + 1 that keeps its pivot still: the ball's, or the toe
// tip's where it is lower, blended over pivot_blend_m of height difference.
void PivotSteps(const FootPoints& feet, const Eigen::Matrix2Xd& translation, double pivot_blend_m,
                bool toe_pivot, Eigen::Matrix2Xd steps[2]) {
  const int T = static_cast<int>(translation.cols());
  for (int f = 0; f < 2; ++f) {
    steps[f].resize(2, T - 1);
    for (int t = 0; t + 1 < T; ++t) {
      const Eigen::Matrix3Xd& b = *feet.ball[f];
      const Eigen::Matrix3Xd& e = *feet.toe[f];
      const double a = toe_pivot ? SmoothStep(0.5 + (b(1, t) - e(1, t)) / pivot_blend_m) : 0.0;
      const Eigen::Vector2d root_step = translation.col(t + 1) - translation.col(t);
      const Eigen::Vector2d ball_step(b(0, t + 1) - b(0, t), b(2, t + 1) - b(2, t));
      const Eigen::Vector2d toe_step(e(0, t + 1) - e(0, t), e(2, t + 1) - e(2, t));
      // The pivot's move relative to the root, undone.
      steps[f].col(t) = root_step - ((1.0 - a) * ball_step + a * toe_step);
    }
  }
}

// Weights from the feet themselves (kinematic stances): foot f stands with
//   s_f(t) = 1 - S((h_f(t) - ground_height_m) / ground_blend_m),
// h_f its pivot's height after the lift, smoothed in time (Gaussian, sigma
// weight_smoothing_frames) and divided by their sum where it is above 1.
Eigen::MatrixXd KinematicWeights(const FootPoints& feet, const Eigen::Vector3d& floor,
                                 const Eigen::VectorXd& lift, const StanceRootOptions& options) {
  const int T = static_cast<int>(lift.size());
  Eigen::MatrixXd s(2, T);
  for (int f = 0; f < 2; ++f) {
    for (int t = 0; t < T; ++t) {
      s(f, t) = 1.0 - SmoothStep((PivotHeight(feet, floor, lift, f, t) - options.ground_height_m) /
                                 options.ground_blend_m);
    }
  }
  Eigen::MatrixXd w = s;
  const double sigma = options.weight_smoothing_frames;
  if (sigma > 0.0) {
    const int reach = static_cast<int>(std::ceil(3.0 * sigma));
    for (int t = 0; t < T; ++t) {
      Eigen::Vector2d num = Eigen::Vector2d::Zero();
      double den = 0.0;
      for (int k = std::max(0, t - reach); k <= std::min(T - 1, t + reach); ++k) {
        const double g = std::exp(-0.5 * (t - k) * (t - k) / (sigma * sigma));
        num += g * s.col(k);
        den += g;
      }
      w.col(t) = num / den;
    }
  }
  for (int t = 0; t < T; ++t) {
    const double total = w.col(t).sum();
    if (total > 1.0) w.col(t) /= total;
  }
  return w;
}

}  // namespace

Status AnchorRootToStance(const Skeleton& skeleton, const Motion& motion,
                          const ContactMask& contacts, const Eigen::Vector3d& floor,
                          const Eigen::Vector2d& stance_height_m, const StanceRootOptions& options,
                          Motion* anchored, StanceRootSummary* summary) {
  CHECK(anchored != nullptr && summary != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  const int T = motion.num_frames();
  if (T < 2 || contacts.cols() != T) {
    return Status::Error("stance root: expected >= 2 frames and one contact column per frame");
  }
  if (!(motion.sample_rate_hz > 0.0)) return Status::Error("stance root: sample rate must be > 0");
  int root[3];
  SLDS_RETURN_IF_ERROR(RootTranslationChannels(skeleton, root));
  const std::string* names[4] = {&options.left_ball_bone, &options.right_ball_bone,
                                 &options.left_toe_bone, &options.right_toe_bone};
  int bones[4];
  for (int i = 0; i < 4; ++i) {
    bones[i] = skeleton.BoneIndex(*names[i]);
    if (bones[i] < 0) return Status::Error("stance root: the skeleton has no bone '" + *names[i] + "'");
  }
  JointPositions joints;
  SLDS_RETURN_IF_ERROR(ComputeJointPositions(skeleton, motion, &joints));
  const FootPoints feet = {{&joints.positions[bones[0]], &joints.positions[bones[1]]},
                           {&joints.positions[bones[2]], &joints.positions[bones[3]]}};
  const double scale = skeleton.MetresPerUnit();
  Eigen::Matrix2Xd translation(2, T);  // root x, z in metres
  translation.row(0) = scale * motion.values.row(root[0]);
  translation.row(1) = scale * motion.values.row(root[2]);
  StanceRootSummary result;
  Eigen::MatrixXd w = StanceWeights(contacts, options, &result.stances);
  Eigen::VectorXd lift = Eigen::VectorXd::Zero(T);
  if (options.height) {
    lift = HeightCorrection(feet, w, floor, stance_height_m, options.height_smoothing_s * motion.sample_rate_hz,
                            options.height_target == "support");
  }
  if (options.stance_source == "kinematic") {
    w = KinematicWeights(feet, floor, lift, options);
  } else if (options.release_height_m > 0.0) {
    const int frames = static_cast<int>(std::lround(options.max_release_s * motion.sample_rate_hz));
    w = StanceWeights(ExtendStances(contacts, feet, floor, lift, options.release_height_m, frames),
                      options, &result.stances);
  }
  result.anchored_share = w.colwise().sum().mean();
  const Eigen::Matrix2Xd raw_steps = translation.rightCols(T - 1) - translation.leftCols(T - 1);
  Eigen::Matrix2Xd path = translation;
  if (options.horizontal) {
    Eigen::Matrix2Xd pivot_steps[2];
    PivotSteps(feet, translation, options.pivot_blend_m, options.toe_pivot, pivot_steps);
    Eigen::Matrix2Xd steps = AnchoredSteps(pivot_steps, w, raw_steps);
    const double limit = options.max_correction_mps / motion.sample_rate_hz;
    for (int t = 0; t + 1 < T; ++t) {
      const Eigen::Vector2d correction = steps.col(t) - raw_steps.col(t);
      if (limit > 0.0 && correction.norm() > limit) {
        steps.col(t) = raw_steps.col(t) + correction * (limit / correction.norm());
        ++result.limited_steps;
      }
      path.col(t + 1) = path.col(t) + steps.col(t);
    }
  }
  *anchored = motion;
  double change = 0.0, raw_length = 0.0, length = 0.0;
  for (int t = 0; t < T; ++t) {
    anchored->values(root[0], t) = path(0, t) / scale;
    anchored->values(root[2], t) = path(1, t) / scale;
    anchored->values(root[1], t) += lift[t] / scale;
    change += (path.col(t) - translation.col(t)).squaredNorm();
    if (t > 0) {
      raw_length += raw_steps.col(t - 1).norm();
      length += (path.col(t) - path.col(t - 1)).norm();
    }
  }
  result.root_change_rms_m = std::sqrt(change / T);
  result.height_change_mean_m = lift.mean();
  result.raw_speed_mps = raw_length * motion.sample_rate_hz / (T - 1);
  result.speed_mps = length * motion.sample_rate_hz / (T - 1);
  *summary = result;
  return Status::Ok();
}

}  // namespace slds
