// Reading a motion for the detection programs: .amc (with its .asf), .bvh or .csv.
//
// AMC and BVH: the sequence of every channel ("bone.dof"), the skeleton map's detection
// channels and signs (mocap/skeleton_map.h: a built-in map found from the joint names,
// or options.skeleton_map; CMU: lfemur.rx, rfemur.rx, ltibia.rx, rtibia.rx), and the
// kinematic reference (Zeni heel strikes and toe-offs per foot, from mocap/) used only
// for scoring and figures. A BVH gives its own frame rate (1 / Frame Time).
// CSV: a header row of channel names; default channels are every column; no reference.
//
//   slds::DetectionInputOptions options;
//   options.input = "35_01.amc";
//   options.asf = "35.asf";
//   slds::DetectionInput input;
//   slds::Status status = slds::ReadDetectionInput(options, &input);
#ifndef SLDS_GAIT_DETECTION_INPUT_H_
#define SLDS_GAIT_DETECTION_INPUT_H_

#include <array>
#include <string>
#include <vector>

#include "slds/base/status.h"
#include "slds/models/sequence.h"

namespace slds {

struct DetectionInputOptions {
  std::string input;
  std::string asf;
  std::string skeleton_map;       // JSON skeleton map (AMC, BVH); empty: built-in
  double sample_rate_hz = 120.0;  // CSV only (AMC is 120 Hz, BVH has its own)
};

struct DetectionInput {
  Sequence sequence;
  std::vector<std::string> default_channels;
  bool is_amc = false;  // AMC or BVH: a skeleton, a map and a reference
  // The gait detector's channels (h_L, h_R, k_L, k_R) and signs (AMC, BVH: the map's).
  std::vector<std::string> gait_channels = {"lfemur.rx", "rfemur.rx", "ltibia.rx", "rtibia.rx"};
  std::array<double, 4> gait_signs = {1.0, 1.0, 1.0, 1.0};
  // Kinematic reference (AMC only): per side (0 left, 1 right), and merged heel strikes.
  std::array<std::vector<int>, 2> heel_strikes;
  std::array<std::vector<int>, 2> toe_offs;
  std::vector<int> reference_heel_strikes;
  std::vector<int> reference_toe_offs;
};

Status ReadDetectionInput(const DetectionInputOptions& options, DetectionInput* input);

}  // namespace slds

#endif  // SLDS_GAIT_DETECTION_INPUT_H_
