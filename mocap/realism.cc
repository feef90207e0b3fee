#include "slds/mocap/realism.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <glog/logging.h>

#include "slds/base/option_checks.h"
#include "slds/base/string_printf.h"
#include "slds/mocap/contact_reference.h"

namespace slds {

bool RealismOptions::IsValid(std::string* error) const {
  if (left_ball_bone.empty() || left_toe_bone.empty() || right_ball_bone.empty() ||
      right_toe_bone.empty()) {
    return InvalidOption(error, "foot bone names must not be empty");
  }
  if (!floor.allFinite()) return InvalidOption(error, "floor must be finite");
  if (!(min_floor_span_m > 0.0)) return InvalidOption(error, "min_floor_span_m must be > 0");
  if (!(skate_height_m > 0.0) || !(skate_speed_mps > 0.0) || left_ankle_bone.empty() ||
      right_ankle_bone.empty()) {
    return InvalidOption(error,
                         "skate_height_m and skate_speed_mps must be > 0 and ankle bones named");
  }
  if (!(floor_speed_mps > 0.0) || !(contact_height_m > 0.0)) {
    return InvalidOption(error, "floor_speed_mps and contact_height_m must be > 0");
  }
  return true;
}

std::string RealismSummary::BriefReport() const {
  return StringPrintf(
      "skating %.3f m/s (p95 %.3f), penetration mean %.4f m max %.4f m, "
      "%d contact frames of %d, foot speed p99 %.2f max %.2f m/s, landing ankle "
      "%.3f m",
      skating_mean_mps, skating_p95_mps, penetration_mean_m, penetration_max_m, contact_frames,
      frames, foot_speed_p99_mps, foot_speed_max_mps, landing_ankle_height_m);
}

namespace {

// Speed of point p at frame t of n by central differences (one-sided at the ends), in m/s;
// horizontal: without the vertical component.
double PointSpeed(const Eigen::Matrix3Xd& p, int t, int n, bool horizontal, double sample_rate_hz) {
  const int a = std::max(0, t - 1), b = std::min(n - 1, t + 1);
  Eigen::Vector3d d = p.col(b) - p.col(a);
  if (horizontal) d[1] = 0.0;
  return d.norm() * sample_rate_hz / (b - a);
}

// The positions of the four named bones' ends.
Status NamedPoints(const Skeleton& skeleton, const JointPositions& joints, const std::string* const (&names)[4],
                   const Eigen::Matrix3Xd* (&points)[4]) {
  for (int i = 0; i < 4; ++i) {
    const int b = skeleton.BoneIndex(*names[i]);
    if (b < 0) return Status::Error("realism: the skeleton has no bone '" + *names[i] + "'");
    points[i] = &joints.positions[b];
  }
  return Status::Ok();
}

double FloorHeightAt(const Eigen::Vector3d& floor, const Eigen::Vector3d& p) {
  return floor[0] + floor[1] * p[0] + floor[2] * p[2];
}

// The floor plane through the support points of the frames where the support point stands
// still (RealismOptions::fit_floor).
Status FitFloor(const Eigen::Matrix3Xd* const (&points)[4], const std::vector<int>& lowest, double sample_rate_hz,
                const RealismOptions& options, Eigen::Vector3d* floor) {
  const int n = static_cast<int>(lowest.size());
  std::vector<int> standing;
  for (int t = 0; t < n; ++t) {
    if (PointSpeed(*points[lowest[t]], t, n, false, sample_rate_hz) < options.floor_speed_mps) standing.push_back(t);
  }
  if (standing.size() < 3) {
    return Status::Error("realism: fewer than 3 frames with a foot standing still (slower than " +
                         std::to_string(options.floor_speed_mps) + " m/s); cannot fit a floor");
  }
  // The plane may only tilt along horizontal directions the standing points span: a
  // straight walk spans about 10 cm across its path, and a slope fitted across it
  // would be noise extrapolated to the swinging foot. Principal axes of the points'
  // (x, z) first, a slope along each axis with a standard deviation above
  // min_floor_span_m, then least squares by QR.
  const int count = static_cast<int>(standing.size());
  Eigen::Matrix2Xd xz(2, count);
  Eigen::VectorXd height(count);
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d p = points[lowest[standing[i]]]->col(standing[i]);
    xz.col(i) = Eigen::Vector2d(p[0], p[2]);
    height[i] = p[1];
  }
  const Eigen::Vector2d center = xz.rowwise().mean();
  const Eigen::Matrix2Xd centered = xz.colwise() - center;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> axes(centered * centered.transpose() /
                                                            count);
  std::vector<Eigen::Vector2d> slopes_along;
  for (int k = 0; k < 2; ++k) {
    if (std::sqrt(std::max(0.0, axes.eigenvalues()[k])) >= options.min_floor_span_m) {
      slopes_along.push_back(axes.eigenvectors().col(k));
    }
  }
  Eigen::MatrixXd design(count, 1 + static_cast<int>(slopes_along.size()));
  design.col(0).setOnes();
  for (size_t k = 0; k < slopes_along.size(); ++k) {
    design.col(1 + static_cast<int>(k)) = (slopes_along[k].transpose() * centered).transpose();
  }
  const Eigen::VectorXd coefficients = design.householderQr().solve(height);
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();
  for (size_t k = 0; k < slopes_along.size(); ++k) {
    gradient += coefficients[1 + static_cast<int>(k)] * slopes_along[k];
  }
  *floor = Eigen::Vector3d(coefficients[0] - gradient.dot(center), gradient[0], gradient[1]);
  if (!floor->allFinite()) *floor = Eigen::Vector3d(height.mean(), 0.0, 0.0);
  return Status::Ok();
}

// Frames where an ankle or toe tip near the floor slides faster than skate_speed_mps.
int SkatingFrames(const Eigen::Matrix3Xd* const (&skate_points)[4], int n, double sample_rate_hz,
                  const RealismOptions& options, const Eigen::Vector3d& floor) {
  int skating_frames = 0;
  for (int t = 0; t < n; ++t) {
    bool skid = false;
    for (int i = 0; i < 4 && !skid; ++i) {
      const Eigen::Vector3d p = skate_points[i]->col(t);
      skid = p[1] - FloorHeightAt(floor, p) < options.skate_height_m &&
             PointSpeed(*skate_points[i], t, n, true, sample_rate_hz) > options.skate_speed_mps;
    }
    skating_frames += skid ? 1 : 0;
  }
  return skating_frames;
}

// Mean ankle height above the floor at the kinematic heel strikes (NaN without one);
// result->heel_strikes counts them.
Status LandingAnkleHeight(const Skeleton& skeleton, const JointPositions& joints, double sample_rate_hz,
                          const RealismOptions& options, const Eigen::Matrix3Xd* const (&skate_points)[4],
                          RealismSummary* result) {
  ContactReferenceOptions reference_options;
  reference_options.left_ankle_bone = options.left_ankle_bone;
  reference_options.right_ankle_bone = options.right_ankle_bone;
  reference_options.left_toe_bone = options.left_ball_bone;
  reference_options.right_toe_bone = options.right_ball_bone;
  ContactReference reference;
  SLDS_RETURN_IF_ERROR(
      ComputeContactReference(skeleton, joints, sample_rate_hz, reference_options, &reference));
  double landing = 0.0;
  for (const ContactEvent& e : reference.events) {
    if (e.kind != ContactKind::kHeelStrike) continue;
    const Eigen::Vector3d p = (e.side == Side::kLeft ? *skate_points[0] : *skate_points[2]).col(e.frame);
    landing += p[1] - FloorHeightAt(result->floor, p);
    ++result->heel_strikes;
  }
  result->landing_ankle_height_m = result->heel_strikes > 0
                                       ? landing / result->heel_strikes
                                       : std::numeric_limits<double>::quiet_NaN();
  return Status::Ok();
}

}  // namespace

