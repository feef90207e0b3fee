// The contracts of the ASF and AMC readers, checked on arbitrary input by the fuzzers
// (mocap/fuzz/*_fuzzer.cc) and on the fuzz corpus by tests/mocap_fuzz_corpus_test.cc.
//
// For any byte string the reader either
//   - fails, leaving its output untouched, with a message that starts with
//     "PATH line N: " (the file and the line), or
//   - succeeds with an output that passes its Validate; for the AMC reader the motion
//     written with 17 significant digits and read back is the same bit for bit, and
//     forward kinematics accepts it; for the ASF reader forward kinematics of the rest
//     pose and of an all-ones frame runs.
// Each function returns "" when the contract holds, else what broke.
//
//   std::string broken = slds::fuzz::CheckAsfContract(contents, "fuzz.asf");
//   if (!broken.empty()) std::abort();
#ifndef SLDS_MOCAP_FUZZ_READER_CONTRACTS_H_
#define SLDS_MOCAP_FUZZ_READER_CONTRACTS_H_

#include <string>

#include "slds/mocap/kinematics.h"
#include "slds/mocap/motion.h"
#include "slds/mocap/skeleton.h"

namespace slds {
namespace fuzz {

// "" when message starts with "path line N: " for a positive N.
inline std::string CheckNamesFileAndLine(const std::string& message, const std::string& path) {
  const std::string prefix = path + " line ";
  if (message.rfind(prefix, 0) != 0) return "message does not name the file: " + message;
  size_t i = prefix.size();
  const size_t digits = i;
  while (i < message.size() && message[i] >= '0' && message[i] <= '9') ++i;
  if (i == digits || message[digits] == '0' || message.compare(i, 2, ": ") != 0) {
    return "message does not name the line: " + message;
  }
  return "";
}

inline std::string CheckAsfContract(const std::string& contents, const std::string& path) {
  Skeleton skeleton;
  skeleton.name = "untouched";
  const Status status = ParseAsf(contents, path, &skeleton);
  if (!status.ok()) {
    if (skeleton.name != "untouched" || !skeleton.bones.empty()) {
      return "failed parse changed the output: " + status.message();
    }
    return CheckNamesFileAndLine(status.message(), path);
  }
  const Status valid = skeleton.Validate();
  if (!valid.ok()) return "parsed skeleton is invalid: " + valid.message();
  if (static_cast<int>(skeleton.ChannelNames().size()) != skeleton.NumChannels()) {
    return "channel names and channel count differ";
  }
  // Absurd lengths may overflow to infinity here; that is not a reader error, but the
  // computation must not crash or hit undefined behaviour.
  Pose pose;
  ComputePose(skeleton, Eigen::VectorXd::Zero(skeleton.NumChannels()), &pose);
  ComputePose(skeleton, Eigen::VectorXd::Ones(skeleton.NumChannels()), &pose);
  return "";
}

inline std::string CheckAmcContract(const std::string& contents, const std::string& path,
                                    const Skeleton& skeleton) {
  Motion motion;
  motion.first_frame_number = -7;
  const Status status = ParseAmc(contents, path, skeleton, &motion);
  if (!status.ok()) {
    if (motion.first_frame_number != -7 || motion.num_frames() != 0) {
      return "failed parse changed the output: " + status.message();
    }
    return CheckNamesFileAndLine(status.message(), path);
  }
  const Status valid = motion.Validate(skeleton);
  if (!valid.ok()) return "parsed motion is invalid: " + valid.message();
  if (motion.num_frames() < 1) return "accepted a motion without frames";
  AmcWriteOptions options;
  options.precision = 17;  // Exact for doubles.
  std::string text;
  const Status formatted = FormatAmc(skeleton, motion, options, &text);
  if (!formatted.ok()) return "cannot format a parsed motion: " + formatted.message();
  Motion back;
  const Status reread = ParseAmc(text, "written.amc", skeleton, &back);
  if (!reread.ok()) return "cannot read back a written motion: " + reread.message();
  if (back.values != motion.values || back.first_frame_number != motion.first_frame_number) {
    return "writing and reading back changed the motion";
  }
  JointPositions joints;
  const Status fk = ComputeJointPositions(skeleton, motion, &joints);
  if (!fk.ok()) return "forward kinematics rejected a parsed motion: " + fk.message();
  return "";
}

}  // namespace fuzz
}  // namespace slds

#endif  // SLDS_MOCAP_FUZZ_READER_CONTRACTS_H_
