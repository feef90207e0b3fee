// Gait clips for the experiment programs: which files, loading, the channels each
// stage uses.
//
// A clip is an AMC trial with its ASF skeleton or a BVH file (skeleton, motion and frame
// rate from the file itself, mocap/bvh.h). Programs name clips by --inputs (a comma list
// of .amc and .bvh files) with --asf (one skeleton for every .amc; empty: SUBJECT.asf
// next to each trial, SUBJECT being the part of the file name before the first '_'), or
// by --data_dir (every *.amc and *.bvh in the folder, sorted, each .amc with its
// subject's ASF; a comma list of folders reads each in turn, e.g.
// "../shared/data/cmu,../shared/data/cmu_more").
//
// Which bones are the pelvis and legs and which channels the detector reads come from a
// skeleton map (mocap/skeleton_map.h): ClipSpec::skeleton_map names a JSON map, empty
// finds a built-in one from the joint names (CMU ASF, CMU BVH, Bandai-Namco).
//
// Loading repairs impossible joint-angle jumps (mocap/angle_continuity.h) and keeps what
// it did in GaitClip::continuity; every stage, scoring included, sees the repaired angles.
//
// Channels: the non-root degrees of freedom (every "bone.dof" of the skeleton but root.*;
// 56 for CMU), in degrees, are what models predict and what errors are scored on; the
// detector reads the map's four sagittal channels only (CMU: lfemur.rx, rfemur.rx,
// ltibia.rx, rtibia.rx), times the map's signs. The kinematic contact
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

#include "slds/base/status.h"
#include "slds/mocap/angle_continuity.h"
#include "slds/mocap/contact_reference.h"
#include "slds/mocap/motion.h"
#include "slds/mocap/skeleton.h"
#include "slds/mocap/skeleton_map.h"

namespace slds {

struct ClipSpec {
  std::string asf_path;      // Empty for a .bvh clip.
  std::string amc_path;      // The motion file: .amc, or .bvh (skeleton inside).
  std::string name;          // file stem, e.g. "35_01"
  std::string skeleton_map;  // JSON skeleton map; empty: a built-in one by joint names.
  bool is_bvh() const;
};

// The subject of a CMU clip name: the part before the first '_' ("35_01" -> "35").
std::string ClipSubject(const std::string& clip_name);

// From the program flags (see above). Exactly one of inputs and data_dir may be set;
// every spec gets skeleton_map (a --skeleton_map flag, may be empty).
Status ResolveClipSpecs(const std::string& inputs, const std::string& asf,
                        const std::string& data_dir, std::vector<ClipSpec>* specs,
                        const std::string& skeleton_map = "");

// The skeleton and motion of one clip file: a .bvh (converted, mocap/bvh.h; asf_path
// must be empty) or an .amc with its ASF.
Status ReadClipFile(const std::string& asf_path, const std::string& motion_path,
                    Skeleton* skeleton, Motion* motion);

// Time constants the gait layer gives as frames at CMU's 120 Hz (switch latency and
// window, near-switch radius, first scored frame): the same time at sample_rate_hz,
// round(frames * rate / 120) and at least minimum; exactly frames_at_120hz at 120 Hz.
int FramesAtRate(int frames_at_120hz, double sample_rate_hz, int minimum);

// All clips of one learning run must share a frame rate: an error naming the first
// clip whose rate differs (time constants are converted with one rate).
Status CheckSameRate(const std::vector<std::string>& names, const std::vector<double>& rates_hz);

// Clip i belongs to shard (i mod num_shards).
std::vector<ClipSpec> SelectShard(const std::vector<ClipSpec>& specs, int shard_index,
                                  int num_shards);

struct GaitClip {
  ClipSpec spec;
  Skeleton skeleton;
  Motion motion;
  SkeletonMap map;                        // pelvis, legs, detection channels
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

// CMU's detection channels (the cmu_asf map's): lfemur.rx, rfemur.rx, ltibia.rx, rtibia.rx.
extern const char* const kDetectionChannels[4];
// The detector's input: the map's channels h_L, h_R, k_L, k_R times its signs (4 x T).
Eigen::MatrixXd DetectionChannels(const GaitClip& clip);

// Reference heel strikes (both feet, sorted) of the clip.
std::vector<int> ReferenceHeelStrikes(const GaitClip& clip);

}  // namespace slds

#endif  // SLDS_GAIT_GAIT_DATA_H_
