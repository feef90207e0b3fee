#include "slds/gait/detection_input.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "slds/mocap/contact_reference.h"
#include "slds/mocap/motion.h"
#include "slds/mocap/skeleton.h"
#include "slds/models/file_util.h"
#include "slds/models/sequence_io.h"

namespace slds {
namespace {

// The input's kind: "amc" or "csv" from the extension in any case (.amc; .csv, .tsv,
// .txt), or for a file without an extension from its first kilobyte (an AMC header
// keyword such as :FULLY-SPECIFIED or :DEGREES); "" if neither.
std::string InputKind(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension == ".amc") return "amc";
  if (extension == ".csv" || extension == ".tsv" || extension == ".txt") return "csv";
  if (!extension.empty()) return "";
  std::string contents;
  if (!ReadFileToString(path, &contents).ok()) return "csv";  // the reader says why
  std::string head = contents.substr(0, 1024);
  std::transform(head.begin(), head.end(), head.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const bool amc = head.find(":fully-specified") != std::string::npos ||
                   head.find(":degrees") != std::string::npos ||
                   head.find(":radians") != std::string::npos;
  return amc ? "amc" : "csv";
}

}  // namespace

Status ReadDetectionInput(const DetectionInputOptions& options, DetectionInput* input) {
  if (options.input.empty()) return Status::Error("--input: missing (a .amc or .csv file)");
  DetectionInput result;
  const std::string kind = InputKind(options.input);
  if (kind == "csv") {
    SLDS_RETURN_IF_ERROR(ReadSequenceCsv(options.input, &result.sequence));
    result.sequence.sample_rate_hz = options.sample_rate_hz;
    result.default_channels = result.sequence.channel_names;
  } else if (kind == "amc") {
    if (options.asf.empty()) {
      return Status::Error("--asf: an .amc input needs its skeleton (--asf=SUBJECT.asf)");
    }
    Skeleton skeleton;
    Motion motion;
    SLDS_RETURN_IF_ERROR(ReadAsfAmc(options.asf, options.input, &skeleton, &motion));
    SLDS_RETURN_IF_ERROR(MotionToSequence(skeleton, motion, &result.sequence));
    result.default_channels = {"lfemur.rx", "rfemur.rx", "ltibia.rx", "rtibia.rx"};
    result.is_amc = true;
    ContactReference reference;
    SLDS_RETURN_IF_ERROR(ComputeContactReference(skeleton, motion, ContactReferenceOptions(),
                                                 &reference)
                             .WithContext(options.input));
    result.heel_strikes[0] = reference.Frames(ContactKind::kHeelStrike, Side::kLeft);
    result.heel_strikes[1] = reference.Frames(ContactKind::kHeelStrike, Side::kRight);
    result.toe_offs[0] = reference.Frames(ContactKind::kToeOff, Side::kLeft);
    result.toe_offs[1] = reference.Frames(ContactKind::kToeOff, Side::kRight);
    result.reference_heel_strikes = reference.Frames(ContactKind::kHeelStrike);
    result.reference_toe_offs = reference.Frames(ContactKind::kToeOff);
  } else {
    return Status::Error("--input: expected a .amc, .csv, .tsv or .txt file (or one without "
                         "an extension), got '" + options.input + "'");
  }
  *input = std::move(result);
  return Status::Ok();
}

}  // namespace slds
