#include "slds/mocap/bvh.h"

#include <cmath>
#include <cstdio>

#include "slds/mocap/kinematics.h"
#include "slds/mocap/internal/text_lines.h"
#include "slds/models/file_util.h"

namespace slds {
namespace {

const char* ChannelName(BvhChannel channel) {
  switch (channel) {
    case BvhChannel::kXposition: return "Xposition";
    case BvhChannel::kYposition: return "Yposition";
    case BvhChannel::kZposition: return "Zposition";
    case BvhChannel::kXrotation: return "Xrotation";
    case BvhChannel::kYrotation: return "Yrotation";
    case BvhChannel::kZrotation: return "Zrotation";
  }
  return "?";
}

bool ParseChannel(const std::string& token, BvhChannel* channel) {
  const std::string lower = ToLower(token);
  const BvhChannel all[] = {BvhChannel::kXposition, BvhChannel::kYposition,
                            BvhChannel::kZposition, BvhChannel::kXrotation,
                            BvhChannel::kYrotation, BvhChannel::kZrotation};
  for (const BvhChannel c : all) {
    if (lower == ToLower(ChannelName(c))) {
      *channel = c;
      return true;
    }
  }
  return false;
}

std::string FormatNumber(double value, int precision) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*g", precision, value);
  return buffer;
}

std::string FormatVector(const Eigen::Vector3d& v, int precision) {
  return FormatNumber(v[0], precision) + " " + FormatNumber(v[1], precision) + " " +
         FormatNumber(v[2], precision);
}

// Tokens with the line each came from.
struct Token {
  std::string text;
  int line = 0;
};

class BvhParser {
 public:
  BvhParser(const std::string& path, std::vector<Token> tokens)
      : path_(path), tokens_(std::move(tokens)) {}

  Status Parse(BvhMotion* bvh);

 private:
  Status Error(const std::string& what) const {
    const int line = position_ < tokens_.size() ? tokens_[position_].line
                                                 : (tokens_.empty() ? 1 : tokens_.back().line);
    return Status::Error(AtLine(path_, line) + what);
  }
  bool AtEnd() const { return position_ >= tokens_.size(); }
  const std::string& Peek() const { return tokens_[position_].text; }
  Status Expect(const std::string& keyword) {
    if (AtEnd() || ToLower(Peek()) != ToLower(keyword)) {
      return Error("expected '" + keyword + "', found " +
                   (AtEnd() ? std::string("end of file") : QuoteToken(Peek())));
    }
    ++position_;
    return Status::Ok();
  }
  Status Number(const std::string& what, double* value) {
    if (AtEnd() || !ParseFiniteDouble(Peek(), value)) {
      return Error(what + ": expected a finite number, found " +
                   (AtEnd() ? std::string("end of file") : QuoteToken(Peek())));
    }
    ++position_;
    return Status::Ok();
  }
  Status Vector(const std::string& what, Eigen::Vector3d* v) {
    for (int i = 0; i < 3; ++i) SLDS_RETURN_IF_ERROR(Number(what, &(*v)[i]));
    return Status::Ok();
  }
  Status Joint(int parent, int depth);

