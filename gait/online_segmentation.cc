#include "slds/gait/online_segmentation.h"

#include <algorithm>
#include <string>

#include <glog/logging.h>

namespace slds {

Status DetectClipEventsOnline(const GaitClip& clip, const OnlineGaitOptions& options,
                              std::vector<OnlineGaitEvent>* events,
                              std::vector<OnlineGaitDecision>* decisions) {
  CHECK(events != nullptr);
  events->clear();
  const std::string where = clip.spec.amc_path.empty() ? clip.name() : clip.spec.amc_path;
  const int warm_up = OnlineGaitDetector::WarmUpFrames(options);
  if (clip.num_frames() < warm_up) {
    return Status::Error(where + ": clip has " + std::to_string(clip.num_frames()) +
                         " frames; the online detector needs at least " +
                         std::to_string(warm_up) + " (its warm-up)");
  }
  OnlineGaitOptions clip_options = options;
  clip_options.sample_rate_hz = clip.sample_rate_hz;
  OnlineGaitDetector detector;
  SLDS_RETURN_IF_ERROR(detector.Reset(clip_options).WithContext(where));
  const Eigen::MatrixXd angles = DetectionChannels(clip);
  for (int t = 0; t < angles.cols(); ++t) {
    SLDS_RETURN_IF_ERROR(detector.AddFrame(angles.col(t), events).WithContext(where));
  }
  detector.Finish(events);
  std::stable_sort(events->begin(), events->end(),
                   [](const OnlineGaitEvent& a, const OnlineGaitEvent& b) {
                     return a.event.frame < b.event.frame;
                   });
  if (decisions != nullptr) *decisions = detector.decisions();
  return Status::Ok();
}

Status DetectClipEventsOnline(const GaitClip& clip, int latency, std::vector<GaitEvent>* events,
                              std::vector<int>* reported_at) {
  CHECK(events != nullptr);
  CHECK(reported_at != nullptr);
  OnlineGaitOptions options;
  options.latency = latency;
  std::vector<OnlineGaitEvent> online;
  SLDS_RETURN_IF_ERROR(DetectClipEventsOnline(clip, options, &online, nullptr));
  events->clear();
  reported_at->clear();
  for (const OnlineGaitEvent& e : online) {
    events->push_back(e.event);
    reported_at->push_back(e.reported_at);
  }
  return Status::Ok();
}

}  // namespace slds
