#include "slds/mocap/angle_continuity.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <glog/logging.h>

namespace slds {
namespace {

// value + 360 k nearest reference.
double Unwrapped(double value, double reference) {
  return value + 360.0 * std::round((reference - value) / 360.0);
}

// The rotation channels of each bone (indices into the motion's rows), in dof order.
std::vector<std::vector<int>> RotationChannelsPerBone(const Skeleton& skeleton) {
  std::vector<std::vector<int>> result;
  int channel = 0;
  for (const Bone& bone : skeleton.bones) {
    std::vector<int> rotations;
    for (Dof dof : bone.dofs) {
      if (IsRotation(dof)) rotations.push_back(channel);
      ++channel;
    }
    if (!rotations.empty()) result.push_back(rotations);
  }
  return result;
}

bool DistinctAxes(const Bone& bone) {
  std::vector<int> axes;
  for (Dof dof : bone.dofs) {
    if (IsRotation(dof)) axes.push_back(DofAxis(dof));
  }
  return axes.size() == 3 && axes[0] != axes[1] && axes[1] != axes[2] && axes[0] != axes[2];
}

double MaxStep(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

// Exact repairs of one bone's rotation channels (rows of `values`), frame by frame.
void UnwrapAndFlip(bool can_flip, Eigen::MatrixXd* values, std::vector<ChannelRepair>* repairs) {
  const int T = static_cast<int>(values->cols());
  const int d = static_cast<int>(values->rows());
  for (int t = 1; t < T; ++t) {
    const Eigen::VectorXd previous = values->col(t - 1);
    const Eigen::VectorXd raw = values->col(t);
    Eigen::VectorXd unwrapped(d);
    for (int k = 0; k < d; ++k) unwrapped(k) = Unwrapped(raw(k), previous(k));
    Eigen::VectorXd best = unwrapped;
    bool flipped = false;
    if (can_flip) {
      Eigen::VectorXd flip(3);
      flip << raw(0) + 180.0, 180.0 - raw(1), raw(2) + 180.0;
      for (int k = 0; k < 3; ++k) flip(k) = Unwrapped(flip(k), previous(k));
      if (MaxStep(flip, previous) + 1e-9 < MaxStep(unwrapped, previous)) {
        best = flip;
        flipped = true;
      }
    }
    for (int k = 0; k < d; ++k) {
      if (flipped) {
        ++(*repairs)[k].euler_flips;
      } else if (std::abs(best(k) - raw(k)) > 1e-9) {
        ++(*repairs)[k].unwraps;
      }
    }
    values->col(t) = best;
  }
}

// Interpolates the bad stretches of one channel (see the header).
void Interpolate(double max_step, int max_frames, Eigen::RowVectorXd* values,
                 ChannelRepair* repair) {
  Eigen::RowVectorXd& v = *values;
  const int T = static_cast<int>(v.size());
  for (int t = 1; t < T; ++t) {
    if (std::abs(v(t) - v(t - 1)) <= max_step) continue;
    // The stretch ends where the angle is back near the last good frame, possibly on
    // another 360-degree branch (then the rest of the channel is unwrapped onto it).
    int u = -1;
    double shift = 0.0;
    for (int candidate = t + 1; candidate < T && candidate - t <= max_frames; ++candidate) {
      const double wrapped = Unwrapped(v(candidate), v(t - 1));
      if (std::abs(wrapped - v(t - 1)) <= max_step) {
        u = candidate;
        shift = wrapped - v(candidate);
        break;
      }
    }
    if (u < 0) {
      ++repair->unrepaired_jumps;
      continue;
    }
    if (std::abs(shift) > 1e-9) {
      for (int k = u; k < T; ++k) v(k) += shift;
      repair->unwraps += T - u;
    }
    for (int k = t; k < u; ++k) {
      const double w = static_cast<double>(k - t + 1) / (u - t + 1);
      v(k) = (1.0 - w) * v(t - 1) + w * v(u);
    }
    repair->interpolated_frames += u - t;
    t = u;
  }
}

double LargestJump(const Eigen::RowVectorXd& v) {
  double largest = 0.0;
  for (int t = 1; t < v.size(); ++t) largest = std::max(largest, std::abs(v(t) - v(t - 1)));
  return largest;
}

}  // namespace

bool AngleContinuityOptions::IsValid(std::string* error) const {
  if (!(max_step_degrees_at_120hz > 0.0 && max_step_degrees_at_120hz < 180.0)) {
    if (error) *error = "max_step_degrees_at_120hz must be in (0, 180)";
    return false;
  }
  if (!(max_interpolated_seconds >= 0.0 && max_interpolated_seconds <= 10.0)) {
    if (error) *error = "max_interpolated_seconds must be in [0, 10]";
    return false;
  }
  return true;
}

int AngleContinuitySummary::unwraps() const {
  int total = 0;
  for (const ChannelRepair& c : channels) total += c.unwraps;
  return total;
}
int AngleContinuitySummary::euler_flips() const {
  int total = 0;
  for (const ChannelRepair& c : channels) total += c.euler_flips;
  return total;
}
int AngleContinuitySummary::interpolated_frames() const {
  int total = 0;
  for (const ChannelRepair& c : channels) total += c.interpolated_frames;
  return total;
}
int AngleContinuitySummary::unrepaired_jumps() const {
  int total = 0;
  for (const ChannelRepair& c : channels) total += c.unrepaired_jumps;
  return total;
}

std::string AngleContinuitySummary::BriefReport() const {
  std::ostringstream out;
  out << unwraps() << " unwraps, " << euler_flips() << " Euler flips, " << interpolated_frames()
      << " frames interpolated, " << unrepaired_jumps() << " jumps unrepaired";
  for (const ChannelRepair& c : channels) {
    out << "; " << c.channel << " " << c.largest_jump_before << " -> " << c.largest_jump_after << " deg";
  }
  return out.str();
}

nlohmann::json AngleContinuitySummary::ToJson() const {
  nlohmann::json list = nlohmann::json::array();
  for (const ChannelRepair& c : channels) {
    list.push_back({{"channel", c.channel},
                    {"unwraps", c.unwraps},
                    {"euler_flips", c.euler_flips},
                    {"interpolated_frames", c.interpolated_frames},
                    {"unrepaired_jumps", c.unrepaired_jumps},
                    {"largest_jump_before_deg", c.largest_jump_before},
                    {"largest_jump_after_deg", c.largest_jump_after}});
  }
  return {{"unwraps", unwraps()},
          {"euler_flips", euler_flips()},
          {"interpolated_frames", interpolated_frames()},
          {"unrepaired_jumps", unrepaired_jumps()},
          {"channels", list}};
}

Status RepairAngleContinuity(const Skeleton& skeleton, const AngleContinuityOptions& options,
                             Motion* motion, AngleContinuitySummary* summary) {
  CHECK(motion != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("AngleContinuityOptions: " + error);
  SLDS_RETURN_IF_ERROR(motion->Validate(skeleton));
  const double rate = motion->sample_rate_hz;
  const double max_step = options.max_step_degrees_at_120hz * 120.0 / rate;
  const int max_frames = static_cast<int>(std::lround(options.max_interpolated_seconds * rate));
  Eigen::MatrixXd values = motion->values;
  AngleContinuitySummary result;
  const std::vector<std::vector<int>> bones = RotationChannelsPerBone(skeleton);
  size_t bone_index = 0;
  for (const Bone& bone : skeleton.bones) {
    if (std::none_of(bone.dofs.begin(), bone.dofs.end(), IsRotation)) continue;
    const std::vector<int>& rows = bones[bone_index++];
    std::vector<ChannelRepair> repairs(rows.size());
    Eigen::MatrixXd block(rows.size(), values.cols());
    for (size_t k = 0; k < rows.size(); ++k) {
      block.row(k) = values.row(rows[k]);
      repairs[k].channel = motion->channel_names[rows[k]];
      repairs[k].largest_jump_before = LargestJump(block.row(k));
    }
    UnwrapAndFlip(DistinctAxes(bone), &block, &repairs);
    for (size_t k = 0; k < rows.size(); ++k) {
      Eigen::RowVectorXd channel = block.row(k);
      Interpolate(max_step, max_frames, &channel, &repairs[k]);
      repairs[k].largest_jump_after = LargestJump(channel);
      values.row(rows[k]) = channel;
      const ChannelRepair& r = repairs[k];
      if (r.unwraps + r.euler_flips + r.interpolated_frames + r.unrepaired_jumps > 0) {
        result.channels.push_back(r);
      }
    }
  }
  motion->values = std::move(values);
  if (summary != nullptr) *summary = std::move(result);
  return Status::Ok();
}

}  // namespace slds
