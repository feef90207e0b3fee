#include "slds/mocap/skeleton.h"

#include <cctype>
#include <cmath>
#include <map>
#include <set>
#include <utility>

#include "slds/base/enum_names.h"
#include "slds/base/file_util.h"
#include "slds/mocap/internal/text_lines.h"

namespace slds {
namespace {

// Bound on every ASF number (docs/robustness.md).
constexpr double kMaxAsfMagnitude = 1e6;
constexpr int kMaxAsfBones = 1000;

// "xyz" -> "XYZ"; true when the result is a permutation of XYZ.
bool ParseAxisOrder(const std::string& token, std::string* order) {
  std::string upper = token;
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (upper.size() != 3 ||
      std::set<char>(upper.begin(), upper.end()) != std::set<char>{'X', 'Y', 'Z'}) {
    return false;
  }
  *order = upper;
  return true;
}

}  // namespace

constexpr EnumName<Dof> kDofNames[] = {{Dof::kTx, "tx"}, {Dof::kTy, "ty"}, {Dof::kTz, "tz"},
                                       {Dof::kRx, "rx"}, {Dof::kRy, "ry"}, {Dof::kRz, "rz"}};

const char* DofName(Dof dof) { return NameOf(kDofNames, dof, "?"); }

bool ParseDof(const std::string& token, Dof* dof) {
  return ParseName(kDofNames, ToLower(token), dof);  // ASF and BVH spell dofs in any case
}

int Skeleton::BoneIndex(const std::string& name) const {
  for (int b = 0; b < num_bones(); ++b) {
    if (bones[b].name == name) return b;
  }
  if (!bones.empty() && !root_name.empty() && name == root_name) return 0;
  return -1;
}

std::vector<std::string> Skeleton::ChannelNames() const {
  std::vector<std::string> names;
  for (const Bone& bone : bones) {
    for (const Dof dof : bone.dofs) names.push_back(bone.name + "." + DofName(dof));
  }
  return names;
}

int Skeleton::NumChannels() const {
  int count = 0;
  for (const Bone& bone : bones) count += static_cast<int>(bone.dofs.size());
  return count;
}

std::vector<int> Skeleton::ChannelOffsets() const {
  std::vector<int> offsets;
  int count = 0;
  for (const Bone& bone : bones) {
    offsets.push_back(count);
    count += static_cast<int>(bone.dofs.size());
  }
  return offsets;
}

Status Skeleton::Validate() const {
  if (bones.empty() || bones[0].name != "root" || bones[0].parent != -1) {
    return Status::Error("skeleton: bones[0] must be the root (name 'root', no parent)");
  }
  if (!(length_unit > 0.0) || !std::isfinite(length_unit)) {
    return Status::Error("skeleton: length_unit must be positive");
  }
  std::set<std::string> names;
  for (int b = 0; b < num_bones(); ++b) {
    const Bone& bone = bones[b];
    if (bone.name.empty() || !names.insert(bone.name).second) {
      return Status::Error("skeleton: bone " + std::to_string(b) +
                           " has an empty or repeated name '" + bone.name + "'");
    }
    if (b > 0 && (bone.parent < 0 || bone.parent >= num_bones() || bone.parent == b)) {
      return Status::Error("skeleton: bone '" + bone.name + "' has no valid parent");
    }
    if (!bone.limits.empty() && bone.limits.size() != bone.dofs.size()) {
      return Status::Error("skeleton: bone '" + bone.name + "' has " +
                           std::to_string(bone.limits.size()) + " limits for " +
                           std::to_string(bone.dofs.size()) + " dofs");
    }
    if (!bone.direction.allFinite() || !bone.axis.allFinite() ||
        !std::isfinite(bone.length) || bone.length < 0.0) {
      return Status::Error("skeleton: bone '" + bone.name +
                           "' has a non-finite direction/axis or a negative length");
    }
    std::string order;
    if (!ParseAxisOrder(bone.axis_order, &order) || order != bone.axis_order) {
      return Status::Error("skeleton: bone '" + bone.name + "' has axis order '" +
                           bone.axis_order + "' (expected a permutation of XYZ)");
    }
    std::set<Dof> seen;
    for (const Dof dof : bone.dofs) {
      if (!seen.insert(dof).second) {
        return Status::Error("skeleton: bone '" + bone.name + "' repeats dof " +
                             DofName(dof));
      }
      if (b > 0 && !IsRotation(dof)) {
        return Status::Error("skeleton: bone '" + bone.name + "' has translation dof " +
                             DofName(dof) + " (only the root may translate)");
      }
    }
  }
  if (static_cast<int>(parents_first.size()) != num_bones()) {
    return Status::Error("skeleton: parents_first must list every bone once");
  }
  std::vector<bool> placed(bones.size(), false);
  for (const int b : parents_first) {
    if (b < 0 || b >= num_bones() || placed[b] || (b > 0 && !placed[bones[b].parent])) {
      return Status::Error("skeleton: parents_first is not a parents-before-children order");
    }
    placed[b] = true;
  }
  return Status::Ok();
}

namespace {

// The parser state for one ASF file.
class AsfParser {
 public:
  AsfParser(const std::string& path, const std::vector<TextLine>& lines)
      : path_(path), lines_(lines) {}

