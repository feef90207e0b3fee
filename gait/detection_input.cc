#include "slds/gait/detection_input.h"

#include <algorithm>

#include "slds/mocap/contact_reference.h"
#include "slds/mocap/motion.h"
#include "slds/mocap/skeleton.h"
#include "slds/models/sequence_io.h"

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
    return Status::Error("--input: expected a .amc or .csv file, got '" + options.input + "'");
  }
  *input = std::move(result);
  return Status::Ok();
}

}  // namespace slds
