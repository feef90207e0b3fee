// Sequence: a multichannel time series, the data every algorithm consumes.
//
// samples is m x T (one column per frame, one row per channel), channel_names has m
// entries (for motion capture "bone.dof", e.g. "lfemur.rx"), sample_rate_hz is the
// frame rate (CMU: 120). Optionally the series is cut into segments:
// segment_starts[s] is the first frame of segment s (strictly increasing, the first is
// 0), and mode_labels[s] is the mode of segment s (for a gait: s mod number of modes).
//
//   slds::Sequence sequence;
//   sequence.samples = Eigen::MatrixXd::Random(4, 200);
//   sequence.channel_names = {"lfemur.rx", "rfemur.rx", "ltibia.rx", "rtibia.rx"};
//   slds::Sequence hips;
//   slds::Status status = sequence.SelectChannels({"lfemur.rx", "rfemur.rx"}, &hips);
#ifndef SLDS_MODELS_SEQUENCE_H_
#define SLDS_MODELS_SEQUENCE_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"

namespace slds {

struct Sequence {
  Eigen::MatrixXd samples;                 // m x T.
  std::vector<std::string> channel_names;  // m names, unique.
  double sample_rate_hz = 120.0;
  std::vector<int> segment_starts;         // Optional; first frame of each segment.
  std::vector<int> mode_labels;            // Optional; one per segment.

  int num_channels() const { return static_cast<int>(samples.rows()); }
  int num_frames() const { return static_cast<int>(samples.cols()); }

  // Index of the named channel, or -1.
  int ChannelIndex(const std::string& name) const;

  // Checks shapes, names (present, unique), finiteness of every sample, sample rate,
  // and the segment fields. The message names the first problem found.
  Status Validate() const;

  // Copies the named channels, in the given order, into *selected (segments kept).
  // Fails naming the first unknown channel.
  Status SelectChannels(const std::vector<std::string>& names, Sequence* selected) const;

  // Frames [begin, end) as a new sequence; segments are clipped and shifted.
  Sequence Slice(int begin, int end) const;
};

}  // namespace slds

#endif  // SLDS_MODELS_SEQUENCE_H_