  Status Parse(Skeleton* skeleton);

 private:
  Status Error(int line, const std::string& what) const {
    return Status::Error(AtLine(path_, line) + what);
  }
  Status ParseNumbers(const TextLine& line, const std::vector<std::string>& tokens,
                      size_t first, size_t count, const std::string& field,
                      std::vector<double>* values) const;
  Status ParseUnits(const TextLine& line, const std::vector<std::string>& tokens);
  Status ParseRoot(const TextLine& line, const std::vector<std::string>& tokens);
  Status ParseBoneLine(const TextLine& line, const std::vector<std::string>& tokens);
  Status FinishBone(const TextLine& line);
  Status ParseHierarchyLine(const TextLine& line, const std::vector<std::string>& tokens);
  Status Finish(int last_line);
  double AngleToRadians(double value) const {
    return skeleton_.angles_in_degrees ? value * M_PI / 180.0 : value;
  }

  const std::string& path_;
  const std::vector<TextLine>& lines_;
  Skeleton skeleton_;
  Eigen::Vector3d root_orientation_ = Eigen::Vector3d::Zero();  // ASF angle unit.
  bool root_orientation_given_ = false;
  bool root_order_given_ = false;
  bool seen_bonedata_ = false;
  bool seen_hierarchy_ = false;
  bool hierarchy_open_ = false;
  bool hierarchy_closed_ = false;
  // The bone being read (inside begin ... end of :bonedata).
  bool in_bone_ = false;
  int bone_begin_line_ = 0;
  Bone bone_;
  bool bone_has_direction_ = false, bone_has_length_ = false, bone_has_axis_ = false;
  Eigen::Vector3d bone_axis_raw_ = Eigen::Vector3d::Zero();
  int bone_dof_line_ = 0;       // Line of the bone's "dof" line, 0 before it.
  size_t limits_expected_ = 0;  // Remaining "(min max)" pairs after a limits line.
  std::map<std::string, int> bone_lines_;   // name -> line of its "name" field.
  std::map<int, int> parent_lines_;         // bone index -> hierarchy line naming it.
};

Status AsfParser::ParseNumbers(const TextLine& line, const std::vector<std::string>& tokens,
                               size_t first, size_t count, const std::string& field,
                               std::vector<double>* values) const {
  if (tokens.size() < first + count) {
    return Error(line.number, field + ": expected " + std::to_string(count) +
                                  " numbers, found " + std::to_string(tokens.size() - first));
  }
  values->resize(count);
  for (size_t i = 0; i < count; ++i) {
    if (!ParseFiniteDouble(tokens[first + i], &(*values)[i])) {
      return Error(line.number, field + ": expected a finite number, found " +
                                    QuoteToken(tokens[first + i]));
    }
    // Lengths, offsets and angles beyond this overflow forward kinematics downstream
    // (docs/robustness.md); no skeleton comes near it.
    if (std::abs((*values)[i]) > kMaxAsfMagnitude) {
      return Error(line.number, field + ": " + QuoteToken(tokens[first + i]) +
                                    " is out of range (expected |value| <= 1e6)");
    }
  }
  return Status::Ok();
}

Status AsfParser::ParseUnits(const TextLine& line, const std::vector<std::string>& tokens) {
  const std::string key = ToLower(tokens[0]);
  if (tokens.size() != 2) {
    return Error(line.number, ":units " + key + ": expected one value");
  }
  if (key == "angle") {
    const std::string unit = ToLower(tokens[1]);
    if (unit == "deg" || unit == "degree" || unit == "degrees") {
      skeleton_.angles_in_degrees = true;
    } else if (unit == "rad" || unit == "radian" || unit == "radians") {
      skeleton_.angles_in_degrees = false;
    } else {
      return Error(line.number, ":units angle: expected deg or rad, found " +
                                    QuoteToken(tokens[1]));
    }
    return Status::Ok();
  }
  std::vector<double> value;
  SLDS_RETURN_IF_ERROR(ParseNumbers(line, tokens, 1, 1, ":units " + key, &value));
  if (key == "mass") {
    skeleton_.mass_unit = value[0];
  } else if (key == "length") {
    if (!(value[0] > 0.0)) return Error(line.number, ":units length: expected a positive number");
    skeleton_.length_unit = value[0];
  } else {
    return Error(line.number, ":units: expected mass, length or angle, found " +
                                  QuoteToken(tokens[0]));
  }
  return Status::Ok();
}

Status AsfParser::ParseRoot(const TextLine& line, const std::vector<std::string>& tokens) {
  const std::string key = ToLower(tokens[0]);
  Bone& root = skeleton_.bones[0];
  if (key == "order") {
    root.dofs.clear();
    for (size_t i = 1; i < tokens.size(); ++i) {
      Dof dof;
      if (!ParseDof(tokens[i], &dof)) {
        return Error(line.number, ":root order: expected TX TY TZ RX RY RZ, found " +
                                      QuoteToken(tokens[i]));
      }
      for (const Dof other : root.dofs) {
        if (other == dof) return Error(line.number, ":root order: repeats " + tokens[i]);
      }
      root.dofs.push_back(dof);
    }
    root_order_given_ = true;
  } else if (key == "axis") {
    if (tokens.size() != 2 || !ParseAxisOrder(tokens[1], &root.axis_order)) {
      return Error(line.number, ":root axis: expected a permutation of XYZ");
    }
  } else if (key == "position" || key == "orientation") {
    std::vector<double> values;
    SLDS_RETURN_IF_ERROR(ParseNumbers(line, tokens, 1, 3, ":root " + key, &values));
    const Eigen::Vector3d v(values[0], values[1], values[2]);
    if (key == "position") {
      skeleton_.root_position = v;
    } else {
      root_orientation_ = v;
      root_orientation_given_ = true;
    }
  } else {
    return Error(line.number, ":root: expected order, axis, position or orientation, found " +
                                  QuoteToken(tokens[0]));
  }
  return Status::Ok();
}

Status AsfParser::ParseBoneLine(const TextLine& line, const std::vector<std::string>& tokens) {
  const std::string key = ToLower(tokens[0]);
  if (!in_bone_) {
    if (key != "begin" || tokens.size() != 1) {
      return Error(line.number, ":bonedata: expected 'begin', found " + QuoteToken(tokens[0]));
    }
    in_bone_ = true;
    bone_begin_line_ = line.number;
    bone_ = Bone();
    bone_has_direction_ = bone_has_length_ = bone_has_axis_ = false;
    bone_dof_line_ = 0;
    limits_expected_ = 0;
    return Status::Ok();
  }
  // Continuation lines of a limits block: "(min max)", possibly several per line.
  if (limits_expected_ > 0 && tokens[0][0] == '(') {
    std::string text = line.text;
    for (char& c : text) {
      if (c == '(' || c == ')') c = ' ';
    }
    const std::vector<std::string> values = SplitTokens(text);
    if (values.size() % 2 != 0 || values.size() / 2 > limits_expected_) {
      return Error(line.number, "limits: expected " + std::to_string(limits_expected_) +
                                    " more '(min max)' pairs, found " +
                                    std::to_string(values.size()) + " numbers");
    }
    for (size_t i = 0; i < values.size(); i += 2) {
      double lo, hi;
      if (!ParseDoubleOrInfinity(values[i], &lo) || !ParseDoubleOrInfinity(values[i + 1], &hi)) {
        return Error(line.number, "limits: expected '(min max)' with two numbers");
      }
      // Some exporters write (max min): the limit is the same interval.
      if (lo > hi) std::swap(lo, hi);
      bone_.limits.emplace_back(lo, hi);
      --limits_expected_;
    }
    return Status::Ok();
  }
  if (limits_expected_ > 0) {
    return Error(line.number, "limits: expected " + std::to_string(limits_expected_) +
                                  " more '(min max)' pairs for bone '" + bone_.name + "'");
  }
  if (key == "end") return FinishBone(line);
  if (key == "id") {
    if (tokens.size() != 2 || !ParseInt(tokens[1], &bone_.id)) {
      return Error(line.number, "id: expected one integer");
    }
  } else if (key == "name") {
    if (tokens.size() != 2) return Error(line.number, "name: expected one bone name");
    bone_.name = tokens[1];
    if (bone_.name == "root") return Error(line.number, "name: 'root' is reserved for :root");
    const auto it = bone_lines_.find(bone_.name);
    if (it != bone_lines_.end()) {
      return Error(line.number, "bone '" + bone_.name + "' is defined twice (first at line " +
                                    std::to_string(it->second) + ")");
    }
  } else if (key == "direction") {
    std::vector<double> v;
    SLDS_RETURN_IF_ERROR(ParseNumbers(line, tokens, 1, 3, "direction", &v));
    if (tokens.size() != 4) return Error(line.number, "direction: expected 3 numbers");
    bone_.direction = Eigen::Vector3d(v[0], v[1], v[2]);
    bone_has_direction_ = true;
  } else if (key == "length") {
    std::vector<double> v;
    SLDS_RETURN_IF_ERROR(ParseNumbers(line, tokens, 1, 1, "length", &v));
    if (tokens.size() != 2 || v[0] < 0.0) {
      return Error(line.number, "length: expected one number >= 0");
    }
    bone_.length = v[0];
    bone_has_length_ = true;
  } else if (key == "axis") {
    std::vector<double> v;
    SLDS_RETURN_IF_ERROR(ParseNumbers(line, tokens, 1, 3, "axis", &v));
    if (tokens.size() != 5 || !ParseAxisOrder(tokens[4], &bone_.axis_order)) {
      return Error(line.number, "axis: expected three angles and an order such as XYZ");
    }
    bone_axis_raw_ = Eigen::Vector3d(v[0], v[1], v[2]);
    bone_has_axis_ = true;
  } else if (key == "dof") {
    // A second dof line would silently change the meaning of the limits read after the
    // first (found by the fuzz contract check).
    if (bone_dof_line_ > 0) {
      return Error(line.number, "dof: given twice for bone '" + bone_.name + "' (first at line " +
                                    std::to_string(bone_dof_line_) + ")");
    }
    bone_dof_line_ = line.number;
    for (size_t i = 1; i < tokens.size(); ++i) {
      Dof dof;
      if (!ParseDof(tokens[i], &dof)) {
        if (ToLower(tokens[i]) == "l") {
          return Error(line.number, "dof: 'l' (a bone whose length changes per frame) is not "
                                    "supported (expected rx, ry or rz: rigid bones)");
        }
        return Error(line.number, "dof: expected rx, ry or rz, found " + QuoteToken(tokens[i]));
      }
      if (!IsRotation(dof)) {
        return Error(line.number, "dof: translation " + tokens[i] +
                                      " on a bone is not supported (expected rx, ry or rz)");
      }
      for (const Dof other : bone_.dofs) {
        if (other == dof) return Error(line.number, "dof: repeats " + tokens[i]);
      }
      bone_.dofs.push_back(dof);
    }
  } else if (key == "limits") {
    if (bone_.dofs.empty()) return Error(line.number, "limits: the bone has no dof line before");
    if (!bone_.limits.empty()) return Error(line.number, "limits: given twice");
    limits_expected_ = bone_.dofs.size();
    // The first pair is on this line.
    TextLine rest{line.number, line.text.substr(ToLower(line.text).find("limits") + 6)};
    const std::vector<std::string> rest_tokens = SplitTokens(rest.text);
    if (rest_tokens.empty() || rest_tokens[0][0] != '(') {
      return Error(line.number, "limits: expected '(min max)' after 'limits'");
    }
    return ParseBoneLine(rest, rest_tokens);
  } else if (key == "bodymass" || key == "cofmass") {
    std::vector<double> v;
    SLDS_RETURN_IF_ERROR(ParseNumbers(line, tokens, 1, 1, key, &v));
  } else {
    return Error(line.number, "bone field: expected id, name, direction, length, axis, dof, "
                              "limits or end, found " + QuoteToken(tokens[0]));
  }
  return Status::Ok();
}

Status AsfParser::FinishBone(const TextLine& line) {
  in_bone_ = false;
  const std::string where = "bone starting at line " + std::to_string(bone_begin_line_);
  if (bone_.name.empty()) return Error(line.number, where + " has no name");
  if (!bone_has_direction_) return Error(line.number, "bone '" + bone_.name + "' has no direction");
  if (!bone_has_length_) return Error(line.number, "bone '" + bone_.name + "' has no length");
  if (!bone_has_axis_) return Error(line.number, "bone '" + bone_.name + "' has no axis");
  bone_.axis = Eigen::Vector3d(AngleToRadians(bone_axis_raw_[0]),
                               AngleToRadians(bone_axis_raw_[1]),
                               AngleToRadians(bone_axis_raw_[2]));
  // A bound on the work of every skeleton pass (kinematics, channel lookups): a CMU
  // skeleton has 31 bones, the largest BVH rigs a few hundred.
  if (skeleton_.bones.size() + 1 > static_cast<size_t>(kMaxAsfBones)) {
    return Error(bone_begin_line_, "more than " + std::to_string(kMaxAsfBones) +
                                       " bones (expected a human skeleton)");
  }
  bone_lines_[bone_.name] = bone_begin_line_;
  skeleton_.bones.push_back(bone_);
  return Status::Ok();
}

Status AsfParser::ParseHierarchyLine(const TextLine& line,
                                     const std::vector<std::string>& tokens) {
  const std::string key = ToLower(tokens[0]);
  if (!hierarchy_open_) {
    if (key != "begin" || tokens.size() != 1) {
      return Error(line.number, ":hierarchy: expected 'begin', found " + QuoteToken(tokens[0]));
    }
    hierarchy_open_ = true;
    return Status::Ok();
  }
  if (hierarchy_closed_) {
    return Error(line.number, ":hierarchy: expected nothing after 'end', found " +
                                  QuoteToken(tokens[0]));
  }
  if (key == "end" && tokens.size() == 1) {
    hierarchy_closed_ = true;
    return Status::Ok();
  }
  if (tokens.size() < 2) {
    return Error(line.number, ":hierarchy: expected a parent followed by its children");
  }
  const int parent = skeleton_.BoneIndex(tokens[0]);
  if (parent < 0) {
    return Error(line.number, ":hierarchy: parent " + QuoteToken(tokens[0]) +
                                  " is not a bone defined in :bonedata");
  }
  for (size_t i = 1; i < tokens.size(); ++i) {
    const int child = skeleton_.BoneIndex(tokens[i]);
    if (child < 0) {
      return Error(line.number, ":hierarchy: child " + QuoteToken(tokens[i]) +
                                    " is not a bone defined in :bonedata");
    }
    if (child == 0) return Error(line.number, ":hierarchy: 'root' cannot be a child");
    if (child == parent) {
      return Error(line.number, ":hierarchy: cycle: bone '" + tokens[i] + "' is its own parent");
    }
    const auto it = parent_lines_.find(child);
    if (it != parent_lines_.end()) {
      return Error(line.number, ":hierarchy: bone '" + tokens[i] +
                                    "' already has a parent (line " +
                                    std::to_string(it->second) + ")");
    }
    parent_lines_[child] = line.number;
    skeleton_.bones[child].parent = parent;
    skeleton_.bones[parent].children.push_back(child);
  }
  return Status::Ok();
}

Status AsfParser::Finish(int last_line) {
  const std::string at_end = " (at end of file)";
  if (in_bone_) {
    return Error(last_line, "bone starting at line " + std::to_string(bone_begin_line_) +
                                " has no 'end'" + at_end);
  }
  if (limits_expected_ > 0) return Error(last_line, "limits: missing pairs" + at_end);
  if (!root_order_given_) return Error(last_line, "expected ':root' with an 'order' line" + at_end);
  if (!seen_bonedata_) return Error(last_line, "expected a ':bonedata' section" + at_end);
  if (!seen_hierarchy_ || !hierarchy_open_ || !hierarchy_closed_) {
    return Error(last_line, "expected a ':hierarchy' section closed by 'end'" + at_end);
  }
  // Every bone needs a parent; bones not reachable from the root form a cycle.
  for (int b = 1; b < skeleton_.num_bones(); ++b) {
    if (skeleton_.bones[b].parent < 0) {
      return Error(bone_lines_[skeleton_.bones[b].name],
                   "bone '" + skeleton_.bones[b].name + "' has no parent in :hierarchy");
    }
  }
  std::vector<bool> reached(skeleton_.bones.size(), false);
  std::vector<int> stack = {0};
  skeleton_.parents_first.clear();
  while (!stack.empty()) {
    const int b = stack.back();
    stack.pop_back();
    reached[b] = true;
    skeleton_.parents_first.push_back(b);
    const std::vector<int>& children = skeleton_.bones[b].children;
    for (auto it = children.rbegin(); it != children.rend(); ++it) stack.push_back(*it);
  }
  for (int b = 1; b < skeleton_.num_bones(); ++b) {
    if (reached[b]) continue;
    // Follow the parents from b until a bone repeats: that loop is the cycle.
    std::vector<int> path = {b};
    std::set<int> seen = {b};
    int current = skeleton_.bones[b].parent;
    while (seen.insert(current).second) {
      path.push_back(current);
      current = skeleton_.bones[current].parent;
    }
    std::string cycle;
    bool in_cycle = false;
    for (const int p : path) {
      if (p == current) in_cycle = true;
      if (in_cycle) cycle += skeleton_.bones[p].name + " -> ";
    }
    cycle += skeleton_.bones[current].name;
    return Error(parent_lines_[current],
                 ":hierarchy: cycle " + cycle + " (expected a tree below root)");
  }
  Bone& root = skeleton_.bones[0];
  root.axis = Eigen::Vector3d(AngleToRadians(root_orientation_[0]),
                              AngleToRadians(root_orientation_[1]),
                              AngleToRadians(root_orientation_[2]));
  // The checks above make this pass; should one slip, the message still names a line.
  return skeleton_.Validate().WithContext(AtLine(path_, last_line) + "at end of file");
}

Status AsfParser::Parse(Skeleton* skeleton) {
  skeleton_ = Skeleton();
  Bone root;
  root.name = "root";
  skeleton_.bones.push_back(root);
  enum class Section { kNone, kSkip, kUnits, kDocumentation, kRoot, kBonedata, kHierarchy };
  Section section = Section::kNone;
  bool any_content = false;
  int last_line = lines_.empty() ? 1 : lines_.back().number;
  for (const TextLine& line : lines_) {
    const std::vector<std::string> tokens = SplitTokens(line.text);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    any_content = true;
    if (tokens[0][0] == ':') {
      if (in_bone_) {
        return Error(line.number, "bone starting at line " + std::to_string(bone_begin_line_) +
                                      " has no 'end' before " + QuoteToken(tokens[0]));
      }
      if (seen_hierarchy_ && !hierarchy_closed_) {
        return Error(line.number, ":hierarchy: expected 'end' before " + QuoteToken(tokens[0]));
      }
      const std::string keyword = ToLower(tokens[0]);
      if (keyword == ":version") {
        section = Section::kNone;
      } else if (keyword == ":name") {
        if (tokens.size() >= 2) skeleton_.name = tokens[1];
        section = Section::kNone;
      } else if (keyword == ":units") {
        section = Section::kUnits;
      } else if (keyword == ":documentation") {
        section = Section::kDocumentation;
      } else if (keyword == ":root") {
        section = Section::kRoot;
      } else if (keyword == ":bonedata") {
        if (seen_bonedata_) return Error(line.number, ":bonedata given twice");
        seen_bonedata_ = true;
        section = Section::kBonedata;
      } else if (keyword == ":hierarchy") {
        if (!seen_bonedata_) return Error(line.number, ":hierarchy before :bonedata");
        if (seen_hierarchy_) return Error(line.number, ":hierarchy given twice");
        seen_hierarchy_ = true;
        section = Section::kHierarchy;
      } else {
        section = Section::kSkip;
      }
      if (tokens.size() > 1 && (section == Section::kUnits || section == Section::kRoot ||
                                section == Section::kBonedata ||
                                section == Section::kHierarchy)) {
        return Error(line.number, "expected nothing after " + tokens[0]);
      }
      continue;
    }
    switch (section) {
      case Section::kNone:
        return Error(line.number, "expected a ':keyword' line, found " + QuoteToken(tokens[0]));
      case Section::kSkip:
      case Section::kDocumentation:
        break;
      case Section::kUnits:
        SLDS_RETURN_IF_ERROR(ParseUnits(line, tokens));
        break;
      case Section::kRoot:
        SLDS_RETURN_IF_ERROR(ParseRoot(line, tokens));
        break;
      case Section::kBonedata:
        SLDS_RETURN_IF_ERROR(ParseBoneLine(line, tokens));
        break;
      case Section::kHierarchy:
        SLDS_RETURN_IF_ERROR(ParseHierarchyLine(line, tokens));
        break;
    }
  }
  if (!any_content) {
    return Error(last_line, "empty file (expected an ASF skeleton with :root, :bonedata "
                            "and :hierarchy)");
  }
  SLDS_RETURN_IF_ERROR(Finish(last_line));
  *skeleton = std::move(skeleton_);
  return Status::Ok();
}

}  // namespace

Status ParseAsf(const std::string& contents, const std::string& path, Skeleton* skeleton) {
  std::vector<TextLine> lines;
  SLDS_RETURN_IF_ERROR(SplitTextLines(contents, path, &lines));
  AsfParser parser(path, lines);
  return parser.Parse(skeleton);
}

Status ReadAsf(const std::string& path, Skeleton* skeleton) {
  std::string contents;
  SLDS_RETURN_IF_ERROR(ReadFileToString(path, &contents));
  return ParseAsf(contents, path, skeleton);
}

}  // namespace slds