  const std::string& path_;
  std::vector<Token> tokens_;
  size_t position_ = 0;
  BvhMotion bvh_;
};

Status BvhParser::Joint(int parent, int depth) {
  if (depth > 200) return Error("hierarchy nested deeper than 200 joints");
  if (AtEnd()) return Error("expected a joint name, found end of file");
  BvhJoint joint;
  joint.name = Peek();
  joint.parent = parent;
  ++position_;
  SLDS_RETURN_IF_ERROR(Expect("{"));
  SLDS_RETURN_IF_ERROR(Expect("OFFSET"));
  SLDS_RETURN_IF_ERROR(Vector("OFFSET", &joint.offset));
  SLDS_RETURN_IF_ERROR(Expect("CHANNELS"));
  int count = 0;
  if (AtEnd() || !ParseInt(Peek(), &count) || count < 0 || count > 6) {
    return Error("CHANNELS: expected a count from 0 to 6");
  }
  ++position_;
  for (int i = 0; i < count; ++i) {
    BvhChannel channel;
    if (AtEnd() || !ParseChannel(Peek(), &channel)) {
      return Error("CHANNELS: expected Xposition ... Zrotation, found " +
                   (AtEnd() ? std::string("end of file") : QuoteToken(Peek())));
    }
    joint.channels.push_back(channel);
    ++position_;
  }
  const int index = static_cast<int>(bvh_.joints.size());
  bvh_.joints.push_back(joint);
  while (true) {
    if (AtEnd()) return Error("joint '" + joint.name + "': expected '}', found end of file");
    const std::string keyword = ToLower(Peek());
    if (keyword == "}") {
      ++position_;
      return Status::Ok();
    }
    if (keyword == "joint") {
      ++position_;
      SLDS_RETURN_IF_ERROR(Joint(index, depth + 1));
    } else if (keyword == "end") {
      ++position_;
      SLDS_RETURN_IF_ERROR(Expect("Site"));
      SLDS_RETURN_IF_ERROR(Expect("{"));
      SLDS_RETURN_IF_ERROR(Expect("OFFSET"));
      Eigen::Vector3d site;
      SLDS_RETURN_IF_ERROR(Vector("End Site OFFSET", &site));
      SLDS_RETURN_IF_ERROR(Expect("}"));
      bvh_.joints[index].has_end_site = true;
      bvh_.joints[index].end_site = site;
    } else {
      return Error("expected JOINT, End Site or '}', found " + QuoteToken(Peek()));
    }
  }
}

Status BvhParser::Parse(BvhMotion* bvh) {
  if (tokens_.empty()) return Status::Error(path_ + ": empty file (expected a BVH hierarchy)");
  SLDS_RETURN_IF_ERROR(Expect("HIERARCHY"));
  SLDS_RETURN_IF_ERROR(Expect("ROOT"));
  SLDS_RETURN_IF_ERROR(Joint(-1, 0));
  SLDS_RETURN_IF_ERROR(Expect("MOTION"));
  SLDS_RETURN_IF_ERROR(Expect("Frames:"));
  int frames = 0;
  if (AtEnd() || !ParseInt(Peek(), &frames) || frames < 0) {
    return Error("Frames: expected a count >= 0");
  }
  ++position_;
  SLDS_RETURN_IF_ERROR(Expect("Frame"));
  SLDS_RETURN_IF_ERROR(Expect("Time:"));
  SLDS_RETURN_IF_ERROR(Number("Frame Time", &bvh_.frame_time));
  if (!(bvh_.frame_time > 0.0)) return Error("Frame Time: expected a positive number");
  const int channels = bvh_.NumChannels();
  const size_t remaining = tokens_.size() - position_;
  if (remaining != static_cast<size_t>(frames) * static_cast<size_t>(channels)) {
    return Error("MOTION: expected " + std::to_string(frames) + " frames of " +
                 std::to_string(channels) + " values, found " + std::to_string(remaining) +
                 " values");
  }
  bvh_.values.resize(channels, frames);
  int last_line = position_ > 0 ? tokens_[position_ - 1].line : 0;
  for (int t = 0; t < frames; ++t) {
    if (channels > 0 && tokens_[position_].line == last_line) {
      return Error("expected frame " + std::to_string(t + 1) + " to start a new line");
    }
    const int line = channels > 0 ? tokens_[position_].line : last_line;
    for (int c = 0; c < channels; ++c) {
      if (tokens_[position_].line != line) {
        return Error("frame " + std::to_string(t + 1) + ": expected " +
                     std::to_string(channels) + " values on one line");
      }
      SLDS_RETURN_IF_ERROR(Number("frame " + std::to_string(t + 1), &bvh_.values(c, t)));
    }
    last_line = line;
  }
  *bvh = std::move(bvh_);
  return Status::Ok();
}

}  // namespace

int BvhMotion::NumChannels() const {
  int count = 0;
  for (const BvhJoint& joint : joints) count += static_cast<int>(joint.channels.size());
  return count;
}

bool BvhWriteOptions::IsValid(std::string* error) const {
  if (!(length_scale >= 0.0) || !std::isfinite(length_scale)) {
    *error = "length_scale must be >= 0 (0: metres)";
    return false;
  }
  if (precision < 1 || precision > 17) {
    *error = "precision must be in [1, 17]";
    return false;
  }
  return true;
}

Eigen::Vector3d EulerZyxAngles(const Eigen::Matrix3d& r) {
  // R = Rz(z) Ry(y) Rx(x): R(2,0) = -sin y, R(2,1) = cos y sin x, R(2,2) = cos y cos x,
  // R(1,0) = sin z cos y, R(0,0) = cos z cos y.
  const double sy = std::max(-1.0, std::min(1.0, -r(2, 0)));
  const double y = std::asin(sy);
  const double cy = std::sqrt(r(2, 1) * r(2, 1) + r(2, 2) * r(2, 2));
  if (cy > 1e-12) {
    return Eigen::Vector3d(std::atan2(r(2, 1), r(2, 2)), std::atan2(sy, cy),
                           std::atan2(r(1, 0), r(0, 0)));
  }
  // Gimbal lock (y = +-90 degrees): only x -+ z is defined; put it all in x.
  const double x = std::atan2(sy > 0 ? r(0, 1) : -r(0, 1), r(1, 1));
  return Eigen::Vector3d(x, y, 0.0);
}

