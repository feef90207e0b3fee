// mocap_info: what is in a motion clip (CMU ASF/AMC, or BVH with --bvh). Prints frames, bones, channels, duration, speed,
// the kinematic contact reference (heel strikes and toe-offs per foot, step times) and
// the realism figures (foot skating, ground penetration), as text and as JSON.
//
//   build/bin/mocap_info --asf=../shared/data/cmu/07.asf --amc=../shared/data/cmu/07_01.amc \
//       --summary_json=07_01.json --filmstrip_png=07_01_strip.png --plot_png=07_01_hips.png
//   build/bin/mocap_info --bvh=../shared/data/bandai/walk_normal_001.bvh
//
// A BVH brings its skeleton and frame rate (mocap/bvh.h); the contact reference and the
// realism figures use the skeleton map's feet (mocap/skeleton_map.h: built-in for CMU's
// ASF, CMU's BVH and Bandai-Namco, --skeleton_map=FILE.json otherwise).
//
// Bad input (unreadable or malformed files, bad flags): one line, exit code 2.
#include <cmath>
#include <iostream>
#include <sstream>

#include <gflags/gflags.h>
#include <nlohmann/json.hpp>

#include "experiments/common/program.h"
#include "slds/mocap/angle_continuity.h"
#include "slds/mocap/bvh.h"
#include "slds/mocap/contact_reference.h"
#include "slds/mocap/figures.h"
#include "slds/mocap/kinematics.h"
#include "slds/mocap/motion.h"
#include "slds/mocap/realism.h"
#include "slds/mocap/skeleton_map.h"

DEFINE_string(asf, "", "ASF skeleton (with --amc)");
DEFINE_string(amc, "", "AMC motion of that skeleton (with --asf)");
DEFINE_string(bvh, "", "instead of --asf/--amc: a BVH clip (skeleton and frame rate inside)");
DEFINE_string(skeleton_map, "", "JSON skeleton map (default: a built-in one by joint names)");
DEFINE_double(sample_rate_hz, 120.0, "frame rate of an AMC (AMC files do not record it; CMU: 120)");
DEFINE_string(summary_json, "", "write the summary here as JSON");
DEFINE_string(filmstrip_png, "", "stick-figure filmstrip of the clip (PNG)");
DEFINE_int32(filmstrip_frames, 8, "frames in the filmstrip, evenly spaced");
DEFINE_string(plot_png, "", "plot of --plot_channels over time with contacts marked (PNG)");
DEFINE_string(plot_channels, "",
              "comma list of bone.dof channels for --plot_png (default: the skeleton map's "
              "sagittal hip and knee channels, CMU lfemur.rx,rfemur.rx,ltibia.rx,rtibia.rx)");
DEFINE_string(bvh_out, "", "also write the motion as BVH here (metres for an ASF skeleton, "
                           "the input's layout and unit for a BVH one)");
DEFINE_bool(quiet, false, "print nothing on stdout (only write the outputs)");

