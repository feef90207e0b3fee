#include "slds/mocap/motion.h"

#include <climits>
#include <cmath>
#include <cstdio>
#include <map>

#include "slds/base/file_util.h"
#include "slds/base/option_checks.h"
#include "slds/mocap/internal/text_lines.h"

namespace slds {

// Bound on every AMC value, degrees or length units (docs/robustness.md).
constexpr double kMaxAmcMagnitude = 1e6;

Status Motion::Validate(const Skeleton& skeleton) const {
  if (channel_names != skeleton.ChannelNames()) {
    return Status::Error("motion: channels differ from the skeleton's (expected " +
                         std::to_string(skeleton.NumChannels()) +
                         " channels in skeleton order)");
  }
  if (values.rows() != static_cast<int>(channel_names.size())) {
    return Status::Error("motion: values has " + std::to_string(values.rows()) +
                         " rows for " + std::to_string(channel_names.size()) + " channels");
  }
  if (!values.allFinite()) return Status::Error("motion: values must be finite");
  if (static_cast<long long>(first_frame_number) + num_frames() - 1 > INT_MAX) {
    return Status::Error("motion: frame numbers from first_frame_number " +
                         std::to_string(first_frame_number) + " overflow an int");
  }
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz)) {
    return Status::Error("motion: sample_rate_hz must be positive");
  }
  return Status::Ok();
}

namespace {

// The state of an AMC parse: the frames read so far and where each came from.
class AmcParser {
 public:
  AmcParser(const std::string& path, const Skeleton& skeleton)
      : path_(path), skeleton_(skeleton), offsets_(skeleton.ChannelOffsets()),
        num_channels_(skeleton.NumChannels()), radians_(!skeleton.angles_in_degrees) {
    for (int b = 0; b < skeleton.num_bones(); ++b) bone_of_name_[skeleton.bones[b].name] = b;
    for (const Bone& bone : skeleton.bones) bones_with_dofs_ += bone.dofs.empty() ? 0 : 1;
  }

  // One line's tokens (not empty, not a comment).
  Status ParseLine(const TextLine& line, const std::vector<std::string>& tokens) {
    if (tokens[0][0] == ':') return Keyword(line, tokens[0]);
    int number = 0;
    if (tokens.size() == 1 && ParseInt(tokens[0], &number)) return FrameNumber(line, number);
    return BoneValues(line, tokens);
  }

  // Checks that the frame just read has every bone with dofs.
  Status CheckFrame(bool last) const {
    if (frame_count_ == 0) return Status::Ok();
    for (int b = 0; b < skeleton_.num_bones(); ++b) {
      if (skeleton_.bones[b].dofs.empty() || bone_line_[b] > 0) continue;
      const std::string what = last ? "truncated last frame " : "frame ";
      return Status::Error(AtLine(path_, frame_line_) + what + std::to_string(previous_frame_) +
                           ": missing bone '" + skeleton_.bones[b].name + "' (expected all " +
                           std::to_string(bones_with_dofs_) + " bones with dofs)");
    }
    return Status::Ok();
  }

  int frame_count() const { return frame_count_; }

  Motion TakeMotion() const {
    Motion result;
    result.channel_names = skeleton_.ChannelNames();
    result.values = Eigen::Map<const Eigen::MatrixXd>(values_.data(), num_channels_, frame_count_);
    result.first_frame_number = first_frame_;
    return result;
  }

 private:
  Status Keyword(const TextLine& line, const std::string& token) {
    if (frame_count_ > 0) {
      return Status::Error(AtLine(path_, line.number) + "keyword " + QuoteToken(token) +
                           " after the first frame (expected a bone or frame number)");
    }
    const std::string keyword = ToLower(token);
    if (keyword == ":degrees") {
      radians_ = false;
    } else if (keyword == ":radians") {
      radians_ = true;
    } else if (keyword != ":fully-specified") {
      return Status::Error(AtLine(path_, line.number) + "unknown keyword " + QuoteToken(token) +
                           " (expected :FULLY-SPECIFIED, :DEGREES or :RADIANS)");
    }
    return Status::Ok();
  }

