// Contacts of gait clips as segments of the switching model's modes (paper section 3:
// "the segments are grouped in two classes, one for each system").
//
// A segmentation source labels events on a clip (heel strikes and toe-offs, or the
// paper's unlabelled switches); the mode events say which label starts each mode;
// segments run from one accepted event to the next:
//
//   switches[s]      the first frame of segment s + 1 (sorted, inside (0, T))
//   segment_modes[s] the mode of segment s (switches.size() + 1 entries; segment 0
//                    runs from frame 0 and takes the mode before the first event's)
//
// Events closer than the minimum segment length to the previous accepted one are
// dropped: one contact, one switch.
//
//   std::vector<slds::GaitEvent> events;
//   SLDS_RETURN_IF_ERROR(slds::DetectClipEvents(clip, slds::SegmentationSource::kRobust, &events));
//   slds::ClipSegmentation segmentation;
//   SLDS_RETURN_IF_ERROR(slds::SegmentFromEvents(events, {"heel_strike:left", "heel_strike:right"},
//                                                clip.num_frames(), slds::kMinSegmentFrames,
//                                                &segmentation));
#ifndef SLDS_GAIT_GAIT_SEGMENTATION_H_
#define SLDS_GAIT_GAIT_SEGMENTATION_H_

#include <string>
#include <vector>

#include "slds/base/status.h"
#include "slds/detection/gait_events.h"
#include "slds/gait/gait_data.h"
#include "slds/gait/gait_model.h"

namespace slds {

// Contacts closer than this are one contact (67 ms at 120 Hz); also the shortest
// segment the identification uses (>= 2 i + 2 for i <= 3). Frames at 120 Hz: a clip at
// another rate uses MinSegmentFrames(rate), the same time (at least 2 frames).
constexpr int kMinSegmentFrames = 8;
int MinSegmentFrames(double sample_rate_hz);

enum class SegmentationSource { kRobust, kPaper, kHipExtremum, kReference };
// "robust", "paper", "hip_extremum", "reference"; false if unknown.
bool ParseSegmentationSource(const std::string& name, SegmentationSource* source);
const char* SegmentationSourceName(SegmentationSource source);

// Contacts of one clip as segments: switches[s] is the first frame of segment s + 1,
// segment_modes has switches.size() + 1 entries (segment 0 runs from frame 0).
struct ClipSegmentation {
  std::vector<int> switches;
  std::vector<int> segment_modes;
  std::vector<GaitEvent> events;  // every event the segmentation source labelled
};

// The event labels ("heel_strike:left", ...) that start each mode. For 4 modes the
// toe-off that follows a left heel strike most often in the clips' events is mode 1.
// "switch" entries (unlabelled contacts, the paper's detector) mean cyclic order.
Status ChooseModeEvents(SegmentationSource source, int num_modes,
                        const std::vector<std::vector<GaitEvent>>& clip_events,
                        std::vector<std::string>* mode_events);

// The labelled events of a clip from the given source (detectors see only the four
// leg angles; kReference reads the kinematic contact reference).
Status DetectClipEvents(const GaitClip& clip, SegmentationSource source,
                        std::vector<GaitEvent>* events);

// Events -> segments. Events closer than min_segment_length frames to the previous
// switch are dropped (one contact, one switch).
Status SegmentFromEvents(const std::vector<GaitEvent>& events,
                         const std::vector<std::string>& mode_events, int frames,
                         int min_segment_length, ClipSegmentation* segmentation);

// Segments a clip with the model's own segmentation method and mode events.
Status SegmentWithModel(const GaitModel& model, const GaitClip& clip,
                        ClipSegmentation* segmentation);

}  // namespace slds

#endif  // SLDS_GAIT_GAIT_SEGMENTATION_H_
