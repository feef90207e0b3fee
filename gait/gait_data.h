// Gait clips for the experiment programs: which files, loading, the channels each
// stage uses.
//
// A clip is an AMC trial with its ASF skeleton. Programs name clips by --inputs (a
// comma list of .amc files) with --asf (one skeleton for all; empty: SUBJECT.asf next
// to each trial, SUBJECT being the part of the file name before the first '_'), or by
// --data_dir (every *.amc in the folder, sorted, each with its subject's ASF; a comma
// list of folders reads each in turn, e.g. "../shared/data/cmu,../shared/data/cmu_more").
//
// Loading repairs impossible joint-angle jumps (mocap/angle_continuity.h) and keeps what
// it did in GaitClip::continuity; every stage, scoring included, sees the repaired angles.
//
// Channels: the 56 non-root degrees of freedom (every "bone.dof" of the skeleton but
// root.*), in degrees, are what models predict and what errors are scored on; the
// detector reads lfemur.rx, rfemur.rx, ltibia.rx, rtibia.rx only. The kinematic contact
// reference is computed for scoring and figures; no learning stage may read it unless
// an ablation asks for reference segmentation explicitly.
//
//   std::vector<slds::ClipSpec> specs;
//   SLDS_RETURN_IF_ERROR(slds::ResolveClipSpecs("a.amc,b.amc", "", "", &specs));
//   slds::GaitClip clip;
//   SLDS_RETURN_IF_ERROR(slds::LoadGaitClip(specs[0], &clip));
//   Eigen::MatrixXd legs = slds::DetectionChannels(clip);  // 4 x T
#ifndef SLDS_GAIT_GAIT_DATA_H_
#define SLDS_GAIT_GAIT_DATA_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/mocap/angle_continuity.h"
#include "slds/mocap/contact_reference.h"
#include "slds/mocap/motion.h"
#include "slds/mocap/skeleton.h"
#include "slds/models/status.h"

namespace slds {

struct ClipSpec {
  std::string asf_path;
  std::string amc_path;
  std::string name;  // file stem, e.g. "35_01"
};

// The subject of a CMU clip name: the part before the first '_' ("35_01" -> "35").
std::string ClipSubject(const std::string& clip_name);

// From the program flags (see above). Exactly one of inputs and data_dir may be set.
Status ResolveClipSpecs(const std::string& inputs, const std::string& asf,
                        const std::string& data_dir, std::vector<ClipSpec>* specs);

// Clip i belongs to shard (i mod num_shards).
std::vector<ClipSpec> SelectShard(const std::vector<ClipSpec>& specs, int shard_index,
                                  int num_shards);

struct GaitClip {
  ClipSpec spec;
  Skeleton skeleton;
  Motion motion;
  std::vector<std::string> angle_names;  // the non-root channels, skeleton order
  Eigen::MatrixXd angles;                // angle_names.size() x T, degrees
  ContactReference reference;            // scoring only
  // What the angle-continuity repair changed (mocap/angle_continuity.h): motion and
  // angles hold the repaired values.
  AngleContinuitySummary continuity;
  double sample_rate_hz = 120.0;

  int num_frames() const { return static_cast<int>(angles.cols()); }
  const std::string& name() const { return spec.name; }
};

Status LoadGaitClip(const ClipSpec& spec, GaitClip* clip);
Status LoadGaitClips(const std::vector<ClipSpec>& specs, std::vector<GaitClip>* clips);

// The detector's channels: rows lfemur.rx, rfemur.rx, ltibia.rx, rtibia.rx (4 x T).
extern const char* const kDetectionChannels[4];
Eigen::MatrixXd DetectionChannels(const GaitClip& clip);

// Reference heel strikes (both feet, sorted) of the clip.
std::vector<int> ReferenceHeelStrikes(const GaitClip& clip);

}  // namespace slds

#endif  // SLDS_GAIT_GAIT_DATA_H_
