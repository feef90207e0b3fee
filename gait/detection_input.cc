#include "slds/gait/detection_input.h"

#include <algorithm>

#include "slds/mocap/angle_continuity.h"
#include "slds/mocap/bvh.h"
#include "slds/mocap/contact_reference.h"
#include "slds/mocap/motion.h"
#include "slds/mocap/skeleton.h"
#include "slds/mocap/skeleton_map.h"
#include "slds/models/sequence_io.h"

namespace slds {
namespace {

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

Status ReadDetectionInput(const DetectionInputOptions& options, DetectionInput* input) {
  if (options.input.empty()) return Status::Error("--input: missing (a .amc, .bvh or .csv file)");
  DetectionInput result;
  if (EndsWith(options.input, ".csv")) {
    SLDS_RETURN_IF_ERROR(ReadSequenceCsv(options.input, &result.sequence));
    result.sequence.sample_rate_hz = options.sample_rate_hz;
    result.default_channels = result.sequence.channel_names;
  } else if (EndsWith(options.input, ".amc") || EndsWith(options.input, ".bvh")) {
    const bool bvh = EndsWith(options.input, ".bvh");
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
    return Status::Error("--input: expected a .amc, .bvh or .csv file, got '" + options.input + "'");
  }
  *input = std::move(result);
  return Status::Ok();
}

}  // namespace slds
