#include "slds/mocap/preprocess.h"

#include <cmath>
#include <set>
#include <sstream>

#include <Eigen/QR>

namespace slds {
namespace {

// The dof suffix of "bone.dof", or "".
std::string DofSuffix(const std::string& name) {
  const size_t dot = name.rfind('.');
  return dot == std::string::npos ? std::string() : name.substr(dot + 1);
}

std::string BonePrefix(const std::string& name) {
  const size_t dot = name.rfind('.');
  return dot == std::string::npos ? name : name.substr(0, dot);
}

bool Matches(const std::string& pattern, const std::string& name) {
  if (pattern == "*") return true;
  if (pattern.size() > 2 && pattern.compare(pattern.size() - 2, 2, ".*") == 0) {
    return BonePrefix(name) == pattern.substr(0, pattern.size() - 2);
  }
  if (pattern.size() > 2 && pattern.compare(0, 2, "*.") == 0) {
    return DofSuffix(name) == pattern.substr(2);
  }
  return pattern == name;
}

}  // namespace

std::vector<std::string> RootPositionChannels() { return {"root.tx", "root.ty", "root.tz"}; }

Status RemoveLinearTrend(const Sequence& input, const std::vector<std::string>& channels,
                         Sequence* detrended, LinearTrend* trend) {
  const int num_frames = input.num_frames();
  if (num_frames < 2) {
    return Status::Error("linear trend: expected at least 2 frames, found " +
                         std::to_string(num_frames));
  }
  LinearTrend result_trend;
  result_trend.channels = channels;
  result_trend.offset.resize(static_cast<int>(channels.size()));
  result_trend.slope.resize(static_cast<int>(channels.size()));
  Sequence result = input;
  Eigen::MatrixXd design(num_frames, 2);
  design.col(0).setOnes();
  for (int t = 0; t < num_frames; ++t) design(t, 1) = t;
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(design);
  for (size_t c = 0; c < channels.size(); ++c) {
    const int row = input.ChannelIndex(channels[c]);
    if (row < 0) {
      return Status::Error("linear trend: the sequence has no channel '" + channels[c] + "'");
    }
    const Eigen::VectorXd y = input.samples.row(row).transpose();
    const Eigen::Vector2d coefficients = qr.solve(y);
    result_trend.offset[static_cast<int>(c)] = coefficients[0];
    result_trend.slope[static_cast<int>(c)] = coefficients[1];
    result.samples.row(row) = (y - design * coefficients).transpose();
  }
  *detrended = std::move(result);
  *trend = std::move(result_trend);
  return Status::Ok();
}

Status AddLinearTrend(const LinearTrend& trend, Sequence* sequence) {
  if (trend.offset.size() != static_cast<int>(trend.channels.size()) ||
      trend.slope.size() != static_cast<int>(trend.channels.size())) {
    return Status::Error("linear trend: offset and slope must have one entry per channel");
  }
  std::vector<int> rows;
  for (const std::string& name : trend.channels) {
    rows.push_back(sequence->ChannelIndex(name));
    if (rows.back() < 0) {
      return Status::Error("linear trend: the sequence has no channel '" + name + "'");
    }
  }
  for (size_t c = 0; c < rows.size(); ++c) {
    for (int t = 0; t < sequence->num_frames(); ++t) {
      sequence->samples(rows[c], t) +=
          trend.offset[static_cast<int>(c)] + trend.slope[static_cast<int>(c)] * t;
    }
  }
  return Status::Ok();
}

Status ExpandChannelPatterns(const std::vector<std::string>& available,
                             const std::vector<std::string>& patterns,
                             std::vector<std::string>* names) {
  std::vector<std::string> result;
  std::set<std::string> taken;
  for (const std::string& pattern : patterns) {
    bool matched = false;
    for (const std::string& name : available) {
      if (!Matches(pattern, name)) continue;
      matched = true;
      if (taken.insert(name).second) result.push_back(name);
    }
    if (!matched) {
      return Status::Error("channels: '" + pattern + "' matches no channel (expected bone.dof, "
                           "bone.*, *.dof or *)");
    }
  }
  *names = std::move(result);
  return Status::Ok();
}

std::vector<std::string> NonRootChannels(const Skeleton& skeleton) {
  std::vector<std::string> names;
  for (const std::string& name : skeleton.ChannelNames()) {
    if (BonePrefix(name) != "root") names.push_back(name);
  }
  return names;
}

Status ConvertUnits(const Sequence& input, AngleUnit from, AngleUnit to, double length_factor,
                    Sequence* output) {
  if (!std::isfinite(length_factor) || length_factor == 0.0) {
    return Status::Error("unit conversion: length_factor must be finite and non-zero");
  }
  double angle_factor = 1.0;
  if (from == AngleUnit::kDegrees && to == AngleUnit::kRadians) angle_factor = M_PI / 180.0;
  if (from == AngleUnit::kRadians && to == AngleUnit::kDegrees) angle_factor = 180.0 / M_PI;
  Sequence result = input;
  for (int c = 0; c < input.num_channels(); ++c) {
    const std::string dof = DofSuffix(input.channel_names[c]);
    if (dof == "rx" || dof == "ry" || dof == "rz") {
      result.samples.row(c) *= angle_factor;
    } else if (dof == "tx" || dof == "ty" || dof == "tz") {
      result.samples.row(c) *= length_factor;
    }
  }
  *output = std::move(result);
  return Status::Ok();
}

bool StackOptions::IsValid(std::string* error) const {
  if (channels.empty()) {
    *error = "channels must not be empty";
    return false;
  }
  return true;
}

std::string StackedClips::BriefReport() const {
  std::ostringstream out;
  out << clip_frames.size() << " clips, " << sequence.num_frames() << " frames, "
      << sequence.num_channels() << " channels";
  return out.str();
}

Status StackClips(const std::vector<Sequence>& clips, const StackOptions& options,
                  StackedClips* stacked) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("StackOptions: " + error);
  if (clips.empty()) return Status::Error("stack: expected at least one clip");
  std::vector<std::string> names;
  SLDS_RETURN_IF_ERROR(ExpandChannelPatterns(clips[0].channel_names, options.channels, &names));
  const std::set<std::string> kept(names.begin(), names.end());
  std::vector<std::string> detrend;
  for (const std::string& name : options.detrend_channels) {
    if (kept.count(name) > 0) detrend.push_back(name);
  }
  StackedClips result;
  int total = 0;
  std::vector<Sequence> selected(clips.size());
  for (size_t k = 0; k < clips.size(); ++k) {
    const std::string which = "stack: clip " + std::to_string(k);
    if (clips[k].sample_rate_hz != clips[0].sample_rate_hz) {
      return Status::Error(which + " has sample rate " + std::to_string(clips[k].sample_rate_hz) +
                           " Hz (expected " + std::to_string(clips[0].sample_rate_hz) + ")");
    }
    Sequence chosen;
    SLDS_RETURN_IF_ERROR(clips[k].SelectChannels(names, &chosen).WithContext(which));
    chosen.segment_starts.clear();
    chosen.mode_labels.clear();
    LinearTrend trend;
    SLDS_RETURN_IF_ERROR(RemoveLinearTrend(chosen, detrend, &selected[k], &trend)
                             .WithContext(which));
    if (options.angle_unit == AngleUnit::kRadians) {
      SLDS_RETURN_IF_ERROR(ConvertUnits(selected[k], AngleUnit::kDegrees, AngleUnit::kRadians,
                                        1.0, &selected[k]));
    }
    result.trends.push_back(trend);
    result.clip_frames.push_back(selected[k].num_frames());
    result.sequence.segment_starts.push_back(total);
    total += selected[k].num_frames();
  }
  result.sequence.channel_names = names;
  result.sequence.sample_rate_hz = clips[0].sample_rate_hz;
  result.sequence.samples.resize(static_cast<int>(names.size()), total);
  int column = 0;
  for (const Sequence& clip : selected) {
    result.sequence.samples.middleCols(column, clip.num_frames()) = clip.samples;
    column += clip.num_frames();
  }
  SLDS_RETURN_IF_ERROR(result.sequence.Validate().WithContext("stack"));
  *stacked = std::move(result);
  return Status::Ok();
}

}  // namespace slds