Status MotionToBvh(const Skeleton& skeleton, const Motion& motion, const BvhWriteOptions& options,
                   BvhMotion* bvh) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("BvhWriteOptions: " + error);
  SLDS_RETURN_IF_ERROR(motion.Validate(skeleton));
  SLDS_RETURN_IF_ERROR(skeleton.Validate());
  const double scale = options.length_scale > 0.0 ? options.length_scale : skeleton.MetresPerUnit();
  BvhMotion result;
  result.frame_time = 1.0 / motion.sample_rate_hz;
  // Joints in parents-first order; bvh index of each bone.
  std::vector<int> joint_of_bone(skeleton.bones.size(), -1);
  for (const int b : skeleton.parents_first) {
    const Bone& bone = skeleton.bones[b];
    BvhJoint joint;
    joint.name = bone.name;
    if (bone.parent >= 0) {
      const Bone& parent = skeleton.bones[bone.parent];
      joint.parent = joint_of_bone[bone.parent];
      joint.offset = scale * parent.length * parent.direction;
    } else {
      joint.channels = {BvhChannel::kXposition, BvhChannel::kYposition, BvhChannel::kZposition};
    }
    joint.channels.insert(joint.channels.end(), {BvhChannel::kZrotation, BvhChannel::kYrotation,
                                                 BvhChannel::kXrotation});
    if (bone.children.empty()) {
      joint.has_end_site = true;
      joint.end_site = scale * bone.length * bone.direction;
    }
    joint_of_bone[b] = static_cast<int>(result.joints.size());
    result.joints.push_back(joint);
  }
  // The BVH is written in depth-first order, which parents_first already is.
  result.values.resize(result.NumChannels(), motion.num_frames());
  Pose pose;
  for (int t = 0; t < motion.num_frames(); ++t) {
    ComputePose(skeleton, motion.values.col(t), &pose);
    int row = 0;
    for (const int b : skeleton.parents_first) {
      const Bone& bone = skeleton.bones[b];
      const Eigen::Matrix3d local =
          bone.parent < 0 ? pose.rotation[b]
                          : Eigen::Matrix3d(pose.rotation[bone.parent].transpose() *
                                            pose.rotation[b]);
      if (bone.parent < 0) {
        // The root joint sits at the root's position (its OFFSET is zero).
        result.values.block<3, 1>(row, t) = pose.end[b] / skeleton.MetresPerUnit() * scale;
        row += 3;
      }
      const Eigen::Vector3d xyz = EulerZyxAngles(local) * (180.0 / M_PI);
      result.values(row++, t) = xyz[2];
      result.values(row++, t) = xyz[1];
      result.values(row++, t) = xyz[0];
    }
  }
  *bvh = std::move(result);
  return Status::Ok();
}

Status FormatBvh(const BvhMotion& bvh, int precision, std::string* text) {
  if (bvh.joints.empty()) return Status::Error("bvh: no joints");
  std::string out = "HIERARCHY\n";
  // Depth-first: joints are stored parents first in depth-first order, so a joint's
  // subtree ends at the next joint whose parent is not inside it.
  std::vector<int> depth(bvh.joints.size(), 0);
  std::vector<int> open;  // Stack of open joints.
  auto close_to = [&](int parent) {
    while (!open.empty() && open.back() != parent) {
      const int j = open.back();
      open.pop_back();
      const std::string indent(2 * depth[j], ' ');
      if (bvh.joints[j].has_end_site) {
        out += indent + "  End Site\n" + indent + "  {\n" + indent + "    OFFSET " +
               FormatVector(bvh.joints[j].end_site, precision) + "\n" + indent + "  }\n";
      }
      out += indent + "}\n";
    }
  };
  for (size_t j = 0; j < bvh.joints.size(); ++j) {
    const BvhJoint& joint = bvh.joints[j];
    if (j == 0 && joint.parent != -1) return Status::Error("bvh: the first joint must be the root");
    if (j > 0 && (joint.parent < 0 || joint.parent >= static_cast<int>(j))) {
      return Status::Error("bvh: joint '" + joint.name + "' must follow its parent");
    }
    close_to(joint.parent);
    if (joint.parent >= 0 && (open.empty() || open.back() != joint.parent)) {
      return Status::Error("bvh: joints are not in depth-first order at '" + joint.name + "'");
    }
    depth[j] = joint.parent < 0 ? 0 : depth[joint.parent] + 1;
    const std::string indent(2 * depth[j], ' ');
    out += indent + (joint.parent < 0 ? "ROOT " : "JOINT ") + joint.name + "\n";
    out += indent + "{\n";
    out += indent + "  OFFSET " + FormatVector(joint.offset, precision) + "\n";
    out += indent + "  CHANNELS " + std::to_string(joint.channels.size());
    for (const BvhChannel c : joint.channels) out += std::string(" ") + ChannelName(c);
    out += "\n";
    open.push_back(static_cast<int>(j));
  }
  close_to(-1);
  out += "MOTION\n";
  out += "Frames: " + std::to_string(bvh.num_frames()) + "\n";
  out += "Frame Time: " + FormatNumber(bvh.frame_time, precision) + "\n";
  if (bvh.values.rows() != bvh.NumChannels()) return Status::Error("bvh: values do not match channels");
  for (int t = 0; t < bvh.num_frames(); ++t) {
    for (int c = 0; c < bvh.values.rows(); ++c) {
      if (c > 0) out += ' ';
      out += FormatNumber(bvh.values(c, t), precision);
    }
    out += "\n";
  }
  *text = std::move(out);
  return Status::Ok();
}