Status ComputeRealism(const Skeleton& skeleton, const JointPositions& joints,
                      double sample_rate_hz, const RealismOptions& options,
                      RealismSummary* summary) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("RealismOptions: " + error);
  if (!(sample_rate_hz > 0.0)) return Status::Error("realism: sample rate must be > 0");
  if (static_cast<int>(joints.positions.size()) != skeleton.num_bones()) {
    return Status::Error("realism: joint positions do not match the skeleton");
  }
  const std::string* const names[4] = {&options.left_ball_bone, &options.left_toe_bone,
                                       &options.right_ball_bone, &options.right_toe_bone};
  const Eigen::Matrix3Xd* points[4];
  SLDS_RETURN_IF_ERROR(NamedPoints(skeleton, joints, names, points));
  const int n = joints.num_frames();
  if (n < 3) return Status::Error("realism: expected at least 3 frames, found " + std::to_string(n));
  // The support point: the lowest of the four foot points per frame.
  std::vector<int> lowest(n, 0);
  for (int t = 0; t < n; ++t) {
    for (int i = 1; i < 4; ++i) {
      if ((*points[i])(1, t) < (*points[lowest[t]])(1, t)) lowest[t] = i;
    }
  }
  RealismSummary result;
  result.frames = n;
  result.floor = options.floor;
  if (options.fit_floor) SLDS_RETURN_IF_ERROR(FitFloor(points, lowest, sample_rate_hz, options, &result.floor));
  std::vector<double> skating;
  double penetration_sum = 0.0;
  for (int t = 0; t < n; ++t) {
    const Eigen::Vector3d low = points[lowest[t]]->col(t);
    const double depth = std::max(0.0, FloorHeightAt(result.floor, low) - low[1]);
    penetration_sum += depth;
    result.penetration_max_m = std::max(result.penetration_max_m, depth);
    // The support point: the lowest foot point, when it is on the floor.
    if (low[1] - FloorHeightAt(result.floor, low) < options.contact_height_m) {
      skating.push_back(PointSpeed(*points[lowest[t]], t, n, true, sample_rate_hz));
    }
  }
  result.penetration_mean_m = penetration_sum / n;
  result.contact_frames = static_cast<int>(skating.size());
  result.contact_fraction = static_cast<double>(result.contact_frames) / n;
  // Skate ratio over ankles and toe tips.
  const std::string* const skate_names[4] = {&options.left_ankle_bone, &options.left_toe_bone,
                                             &options.right_ankle_bone, &options.right_toe_bone};
  const Eigen::Matrix3Xd* skate_points[4];
  SLDS_RETURN_IF_ERROR(NamedPoints(skeleton, joints, skate_names, skate_points));
  result.skate_ratio =
      static_cast<double>(SkatingFrames(skate_points, n, sample_rate_hz, options, result.floor)) / n;
  // Foot speed over every frame of the four foot points.
  std::vector<double> foot_speeds;
  foot_speeds.reserve(4 * n);
  for (int i = 0; i < 4; ++i) {
    for (int t = 0; t < n; ++t) foot_speeds.push_back(PointSpeed(*points[i], t, n, false, sample_rate_hz));
  }
  result.foot_speed_max_mps = *std::max_element(foot_speeds.begin(), foot_speeds.end());
  const size_t k99 = std::min(foot_speeds.size() - 1, static_cast<size_t>(0.99 * foot_speeds.size()));
  std::nth_element(foot_speeds.begin(), foot_speeds.begin() + k99, foot_speeds.end());
  result.foot_speed_p99_mps = foot_speeds[k99];
  SLDS_RETURN_IF_ERROR(LandingAnkleHeight(skeleton, joints, sample_rate_hz, options, skate_points, &result));
  if (!skating.empty()) {
    double sum = 0.0;
    for (const double s : skating) sum += s;
    result.skating_mean_mps = sum / skating.size();
    const size_t k = std::min(skating.size() - 1, static_cast<size_t>(0.95 * skating.size()));
    std::nth_element(skating.begin(), skating.begin() + k, skating.end());
    result.skating_p95_mps = skating[k];
  }
  *summary = result;
  return Status::Ok();
}

