#include "slds/mocap/skeleton_map.h"

#include <algorithm>

#include <nlohmann/json.hpp>

#include "slds/models/model_io.h"

namespace slds {
namespace {

SkeletonMap MakeMap(const std::string& name, const std::string& pelvis,
                    const std::array<std::string, 4>& left, const std::array<std::string, 4>& right,
                    const std::string& hip_dof, double hip_sign, const std::string& knee_dof,
                    double knee_sign) {
  SkeletonMap map;
  map.name = name;
  map.pelvis = pelvis;
  LegMap* legs[2] = {&map.left, &map.right};
  const std::array<std::string, 4>* names[2] = {&left, &right};
  for (int side = 0; side < 2; ++side) {
    LegMap& leg = *legs[side];
    leg.hip = (*names[side])[0];
    leg.knee = (*names[side])[1];
    leg.ankle = (*names[side])[2];
    leg.toe = (*names[side])[3];
    leg.hip_sagittal = leg.hip + "." + hip_dof;
    leg.knee_sagittal = leg.knee + "." + knee_dof;
    leg.hip_sign = hip_sign;
    leg.knee_sign = knee_sign;
  }
  return map;
}

Status ReadLeg(const nlohmann::json& json, const std::string& where, LegMap* leg) {
  if (!json.is_object()) return Status::Error(where + ": expected an object");
  std::string* names[6] = {&leg->hip, &leg->knee, &leg->ankle, &leg->toe, &leg->hip_sagittal,
                           &leg->knee_sagittal};
  const char* keys[6] = {"hip", "knee", "ankle", "toe", "hip_sagittal", "knee_sagittal"};
  for (int i = 0; i < 6; ++i) {
    if (!json.contains(keys[i]) || !json[keys[i]].is_string() ||
        json[keys[i]].get<std::string>().empty()) {
      return Status::Error(where + "." + keys[i] + ": expected a joint or channel name");
    }
    *names[i] = json[keys[i]].get<std::string>();
  }
  double* signs[2] = {&leg->hip_sign, &leg->knee_sign};
  const char* sign_keys[2] = {"hip_sign", "knee_sign"};
  for (int i = 0; i < 2; ++i) {
    if (!json.contains(sign_keys[i]) || !json[sign_keys[i]].is_number() ||
        (json[sign_keys[i]].get<double>() != 1.0 && json[sign_keys[i]].get<double>() != -1.0)) {
      return Status::Error(where + "." + sign_keys[i] + ": expected 1 or -1");
    }
    *signs[i] = json[sign_keys[i]].get<double>();
  }
  return Status::Ok();
}

}  // namespace

std::array<std::string, 4> SkeletonMap::DetectionChannels() const {
  return {left.hip_sagittal, right.hip_sagittal, left.knee_sagittal, right.knee_sagittal};
}

std::array<double, 4> SkeletonMap::DetectionSigns() const {
  return {left.hip_sign, right.hip_sign, left.knee_sign, right.knee_sign};
}

std::vector<std::string> SkeletonMap::Missing(const Skeleton& skeleton) const {
  std::vector<std::string> missing;
  for (const std::string* bone : {&pelvis, &left.hip, &left.knee, &left.ankle, &left.toe,
                                  &right.hip, &right.knee, &right.ankle, &right.toe}) {
    if (skeleton.BoneIndex(*bone) < 0) missing.push_back(*bone);
  }
  const std::vector<std::string> channels = skeleton.ChannelNames();
  for (const std::string& channel : DetectionChannels()) {
    // A channel of a missing bone is already reported by the bone.
    const std::string bone = channel.substr(0, channel.rfind('.'));
    if (skeleton.BoneIndex(bone) < 0) continue;
    if (std::find(channels.begin(), channels.end(), channel) == channels.end()) {
      missing.push_back(channel);
    }
  }
  return missing;
}

const std::vector<SkeletonMap>& BuiltInSkeletonMaps() {
  static const std::vector<SkeletonMap> maps = {
      MakeMap("cmu_asf", "root", {"lfemur", "ltibia", "lfoot", "ltoes"},
              {"rfemur", "rtibia", "rfoot", "rtoes"}, "rx", 1.0, "rx", 1.0),
      MakeMap("cmu_bvh", "Hips", {"LeftUpLeg", "LeftLeg", "LeftFoot", "LeftToeBase"},
              {"RightUpLeg", "RightLeg", "RightFoot", "RightToeBase"}, "rx", 1.0, "rx", 1.0),
      MakeMap("bandai", "Hips", {"UpperLeg_L", "LowerLeg_L", "Foot_L", "Toes_L"},
              {"UpperLeg_R", "LowerLeg_R", "Foot_R", "Toes_R"}, "ry", 1.0, "ry", 1.0),
  };
  return maps;
}

Status FindSkeletonMap(const Skeleton& skeleton, SkeletonMap* map) {
  const std::vector<SkeletonMap>& maps = BuiltInSkeletonMaps();
  size_t best = 0;
  std::vector<std::string> best_missing;
  for (size_t i = 0; i < maps.size(); ++i) {
    const std::vector<std::string> missing = maps[i].Missing(skeleton);
    if (missing.empty()) {
      *map = maps[i];
      return Status::Ok();
    }
    if (i == 0 || missing.size() < best_missing.size()) {
      best = i;
      best_missing = missing;
    }
  }
  std::string list;
  for (const std::string& name : best_missing) list += (list.empty() ? "" : ", ") + name;
  return Status::Error("skeleton '" + skeleton.name + "' fits no built-in skeleton map (closest, " +
                       maps[best].name + ", finds no " + list +
                       "); give one with --skeleton_map=FILE.json");
}

Status ReadSkeletonMap(const std::string& path, SkeletonMap* map) {
  nlohmann::json json;
  SLDS_RETURN_IF_ERROR(ReadJsonFile(path, &json));
  SkeletonMap result;
  result.name = path;
  if (!json.is_object()) return Status::Error(path + ": expected a JSON object");
  for (auto it = json.begin(); it != json.end(); ++it) {
    if (it.key() != "pelvis" && it.key() != "left" && it.key() != "right") {
      return Status::Error(path + ": unknown key '" + it.key() +
                           "' (expected pelvis, left, right)");
    }
  }
  if (!json.contains("pelvis") || !json["pelvis"].is_string() ||
      json["pelvis"].get<std::string>().empty()) {
    return Status::Error(path + ": pelvis: expected a joint name");
  }
  result.pelvis = json["pelvis"].get<std::string>();
  if (!json.contains("left")) return Status::Error(path + ": left: missing");
  if (!json.contains("right")) return Status::Error(path + ": right: missing");
  SLDS_RETURN_IF_ERROR(ReadLeg(json["left"], path + ": left", &result.left));
  SLDS_RETURN_IF_ERROR(ReadLeg(json["right"], path + ": right", &result.right));
  *map = std::move(result);
  return Status::Ok();
}

Status CheckSkeletonMap(const Skeleton& skeleton, const SkeletonMap& map) {
  const std::vector<std::string> missing = map.Missing(skeleton);
  if (missing.empty()) return Status::Ok();
  std::string list;
  for (const std::string& name : missing) list += (list.empty() ? "" : ", ") + name;
  return Status::Error("skeleton map " + map.name + ": skeleton '" + skeleton.name +
                       "' has no " + list);
}

void ApplySkeletonMap(const SkeletonMap& map, ContactReferenceOptions* options) {
  options->pelvis_bone = map.pelvis;
  options->left_ankle_bone = map.left.knee;  // Its end is the ankle.
  options->right_ankle_bone = map.right.knee;
  options->left_toe_bone = map.left.ankle;   // Its end is the ball of the foot.
  options->right_toe_bone = map.right.ankle;
}

void ApplySkeletonMap(const SkeletonMap& map, RealismOptions* options) {
  options->left_ball_bone = map.left.ankle;
  options->right_ball_bone = map.right.ankle;
  options->left_toe_bone = map.left.toe;
  options->right_toe_bone = map.right.toe;
  options->left_ankle_bone = map.left.knee;
  options->right_ankle_bone = map.right.knee;
}

}  // namespace slds
