// Motion: the joint-angle time series of an Acclaim AMC file, the AMC reader and
// writer, and the conversion to and from slds::Sequence.
//
// values is C x T: one row per channel in the skeleton's channel order (see
// mocap/skeleton.h: root first, then bones in :bonedata order, each bone's dofs in its
// "dof" order, names "bone.dof"), one column per frame. Rotations are in degrees
// whatever the file used (a :RADIANS file is converted on reading), root translations
// in ASF length units (metres = units * skeleton.MetresPerUnit()).
//
// AMC format: '#' comment lines, keyword lines (:FULLY-SPECIFIED, :DEGREES, :RADIANS;
// without either unit keyword the ASF's angle unit applies), then frames: a line with
// the frame number followed by one line per bone with dofs, "name v1 v2 ...", in any
// order. Frame numbers must increase by one. LF and CRLF are both accepted.
//
//   slds::Skeleton skeleton;
//   slds::Motion motion;
//   SLDS_RETURN_IF_ERROR(slds::ReadAsf("07.asf", &skeleton));
//   SLDS_RETURN_IF_ERROR(slds::ReadAmc("07_01.amc", skeleton, &motion));
//   slds::Sequence sequence;  // 62 x 316, "root.tx", ..., 120 Hz
//   SLDS_RETURN_IF_ERROR(slds::MotionToSequence(skeleton, motion, &sequence));
#ifndef SLDS_MOCAP_MOTION_H_
#define SLDS_MOCAP_MOTION_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/mocap/skeleton.h"
#include "slds/models/sequence.h"

namespace slds {

struct Motion {
  std::vector<std::string> channel_names;  // skeleton.ChannelNames().
  Eigen::MatrixXd values;                  // C x T; degrees and ASF length units.
  int first_frame_number = 1;              // Number of the first frame in the file.
  double sample_rate_hz = 120.0;           // CMU; AMC files do not record it.

  int num_channels() const { return static_cast<int>(values.rows()); }
  int num_frames() const { return static_cast<int>(values.cols()); }
  // Checks that the channels are the skeleton's, in its order, values finite, the sample
  // rate positive and the frame numbers (first_frame_number onwards) within an int.
  Status Validate(const Skeleton& skeleton) const;
};

// Reads an AMC file against its skeleton. On failure *motion is untouched and the
// message names the file and line and what was expected: a bone missing from a frame
// (also a truncated last frame), a wrong number of values, a non-numeric or non-finite
// value, an unknown bone, a repeated bone, a duplicate or out-of-sequence frame number,
// an empty file, binary bytes.
Status ReadAmc(const std::string& path, const Skeleton& skeleton, Motion* motion);
// The same from text in memory; path is only used in messages.
Status ParseAmc(const std::string& contents, const std::string& path,
                const Skeleton& skeleton, Motion* motion);

// ReadAsf then ReadAmc: the usual way to load one CMU trial. Both outputs are untouched
// unless both files read.
Status ReadAsfAmc(const std::string& asf_path, const std::string& amc_path, Skeleton* skeleton,
                  Motion* motion);

struct AmcWriteOptions {
  bool radians = false;      // Write :RADIANS instead of :DEGREES.
  int precision = 8;         // Significant digits (%.*g); CMU files use 6.
  bool crlf = false;         // CRLF line endings (as the CMU originals) instead of LF.
  std::string header_comment = "#!OML:ASF";  // First line; empty for none.
  bool IsValid(std::string* error) const;
};

// The AMC text: header, then every frame with the bones in skeleton order.
Status FormatAmc(const Skeleton& skeleton, const Motion& motion, const AmcWriteOptions& options,
                 std::string* text);
// Writes FormatAmc's text atomically.
Status WriteAmc(const std::string& path, const Skeleton& skeleton, const Motion& motion,
                const AmcWriteOptions& options = AmcWriteOptions());

// Copies the motion into a sequence (channels "bone.dof" in skeleton order, degrees and
// ASF length units, the motion's sample rate).
Status MotionToSequence(const Skeleton& skeleton, const Motion& motion, Sequence* sequence);
// The inverse: picks every skeleton channel from the sequence by name (any order, extra
// channels ignored). Fails naming the first missing channel.
Status SequenceToMotion(const Skeleton& skeleton, const Sequence& sequence, Motion* motion);

}  // namespace slds

#endif  // SLDS_MOCAP_MOTION_H_
