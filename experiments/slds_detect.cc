// slds_detect: contact switches of a motion (the paper's section 3.1, made robust).
//
//   build/bin/slds_detect --input=walk.csv --summary_json=out.json
//   build/bin/slds_detect --input=35_01.amc --asf=35.asf --method=paper --rank=8 \
//       --residual_csv=residual.csv --figure_png=35_01.png
//
// Input: .amc (with --asf) or .bvh (skeleton and frame rate inside; default channels:
// the skeleton map's four sagittal leg angles, CMU lfemur.rx,rfemur.rx,ltibia.rx,
// rtibia.rx; --skeleton_map=FILE.json for a skeleton no built-in map fits) or .csv with
// a header row (default: every column; quoted names as R's write.csv writes them). Summary keys: switches (heel
// strikes, or every switch for data without a gait), events ({frame, kind, side}),
// block_rows, frames, threshold, method, channels. --online --latency=L runs the
// streaming detector (detection/online_gait_events.h) on the four leg angles: each event
// carries "reported_at" (<= frame + L), and the summary adds "latency", "gait" (the final
// decision) and "gait_decisions" (every revision).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>

#include <gflags/gflags.h>

#include "slds/detection/detection_figure.h"
#include "slds/detection/online_gait_events.h"
#include "slds/detection/switch_detector.h"
#include "slds/detection/switch_scoring.h"
#include "slds/gait/detection_input.h"
#include "experiments/common/program.h"
#include "slds/base/file_util.h"
#include "slds/models/sequence_io.h"

DEFINE_string(input, "", "Motion: .amc (needs --asf), .bvh or .csv with a header row.");
DEFINE_string(asf, "", "Skeleton for an .amc input.");
DEFINE_string(skeleton_map, "", "JSON skeleton map for an .amc/.bvh skeleton no built-in map "
                                "fits (mocap/skeleton_map.h).");
DEFINE_string(method, "robust", "robust (default), paper or hip_extremum.");
DEFINE_string(channels, "", "Comma list of channels for the residual (default: the four "
                            "leg angles for AMC, every column for CSV).");
DEFINE_int32(block_rows, 3, "i, block rows of the Hankel matrices (>= 1).");
DEFINE_int32(rank, 0, "Rank r of M_hat W_p (0 = no constraint; the paper uses 2m).");
DEFINE_int32(window, 11, "Peak window in frames (odd).");
DEFINE_string(threshold, "auto", "Residual threshold: a number, or auto (median + k MAD).");
DEFINE_double(sample_rate_hz, 120.0, "Frame rate of a CSV input.");
DEFINE_string(reference, "", "Optional comma list of reference switch frames to mark in the "
                             "figure and score (AMC inputs use the kinematic heel strikes "
                             "when this is empty).");
DEFINE_int32(tolerance, 4, "Scoring tolerance in frames for the reference (summary only).");
DEFINE_string(residual_csv, "", "Writes sample,residual (aligned: a peak at s = switch at s).");
DEFINE_string(figure_png, "", "Writes a figure like the paper's Figures 2-3.");
DEFINE_bool(online, false, "Streaming detection: each event reported within --latency frames.");
DEFINE_int32(latency, 10, "Online only: frames after an event by which it is reported (>= 1).");
DEFINE_string(summary_json, "", "Writes the summary JSON here.");