namespace slds {
namespace {

nlohmann::json EventsJson(const ContactReference& reference) {
  nlohmann::json events = nlohmann::json::array();
  for (const ContactEvent& e : reference.events) {
    events.push_back({{"frame", e.frame}, {"kind", ContactKindName(e.kind)},
                      {"side", SideName(e.side)}});
  }
  return events;
}

std::string FramesText(const std::vector<int>& frames) {
  std::ostringstream out;
  for (size_t i = 0; i < frames.size(); ++i) out << (i ? " " : "") << frames[i];
  return out.str();
}

// The flag checks (exit 2 naming the flag); the input file's name for messages.
std::string CheckFlagsOrExit() {
  const bool bvh = !FLAGS_bvh.empty();
  if (bvh && (!FLAGS_asf.empty() || !FLAGS_amc.empty())) {
    ExitWithFlagError("bvh", "give either --bvh or --asf with --amc, not both");
  }
  if (bvh && !gflags::GetCommandLineFlagInfoOrDie("sample_rate_hz").is_default) {
    ExitWithFlagError("sample_rate_hz", "a BVH gives its own frame rate (Frame Time)");
  }
  if (!bvh && FLAGS_asf.empty()) ExitWithFlagError("asf", "required (an ASF skeleton), or --bvh");
  if (!bvh && FLAGS_amc.empty()) ExitWithFlagError("amc", "required (an AMC motion), or --bvh");
  const std::string input = bvh ? FLAGS_bvh : FLAGS_amc;
  if (!(FLAGS_sample_rate_hz > 0.0) || !std::isfinite(FLAGS_sample_rate_hz)) {
    ExitWithFlagError("sample_rate_hz", "expected a positive number");
  }
  if (FLAGS_filmstrip_frames < 1 || FLAGS_filmstrip_frames > 100) {
    ExitWithFlagError("filmstrip_frames", "expected an integer in [1, 100]");
  }
  return input;
}

// The clip (BVH or ASF/AMC) and its skeleton map (--skeleton_map or a built-in one).
void ReadClipOrExit(const std::string& input, Skeleton* skeleton, Motion* motion, BvhSkeletonSummary* bvh_summary,
                    SkeletonMap* map) {
  if (!FLAGS_bvh.empty()) {
    ExitIfError(ReadBvhClip(FLAGS_bvh, BvhSkeletonOptions(), skeleton, motion, bvh_summary));
  } else {
    ExitIfError(ReadAsfAmc(FLAGS_asf, FLAGS_amc, skeleton, motion));
    motion->sample_rate_hz = FLAGS_sample_rate_hz;
  }
  if (FLAGS_skeleton_map.empty()) {
    ExitIfError(FindSkeletonMap(*skeleton, map).WithContext(input));
  } else {
    ExitIfError(ReadSkeletonMap(FLAGS_skeleton_map, map));
    ExitIfError(CheckSkeletonMap(*skeleton, *map).WithContext(input));
  }
}

// The contact reference's keys and lines ("contacts_error" when there is none).
void AddContacts(const Skeleton& skeleton, const JointPositions& joints, const Motion& motion, const SkeletonMap& map,
                 ContactReference* reference, nlohmann::json* summary, std::ostringstream* text) {
  ContactReferenceOptions reference_options;
  ApplySkeletonMap(map, &reference_options);
  const Status contacts =
      motion.num_frames() >= 3 ? ComputeContactReference(skeleton, joints, motion.sample_rate_hz,
                                                         reference_options, reference)
                               : Status::Error("contact reference: fewer than 3 frames");
  if (!contacts.ok()) {
    (*summary)["contacts_error"] = contacts.message();
    *text << "contacts: not available (" << contacts.message() << ")\n";
    return;
  }
  std::vector<int> strikes = reference->Frames(ContactKind::kHeelStrike);
  std::vector<double> steps;
  for (size_t i = 1; i < strikes.size(); ++i) {
    steps.push_back((strikes[i] - strikes[i - 1]) / motion.sample_rate_hz);
  }
  double mean_step = 0.0;
  for (const double s : steps) mean_step += s / steps.size();
  nlohmann::json contact_intervals = nlohmann::json::array();
  for (const ContactInterval& c : reference->contacts) {
    contact_intervals.push_back({{"begin", c.begin}, {"end", c.end}, {"side", SideName(c.side)}});
  }
  (*summary)["events"] = EventsJson(*reference);
  (*summary)["heel_strikes"] = strikes;
  (*summary)["step_times_s"] = steps;
  if (!steps.empty()) (*summary)["mean_step_time_s"] = mean_step;  // left out: no two strikes
  (*summary)["contacts"] = contact_intervals;
  *text << "contacts: " << reference->BriefReport() << "\n";
  for (const Side side : {Side::kLeft, Side::kRight}) {
    *text << "  " << SideName(side) << " heel strikes: "
          << FramesText(reference->Frames(ContactKind::kHeelStrike, side)) << "; toe-offs: "
          << FramesText(reference->Frames(ContactKind::kToeOff, side)) << "\n";
  }
  if (!steps.empty()) *text << "  mean step time " << mean_step << " s\n";
}

// The realism figures' keys and line ("realism_error" when there are none).
void AddRealism(const Skeleton& skeleton, const JointPositions& joints, const Motion& motion, const SkeletonMap& map,
                nlohmann::json* summary, std::ostringstream* text) {
  RealismOptions realism_options;
  ApplySkeletonMap(map, &realism_options);
  RealismSummary realism;
  const Status realism_status =
      motion.num_frames() >= 3 ? ComputeRealism(skeleton, joints, motion.sample_rate_hz, realism_options,
                                                &realism)
                               : Status::Error("realism: fewer than 3 frames");
  if (realism_status.ok()) {
    (*summary)["realism"] = {{"skating_mean_mps", realism.skating_mean_mps},
                             {"skating_p95_mps", realism.skating_p95_mps},
                             {"penetration_mean_m", realism.penetration_mean_m},
                             {"penetration_max_m", realism.penetration_max_m},
                             {"contact_frames", realism.contact_frames},
                             {"floor", {realism.floor[0], realism.floor[1], realism.floor[2]}}};
    *text << "realism: " << realism.BriefReport() << "\n";
  } else {
    (*summary)["realism_error"] = realism_status.message();
    *text << "realism: not available (" << realism_status.message() << ")\n";
  }
}

// --filmstrip_png, --plot_png and --bvh_out.
void WriteFiguresOrExit(const std::string& input, const Skeleton& skeleton, const Motion& motion,
                        const ContactReference& reference, const std::vector<std::string>& plot_channels,
                        Outputs* outputs) {
  if (!FLAGS_filmstrip_png.empty()) {
    FilmstripOptions options;
    options.num_frames = FLAGS_filmstrip_frames;
    options.title = input;
    ExitIfError(RenderFilmstrip(skeleton, motion, options, outputs->Path("filmstrip_png")));
  }
  if (!FLAGS_plot_png.empty()) {
    Sequence sequence;
    ExitIfError(MotionToSequence(skeleton, motion, &sequence));
    ChannelPlotOptions options;
    options.channels = plot_channels;
    options.title = input;
    ExitIfError(RenderChannelPlot(sequence, reference, options, outputs->Path("plot_png")));
  }
  if (!FLAGS_bvh_out.empty()) ExitIfError(WriteBvh(outputs->Path("bvh_out"), skeleton, motion));
}

int Main() {
  const std::string input = CheckFlagsOrExit();
  Outputs outputs;
  outputs.Declare("summary_json", FLAGS_summary_json);
  outputs.Declare("filmstrip_png", FLAGS_filmstrip_png);
  outputs.Declare("plot_png", FLAGS_plot_png);
  outputs.Declare("bvh_out", FLAGS_bvh_out);
  outputs.OpenOrExit();
  Skeleton skeleton;
  Motion motion;
  BvhSkeletonSummary bvh_summary;
  SkeletonMap map;
  ReadClipOrExit(input, &skeleton, &motion, &bvh_summary, &map);
  std::vector<std::string> plot_channels;
  if (FLAGS_plot_channels.empty()) {
    for (const std::string& c : map.DetectionChannels()) plot_channels.push_back(c);
  } else {
    plot_channels = ParseStringListOrExit("plot_channels", FLAGS_plot_channels);
  }
  // Everything below reads the repaired angles (mocap/angle_continuity.h).
  AngleContinuitySummary continuity;
  ExitIfError(RepairAngleContinuity(skeleton, AngleContinuityOptions(), &motion, &continuity)
                  .WithContext(input));
  JointPositions joints;
  ExitIfError(ComputeJointPositions(skeleton, motion, &joints));
  const int frames = motion.num_frames();
  const double duration = frames / motion.sample_rate_hz;
  // Mean horizontal root speed: horizontal path length over the clip's time span.
  double path = 0.0;
  const Eigen::Matrix3Xd& root = joints.positions[0];
  for (int t = 1; t < frames; ++t) {
    path += std::hypot(root(0, t) - root(0, t - 1), root(2, t) - root(2, t - 1));
  }
  const double speed = frames > 1 ? path * motion.sample_rate_hz / (frames - 1) : 0.0;
  int bones_with_dofs = 0;
  for (const Bone& bone : skeleton.bones) bones_with_dofs += bone.dofs.empty() ? 0 : 1;

  nlohmann::json summary = {{"asf", FLAGS_asf},
                            {"amc", FLAGS_amc},
                            {"skeleton_map", map.name},
                            {"frames", frames},
                            {"bones", skeleton.num_bones()},
                            {"bones_with_dofs", bones_with_dofs},
                            {"channels", motion.num_channels()},
                            {"channel_names", motion.channel_names},
                            {"sample_rate_hz", motion.sample_rate_hz},
                            {"duration_s", duration},
                            {"speed_mps", speed},
                            {"continuity", continuity.ToJson()}};
  std::ostringstream text;
  text << "frames " << frames << ", bones " << skeleton.num_bones() << " (" << bones_with_dofs
       << " with dofs), channels " << motion.num_channels() << ", duration " << duration
       << " s at " << motion.sample_rate_hz << " Hz, speed " << speed << " m/s\n"
       << "angle continuity: " << continuity.BriefReport() << "\n"
       << "skeleton map: " << map.name << "\n";
  if (!FLAGS_bvh.empty()) {
    summary["bvh"] = FLAGS_bvh;
    summary["bvh_conversion"] = bvh_summary.BriefReport();
    summary["metres_per_unit"] = bvh_summary.metres_per_unit;
    text << "bvh: " << bvh_summary.BriefReport() << "\n";
  }
  ContactReference reference;
  AddContacts(skeleton, joints, motion, map, &reference, &summary, &text);
  AddRealism(skeleton, joints, motion, map, &summary, &text);
  WriteFiguresOrExit(input, skeleton, motion, reference, plot_channels, &outputs);
  WriteSummaryOrExit(FLAGS_summary_json, summary);
  outputs.CommitOrExit();
  if (!FLAGS_quiet) std::cout << text.str();
  return 0;
}

}  // namespace
}  // namespace slds

int main(int argc, char** argv) {
  slds::ParseFlagsOrExit("Prints what is in an ASF/AMC or BVH clip: frames, bones, channels, "
                         "duration, speed, contacts, realism.",
                         &argc, &argv);
  slds::RequireFlagsOrExit({});  // its own checks name what is missing
  return slds::Main();
}
