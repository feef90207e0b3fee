#include "slds/models/sequence.h"

#include <cmath>
#include <set>

#include <glog/logging.h>

namespace slds {

int Sequence::ChannelIndex(const std::string& name) const {
  for (size_t i = 0; i < channel_names.size(); ++i) {
    if (channel_names[i] == name) return static_cast<int>(i);
  }
  return -1;
}

Status Sequence::Validate() const {
  if (static_cast<int>(channel_names.size()) != num_channels()) {
    return Status::Error("sequence has " + std::to_string(num_channels()) +
                         " channels but " + std::to_string(channel_names.size()) +
                         " channel names");
  }
  std::set<std::string> seen;
  for (const std::string& name : channel_names) {
    if (name.empty()) return Status::Error("sequence has an empty channel name");
    if (!seen.insert(name).second) {
      return Status::Error("sequence has the channel name '" + name + "' twice");
    }
  }
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz)) {
    return Status::Error("sequence sample rate must be a positive number, got " +
                         std::to_string(sample_rate_hz));
  }
  for (int t = 0; t < num_frames(); ++t) {
    for (int c = 0; c < num_channels(); ++c) {
      if (!std::isfinite(samples(c, t))) {
        return Status::Error("sequence channel '" + channel_names[c] + "' frame " +
                             std::to_string(t) + " is not a finite number");
      }
    }
  }
  if (!segment_starts.empty()) {
    if (segment_starts.front() != 0) {
      return Status::Error("sequence segment_starts must begin at frame 0");
    }
    for (size_t s = 1; s < segment_starts.size(); ++s) {
      if (segment_starts[s] <= segment_starts[s - 1] || segment_starts[s] >= num_frames()) {
        return Status::Error("sequence segment_starts must increase strictly and stay "
                             "below the number of frames (segment " +
                             std::to_string(s) + ")");
      }
    }
  }
  if (!mode_labels.empty() && mode_labels.size() != segment_starts.size()) {
    return Status::Error("sequence has " + std::to_string(mode_labels.size()) +
                         " mode labels for " + std::to_string(segment_starts.size()) +
                         " segments");
  }
  return Status::Ok();
}

Status Sequence::SelectChannels(const std::vector<std::string>& names,
                                Sequence* selected) const {
  CHECK(selected != nullptr);
  if (names.empty()) return Status::Error("no channels selected");
  Eigen::MatrixXd rows(names.size(), num_frames());
  for (size_t i = 0; i < names.size(); ++i) {
    const int index = ChannelIndex(names[i]);
    if (index < 0) return Status::Error("unknown channel '" + names[i] + "'");
    rows.row(i) = samples.row(index);
  }
  Sequence result = *this;
  result.samples = std::move(rows);
  result.channel_names = names;
  *selected = std::move(result);
  return Status::Ok();
}

Sequence Sequence::Slice(int begin, int end) const {
  CHECK(0 <= begin && begin <= end && end <= num_frames());
  Sequence result;
  result.samples = samples.middleCols(begin, end - begin);
  result.channel_names = channel_names;
  result.sample_rate_hz = sample_rate_hz;
  for (size_t s = 0; s < segment_starts.size(); ++s) {
    const int segment_end =
        s + 1 < segment_starts.size() ? segment_starts[s + 1] : num_frames();
    if (segment_end <= begin || segment_starts[s] >= end) continue;
    result.segment_starts.push_back(std::max(segment_starts[s], begin) - begin);
    if (!mode_labels.empty()) result.mode_labels.push_back(mode_labels[s]);
  }
  return result;
}

}  // namespace slds