namespace {

// The online path: the four gait channels streamed frame by frame.
nlohmann::json DetectOnline(const slds::DetectionInput& input,
                            const slds::SwitchDetectorOptions& options,
                            std::vector<int>* heel_strikes) {
  slds::Sequence angles;
  slds::Status status = input.sequence.SelectChannels(options.gait_channels, &angles);
  if (!status.ok()) {
    slds::ExitWithInputError(FLAGS_input + ": --online needs the gait channels lfemur.rx, "
                             "rfemur.rx, ltibia.rx, rtibia.rx (" + status.message() + ")");
  }
  for (int i = 0; i < 4; ++i) {
    if (options.gait_signs[i] != 1.0) angles.samples.row(i) *= options.gait_signs[i];
  }
  slds::OnlineGaitOptions online;
  online.latency = FLAGS_latency;
  online.sample_rate_hz = input.sequence.sample_rate_hz;
  online.gait = options.gait;
  const int warm_up = slds::OnlineGaitDetector::WarmUpFrames(online);
  if (angles.num_frames() < warm_up) {
    slds::ExitWithInputError(FLAGS_input + ": " + std::to_string(angles.num_frames()) +
                             " frames; the online detector needs at least " +
                             std::to_string(warm_up) + " (its warm-up)");
  }
  slds::OnlineGaitDetector detector;
  slds::ExitIfError(detector.Reset(online));
  std::vector<slds::OnlineGaitEvent> reported;
  for (int t = 0; t < angles.num_frames(); ++t) {
    slds::ExitIfError(detector.AddFrame(angles.samples.col(t), &reported).WithContext(FLAGS_input));
  }
  detector.Finish(&reported);
  std::stable_sort(reported.begin(), reported.end(),
                   [](const slds::OnlineGaitEvent& a, const slds::OnlineGaitEvent& b) {
                     return a.event.frame < b.event.frame;
                   });
  nlohmann::json events = nlohmann::json::array();
  for (const slds::OnlineGaitEvent& e : reported) {
    events.push_back({{"frame", e.event.frame}, {"kind", slds::EventKindName(e.event.kind)},
                      {"side", slds::EventSideName(e.event.side)}, {"reported_at", e.reported_at},
                      {"gait", slds::GaitName(e.gait)}});
    if (e.event.kind == slds::EventKind::kHeelStrike) heel_strikes->push_back(e.event.frame);
  }
  nlohmann::json decisions = nlohmann::json::array();
  for (const slds::OnlineGaitDecision& d : detector.decisions()) {
    decisions.push_back({{"frame", d.frame}, {"gait", slds::GaitName(d.gait)}, {"margin", d.margin}});
  }
  return {{"events", events}, {"gait", slds::GaitName(detector.gait())},
          {"gait_margin", detector.gait_margin()}, {"gait_decisions", decisions},
          {"stride_frames", detector.stride_frames()}};
}

// The detector's options from the flags (exits 2 on a bad one; the channels default later).
slds::SwitchDetectorOptions DetectorOptionsOrExit() {
  slds::SwitchDetectorOptions options;
  if (!slds::ParseDetectionMethod(FLAGS_method, &options.method)) {
    slds::ExitWithFlagError("method", "expected robust, paper or hip_extremum, got '" +
                                          FLAGS_method + "'");
  }
  if (FLAGS_block_rows < 1) slds::ExitWithFlagError("block_rows", "expected an integer >= 1");
  if (FLAGS_rank < 0) slds::ExitWithFlagError("rank", "expected an integer >= 0");
  if (FLAGS_window < 1 || FLAGS_window % 2 == 0) {
    slds::ExitWithFlagError("window", "expected an odd integer >= 1");
  }
  if (!(FLAGS_sample_rate_hz > 0.0)) {
    slds::ExitWithFlagError("sample_rate_hz", "expected a positive number");
  }
  if (FLAGS_tolerance < 0) slds::ExitWithFlagError("tolerance", "expected an integer >= 0");
  if (FLAGS_latency < 1) slds::ExitWithFlagError("latency", "expected an integer >= 1");
  if (FLAGS_online && FLAGS_method != "robust") {
    slds::ExitWithFlagError("online", "streams the robust gait detector only (got --method=" +
                                          FLAGS_method + ")");
  }
  if (FLAGS_threshold != "auto") {
    char* end = nullptr;
    const double value = std::strtod(FLAGS_threshold.c_str(), &end);
    if (FLAGS_threshold.empty() || end != FLAGS_threshold.c_str() + FLAGS_threshold.size() ||
        !std::isfinite(value) || value < 0.0) {
      slds::ExitWithFlagError("threshold", "expected a number >= 0 or auto, got '" +
                                               FLAGS_threshold + "'");
    }
    options.automatic_threshold = false;
    options.threshold = value;
  }
  options.residual.block_rows = FLAGS_block_rows;
  options.residual.rank = FLAGS_rank;
  options.window = FLAGS_window;
  if (!FLAGS_channels.empty()) {
    options.channels = slds::ParseStringListOrExit("channels", FLAGS_channels);
  }
  return options;
}

// The "reference" and "score" summary keys of detected against reference (none when the
// reference is empty).
void AddScoreOrExit(const std::vector<int>& detected, const std::vector<int>& reference, nlohmann::json* summary) {
  if (reference.empty()) return;
  slds::SwitchScoreOptions score_options;
  score_options.tolerance = FLAGS_tolerance;
  slds::SwitchScore score;
  slds::ExitIfError(slds::ScoreSwitches(detected, reference, score_options, &score));
  (*summary)["reference"] = reference;
  (*summary)["score"] = {{"tolerance", FLAGS_tolerance}, {"precision", score.precision},
                         {"recall", score.recall}, {"f1", score.f1},
                         {"offset_mean", score.offset_mean}, {"offset_sd", score.offset_sd}};
}

// --online: the streaming detector's summary and report.
int RunOnline(const slds::DetectionInput& input, const slds::SwitchDetectorOptions& options,
              const std::vector<int>& reference, slds::Outputs* outputs) {
  std::vector<int> strikes;
  nlohmann::json summary = DetectOnline(input, options, &strikes);
  summary["input"] = FLAGS_input;
  summary["method"] = "robust";
  summary["online"] = true;
  summary["latency"] = FLAGS_latency;
  summary["switches"] = strikes;
  summary["block_rows"] = FLAGS_block_rows;
  summary["frames"] = input.sequence.num_frames();
  summary["sample_rate_hz"] = input.sequence.sample_rate_hz;
  summary["threshold"] = 0.0;
  summary["channels"] = options.gait_channels;
  summary["used_gait_cues"] = true;
  AddScoreOrExit(strikes, reference, &summary);
  slds::WriteSummaryOrExit(FLAGS_summary_json, summary);
  std::cout << strikes.size() << " heel strikes online (latency " << FLAGS_latency
            << "), gait " << summary["gait"].get<std::string>() << "\n";
  outputs->CommitOrExit();
  return 0;
}

// The summary of an offline detection (without the score).
nlohmann::json DetectionJson(const slds::DetectionInput& input, const slds::SwitchDetectorOptions& options,
                             const slds::SwitchDetection& detection) {
  nlohmann::json summary;
  summary["input"] = FLAGS_input;
  summary["method"] = slds::DetectionMethodName(options.method);
  summary["switches"] = detection.switches;
  nlohmann::json events = nlohmann::json::array();
  for (const slds::GaitEvent& event : detection.events) {
    events.push_back({{"frame", event.frame},
                      {"kind", slds::EventKindName(event.kind)},
                      {"side", slds::EventSideName(event.side)}});
  }
  summary["events"] = events;
  summary["block_rows"] = FLAGS_block_rows;
  summary["rank"] = FLAGS_rank;
  summary["frames"] = input.sequence.num_frames();
  summary["sample_rate_hz"] = input.sequence.sample_rate_hz;
  summary["threshold"] = detection.threshold;
  summary["channels"] = detection.channels;
  summary["wp_rank"] = detection.residual.wp_rank;
  summary["wp_rows"] = detection.residual.wp_rows;
  summary["used_gait_cues"] = detection.used_gait_cues;
  if (detection.used_gait_cues) {
    summary["gait"] = slds::GaitName(detection.gait.gait);
    summary["gait_margin"] = detection.gait.gait_margin;
    summary["gait_feature"] = slds::GaitFeatureName(options.gait.decision.feature);
    summary["stride_frames"] = detection.gait.stride_frames;
    nlohmann::json cues;
    for (int side = 0; side < 2; ++side) {
      for (int cue = 0; cue < slds::kNumGaitCues; ++cue) {
        cues[side == 0 ? "left" : "right"][slds::GaitCueName(cue)] =
            detection.gait.cue_frames[side][cue];
      }
    }
    summary["cue_frames"] = cues;
  }
  return summary;
}

// --residual_csv and --figure_png.
void WriteResidualOutputsOrExit(const slds::DetectionInput& input, const slds::SwitchDetection& detection,
                                const std::vector<int>& reference, slds::Outputs* outputs) {
  if (!FLAGS_residual_csv.empty()) {
    std::string text = "sample,residual\n";
    for (int s = 0; s < detection.residual.signal.size(); ++s) {
      char line[64];
      std::snprintf(line, sizeof(line), "%d,%.17g\n", s, detection.residual.signal(s));
      text += line;
    }
    slds::ExitIfError(slds::WriteFileAtomically(outputs->Path("residual_csv"), text));
  }
  if (!FLAGS_figure_png.empty()) {
    slds::DetectionFigure figure;
    figure.title = slds::FileStem(FLAGS_input) + " (" + FLAGS_method + ", i = " +
                   std::to_string(FLAGS_block_rows) + ")";
    slds::ExitIfError(input.sequence.SelectChannels(detection.channels, &figure.channels));
    figure.residual = detection.residual.signal;
    figure.detected = detection.switches;
    figure.reference = reference;
    slds::ExitIfError(slds::RenderDetectionFigure(figure, outputs->Path("figure_png")));
  }
}

}  // namespace