  Status FrameNumber(const TextLine& line, int number) {
    SLDS_RETURN_IF_ERROR(CheckFrame(/*last=*/false));
    const auto seen = frame_lines_.find(number);
    if (seen != frame_lines_.end()) {
      return Status::Error(AtLine(path_, line.number) + "duplicate frame number " +
                           std::to_string(number) + " (first at line " +
                           std::to_string(seen->second) + ")");
    }
    // In 64 bits: the frame after INT_MAX must not overflow.
    const long long expected_number = static_cast<long long>(previous_frame_) + 1;
    if (frame_count_ > 0 && number != expected_number) {
      // Refused, not filled: a missing frame has no measured pose, and filling
      // (repeating or interpolating) would invent motion and shift every contact.
      return Status::Error(AtLine(path_, line.number) + "expected frame number " +
                           std::to_string(expected_number) + ", found " +
                           std::to_string(number) +
                           (number > expected_number
                                ? " (" + std::to_string(number - expected_number) +
                                      " frames missing; refusing, not filling: AMC frames "
                                      "must be consecutive)"
                                : std::string()));
    }
    if (frame_count_ == 0) first_frame_ = number;
    frame_lines_[number] = line.number;
    previous_frame_ = number;
    frame_line_ = line.number;
    ++frame_count_;
    values_.resize(values_.size() + num_channels_, 0.0);
    bone_line_.assign(skeleton_.bones.size(), 0);
    return Status::Ok();
  }

  Status BoneValues(const TextLine& line, const std::vector<std::string>& tokens) {
    const auto it = bone_of_name_.find(tokens[0]);
    if (frame_count_ == 0) {
      return Status::Error(AtLine(path_, line.number) + "expected a frame number, found " +
                           QuoteToken(tokens[0]));
    }
    if (it == bone_of_name_.end()) {
      return Status::Error(AtLine(path_, line.number) + "unknown bone " + QuoteToken(tokens[0]) +
                           " (not in the ASF skeleton)");
    }
    const int b = it->second;
    const Bone& bone = skeleton_.bones[b];
    if (bone_line_[b] > 0) {
      return Status::Error(AtLine(path_, line.number) + "bone '" + bone.name +
                           "' appears twice in frame " + std::to_string(previous_frame_) +
                           " (first at line " + std::to_string(bone_line_[b]) + ")");
    }
    bone_line_[b] = line.number;
    const size_t expected = bone.dofs.size();
    if (tokens.size() - 1 != expected) {
      return Status::Error(AtLine(path_, line.number) + "bone '" + bone.name + "': expected " +
                           std::to_string(expected) + " values, found " +
                           std::to_string(tokens.size() - 1));
    }
    double* column = values_.data() + values_.size() - num_channels_;
    for (size_t i = 0; i < expected; ++i) {
      double value;
      SLDS_RETURN_IF_ERROR(BoneValue(line, bone, i, tokens[i + 1], &value));
      column[offsets_[b] + i] = value;
    }
    return Status::Ok();
  }

  // Value i of bone, in degrees (or length units).
  Status BoneValue(const TextLine& line, const Bone& bone, size_t i, const std::string& token, double* out) const {
    double value;
    if (!ParseFiniteDouble(token, &value)) {
      return Status::Error(AtLine(path_, line.number) + "bone '" + bone.name + "' value " +
                           std::to_string(i + 1) + ": expected a finite number, found " +
                           QuoteToken(token));
    }
    if (radians_ && IsRotation(bone.dofs[i])) {
      value *= 180.0 / M_PI;
      if (!std::isfinite(value)) {  // Above about 3e306 rad the degrees overflow.
        return Status::Error(AtLine(path_, line.number) + "bone '" + bone.name + "' value " +
                             std::to_string(i + 1) + ": " + QuoteToken(token) +
                             " radians overflows in degrees (expected an angle)");
      }
    }
    // Angles (degrees) and root translations (ASF length units) beyond 1e6 make
    // forward kinematics and every squared error downstream overflow or lose all
    // precision (docs/robustness.md); real motion stays below 1e4.
    if (std::abs(value) > kMaxAmcMagnitude) {
      return Status::Error(AtLine(path_, line.number) + "bone '" + bone.name + "' value " +
                           std::to_string(i + 1) + ": " + QuoteToken(token) +
                           " is out of range (expected |value| <= 1e6 degrees or length "
                           "units)");
    }
    *out = value;
    return Status::Ok();
  }

  const std::string& path_;
  const Skeleton& skeleton_;
  const std::vector<int> offsets_;
  const int num_channels_;
  std::map<std::string, int> bone_of_name_;
  int bones_with_dofs_ = 0;
  bool radians_;
  std::vector<double> values_;  // Frame-major.
  std::vector<int> bone_line_;  // Line where each bone appeared in the current frame.
  int frame_count_ = 0, first_frame_ = 0, frame_line_ = 0, previous_frame_ = 0;
  std::map<int, int> frame_lines_;  // Frame number -> line.
};

}  // namespace

