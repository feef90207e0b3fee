#include "slds/gait/gait_data.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <glog/logging.h>

#include "slds/base/file_util.h"
#include "slds/mocap/bvh.h"

namespace slds {

const char* const kDetectionChannels[4] = {"lfemur.rx", "rfemur.rx", "ltibia.rx",
                                           "rtibia.rx"};

namespace {

// ".BVH" -> ".bvh".
std::string LowerExtension(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return extension;
}

std::vector<std::string> SplitCommas(const std::string& text) {
  std::vector<std::string> items;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos
                                                                           : comma - start);
    if (!item.empty()) items.push_back(item);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return items;
}

// SUBJECT.asf next to the trial, SUBJECT = stem before the first '_'.
std::string SubjectAsf(const std::string& amc_path) {
  const std::filesystem::path path(amc_path);
  const std::string stem = path.stem().string();
  return (path.parent_path() / (ClipSubject(stem) + ".asf")).string();
}

}  // namespace

bool ClipSpec::is_bvh() const { return LowerExtension(amc_path) == ".bvh"; }

std::string ClipSubject(const std::string& clip_name) {
  return clip_name.substr(0, clip_name.find('_'));
}

Status ResolveClipSpecs(const std::string& inputs, const std::string& asf,
                        const std::string& data_dir, std::vector<ClipSpec>* specs,
                        const std::string& skeleton_map) {
  CHECK(specs != nullptr);
  if (!inputs.empty() && !data_dir.empty()) {
    return Status::Error("give clips by --inputs or by --data_dir, not both");
  }
  std::vector<std::string> amc_paths;
  if (!data_dir.empty()) {
    // One folder or a comma-separated list of folders, each read in sorted order.
    if (data_dir.find(",,") != std::string::npos || data_dir.front() == ',' ||
        data_dir.back() == ',') {
      return Status::Error("--data_dir: empty item in the list '" + data_dir + "'");
    }
    for (const std::string& folder : SplitCommas(data_dir)) {
      std::error_code error;
      if (!std::filesystem::is_directory(folder, error)) {
        return Status::Error(folder + ": not a directory (--data_dir)");
      }
      std::vector<std::string> in_folder;
      for (const auto& entry : std::filesystem::directory_iterator(folder, error)) {
        const std::string extension = LowerExtension(entry.path().string());
        if (extension == ".amc" || extension == ".bvh") in_folder.push_back(entry.path().string());
      }
      std::sort(in_folder.begin(), in_folder.end());
      if (in_folder.empty()) return Status::Error(folder + ": no .amc or .bvh files (--data_dir)");
      amc_paths.insert(amc_paths.end(), in_folder.begin(), in_folder.end());
    }
    if (amc_paths.empty()) return Status::Error("no folders given (--data_dir)");
  } else {
    amc_paths = SplitCommas(inputs);
    if (amc_paths.empty()) return Status::Error("no clips given (--inputs or --data_dir)");
    if (inputs.find(",,") != std::string::npos || inputs.front() == ',' || inputs.back() == ',') {
      return Status::Error("--inputs: empty item in the list '" + inputs + "'");
    }
  }
  std::vector<ClipSpec> result;
  for (const std::string& amc : amc_paths) {
    ClipSpec spec;
    spec.amc_path = amc;
    spec.name = FileStem(amc);
    spec.skeleton_map = skeleton_map;
    if (!std::filesystem::exists(spec.amc_path)) {
      return Status::Error(spec.amc_path + ": no such file");
    }
    const std::string extension = LowerExtension(amc);
    if (extension != ".amc" && extension != ".bvh") {
      return Status::Error(amc + ": expected a .amc or .bvh clip");
    }
    if (spec.is_bvh()) {
      // The skeleton is in the file; --asf names the skeleton of .amc clips only.
      result.push_back(spec);
      continue;
    }
    spec.asf_path = asf.empty() ? SubjectAsf(amc) : asf;
    if (!std::filesystem::exists(spec.asf_path)) {
      return Status::Error(spec.asf_path + ": no such file (the skeleton of " + spec.name +
                           "; name it with --asf)");
    }
    result.push_back(spec);
  }
  *specs = std::move(result);
  return Status::Ok();
}

std::vector<ClipSpec> SelectShard(const std::vector<ClipSpec>& specs, int shard_index,
                                  int num_shards) {
  CHECK_GE(num_shards, 1);
  CHECK(shard_index >= 0 && shard_index < num_shards);
  std::vector<ClipSpec> shard;
  for (size_t i = 0; i < specs.size(); ++i) {
    if (static_cast<int>(i % num_shards) == shard_index) shard.push_back(specs[i]);
  }
  return shard;
}

