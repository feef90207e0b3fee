#include "detection/switch_detector.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <glog/logging.h>

#include "detection/peaks.h"

namespace slds {
namespace {

// Peaks closer than min_separation: keep the larger (clusters from one contact).
std::vector<int> MergeClusters(const std::vector<int>& peaks, const Eigen::VectorXd& signal,
                               int min_separation) {
  std::vector<int> merged;
  for (int p : peaks) {
    if (!merged.empty() && p - merged.back() < min_separation) {
      if (signal(p) > signal(merged.back())) merged.back() = p;
      continue;
    }
    merged.push_back(p);
  }
  return merged;
}

Status RobustResidualSwitches(const Eigen::MatrixXd& y, const SwitchDetectorOptions& options,
                              SwitchDetection* detection) {
  const int i = options.residual.block_rows;
  const int min_separation = options.min_separation > 0 ? options.min_separation : 2 * i;
  const ProjectionResidual& first = detection->residual;
  const double threshold =
      options.automatic_threshold
          ? RobustThreshold(first.signal, options.robust_mad_k, options.robust_relative_floor)
          : options.threshold;
  PeakOptions peak_options;
  peak_options.window = std::max(options.window, 2 * i + 1) | 1;
  peak_options.threshold = threshold;
  std::vector<int> peaks =
      MergeClusters(FindWindowPeaks(first.signal, peak_options), first.signal, min_separation);
  detection->threshold = threshold;
  if (peaks.empty()) {
    detection->switches.clear();
    return Status::Ok();
  }
  // Robust refit without the columns of each impulse (columns s - 2i .. s + 2i for a
  // switch at sample s, i.e. Hankel columns touching it).
  const int j = static_cast<int>(first.column_norms.size());
  ProjectionResidualOptions refit_options = options.residual;
  refit_options.excluded_columns.assign(j, false);
  for (int s : peaks) {
    for (int c = s - 3 * i; c <= s + i; ++c) {
      if (c >= 0 && c < j) refit_options.excluded_columns[c] = true;
    }
  }
  ProjectionResidual refit;
  Status status = ComputeProjectionResidual(y, refit_options, &refit);
  if (!status.ok()) {
    // Too few clean columns to refit (switches everywhere): keep the first pass.
    detection->switches = peaks;
    return Status::Ok();
  }
  std::vector<double> clean;
  for (int c = 0; c < j; ++c) {
    if (!refit_options.excluded_columns[c]) clean.push_back(refit.column_norms(c));
  }
  const double floor = Median(clean);
  std::vector<double> deviations;
  for (double v : clean) deviations.push_back(std::abs(v - floor));
  const double floor_level = floor + options.robust_mad_k * Median(deviations);
  const double noise_level =
      std::max(floor_level, options.robust_relative_floor * refit.column_norms.maxCoeff());
  std::vector<int> switches;
  for (int s : peaks) {
    // The refit peak near the first-pass peak.
    int best = s;
    for (int u = std::max(i, s - i); u <= std::min(static_cast<int>(refit.signal.size()) - 1,
                                                   s + i);
         ++u) {
      if (refit.signal(u) > refit.signal(best)) best = u;
    }
    const double peak = refit.signal(best);
    if (!(peak > noise_level)) continue;  // the refit explains it: not a switch
    int located = best;
    if (floor_level <= options.exact_floor_ratio * peak) {
      // Exact data: the impulse occupies columns tau - 2i + 1 .. tau - 1; its onset
      // (first column above the floor, with a margin of 1e-3 of the peak) is exact.
      const double level = std::max(floor_level, 1e-3 * options.exact_floor_ratio * peak);
      const int peak_column = best - i;
      const int search_begin = std::max(0, peak_column - 2 * i);
      int onset = -1;
      for (int c = search_begin; c <= peak_column; ++c) {
        if (refit.column_norms(c) > level) {
          onset = c;
          break;
        }
      }
      // An impulse already present in the first column cannot be told from the
      // unexcited start of the record (its onset is not observed): not reported.
      if (onset == 0) continue;
      if (onset > search_begin) located = onset + 2 * i - 1;
    }
    switches.push_back(located);
  }
  std::sort(switches.begin(), switches.end());
  switches.erase(std::unique(switches.begin(), switches.end()), switches.end());
  detection->residual = std::move(refit);
  detection->switches = switches;
  return Status::Ok();
}

Status SelectGaitAngles(const Sequence& sequence, const SwitchDetectorOptions& options,
                        Eigen::MatrixXd* angles) {
  if (options.gait_channels.size() != 4) {
    return Status::Error("gait_channels must name 4 channels (left hip, right hip, left "
                         "knee, right knee)");
  }
  Sequence selected;
  SLDS_RETURN_IF_ERROR(sequence.SelectChannels(options.gait_channels, &selected));
  *angles = selected.samples;
  return Status::Ok();
}

bool HasChannels(const Sequence& sequence, const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    if (sequence.ChannelIndex(name) < 0) return false;
  }
  return !names.empty();
}

}  // namespace