int main(int argc, char** argv) {
  slds::ParseFlagsOrExit("Detects contact switches in a motion.", &argc, &argv);
  slds::RequireFlagsOrExit({});  // its own checks name what is missing
  slds::DetectionInputOptions input_options;
  input_options.input = FLAGS_input;
  input_options.asf = FLAGS_asf;
  input_options.skeleton_map = FLAGS_skeleton_map;
  input_options.sample_rate_hz = FLAGS_sample_rate_hz;
  slds::SwitchDetectorOptions options = DetectorOptionsOrExit();
  std::vector<int> reference;
  if (!FLAGS_reference.empty()) {
    reference = slds::ParseIntListOrExit("reference", FLAGS_reference);
    for (int frame : reference) {
      if (frame < 0) slds::ExitWithFlagError("reference", "expected frame numbers >= 0");
    }
  }
  slds::Outputs outputs;
  outputs.Declare("residual_csv", FLAGS_residual_csv);
  outputs.Declare("figure_png", FLAGS_figure_png);
  outputs.Declare("summary_json", FLAGS_summary_json);
  outputs.OpenOrExit();
  slds::DetectionInput input;
  slds::ExitIfError(slds::ReadDetectionInput(input_options, &input));
  if (options.channels.empty()) options.channels = input.default_channels;
  if (input.is_amc) {
    options.gait_channels = input.gait_channels;
    options.gait_signs = input.gait_signs;
  }
  // The block Hankel matrices and their factorization: about 4 copies of (2 i q + 1) x T.
  slds::CheckMemoryOrExit("block_rows", 4.0 * 8.0 * (2.0 * FLAGS_block_rows *
                                                     options.channels.size() + 1.0) *
                                            input.sequence.num_frames());
  if (reference.empty()) reference = input.reference_heel_strikes;
  if (FLAGS_online) return RunOnline(input, options, reference, &outputs);

  slds::SwitchDetection detection;
  slds::ExitIfError(slds::DetectSwitches(input.sequence, options, &detection)
                        .WithContext(FLAGS_input));
  nlohmann::json summary = DetectionJson(input, options, detection);
  AddScoreOrExit(detection.switches, reference, &summary);
  WriteResidualOutputsOrExit(input, detection, reference, &outputs);
  slds::WriteSummaryOrExit(FLAGS_summary_json, summary);
  outputs.CommitOrExit();
  std::cout << detection.BriefReport() << "\n";
  return 0;
}
