#include "slds/gait/detection_input.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "slds/base/file_util.h"
#include "slds/mocap/angle_continuity.h"
#include "slds/mocap/bvh.h"
#include "slds/mocap/contact_reference.h"
#include "slds/mocap/motion.h"
#include "slds/mocap/skeleton.h"
#include "slds/mocap/skeleton_map.h"
#include "slds/models/sequence_io.h"

namespace slds {
namespace {

// The input's kind: "amc", "bvh" or "csv" from the extension in any case (.amc; .bvh; .csv, .tsv,
// .txt), or for a file without an extension from its first kilobyte (an AMC header
// keyword such as :FULLY-SPECIFIED or :DEGREES); "" if neither.
std::string InputKind(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == ".amc") return "amc";
  if (extension == ".bvh") return "bvh";
  if (extension == ".csv" || extension == ".tsv" || extension == ".txt") return "csv";
  if (!extension.empty()) return "";
  std::string contents;
  if (!ReadFileToString(path, &contents).ok()) return "csv";  // the reader says why
  std::string head = contents.substr(0, 1024);
  std::transform(head.begin(), head.end(), head.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const bool amc = head.find(":fully-specified") != std::string::npos ||
                   head.find(":degrees") != std::string::npos ||
                   head.find(":radians") != std::string::npos;
  return amc ? "amc" : "csv";
}

}  // namespace

Status ReadDetectionInput(const DetectionInputOptions& options, DetectionInput* input) {
  if (options.input.empty()) return Status::Error("--input: missing (a .amc, .bvh or .csv file)");
  DetectionInput result;
  const std::string kind = InputKind(options.input);
  if (kind == "csv") {
    SLDS_RETURN_IF_ERROR(ReadSequenceCsv(options.input, &result.sequence));
    result.sequence.sample_rate_hz = options.sample_rate_hz;
    result.default_channels = result.sequence.channel_names;
  } else if (kind == "amc" || kind == "bvh") {
    const bool bvh = kind == "bvh";
    if (!bvh && options.asf.empty()) {
      return Status::Error("--asf: an .amc input needs its skeleton (--asf=SUBJECT.asf)");
    }
    if (bvh && !options.asf.empty()) {
      return Status::Error("--asf: a .bvh input carries its own skeleton (drop --asf)");
    }
    Skeleton skeleton;
    Motion motion;
    if (bvh) {
      SLDS_RETURN_IF_ERROR(ReadBvhClip(options.input, BvhSkeletonOptions(), &skeleton, &motion, nullptr));
      // BVH exporters wrap angles at +-180 degrees (Bandai's hips sit near it): unwrap
      // as the gait layer does (mocap/angle_continuity.h). AMC input is left as read.
      AngleContinuitySummary continuity;
      SLDS_RETURN_IF_ERROR(RepairAngleContinuity(skeleton, AngleContinuityOptions(), &motion, &continuity)
                               .WithContext(options.input));
    } else {
      SLDS_RETURN_IF_ERROR(ReadAsfAmc(options.asf, options.input, &skeleton, &motion));
    }
    SkeletonMap map;
    if (options.skeleton_map.empty()) {
      SLDS_RETURN_IF_ERROR(FindSkeletonMap(skeleton, &map).WithContext(options.input));
    } else {
      SLDS_RETURN_IF_ERROR(ReadSkeletonMap(options.skeleton_map, &map));
      SLDS_RETURN_IF_ERROR(CheckSkeletonMap(skeleton, map).WithContext(options.input));
    }
    SLDS_RETURN_IF_ERROR(MotionToSequence(skeleton, motion, &result.sequence));
    const std::array<std::string, 4> channels = map.DetectionChannels();
    result.gait_channels.assign(channels.begin(), channels.end());
    result.gait_signs = map.DetectionSigns();
    result.default_channels = result.gait_channels;
    result.is_amc = true;
    ContactReferenceOptions reference_options;
    ApplySkeletonMap(map, &reference_options);
    ContactReference reference;
    SLDS_RETURN_IF_ERROR(ComputeContactReference(skeleton, motion, reference_options, &reference)
                             .WithContext(options.input));
    result.heel_strikes[0] = reference.Frames(ContactKind::kHeelStrike, Side::kLeft);
    result.heel_strikes[1] = reference.Frames(ContactKind::kHeelStrike, Side::kRight);
    result.toe_offs[0] = reference.Frames(ContactKind::kToeOff, Side::kLeft);
    result.toe_offs[1] = reference.Frames(ContactKind::kToeOff, Side::kRight);
    result.reference_heel_strikes = reference.Frames(ContactKind::kHeelStrike);
    result.reference_toe_offs = reference.Frames(ContactKind::kToeOff);
  } else {
    return Status::Error("--input: expected a .amc, .bvh, .csv, .tsv or .txt file (or one "
                         "without an extension), got '" + options.input + "'");
  }
  *input = std::move(result);
  return Status::Ok();
}

}  // namespace slds
