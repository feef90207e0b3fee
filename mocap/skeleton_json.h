// Skeleton <-> JSON: every field of the Skeleton struct (mocap/skeleton.h), so a model
// file can carry the skeleton it was learned on (an ASF-read or a BVH-derived one)
// and synthesis needs no skeleton file.
//
// Object: {"name", "mass_unit", "length_unit", "angles_in_degrees", "root_position":
// [x, y, z], "bones": [{"name", "id", "direction": [3], "length", "axis": [3] (radians),
// "axis_order", "dofs": ["tx", "rx", ...], "limits": [[min, max], ...] (each bound a
// number or the string "inf" / "-inf"), "parent", "children": [...]}, ...],
// "parents_first": [...]}. Reading checks types and sizes and then
// Skeleton::Validate (names unique, root first, parents acyclic, finite numbers); the
// message names the field.
//
//   nlohmann::json json = slds::SkeletonToJson(skeleton);
//   slds::Skeleton copy;
//   SLDS_RETURN_IF_ERROR(slds::SkeletonFromJson(json, "model.json: skeleton", &copy));
#ifndef SLDS_MOCAP_SKELETON_JSON_H_
#define SLDS_MOCAP_SKELETON_JSON_H_

#include <string>

#include <nlohmann/json.hpp>

#include "slds/base/status.h"
#include "slds/mocap/skeleton.h"

namespace slds {

nlohmann::json SkeletonToJson(const Skeleton& skeleton);

// context starts every message ("walk.json: field skeleton").
Status SkeletonFromJson(const nlohmann::json& json, const std::string& context,
                        Skeleton* skeleton);

}  // namespace slds

#endif  // SLDS_MOCAP_SKELETON_JSON_H_
