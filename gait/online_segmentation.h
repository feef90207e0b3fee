// Online contacts of a clip: the labelled events (heel strikes and toe-offs, left and
// right) of the streaming detector (detection/online_gait_events.h) fed the clip's four
// leg angles frame by frame, and the frame at which each event became known.
//
// For every event k:  events[k].frame <= reported_at[k] <= events[k].frame + latency,
// and the event was computed from frames 0 .. reported_at[k] only, so a causal
// predictor may use it from frame reported_at[k] on (DetectClipEvents of
// gait_pipeline.h is the offline counterpart with the robust source).
//
//   std::vector<slds::GaitEvent> events;
//   std::vector<int> reported_at;
//   SLDS_RETURN_IF_ERROR(slds::DetectClipEventsOnline(clip, 10, &events, &reported_at));
#ifndef SLDS_GAIT_ONLINE_SEGMENTATION_H_
#define SLDS_GAIT_ONLINE_SEGMENTATION_H_

#include <vector>

#include "slds/base/status.h"
#include "slds/detection/gait_events.h"
#include "slds/detection/online_gait_events.h"
#include "slds/gait/gait_data.h"

namespace slds {

// Events sorted by frame, reported_at aligned with them. Fails (one line naming the
// clip) on a clip shorter than the detector's warm-up, latency < 1, or bad angles.
Status DetectClipEventsOnline(const GaitClip& clip, int latency, std::vector<GaitEvent>* events,
                              std::vector<int>* reported_at);

// The same with every option of the streaming detector (latency and rate from options;
// the clip's rate must match), and the decision history if wanted.
Status DetectClipEventsOnline(const GaitClip& clip, const OnlineGaitOptions& options,
                              std::vector<OnlineGaitEvent>* events,
                              std::vector<OnlineGaitDecision>* decisions);

}  // namespace slds

#endif  // SLDS_GAIT_ONLINE_SEGMENTATION_H_