Status ParseAmc(const std::string& contents, const std::string& path,
                const Skeleton& skeleton, Motion* motion) {
  std::vector<TextLine> lines;
  SLDS_RETURN_IF_ERROR(SplitTextLines(contents, path, &lines));
  AmcParser parser(path, skeleton);
  bool any_content = false;
  for (const TextLine& line : lines) {
    const std::vector<std::string> tokens = SplitTokens(line.text);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    any_content = true;
    SLDS_RETURN_IF_ERROR(parser.ParseLine(line, tokens));
  }
  if (!any_content) {
    return Status::Error(AtLine(path, lines.empty() ? 1 : lines.back().number) +
                         "empty file (expected an AMC motion: header and frames)");
  }
  if (parser.frame_count() == 0) {
    return Status::Error(AtLine(path, lines.back().number) +
                         "no frames (expected a frame number after the header)");
  }
  SLDS_RETURN_IF_ERROR(parser.CheckFrame(/*last=*/true));
  *motion = parser.TakeMotion();
  return Status::Ok();
}

Status ReadAmc(const std::string& path, const Skeleton& skeleton, Motion* motion) {
  std::string contents;
  SLDS_RETURN_IF_ERROR(ReadFileToString(path, &contents));
  return ParseAmc(contents, path, skeleton, motion);
}

Status ReadAsfAmc(const std::string& asf_path, const std::string& amc_path, Skeleton* skeleton,
                  Motion* motion) {
  Skeleton read_skeleton;
  Motion read_motion;
  SLDS_RETURN_IF_ERROR(ReadAsf(asf_path, &read_skeleton));
  SLDS_RETURN_IF_ERROR(ReadAmc(amc_path, read_skeleton, &read_motion));
  *skeleton = std::move(read_skeleton);
  *motion = std::move(read_motion);
  return Status::Ok();
}

bool AmcWriteOptions::IsValid(std::string* error) const {
  if (precision < 1 || precision > 17) return InvalidOption(error, "precision must be in [1, 17]");
  if (header_comment.find('\n') != std::string::npos ||
      (!header_comment.empty() && header_comment[0] != '#')) {
    return InvalidOption(error, "header_comment must be one line starting with '#'");
  }
  return true;
}

Status FormatAmc(const Skeleton& skeleton, const Motion& motion, const AmcWriteOptions& options,
                 std::string* text) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("AmcWriteOptions: " + error);
  SLDS_RETURN_IF_ERROR(motion.Validate(skeleton));
  const std::string eol = options.crlf ? "\r\n" : "\n";
  std::string out;
  if (!options.header_comment.empty()) out += options.header_comment + eol;
  out += ":FULLY-SPECIFIED" + eol;
  out += (options.radians ? ":RADIANS" : ":DEGREES") + eol;
  const std::vector<int> offsets = skeleton.ChannelOffsets();
  char buffer[64];
  for (int t = 0; t < motion.num_frames(); ++t) {
    out += std::to_string(motion.first_frame_number + t) + eol;
    for (int b = 0; b < skeleton.num_bones(); ++b) {
      const Bone& bone = skeleton.bones[b];
      if (bone.dofs.empty()) continue;
      out += bone.name;
      for (size_t i = 0; i < bone.dofs.size(); ++i) {
        double value = motion.values(offsets[b] + static_cast<int>(i), t);
        if (options.radians && IsRotation(bone.dofs[i])) value *= M_PI / 180.0;
        std::snprintf(buffer, sizeof(buffer), " %.*g", options.precision, value);
        out += buffer;
      }
      out += eol;
    }
  }
  *text = std::move(out);
  return Status::Ok();
}

Status WriteAmc(const std::string& path, const Skeleton& skeleton, const Motion& motion,
                const AmcWriteOptions& options) {
  std::string text;
  SLDS_RETURN_IF_ERROR(FormatAmc(skeleton, motion, options, &text).WithContext(path));
  return WriteFileAtomically(path, text);
}

Status MotionToSequence(const Skeleton& skeleton, const Motion& motion, Sequence* sequence) {
  SLDS_RETURN_IF_ERROR(motion.Validate(skeleton));
  Sequence result;
  result.samples = motion.values;
  result.channel_names = motion.channel_names;
  result.sample_rate_hz = motion.sample_rate_hz;
  *sequence = std::move(result);
  return Status::Ok();
}

Status SequenceToMotion(const Skeleton& skeleton, const Sequence& sequence, Motion* motion) {
  const std::vector<std::string> names = skeleton.ChannelNames();
  Motion result;
  result.channel_names = names;
  result.values.resize(static_cast<int>(names.size()), sequence.num_frames());
  for (size_t c = 0; c < names.size(); ++c) {
    const int index = sequence.ChannelIndex(names[c]);
    if (index < 0) {
      return Status::Error("sequence: missing channel '" + names[c] +
                           "' (expected every skeleton channel)");
    }
    result.values.row(static_cast<int>(c)) = sequence.samples.row(index);
  }
  result.sample_rate_hz = sequence.sample_rate_hz;
  SLDS_RETURN_IF_ERROR(result.Validate(skeleton).WithContext("sequence"));
  *motion = std::move(result);
  return Status::Ok();
}

}  // namespace slds
