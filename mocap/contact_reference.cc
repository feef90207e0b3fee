#include "slds/mocap/contact_reference.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "slds/base/enum_names.h"
#include "slds/base/option_checks.h"

namespace slds {

constexpr EnumName<ContactKind> kContactKindNames[] = {{ContactKind::kHeelStrike, "heel_strike"},
                                                       {ContactKind::kToeOff, "toe_off"}};
constexpr EnumName<Side> kSideNames[] = {{Side::kLeft, "left"}, {Side::kRight, "right"}};

const char* ContactKindName(ContactKind kind) { return NameOf(kContactKindNames, kind, "toe_off"); }
const char* SideName(Side side) { return NameOf(kSideNames, side, "right"); }

bool ContactReferenceOptions::IsValid(std::string* error) const {
  if (pelvis_bone.empty() || left_ankle_bone.empty() || right_ankle_bone.empty() ||
      left_toe_bone.empty() || right_toe_bone.empty()) {
    return InvalidOption(error, "bone names must not be empty");
  }
  if (!(travel_window_seconds > 0.0)) {
    return InvalidOption(error, "travel_window_seconds must be > 0");
  }
  if (!(min_travel_speed_mps >= 0.0)) {
    return InvalidOption(error, "min_travel_speed_mps must be >= 0");
  }
  if (!(min_event_separation_seconds > 0.0)) {
    return InvalidOption(error, "min_event_separation_seconds must be > 0");
  }
  if (!(contact_height_m > 0.0) || !(contact_speed_mps > 0.0)) {
    return InvalidOption(error, "contact_height_m and contact_speed_mps must be > 0");
  }
  if (!(floor_window_seconds > 0.0)) {
    return InvalidOption(error, "floor_window_seconds must be > 0");
  }
  if (!(min_gap_seconds >= 0.0) || !(min_contact_seconds > 0.0)) {
    return InvalidOption(error, "min_gap_seconds must be >= 0 and min_contact_seconds > 0");
  }
  return true;
}

std::vector<int> ContactReference::Frames(ContactKind kind, Side side) const {
  std::vector<int> frames;
  for (const ContactEvent& e : events) {
    if (e.kind == kind && e.side == side) frames.push_back(e.frame);
  }
  return frames;
}

std::vector<int> ContactReference::Frames(ContactKind kind) const {
  std::vector<int> frames;
  for (const ContactEvent& e : events) {
    if (e.kind == kind) frames.push_back(e.frame);
  }
  return frames;
}

Eigen::Matrix<bool, 2, Eigen::Dynamic> ContactReference::ContactMask() const {
  Eigen::Matrix<bool, 2, Eigen::Dynamic> mask(2, num_frames);
  mask.setConstant(false);
  for (const ContactInterval& c : contacts) {
    const int row = c.side == Side::kLeft ? 0 : 1;
    for (int t = std::max(0, c.begin); t < std::min(num_frames, c.end); ++t) mask(row, t) = true;
  }
  return mask;
}

std::string ContactReference::BriefReport() const {
  std::ostringstream out;
  const auto count = [this](ContactKind kind, Side side) {
    return static_cast<int>(Frames(kind, side).size());
  };
  out << num_frames << " frames: "
      << count(ContactKind::kHeelStrike, Side::kLeft) +
             count(ContactKind::kHeelStrike, Side::kRight)
      << " heel strikes (L " << count(ContactKind::kHeelStrike, Side::kLeft) << ", R "
      << count(ContactKind::kHeelStrike, Side::kRight) << "), "
      << count(ContactKind::kToeOff, Side::kLeft) + count(ContactKind::kToeOff, Side::kRight)
      << " toe-offs (L " << count(ContactKind::kToeOff, Side::kLeft) << ", R "
      << count(ContactKind::kToeOff, Side::kRight) << "), " << contacts.size()
      << " contact intervals";
  return out.str();
}

std::vector<int> LocalMaxima(const Eigen::Ref<const Eigen::VectorXd>& signal, int half_window) {
  std::vector<int> maxima;
  const int n = static_cast<int>(signal.size());
  for (int t = 1; t + 1 < n; ++t) {
    if (!(signal[t] > signal[t - 1] && signal[t] > signal[t + 1])) continue;
    const int begin = std::max(0, t - half_window);
    const int end = std::min(n - 1, t + half_window);
    bool is_max = true;
    for (int u = begin; u <= end && is_max; ++u) {
      // Ties go to the earlier frame.
      if (signal[u] > signal[t] || (signal[u] == signal[t] && u < t)) is_max = false;
    }
    if (is_max) maxima.push_back(t);
  }
  return maxima;
}

Eigen::Matrix2Xd TravelDirections(const Eigen::Ref<const Eigen::Matrix3Xd>& root,
                                  double sample_rate_hz, int half_window,
                                  double min_speed_mps) {
  const int n = static_cast<int>(root.cols());
  Eigen::Matrix2Xd directions = Eigen::Matrix2Xd::Zero(2, n);
  for (int t = 0; t < n; ++t) {
    const int begin = std::max(0, t - half_window);
    const int end = std::min(n - 1, t + half_window);
    if (end <= begin) continue;
    const Eigen::Vector2d displacement(root(0, end) - root(0, begin),
                                       root(2, end) - root(2, begin));
    const double speed = displacement.norm() * sample_rate_hz / (end - begin);
    if (speed < min_speed_mps || speed == 0.0) continue;
    directions.col(t) = displacement.normalized();
  }
  return directions;
}

namespace {

// Frames where a point is low and slow, cleaned of short gaps and short intervals.
std::vector<ContactInterval> ContactIntervals(const Eigen::Matrix3Xd& ankle,
                                              const Eigen::Matrix3Xd& toe, double sample_rate_hz,
                                              const ContactReferenceOptions& options, Side side) {
  const int n = static_cast<int>(ankle.cols());
  std::vector<bool> down(n, false);
  for (const Eigen::Matrix3Xd* point : {&ankle, &toe}) {
    // The floor under the foot: the lowest height of this point within
    // +-floor_window_seconds (CMU floors are not level: subject 07 rises about 6 cm over
    // 07_01), so one window always holds a stance phase of this foot.
    const int half_window = std::max(
        1, static_cast<int>(std::lround(options.floor_window_seconds * sample_rate_hz)));
    for (int t = 0; t < n; ++t) {
      const int begin = std::max(0, t - half_window);
      const int end = std::min(n - 1, t + half_window);
      const double floor = point->row(1).segment(begin, end - begin + 1).minCoeff();
      const int a = std::max(0, t - 1), b = std::min(n - 1, t + 1);
      const double speed =
          b > a ? (point->col(b) - point->col(a)).norm() * sample_rate_hz / (b - a) : 0.0;
      if ((*point)(1, t) - floor < options.contact_height_m &&
          speed < options.contact_speed_mps) {
        down[t] = true;
      }
    }
  }
  // Fill short gaps between contacts.
  const int min_gap_frames = static_cast<int>(std::lround(options.min_gap_seconds * sample_rate_hz));
  const int min_contact_frames = std::max(
      1, static_cast<int>(std::lround(options.min_contact_seconds * sample_rate_hz)));
  int last_down = -1;
  for (int t = 0; t < n; ++t) {
    if (!down[t]) continue;
    if (last_down >= 0 && t - last_down - 1 > 0 && t - last_down - 1 < min_gap_frames) {
      for (int u = last_down + 1; u < t; ++u) down[u] = true;
    }
    last_down = t;
  }
  std::vector<ContactInterval> intervals;
  for (int t = 0; t < n;) {
    if (!down[t]) {
      ++t;
      continue;
    }
    int end = t;
    while (end < n && down[end]) ++end;
    if (end - t >= min_contact_frames) intervals.push_back(ContactInterval{t, end, side});
    t = end;
  }
  return intervals;
}

}  // namespace

Status ComputeContactReference(const Skeleton& skeleton, const JointPositions& joints,
                               double sample_rate_hz, const ContactReferenceOptions& options,
                               ContactReference* reference) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("ContactReferenceOptions: " + error);
  if (!(sample_rate_hz > 0.0)) return Status::Error("contact reference: sample rate must be > 0");
  if (static_cast<int>(joints.positions.size()) != skeleton.num_bones()) {
    return Status::Error("contact reference: joint positions do not match the skeleton");
  }
  int bones[5];
  const std::string* names[5] = {&options.pelvis_bone, &options.left_ankle_bone,
                                 &options.right_ankle_bone, &options.left_toe_bone,
                                 &options.right_toe_bone};
  for (int i = 0; i < 5; ++i) {
    bones[i] = skeleton.BoneIndex(*names[i]);
    if (bones[i] < 0) {
      return Status::Error("contact reference: the skeleton has no bone '" + *names[i] + "'");
    }
  }
  const int n = joints.num_frames();
  if (n < 3) return Status::Error("contact reference: expected at least 3 frames, found " +
                                  std::to_string(n));
  const Eigen::Matrix3Xd& pelvis = joints.positions[bones[0]];
  const int travel_half_window =
      std::max(1, static_cast<int>(std::lround(options.travel_window_seconds * sample_rate_hz)));
  const Eigen::Matrix2Xd direction =
      TravelDirections(pelvis, sample_rate_hz, travel_half_window, options.min_travel_speed_mps);
  const int event_half_window = std::max(
      1, static_cast<int>(std::lround(0.5 * options.min_event_separation_seconds * sample_rate_hz)));