Status WriteBvh(const std::string& path, const Skeleton& skeleton, const Motion& motion,
                const BvhWriteOptions& options) {
  BvhMotion bvh;
  SLDS_RETURN_IF_ERROR(MotionToBvh(skeleton, motion, options, &bvh).WithContext(path));
  std::string text;
  SLDS_RETURN_IF_ERROR(FormatBvh(bvh, options.precision, &text).WithContext(path));
  return WriteFileAtomically(path, text);
}

Status ParseBvh(const std::string& contents, const std::string& path, BvhMotion* bvh) {
  std::vector<TextLine> lines;
  SLDS_RETURN_IF_ERROR(SplitTextLines(contents, path, &lines));
  std::vector<Token> tokens;
  for (const TextLine& line : lines) {
    for (std::string& token : SplitTokens(line.text)) tokens.push_back(Token{token, line.number});
  }
  BvhParser parser(path, std::move(tokens));
  return parser.Parse(bvh);
}

Status ReadBvh(const std::string& path, BvhMotion* bvh) {
  std::string contents;
  SLDS_RETURN_IF_ERROR(ReadTextFileToString(path, &contents));
  return ParseBvh(contents, path, bvh);
}

void ComputeBvhPositions(const BvhMotion& bvh, std::vector<Eigen::Matrix3Xd>* joints,
                         std::vector<Eigen::Matrix3Xd>* end_sites) {
  const int n = bvh.num_frames();
  const size_t count = bvh.joints.size();
  joints->assign(count, Eigen::Matrix3Xd(3, n));
  end_sites->assign(count, Eigen::Matrix3Xd(3, 0));
  for (size_t j = 0; j < count; ++j) {
    if (bvh.joints[j].has_end_site) (*end_sites)[j].resize(3, n);
  }
  std::vector<Eigen::Matrix3d> global(count);
  for (int t = 0; t < n; ++t) {
    int row = 0;
    for (size_t j = 0; j < count; ++j) {
      const BvhJoint& joint = bvh.joints[j];
      Eigen::Vector3d translation = joint.offset;
      Eigen::Matrix3d local = Eigen::Matrix3d::Identity();
      for (const BvhChannel c : joint.channels) {
        const double v = bvh.values(row++, t);
        switch (c) {
          case BvhChannel::kXposition: translation[0] += v; break;
          case BvhChannel::kYposition: translation[1] += v; break;
          case BvhChannel::kZposition: translation[2] += v; break;
          case BvhChannel::kXrotation: local = local * AxisRotation(0, v * M_PI / 180.0); break;
          case BvhChannel::kYrotation: local = local * AxisRotation(1, v * M_PI / 180.0); break;
          case BvhChannel::kZrotation: local = local * AxisRotation(2, v * M_PI / 180.0); break;
        }
      }
      if (joint.parent < 0) {
        (*joints)[j].col(t) = translation;
        global[j] = local;
      } else {
        (*joints)[j].col(t) = (*joints)[joint.parent].col(t) + global[joint.parent] * translation;
        global[j] = global[joint.parent] * local;
      }
      if (joint.has_end_site) {
        (*end_sites)[j].col(t) = (*joints)[j].col(t) + global[j] * joint.end_site;
      }
    }
  }
}

}  // namespace slds
