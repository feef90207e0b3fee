#include "slds/gait/gait_segmentation.h"

#include <algorithm>
#include <iterator>

#include <glog/logging.h>

#include "slds/base/enum_names.h"
#include "slds/detection/switch_detector.h"
#include "slds/models/sequence.h"

namespace slds {

int MinSegmentFrames(double sample_rate_hz) {
  return FramesAtRate(kMinSegmentFrames, sample_rate_hz, 2);
}
namespace {

std::string EventLabel(const GaitEvent& event) {
  if (event.kind == EventKind::kSwitch) return "switch";
  return std::string(EventKindName(event.kind)) + ":" + EventSideName(event.side);
}

}  // namespace

constexpr EnumName<SegmentationSource> kSegmentationSourceNames[] = {
    {SegmentationSource::kRobust, "robust"},
    {SegmentationSource::kPaper, "paper"},
    {SegmentationSource::kHipExtremum, "hip_extremum"},
    {SegmentationSource::kReference, "reference"}};

bool ParseSegmentationSource(const std::string& name, SegmentationSource* source) {
  return ParseName(kSegmentationSourceNames, name, source);
}

const char* SegmentationSourceName(SegmentationSource source) {
  return NameOf(kSegmentationSourceNames, source, "robust");
}

Status DetectClipEvents(const GaitClip& clip, SegmentationSource source,
                        std::vector<GaitEvent>* events) {
  CHECK(events != nullptr);
  events->clear();
  if (source == SegmentationSource::kReference) {
    for (const ContactEvent& contact : clip.reference.events) {
      GaitEvent event;
      event.frame = contact.frame;
      event.kind = contact.kind == ContactKind::kHeelStrike ? EventKind::kHeelStrike
                                                            : EventKind::kToeOff;
      event.side = contact.side == Side::kLeft ? EventSide::kLeft : EventSide::kRight;
      events->push_back(event);
    }
    return Status::Ok();
  }
  Sequence legs;
  legs.samples = DetectionChannels(clip);
  legs.channel_names.assign(std::begin(kDetectionChannels), std::end(kDetectionChannels));
  legs.sample_rate_hz = clip.sample_rate_hz;
  SwitchDetectorOptions options;
  if (source == SegmentationSource::kPaper) {
    options.method = DetectionMethod::kPaper;
    options.residual.block_rows = 3;
    options.residual.rank = 2 * legs.num_channels();  // the paper's best rank-2m M_hat
  } else if (source == SegmentationSource::kHipExtremum) {
    options.method = DetectionMethod::kHipExtremum;
  }
  SwitchDetection detection;
  SLDS_RETURN_IF_ERROR(DetectSwitches(legs, options, &detection).WithContext(clip.spec.amc_path));
  if (detection.used_gait_cues || source == SegmentationSource::kHipExtremum) {
    *events = detection.events;
    if (events->empty()) {
      for (int s : detection.switches) events->push_back({s, EventKind::kHeelStrike, EventSide::kUnknown});
    }
  } else {
    for (int s : detection.switches) events->push_back({s, EventKind::kSwitch, EventSide::kUnknown});
  }
  return Status::Ok();
}

Status ChooseModeEvents(SegmentationSource source, int num_modes,
                        const std::vector<std::vector<GaitEvent>>& clip_events,
                        std::vector<std::string>* mode_events) {
  CHECK(mode_events != nullptr);
  bool labelled = false;
  for (const auto& events : clip_events) {
    for (const GaitEvent& e : events) labelled |= e.kind == EventKind::kHeelStrike && e.side != EventSide::kUnknown;
  }
  if (!labelled) {
    if (num_modes != 2) {
      return Status::Error(std::string("segmentation ") + SegmentationSourceName(source) +
                           " gives unlabelled contacts; " + std::to_string(num_modes) +
                           " modes need labelled heel strikes and toe-offs (use robust or reference)");
    }
    *mode_events = {"switch", "switch"};
    return Status::Ok();
  }
  if (num_modes == 2) {
    *mode_events = {"heel_strike:left", "heel_strike:right"};
    return Status::Ok();
  }
  if (num_modes != 4) return Status::Error("modes must be 2 or 4, got " + std::to_string(num_modes));
  // Which toe-off follows a left heel strike: the right one in a walk (double support
  // ends), the left one in a run (stance ends, flight begins).
  int right_follows = 0, left_follows = 0;
  for (const auto& events : clip_events) {
    for (size_t k = 0; k + 1 < events.size(); ++k) {
      if (EventLabel(events[k]) != "heel_strike:left") continue;
      const std::string next = EventLabel(events[k + 1]);
      right_follows += next == "toe_off:right";
      left_follows += next == "toe_off:left";
    }
  }
  if (right_follows + left_follows == 0) {
    return Status::Error("4 modes need toe-offs after the heel strikes; the segmentation found none");
  }
  if (right_follows >= left_follows) {
    *mode_events = {"heel_strike:left", "toe_off:right", "heel_strike:right", "toe_off:left"};
  } else {
    *mode_events = {"heel_strike:left", "toe_off:left", "heel_strike:right", "toe_off:right"};
  }
  return Status::Ok();
}

Status SegmentFromEvents(const std::vector<GaitEvent>& events,
                         const std::vector<std::string>& mode_events, int frames,
                         int min_segment_length, ClipSegmentation* segmentation) {
  CHECK(segmentation != nullptr);
  const int L = static_cast<int>(mode_events.size());
  if (L < 1) return Status::Error("no mode events");
  ClipSegmentation result;
  result.events = events;
  const bool cyclic = mode_events[0] == "switch";
  std::vector<std::pair<int, int>> starts;  // (frame, mode)
  int counter = 0;
  for (const GaitEvent& event : events) {
    if (event.frame <= 0 || event.frame >= frames) continue;
    int mode = -1;
    if (cyclic) {
      mode = counter % L;
    } else {
      const auto it = std::find(mode_events.begin(), mode_events.end(), EventLabel(event));
      if (it == mode_events.end()) continue;
      mode = static_cast<int>(it - mode_events.begin());
    }
    const int previous = starts.empty() ? 0 : starts.back().first;
    if (!starts.empty() && event.frame - previous < min_segment_length) continue;
    starts.push_back({event.frame, mode});
    ++counter;
  }
  if (starts.empty()) {
    result.segment_modes = {0};
  } else {
    result.segment_modes.push_back((starts[0].second + L - 1) % L);
    for (const auto& start : starts) {
      result.switches.push_back(start.first);
      result.segment_modes.push_back(start.second);
    }
  }
  *segmentation = std::move(result);
  return Status::Ok();
}

Status SegmentWithModel(const GaitModel& model, const GaitClip& clip,
                        ClipSegmentation* segmentation) {
  SegmentationSource source;
  if (!ParseSegmentationSource(model.segmentation, &source)) {
    return Status::Error("model segmentation \"" + model.segmentation + "\" unknown");
  }
  std::vector<GaitEvent> events;
  SLDS_RETURN_IF_ERROR(DetectClipEvents(clip, source, &events));
  return SegmentFromEvents(events, model.mode_events, clip.num_frames(),
                           MinSegmentFrames(clip.sample_rate_hz),
                           segmentation);
}

}  // namespace slds