const char* DetectionMethodName(DetectionMethod method) {
  switch (method) {
    case DetectionMethod::kRobust: return "robust";
    case DetectionMethod::kPaper: return "paper";
    case DetectionMethod::kHipExtremum: return "hip_extremum";
  }
  return "robust";
}

bool ParseDetectionMethod(const std::string& name, DetectionMethod* method) {
  if (name == "robust") *method = DetectionMethod::kRobust;
  else if (name == "paper") *method = DetectionMethod::kPaper;
  else if (name == "hip_extremum") *method = DetectionMethod::kHipExtremum;
  else return false;
  return true;
}

bool SwitchDetectorOptions::IsValid(std::string* error) const {
  if (!residual.IsValid(error)) return false;
  if (window < 1 || window % 2 == 0) {
    *error = "window must be an odd number of frames >= 1, got " + std::to_string(window);
    return false;
  }
  if (!std::isfinite(threshold) || threshold < 0.0) {
    *error = "threshold must be a finite number >= 0";
    return false;
  }
  if (!(paper_mad_k >= 0.0) || !(robust_mad_k >= 0.0)) {
    *error = "MAD multipliers must be >= 0";
    return false;
  }
  if (min_separation < 0) {
    *error = "min_separation must be >= 0 (0 = 2 i)";
    return false;
  }
  return gait.IsValid(error);
}

std::string SwitchDetection::BriefReport() const {
  std::ostringstream out;
  out << switches.size() << " switches, " << events.size() << " events; "
      << residual.BriefReport();
  if (used_gait_cues) out << "; " << gait.BriefReport();
  return out.str();
}

Status DetectSwitches(const Sequence& sequence, const SwitchDetectorOptions& options,
                      SwitchDetection* detection) {
  CHECK(detection != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("switch detection: " + error);
  SwitchDetection result;
  Sequence selected;
  if (options.channels.empty()) {
    selected = sequence;
  } else {
    SLDS_RETURN_IF_ERROR(sequence.SelectChannels(options.channels, &selected)
                             .WithContext("switch detection"));
  }
  result.channels = selected.channel_names;
  SLDS_RETURN_IF_ERROR(
      ComputeProjectionResidual(selected.samples, options.residual, &result.residual)
          .WithContext("switch detection"));

  const bool gait_data = HasChannels(sequence, options.gait_channels);
  if (options.method == DetectionMethod::kHipExtremum ||
      (options.method == DetectionMethod::kRobust && options.use_gait_cues && gait_data)) {
    Eigen::MatrixXd angles;
    SLDS_RETURN_IF_ERROR(SelectGaitAngles(sequence, options, &angles)
                             .WithContext("switch detection (" +
                                          std::string(DetectionMethodName(options.method)) +
                                          " needs the gait channels)"));
    const GaitMethod method = options.method == DetectionMethod::kHipExtremum
                                  ? GaitMethod::kHipExtremum
                                  : GaitMethod::kRobust;
    SLDS_RETURN_IF_ERROR(DetectGaitEvents(angles, sequence.sample_rate_hz, method,
                                          options.gait, &result.gait)
                             .WithContext("switch detection"));
    result.used_gait_cues = true;
    result.switches = result.gait.heel_strikes;
    result.events = result.gait.events;
  } else if (options.method == DetectionMethod::kPaper) {
    PeakOptions peak_options;
    peak_options.window = options.window;
    peak_options.threshold =
        options.automatic_threshold
            ? RobustThreshold(result.residual.signal, options.paper_mad_k, 0.0)
            : options.threshold;
    result.threshold = peak_options.threshold;
    result.switches = FindWindowPeaks(result.residual.signal, peak_options);
  } else {
    SLDS_RETURN_IF_ERROR(RobustResidualSwitches(selected.samples, options, &result));
  }
  if (!result.used_gait_cues) {
    for (int s : result.switches) result.events.push_back({s, EventKind::kSwitch, EventSide::kUnknown});
  }
  *detection = std::move(result);
  return Status::Ok();
}

}  // namespace slds