std::string GaitStatistics::BriefReport() const {
  return StringPrintf("%d heel strikes: step %.3f s, %.3f m, speed %.3f m/s", heel_strikes,
                      step_time_s, step_length_m, speed_mps);
}

Status ComputeGaitStatistics(const Skeleton& skeleton, const Motion& motion,
                             GaitStatistics* statistics,
                             const ContactReferenceOptions& reference_options) {
  CHECK(statistics != nullptr);
  JointPositions joints;
  SLDS_RETURN_IF_ERROR(ComputeJointPositions(skeleton, motion, &joints));
  const ContactReferenceOptions& options = reference_options;
  ContactReference reference;
  SLDS_RETURN_IF_ERROR(ComputeContactReference(skeleton, joints, motion.sample_rate_hz, options, &reference));
  const int left = skeleton.BoneIndex(options.left_ankle_bone);
  const int right = skeleton.BoneIndex(options.right_ankle_bone);
  const int root = skeleton.BoneIndex(options.pelvis_bone);
  if (left < 0 || right < 0 || root < 0) return Status::Error("gait statistics: no ankle or root bone");
  GaitStatistics result;
  const std::vector<int> strikes = reference.Frames(ContactKind::kHeelStrike);
  result.heel_strikes = static_cast<int>(strikes.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  result.step_time_s = strikes.size() >= 2
                           ? (strikes.back() - strikes.front()) / (motion.sample_rate_hz * (strikes.size() - 1))
                           : nan;
  double length = 0.0;
  for (const int t : strikes) {
    Eigen::Vector3d d = joints.positions[left].col(t) - joints.positions[right].col(t);
    d[1] = 0.0;
    length += d.norm();
  }
  result.step_length_m = strikes.empty() ? nan : length / strikes.size();
  const int T = joints.num_frames();
  double path = 0.0;
  for (int t = 1; t < T; ++t) {
    Eigen::Vector3d d = joints.positions[root].col(t) - joints.positions[root].col(t - 1);
    d[1] = 0.0;
    path += d.norm();
  }
  result.speed_mps = T > 1 ? path * motion.sample_rate_hz / (T - 1) : 0.0;
  std::vector<int> rows;
  for (int c = 0; c < motion.num_channels(); ++c) {
    if (motion.channel_names[c].rfind("root.", 0) == 0) continue;
    rows.push_back(c);
    result.channel_names.push_back(motion.channel_names[c]);
  }
  result.channel_mean.resize(rows.size());
  result.channel_range.resize(rows.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    const Eigen::VectorXd v = motion.values.row(rows[k]).transpose();
    result.channel_mean[k] = v.mean();
    result.channel_range[k] = v.maxCoeff() - v.minCoeff();
  }
  *statistics = std::move(result);
  return Status::Ok();
}

Status ComputeRealism(const Skeleton& skeleton, const Motion& motion,
                      const RealismOptions& options, RealismSummary* summary) {
  JointPositions joints;
  SLDS_RETURN_IF_ERROR(ComputeJointPositions(skeleton, motion, &joints));
  return ComputeRealism(skeleton, joints, motion.sample_rate_hz, options, summary);
}

}  // namespace slds
