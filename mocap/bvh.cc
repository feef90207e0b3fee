#include "slds/mocap/bvh.h"

#include <cmath>
#include <algorithm>
#include <cstdio>
#include <filesystem>

#include <set>

#include "slds/base/enum_names.h"
#include "slds/base/file_util.h"
#include "slds/base/numerics.h"
#include "slds/base/option_checks.h"
#include "slds/base/string_printf.h"
#include "slds/mocap/internal/text_lines.h"
#include "slds/mocap/kinematics.h"

namespace slds {
namespace {

constexpr EnumName<BvhChannel> kChannelNames[] = {
    {BvhChannel::kXposition, "Xposition"}, {BvhChannel::kYposition, "Yposition"},
    {BvhChannel::kZposition, "Zposition"}, {BvhChannel::kXrotation, "Xrotation"},
    {BvhChannel::kYrotation, "Yrotation"}, {BvhChannel::kZrotation, "Zrotation"}};

const char* ChannelName(BvhChannel channel) { return NameOf(kChannelNames, channel, "?"); }

// Case-insensitive: files spell channels "Xrotation", "XROTATION" or "xrotation".
bool ParseChannel(const std::string& token, BvhChannel* channel) {
  const std::string lower = ToLower(token);
  for (const EnumName<BvhChannel>& entry : kChannelNames) {
    if (lower == ToLower(entry.name)) {
      *channel = entry.value;
      return true;
    }
  }
  return false;
}

std::string FormatNumber(double value, int precision) {
  return StringPrintf("%.*g", precision, value);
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


bool IsPosition(BvhChannel c) {
  return c == BvhChannel::kXposition || c == BvhChannel::kYposition || c == BvhChannel::kZposition;
}
int ChannelAxis(BvhChannel c) {
  switch (c) {
    case BvhChannel::kXposition: case BvhChannel::kXrotation: return 0;
    case BvhChannel::kYposition: case BvhChannel::kYrotation: return 1;
    case BvhChannel::kZposition: case BvhChannel::kZrotation: return 2;
  }
  return 0;
}
BvhChannel RotationChannel(int axis) {
  return axis == 0 ? BvhChannel::kXrotation : axis == 1 ? BvhChannel::kYrotation : BvhChannel::kZrotation;
}
BvhChannel PositionChannel(int axis) {
  return axis == 0 ? BvhChannel::kXposition : axis == 1 ? BvhChannel::kYposition : BvhChannel::kZposition;
}
Dof RotationDof(int axis) { return axis == 0 ? Dof::kRx : axis == 1 ? Dof::kRy : Dof::kRz; }
Dof TranslationDof(int axis) { return axis == 0 ? Dof::kTx : axis == 1 ? Dof::kTy : Dof::kTz; }

// The BVH of a skeleton that BvhToSkeleton built: one joint per bone except connectors
// (zero-dof bones whose parent has a zero vector, folded into their children's
// offsets), rotation channels = the bone's dofs reversed, lengths times scale.
Status SourceLayoutBvh(const Skeleton& skeleton, const Motion& motion, double scale,
                       BvhMotion* bvh) {
  const int n = skeleton.num_bones();
  const std::vector<int> offsets = skeleton.ChannelOffsets();
  auto vector_of = [&](int b) -> Eigen::Vector3d {
    return skeleton.bones[b].length * skeleton.bones[b].direction;
  };
  for (int b = 0; b < n; ++b) {
    if (skeleton.bones[b].axis.cwiseAbs().maxCoeff() != 0.0) {
      return Status::Error("bvh: bone '" + skeleton.bones[b].name +
                           "' has a local axis; a skeleton read from a BVH has none");
    }
  }
  std::vector<bool> folded(n, false);
  for (int b = 1; b < n; ++b) {
    const Bone& bone = skeleton.bones[b];
    folded[b] = bone.dofs.empty() && !bone.children.empty() &&
                vector_of(bone.parent).squaredNorm() == 0.0;
  }
  BvhMotion result;
  result.frame_time = 1.0 / motion.sample_rate_hz;
  std::vector<int> joint_of_bone(n, -1);
  std::vector<std::vector<int>> rows;  // Motion row of each channel, per joint.
  // Depth-first order so that FormatBvh can nest the joints.
  std::vector<int> stack = {0};
  while (!stack.empty()) {
    const int b = stack.back();
    stack.pop_back();
    const Bone& bone = skeleton.bones[b];
    for (auto it = bone.children.rbegin(); it != bone.children.rend(); ++it) stack.push_back(*it);
    if (folded[b]) continue;
    BvhJoint joint;
    std::vector<int> joint_rows;
    if (b == 0) {
      joint.name = skeleton.root_name.empty() ? "root" : skeleton.root_name;
      joint.offset = scale * skeleton.root_position;
      for (size_t i = 0; i < bone.dofs.size(); ++i) {
        if (IsRotation(bone.dofs[i])) continue;
        joint.channels.push_back(PositionChannel(DofAxis(bone.dofs[i])));
        joint_rows.push_back(offsets[b] + static_cast<int>(i));
        joint.offset[DofAxis(bone.dofs[i])] = 0.0;  // Absolute positions in the channel.
      }
    } else {
      joint.name = bone.name;
      // Offset from the nearest unfolded ancestor: the vectors along the way.
      Eigen::Vector3d offset = Eigen::Vector3d::Zero();
      int a = bone.parent;
      while (true) {
        offset += vector_of(a);
        if (!folded[a]) break;
        a = skeleton.bones[a].parent;
      }
      joint.parent = joint_of_bone[a];
      joint.offset = scale * offset;
    }
    for (int i = static_cast<int>(bone.dofs.size()) - 1; i >= 0; --i) {
      if (!IsRotation(bone.dofs[i])) continue;
      joint.channels.push_back(RotationChannel(DofAxis(bone.dofs[i])));
      joint_rows.push_back(offsets[b] + i);
    }
    if (bone.children.empty()) {
      joint.has_end_site = true;
      joint.end_site = scale * vector_of(b);
    }
    joint_of_bone[b] = static_cast<int>(result.joints.size());
    result.joints.push_back(joint);
    rows.push_back(joint_rows);
  }
  result.values.resize(result.NumChannels(), motion.num_frames());
  int row = 0;
  for (size_t j = 0; j < result.joints.size(); ++j) {
    for (size_t i = 0; i < rows[j].size(); ++i) {
      const int source = rows[j][i];
      const bool position = IsPosition(result.joints[j].channels[i]);
      const int axis = ChannelAxis(result.joints[j].channels[i]);
      for (int t = 0; t < motion.num_frames(); ++t) {
        const double v = motion.values(source, t);
        result.values(row, t) = position ? scale * (skeleton.root_position[axis] + v) : v;
      }
      ++row;
    }
  }
  *bvh = std::move(result);
  return Status::Ok();
}

// Sample rate of a Frame Time: 1 / frame_time, the nearest integer within 1e-5.
double SampleRate(double frame_time) {
  const double rate = 1.0 / frame_time;
  const double rounded = std::round(rate);
  return rounded > 0.0 && std::abs(rate - rounded) <= 1e-5 * rate ? rounded : rate;
}

}  // namespace

int BvhMotion::NumChannels() const {
  int count = 0;
  for (const BvhJoint& joint : joints) count += static_cast<int>(joint.channels.size());
  return count;
}

bool BvhWriteOptions::IsValid(std::string* error) const {
  if (!(length_scale >= 0.0) || !std::isfinite(length_scale)) {
    return InvalidOption(error, "length_scale must be >= 0 (0: metres)");
  }
  if (precision < 1 || precision > 17) return InvalidOption(error, "precision must be in [1, 17]");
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
  if (skeleton.source == SkeletonSource::kBvh) {
    return SourceLayoutBvh(skeleton, motion, options.length_scale > 0.0 ? options.length_scale : 1.0,
                           bvh);
  }
  const double scale = options.length_scale > 0.0 ? options.length_scale : skeleton.MetresPerUnit();
  BvhMotion result;
  result.frame_time = 1.0 / motion.sample_rate_hz;
  // Joints in parents-first order; bvh index of each bone.
  std::vector<int> joint_of_bone(skeleton.bones.size(), -1);
  for (const int b : skeleton.parents_first) {
    const Bone& bone = skeleton.bones[b];
    BvhJoint joint;
    joint.name = bone.parent < 0 && !skeleton.root_name.empty() ? skeleton.root_name : bone.name;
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

bool BvhSkeletonOptions::IsValid(std::string* error) const {
  if (!(metres_per_unit >= 0.0) || !std::isfinite(metres_per_unit)) {
    return InvalidOption(error, "metres_per_unit must be >= 0 (0: inferred from the body's size)");
  }
  return true;
}

std::string BvhSkeletonSummary::BriefReport() const {
  std::string text = std::to_string(connector_bones) + " connector bones";
  for (const std::string& name : dropped_joints) text += ", dropped identity root " + name;
  text += StringPrintf(", %g m per unit", metres_per_unit);
  if (unit_inferred) text += StringPrintf(" (inferred: body %.1f units)", body_size_units);
  return text + StringPrintf(", %g Hz", sample_rate_hz);
}

namespace {

// The joint tree of a BVH: each joint's first row in BvhMotion::values and its children.
struct BvhTree {
  std::vector<int> first_row;
  std::vector<std::vector<int>> children;
};

Status ReadBvhTree(const BvhMotion& bvh, BvhTree* tree) {
  const int count = static_cast<int>(bvh.joints.size());
  if (count == 0) return Status::Error("bvh: no joints");
  if (bvh.num_frames() < 1) return Status::Error("bvh: no frames (expected at least one)");
  if (bvh.values.rows() != bvh.NumChannels()) return Status::Error("bvh: values do not match channels");
  tree->first_row.assign(count, 0);
  tree->children.assign(count, {});
  for (int j = 0, row = 0; j < count; ++j) {
    tree->first_row[j] = row;
    row += static_cast<int>(bvh.joints[j].channels.size());
    if (j > 0) {
      if (bvh.joints[j].parent < 0 || bvh.joints[j].parent >= j) {
        return Status::Error("bvh: joint '" + bvh.joints[j].name + "' must follow its parent");
      }
      tree->children[bvh.joints[j].parent].push_back(j);
    }
  }
  return Status::Ok();
}

// The first joint that is not a leading identity root; the dropped ones' names are appended.
int SkipIdentityRoots(const BvhMotion& bvh, const BvhTree& tree, std::vector<std::string>* dropped) {
  int root = 0;
  while (true) {
    const BvhJoint& joint = bvh.joints[root];
    bool identity = joint.offset.squaredNorm() == 0.0 && tree.children[root].size() == 1;
    for (size_t i = 0; identity && i < joint.channels.size(); ++i) {
      identity = bvh.values.row(tree.first_row[root] + static_cast<int>(i)).cwiseAbs().maxCoeff() == 0.0;
    }
    if (!identity) break;
    dropped->push_back(joint.name);
    root = tree.children[root][0];
  }
  return root;
}

// Effective offsets: constant position channels of non-root joints replace the offset.
Status EffectiveOffsets(const BvhMotion& bvh, const BvhTree& tree, int root, std::vector<Eigen::Vector3d>* offsets) {
  const int count = static_cast<int>(bvh.joints.size());
  std::vector<Eigen::Vector3d>& offset = *offsets;
  offset.assign(count, Eigen::Vector3d::Zero());  // each set below
  for (int j = 0; j < count; ++j) {
    const BvhJoint& joint = bvh.joints[j];
    offset[j] = joint.offset;
    for (size_t i = 0; i < joint.channels.size(); ++i) {
      if (!IsPosition(joint.channels[i])) continue;
      const auto values = bvh.values.row(tree.first_row[j] + static_cast<int>(i));
      if (j == root) {
        offset[j][ChannelAxis(joint.channels[i])] = 0.0;  // Moves with the channel.
        continue;
      }
      const double first = values(0);
      if ((values.array() - first).abs().maxCoeff() > 1e-9 * (1.0 + std::abs(first))) {
        return Status::Error("bvh: joint '" + joint.name + "' translates (its " +
                             ChannelName(joint.channels[i]) +
                             " channel varies over the clip); only the root joint may");
      }
      offset[j][ChannelAxis(joint.channels[i])] = first;
    }
  }
  return Status::Ok();
}

// Appends bone (a non-root bone) under parent; names holds the names taken so far.
Status AddBvhBone(Bone bone, int parent, std::set<std::string>* names, Skeleton* skeleton) {
  if (bone.name.empty() || !names->insert(bone.name).second) {
    return Status::Error("bvh: joint name '" + bone.name + "' is empty or repeated");
  }
  bone.parent = parent;
  bone.id = skeleton->num_bones();
  const int index = skeleton->num_bones();
  if (parent >= 0) skeleton->bones[parent].children.push_back(index);
  skeleton->bones.push_back(bone);
  skeleton->parents_first.push_back(index);
  return Status::Ok();
}

void SetBoneVector(const Eigen::Vector3d& v, Bone* bone) {
  bone->length = v.norm();
  bone->direction = bone->length > 0.0 ? Eigen::Vector3d(v / bone->length) : Eigen::Vector3d(0, 1, 0);
}

// Joint j's bone without its vector: name and dofs (the root's translations first, then the
// rotation channels in reversed file order); each dof's BVH row is appended to channel_rows.
Status BvhJointBone(const BvhMotion& bvh, const BvhTree& tree, int j, int root, Bone* bone,
                    std::vector<int>* channel_rows) {
  const BvhJoint& joint = bvh.joints[j];
  bone->name = j == root ? "root" : joint.name;
  if (j != root && joint.name == "root") {
    return Status::Error("bvh: joint name 'root' is reserved for the root joint");
  }
  if (j == root) {
    for (size_t i = 0; i < joint.channels.size(); ++i) {
      if (!IsPosition(joint.channels[i])) continue;
      bone->dofs.push_back(TranslationDof(ChannelAxis(joint.channels[i])));
      channel_rows->push_back(tree.first_row[j] + static_cast<int>(i));
    }
  }
  for (int i = static_cast<int>(joint.channels.size()) - 1; i >= 0; --i) {
    if (IsPosition(joint.channels[i])) continue;
    const Dof dof = RotationDof(ChannelAxis(joint.channels[i]));
    if (std::find(bone->dofs.begin(), bone->dofs.end(), dof) != bone->dofs.end()) {
      return Status::Error("bvh: joint '" + joint.name + "' repeats " + ChannelName(joint.channels[i]));
    }
    bone->dofs.push_back(dof);
    channel_rows->push_back(tree.first_row[j] + i);
  }
  return Status::Ok();
}

// The bones of result (source, root name and unit flags set), one per joint from root plus
// the connectors; channel_rows: motion row -> BVH row, in skeleton channel order.
Status BuildBvhBones(const BvhMotion& bvh, const BvhTree& tree, int root, const std::vector<Eigen::Vector3d>& offset,
                     Skeleton* skeleton, std::vector<int>* channel_rows, int* connector_bones) {
  Skeleton& result = *skeleton;
  const int count = static_cast<int>(bvh.joints.size());
  std::vector<int> bone_of_joint(count, -1);
  std::vector<Eigen::Vector3d> raw_vector(count, Eigen::Vector3d::Zero());
  std::set<std::string> names = {"root"};
  // Visit joints depth-first from the root (file order is depth-first).
  std::vector<int> stack = {root};
  while (!stack.empty()) {
    const int j = stack.back();
    stack.pop_back();
    const std::vector<int>& children = tree.children[j];
    for (auto it = children.rbegin(); it != children.rend(); ++it) stack.push_back(*it);
    const BvhJoint& joint = bvh.joints[j];
    Bone bone;
    SLDS_RETURN_IF_ERROR(BvhJointBone(bvh, tree, j, root, &bone, channel_rows));
    // The bone's vector: the one offset all children share (a leaf: its End Site).
    bool shared = j != root;
    if (children.empty()) {
      raw_vector[j] = joint.has_end_site ? joint.end_site : Eigen::Vector3d::Zero();
    } else {
      for (const int c : children) shared = shared && offset[c] == offset[children[0]];
      raw_vector[j] = shared ? offset[children[0]] : Eigen::Vector3d::Zero();
    }
    SetBoneVector(raw_vector[j], &bone);
    int parent = -1;
    if (j != root) {
      const int p = joint.parent;
      parent = bone_of_joint[p];
      // The parent's vector as it was given (length * direction may round differently).
      const bool direct = raw_vector[p] == offset[j];
      if (!direct) {
        // The parent's children differ in offset (its vector is zero): a connector.
        Bone connector;
        connector.name = bvh.joints[p].name + ">" + joint.name;
        if (p == root) connector.name = result.root_name + ">" + joint.name;
        SetBoneVector(offset[j], &connector);
        SLDS_RETURN_IF_ERROR(AddBvhBone(connector, parent, &names, &result));
        parent = result.num_bones() - 1;
        ++*connector_bones;
      }
    }
    if (j == root) {
      bone.id = 0;
      result.bones.push_back(bone);
      result.parents_first.push_back(0);
    } else {
      SLDS_RETURN_IF_ERROR(AddBvhBone(bone, parent, &names, &result));
    }
    bone_of_joint[j] = result.num_bones() - 1;
  }
  return Status::Ok();
}

// The metres per unit of skeleton (length_unit 1) posed by values, from the body's size
// (BvhSkeletonOptions::metres_per_unit = 0); the size goes to summary.
Status InferMetresPerUnit(const Skeleton& skeleton, const Eigen::MatrixXd& values, double* metres_per_unit,
                          BvhSkeletonSummary* summary) {
  const int T = static_cast<int>(values.cols());
  JointPositions joints;
  // MetresPerUnit() = 0.0254 here; divide it out to measure in file units.
  SLDS_RETURN_IF_ERROR(ComputeJointPositions(skeleton, values, &joints));
  std::vector<double> sizes(T);
  for (int t = 0; t < T; ++t) {
    Eigen::Vector3d low = Eigen::Vector3d::Constant(1e300), high = -low;
    for (const Eigen::Matrix3Xd& p : joints.positions) {
      low = low.cwiseMin(p.col(t));
      high = high.cwiseMax(p.col(t));
    }
    sizes[t] = (high - low).maxCoeff() / skeleton.MetresPerUnit();
  }
  const double size = UpperMedian(std::move(sizes));
  summary->body_size_units = size;
  summary->unit_inferred = true;
  const double units[4] = {1.0, 0.01, 0.001, 0.0254};
  int matches = 0;
  for (const double u : units) {
    if (size * u >= 1.0 && size * u <= 2.5) {
      *metres_per_unit = u;
      ++matches;
    }
  }
  if (matches != 1) {
    return Status::Error(
        StringPrintf("bvh: cannot tell the length unit: the body is %.4g units tall, which is "
                     "1.0-2.5 m in %s of m, cm, mm and inches; give the metres per unit",
                     size, matches == 0 ? "none" : "more than one"));
  }
  return Status::Ok();
}

}  // namespace

Status BvhToSkeleton(const BvhMotion& bvh, const BvhSkeletonOptions& options, Skeleton* skeleton,
                     Motion* motion, BvhSkeletonSummary* summary) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("BvhSkeletonOptions: " + error);
  const int T = bvh.num_frames();
  BvhTree tree;
  SLDS_RETURN_IF_ERROR(ReadBvhTree(bvh, &tree));
  BvhSkeletonSummary result_summary;
  const int root = SkipIdentityRoots(bvh, tree, &result_summary.dropped_joints);
  std::vector<Eigen::Vector3d> offset;
  SLDS_RETURN_IF_ERROR(EffectiveOffsets(bvh, tree, root, &offset));
  // Bones.
  Skeleton result;
  result.source = SkeletonSource::kBvh;
  result.root_name = bvh.joints[root].name;
  result.angles_in_degrees = true;
  std::vector<int> channel_rows;  // Motion row -> BVH row, in skeleton channel order.
  SLDS_RETURN_IF_ERROR(
      BuildBvhBones(bvh, tree, root, offset, &result, &channel_rows, &result_summary.connector_bones));
  // Root position: the offset where no channel moves it.
  Eigen::Vector3d root_position = offset[root];
  // Motion.
  Motion result_motion;
  result_motion.values.resize(static_cast<int>(channel_rows.size()), T);
  for (size_t c = 0; c < channel_rows.size(); ++c) {
    result_motion.values.row(static_cast<int>(c)) = bvh.values.row(channel_rows[c]);
  }
  result_motion.sample_rate_hz = SampleRate(bvh.frame_time);
  result_summary.sample_rate_hz = result_motion.sample_rate_hz;
  // Length unit.
  double metres_per_unit = options.metres_per_unit;
  result.root_position = root_position;
  result.length_unit = 1.0;  // Units for the size estimate below.
  result_motion.channel_names = result.ChannelNames();
  SLDS_RETURN_IF_ERROR(result.Validate());
  if (!(metres_per_unit > 0.0)) {
    SLDS_RETURN_IF_ERROR(InferMetresPerUnit(result, result_motion.values, &metres_per_unit, &result_summary));
  }
  result.length_unit = 0.0254 / metres_per_unit;
  result_summary.metres_per_unit = metres_per_unit;
  SLDS_RETURN_IF_ERROR(result_motion.Validate(result));
  *skeleton = std::move(result);
  *motion = std::move(result_motion);
  if (summary != nullptr) *summary = std::move(result_summary);
  return Status::Ok();
}

Status ReadBvhClip(const std::string& path, const BvhSkeletonOptions& options, Skeleton* skeleton,
                   Motion* motion, BvhSkeletonSummary* summary) {
  BvhMotion bvh;
  SLDS_RETURN_IF_ERROR(ReadBvh(path, &bvh));
  Skeleton result;
  Motion result_motion;
  SLDS_RETURN_IF_ERROR(BvhToSkeleton(bvh, options, &result, &result_motion, summary).WithContext(path));
  result.name = std::filesystem::path(path).stem().string();
  *skeleton = std::move(result);
  *motion = std::move(result_motion);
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
          // A position channel replaces that component of the offset.
          case BvhChannel::kXposition: translation[0] = v; break;
          case BvhChannel::kYposition: translation[1] = v; break;
          case BvhChannel::kZposition: translation[2] = v; break;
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