Status ReadClipFile(const std::string& asf_path, const std::string& motion_path,
                    Skeleton* skeleton, Motion* motion) {
  if (LowerExtension(motion_path) == ".bvh") {
    if (!asf_path.empty()) {
      return Status::Error(motion_path + ": a BVH clip carries its skeleton (no ASF " + asf_path + ")");
    }
    return ReadBvhClip(motion_path, BvhSkeletonOptions(), skeleton, motion, nullptr);
  }
  return ReadAsfAmc(asf_path, motion_path, skeleton, motion);
}

int FramesAtRate(int frames_at_120hz, double sample_rate_hz, int minimum) {
  if (sample_rate_hz == 120.0) return frames_at_120hz;
  const long frames = std::lround(frames_at_120hz * (sample_rate_hz / 120.0));
  return std::max(minimum, static_cast<int>(frames));
}

Status CheckSameRate(const std::vector<std::string>& names, const std::vector<double>& rates_hz) {
  CHECK_EQ(names.size(), rates_hz.size());
  for (size_t i = 1; i < rates_hz.size(); ++i) {
    if (rates_hz[i] != rates_hz[0]) {
      char rate[32], first_rate[32];
      std::snprintf(rate, sizeof(rate), "%g Hz", rates_hz[i]);
      std::snprintf(first_rate, sizeof(first_rate), "%g Hz", rates_hz[0]);
      return Status::Error(names[i] + ": " + rate + ", but " + names[0] + " is at " + first_rate +
                           " (clips of one run must share a frame rate; resample them first)");
    }
  }
  return Status::Ok();
}

Status LoadGaitClip(const ClipSpec& spec, GaitClip* clip) {
  CHECK(clip != nullptr);
  GaitClip result;
  result.spec = spec;
  SLDS_RETURN_IF_ERROR(ReadClipFile(spec.asf_path, spec.amc_path, &result.skeleton, &result.motion));
  if (spec.skeleton_map.empty()) {
    SLDS_RETURN_IF_ERROR(FindSkeletonMap(result.skeleton, &result.map).WithContext(spec.amc_path));
  } else {
    SLDS_RETURN_IF_ERROR(ReadSkeletonMap(spec.skeleton_map, &result.map));
    SLDS_RETURN_IF_ERROR(CheckSkeletonMap(result.skeleton, result.map).WithContext(spec.amc_path));
  }
  // Impossible frame-to-frame jumps (Euler branch flips, wraps) are repaired before any
  // stage sees the angles; models are learned and scored on the repaired truth.
  SLDS_RETURN_IF_ERROR(RepairAngleContinuity(result.skeleton, AngleContinuityOptions(), &result.motion,
                                             &result.continuity)
                           .WithContext(spec.amc_path));
  result.sample_rate_hz = result.motion.sample_rate_hz;
  std::vector<int> rows;
  for (int c = 0; c < result.motion.num_channels(); ++c) {
    const std::string& name = result.motion.channel_names[c];
    if (name.rfind("root.", 0) == 0) continue;
    rows.push_back(c);
    result.angle_names.push_back(name);
  }
  result.angles.resize(rows.size(), result.motion.num_frames());
  for (size_t i = 0; i < rows.size(); ++i) result.angles.row(i) = result.motion.values.row(rows[i]);
  for (const std::string& channel : result.map.DetectionChannels()) {
    if (std::find(result.angle_names.begin(), result.angle_names.end(), channel) ==
        result.angle_names.end()) {
      return Status::Error(spec.amc_path + ": the skeleton has no channel " + channel +
                           " (needed for contact detection)");
    }
  }
  ContactReferenceOptions reference_options;
  ApplySkeletonMap(result.map, &reference_options);
  const Status reference = ComputeContactReference(result.skeleton, result.motion,
                                                   reference_options, &result.reference);
  if (!reference.ok()) return reference.WithContext(spec.amc_path);
  *clip = std::move(result);
  return Status::Ok();
}

Status LoadGaitClips(const std::vector<ClipSpec>& specs, std::vector<GaitClip>* clips) {
  CHECK(clips != nullptr);
  std::vector<GaitClip> result(specs.size());
  for (size_t i = 0; i < specs.size(); ++i) {
    SLDS_RETURN_IF_ERROR(LoadGaitClip(specs[i], &result[i]));
  }
  *clips = std::move(result);
  return Status::Ok();
}

Eigen::MatrixXd DetectionChannels(const GaitClip& clip) {
  Eigen::MatrixXd channels(4, clip.num_frames());
  const std::array<std::string, 4> names = clip.map.DetectionChannels();
  const std::array<double, 4> signs = clip.map.DetectionSigns();
  for (int i = 0; i < 4; ++i) {
    const auto it = std::find(clip.angle_names.begin(), clip.angle_names.end(), names[i]);
    CHECK(it != clip.angle_names.end());
    channels.row(i) = clip.angles.row(it - clip.angle_names.begin());
    if (signs[i] != 1.0) channels.row(i) *= signs[i];
  }
  return channels;
}

std::vector<int> ReferenceHeelStrikes(const GaitClip& clip) {
  return clip.reference.Frames(ContactKind::kHeelStrike);
}

}  // namespace slds
