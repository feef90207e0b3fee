#include "slds/mocap/skeleton_json.h"

#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include <glog/logging.h>

namespace slds {
namespace {

nlohmann::json Vector3ToJson(const Eigen::Vector3d& v) { return {v[0], v[1], v[2]}; }

// A limit bound: JSON holds no infinity, so +-inf are the strings "inf" / "-inf".
nlohmann::json BoundToJson(double value) {
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  return value;
}

bool BoundFromJson(const nlohmann::json& json, double* value) {
  if (json.is_number()) {
    *value = json.get<double>();
    return std::isfinite(*value);
  }
  if (json.is_string() && (json == "inf" || json == "-inf")) {
    *value = (json == "inf" ? 1.0 : -1.0) * std::numeric_limits<double>::infinity();
    return true;
  }
  return false;
}

bool Vector3FromJson(const nlohmann::json& json, Eigen::Vector3d* v) {
  if (!json.is_array() || json.size() != 3) return false;
  for (int i = 0; i < 3; ++i) {
    if (!json[i].is_number()) return false;
    (*v)[i] = json[i].get<double>();
  }
  return v->allFinite();
}

bool IntFromJson(const nlohmann::json& json, int* value) {
  if (!json.is_number_integer()) return false;
  const int64_t v = json.get<int64_t>();
  if (v < -1 || v > 1000000) return false;
  *value = static_cast<int>(v);
  return true;
}

}  // namespace

nlohmann::json SkeletonToJson(const Skeleton& skeleton) {
  nlohmann::json bones = nlohmann::json::array();
  for (const Bone& bone : skeleton.bones) {
    nlohmann::json dofs = nlohmann::json::array(), limits = nlohmann::json::array();
    for (const Dof dof : bone.dofs) dofs.push_back(DofName(dof));
    for (const auto& [low, high] : bone.limits) limits.push_back({BoundToJson(low), BoundToJson(high)});
    bones.push_back({{"name", bone.name},
                     {"id", bone.id},
                     {"direction", Vector3ToJson(bone.direction)},
                     {"length", bone.length},
                     {"axis", Vector3ToJson(bone.axis)},
                     {"axis_order", bone.axis_order},
                     {"dofs", dofs},
                     {"limits", limits},
                     {"parent", bone.parent},
                     {"children", bone.children}});
  }
  return {{"name", skeleton.name},
          {"source", skeleton.source == SkeletonSource::kBvh ? "bvh" : "asf"},
          {"root_name", skeleton.root_name},
          {"mass_unit", skeleton.mass_unit},
          {"length_unit", skeleton.length_unit},
          {"angles_in_degrees", skeleton.angles_in_degrees},
          {"root_position", Vector3ToJson(skeleton.root_position)},
          {"bones", bones},
          {"parents_first", skeleton.parents_first}};
}

Status SkeletonFromJson(const nlohmann::json& json, const std::string& context,
                        Skeleton* skeleton) {
  CHECK(skeleton != nullptr);
  auto fail = [&](const std::string& message) { return Status::Error(context + ": " + message); };
  if (!json.is_object()) return fail("expected an object");
  for (const char* key : {"name", "mass_unit", "length_unit", "angles_in_degrees", "root_position",
                          "bones", "parents_first"}) {
    if (!json.contains(key)) return fail(std::string("field ") + key + ": missing");
  }
  Skeleton result;
  if (!json["name"].is_string()) return fail("field name: expected a string");
  result.name = json["name"].get<std::string>();
  // "source" and "root_name" (BVH skeletons, mocap/bvh.h): optional, an ASF's by default.
  if (json.contains("source")) {
    const nlohmann::json& source = json["source"];
    if (!source.is_string() || (source != "asf" && source != "bvh")) {
      return fail("field source: expected \"asf\" or \"bvh\"");
    }
    result.source = source == "bvh" ? SkeletonSource::kBvh : SkeletonSource::kAsf;
  }
  if (json.contains("root_name")) {
    if (!json["root_name"].is_string() || json["root_name"].get<std::string>().empty()) {
      return fail("field root_name: expected a non-empty string");
    }
    result.root_name = json["root_name"].get<std::string>();
  }
  if (!json["mass_unit"].is_number() || !json["length_unit"].is_number() ||
      !(json["length_unit"].get<double>() > 0.0) || !std::isfinite(json["mass_unit"].get<double>()) ||
      !std::isfinite(json["length_unit"].get<double>())) {
    return fail("fields mass_unit and length_unit: expected finite numbers, length_unit > 0");
  }
  result.mass_unit = json["mass_unit"].get<double>();
  result.length_unit = json["length_unit"].get<double>();
  if (!json["angles_in_degrees"].is_boolean()) return fail("field angles_in_degrees: expected a boolean");
  result.angles_in_degrees = json["angles_in_degrees"].get<bool>();
  if (!Vector3FromJson(json["root_position"], &result.root_position)) {
    return fail("field root_position: expected 3 finite numbers");
  }
  if (!json["bones"].is_array() || json["bones"].empty()) return fail("field bones: expected a non-empty array");
  for (size_t b = 0; b < json["bones"].size(); ++b) {
    const nlohmann::json& item = json["bones"][b];
    const std::string where = "field bones[" + std::to_string(b) + "]";
    if (!item.is_object()) return fail(where + ": expected an object");
    for (const char* key : {"name", "id", "direction", "length", "axis", "axis_order", "dofs",
                            "limits", "parent", "children"}) {
      if (!item.contains(key)) return fail(where + "." + key + ": missing");
    }
    Bone bone;
    if (!item["name"].is_string() || !item["axis_order"].is_string()) {
      return fail(where + ": name and axis_order must be strings");
    }
    bone.name = item["name"].get<std::string>();
    bone.axis_order = item["axis_order"].get<std::string>();
    if (!IntFromJson(item["id"], &bone.id) || !IntFromJson(item["parent"], &bone.parent)) {
      return fail(where + ": id and parent must be integers >= -1");
    }
    if (!Vector3FromJson(item["direction"], &bone.direction) || !Vector3FromJson(item["axis"], &bone.axis)) {
      return fail(where + ": direction and axis must be 3 finite numbers");
    }
    if (!item["length"].is_number() || !std::isfinite(item["length"].get<double>())) {
      return fail(where + ".length: expected a finite number");
    }
    bone.length = item["length"].get<double>();
    if (!item["dofs"].is_array()) return fail(where + ".dofs: expected an array");
    for (const nlohmann::json& name : item["dofs"]) {
      Dof dof;
      if (!name.is_string() || !ParseDof(name.get<std::string>(), &dof)) {
        return fail(where + ".dofs: expected tx, ty, tz, rx, ry or rz, got " + name.dump());
      }
      bone.dofs.push_back(dof);
    }
    if (!item["limits"].is_array()) return fail(where + ".limits: expected an array");
    for (const nlohmann::json& pair : item["limits"]) {
      std::pair<double, double> limit;
      if (!pair.is_array() || pair.size() != 2 || !BoundFromJson(pair[0], &limit.first) ||
          !BoundFromJson(pair[1], &limit.second)) {
        return fail(where + ".limits: expected [min, max] pairs of numbers or \"inf\"/\"-inf\"");
      }
      bone.limits.push_back(limit);
    }
    if (!item["children"].is_array()) return fail(where + ".children: expected an array");
    for (const nlohmann::json& child : item["children"]) {
      int c = 0;
      if (!IntFromJson(child, &c) || c < 0 || c >= static_cast<int>(json["bones"].size())) {
        return fail(where + ".children: expected bone indices");
      }
      bone.children.push_back(c);
    }
    if (bone.parent >= static_cast<int>(json["bones"].size())) {
      return fail(where + ".parent: not a bone index");
    }
    result.bones.push_back(std::move(bone));
  }
  if (!json["parents_first"].is_array()) return fail("field parents_first: expected an array");
  for (const nlohmann::json& index : json["parents_first"]) {
    int b = 0;
    if (!IntFromJson(index, &b) || b < 0 || b >= result.num_bones()) {
      return fail("field parents_first: expected bone indices");
    }
    result.parents_first.push_back(b);
  }
  SLDS_RETURN_IF_ERROR(result.Validate().WithContext(context));
  *skeleton = std::move(result);
  return Status::Ok();
}

}  // namespace slds
