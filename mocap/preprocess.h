// Preprocessing of motion sequences before identification: the least-squares linear
// trend of the root position (removed and kept, so it can be added back), channel
// selection by name or "bone.*" pattern, angle and length unit conversion, and the
// stacked multi-clip sequence handed to PCA.
//
// Trend: for each trended channel c with samples y_c[t], t = 0..T-1,
//
//   (a_c, b_c) = argmin sum_t (y_c[t] - a_c - b_c t)^2     (QR of the T x 2 matrix [1 t])
//   detrended y_c[t] = y_c[t] - a_c - b_c t
//
// and AddLinearTrend adds a_c + b_c t back (t counted from the first frame of the
// sequence it is given, so a synthesized sequence continues the walk at the same pace).
//
// Stacking: clips (each C x T_k, the same channels) are preprocessed one by one and
// concatenated along time into one C x sum(T_k) sequence whose segment_starts are the
// clip boundaries; no Hankel column may cross them.
//
//   slds::StackOptions options;                 // root trend removed, all channels
//   options.channels = {"lfemur.*", "rfemur.*"};
//   slds::StackedClips stacked;
//   SLDS_RETURN_IF_ERROR(slds::StackClips({walk1, walk2}, options, &stacked));
//   // stacked.sequence.samples: channels x frames, stacked.sequence.segment_starts = {0, T1}
//   // stacked.trends[k] adds clip k's root trend back.
#ifndef SLDS_MOCAP_PREPROCESS_H_
#define SLDS_MOCAP_PREPROCESS_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/mocap/skeleton.h"
#include "slds/models/sequence.h"
#include "slds/models/status.h"

namespace slds {

struct LinearTrend {
  std::vector<std::string> channels;  // Trended channels.
  Eigen::VectorXd offset;             // a_c, one per channel.
  Eigen::VectorXd slope;              // b_c, per frame.
};

// The root position channels.
std::vector<std::string> RootPositionChannels();  // root.tx, root.ty, root.tz

// Fits and removes the trend of the named channels (at least 2 frames). Other channels
// are copied unchanged; segments are kept.
Status RemoveLinearTrend(const Sequence& input, const std::vector<std::string>& channels,
                         Sequence* detrended, LinearTrend* trend);
// Adds offset + slope * t back to the trend's channels (frames t = 0..T-1). Fails naming
// a missing channel. Channels of the trend absent from the sequence are an error.
Status AddLinearTrend(const LinearTrend& trend, Sequence* sequence);

// Expands names and patterns against the available channels, in pattern order then
// channel order: "lfemur.rx" (exact), "lfemur.*" (every dof of a bone), "*.rx" (one dof
// of every bone), "*" (all). A name or pattern matching nothing is an error.
Status ExpandChannelPatterns(const std::vector<std::string>& available,
                             const std::vector<std::string>& patterns,
                             std::vector<std::string>* names);

// Every channel of the skeleton except the root's (CMU: the 56 scored joint angles).
std::vector<std::string> NonRootChannels(const Skeleton& skeleton);

enum class AngleUnit { kDegrees, kRadians };

// Scales every rotation channel (name ending in .rx, .ry or .rz) from one unit to the
// other, and every translation channel (.tx, .ty, .tz) by length_factor (e.g.
// skeleton.MetresPerUnit() for metres).
Status ConvertUnits(const Sequence& input, AngleUnit from, AngleUnit to, double length_factor,
                    Sequence* output);

struct StackOptions {
  // Channel names or patterns (see ExpandChannelPatterns) kept, in this order.
  std::vector<std::string> channels = {"*"};
  // Channels whose linear trend is removed per clip (those not kept are ignored).
  std::vector<std::string> detrend_channels = RootPositionChannels();
  AngleUnit angle_unit = AngleUnit::kDegrees;  // Input is degrees (as Motion).
  bool IsValid(std::string* error) const;
};

struct StackedClips {
  Sequence sequence;                 // Channels x total frames; segment_starts = clips.
  std::vector<LinearTrend> trends;   // One per clip.
  std::vector<int> clip_frames;      // Frames of each clip.
  std::string BriefReport() const;   // "3 clips, 1051 frames, 56 channels".
};

// Preprocesses and stacks clips that share their channels (names must all be present
// in every clip; sample rates must agree).
Status StackClips(const std::vector<Sequence>& clips, const StackOptions& options,
                  StackedClips* stacked);

}  // namespace slds

#endif  // SLDS_MOCAP_PREPROCESS_H_