  ContactReference result;
  result.num_frames = n;
  result.sample_rate_hz = sample_rate_hz;
  for (const Side side : {Side::kLeft, Side::kRight}) {
    const Eigen::Matrix3Xd& ankle = joints.positions[bones[side == Side::kLeft ? 1 : 2]];
    const Eigen::Matrix3Xd& toe = joints.positions[bones[side == Side::kLeft ? 3 : 4]];
    Eigen::VectorXd heel_forward(n), toe_forward(n);
    for (int t = 0; t < n; ++t) {
      const Eigen::Vector2d d = direction.col(t);
      heel_forward[t] = d.dot(Eigen::Vector2d(ankle(0, t) - pelvis(0, t), ankle(2, t) - pelvis(2, t)));
      toe_forward[t] = d.dot(Eigen::Vector2d(toe(0, t) - pelvis(0, t), toe(2, t) - pelvis(2, t)));
    }
    for (const int t : LocalMaxima(heel_forward, event_half_window)) {
      if (heel_forward[t] > 0.0 && direction.col(t).squaredNorm() > 0.0) {
        result.events.push_back(ContactEvent{t, ContactKind::kHeelStrike, side});
      }
    }
    const Eigen::VectorXd toe_backward = -toe_forward;
    for (const int t : LocalMaxima(toe_backward, event_half_window)) {
      if (toe_backward[t] > 0.0 && direction.col(t).squaredNorm() > 0.0) {
        result.events.push_back(ContactEvent{t, ContactKind::kToeOff, side});
      }
    }
    const std::vector<ContactInterval> intervals =
        ContactIntervals(ankle, toe, sample_rate_hz, options, side);
    result.contacts.insert(result.contacts.end(), intervals.begin(), intervals.end());
  }
  std::sort(result.events.begin(), result.events.end(),
            [](const ContactEvent& a, const ContactEvent& b) {
              if (a.frame != b.frame) return a.frame < b.frame;
              if (a.side != b.side) return a.side < b.side;
              return a.kind < b.kind;
            });
  std::sort(result.contacts.begin(), result.contacts.end(),
            [](const ContactInterval& a, const ContactInterval& b) {
              return a.begin != b.begin ? a.begin < b.begin : a.side < b.side;
            });
  *reference = std::move(result);
  return Status::Ok();
}

Status ComputeContactReference(const Skeleton& skeleton, const Motion& motion,
                               const ContactReferenceOptions& options,
                               ContactReference* reference) {
  JointPositions joints;
  SLDS_RETURN_IF_ERROR(ComputeJointPositions(skeleton, motion, &joints));
  return ComputeContactReference(skeleton, joints, motion.sample_rate_hz, options, reference);
}

}  // namespace slds
