#include "experiments/common/detection_input.h"

#include <algorithm>

#include "models/sequence_io.h"

namespace slds {
namespace {

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

Status ReadDetectionInput(const DetectionInputOptions& options, DetectionInput* input) {
  if (options.input.empty()) return Status::Error("--input: missing (a .amc or .csv file)");
  DetectionInput result;
  if (EndsWith(options.input, ".csv")) {
    SLDS_RETURN_IF_ERROR(ReadSequenceCsv(options.input, &result.sequence));
    result.sequence.sample_rate_hz = options.sample_rate_hz;
    result.default_channels = result.sequence.channel_names;
  } else if (EndsWith(options.input, ".amc")) {
    if (options.asf.empty()) {
      return Status::Error("--asf: an .amc input needs its skeleton (--asf=SUBJECT.asf)");
    }
    return Status::Error(options.input + ": AMC input needs the mocap reader");
  } else {
    return Status::Error("--input: expected a .amc or .csv file, got '" + options.input + "'");
  }
  *input = std::move(result);
  return Status::Ok();
}

}  // namespace slds
