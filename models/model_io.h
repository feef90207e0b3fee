// Model files: JSON for AffineStateSpace and SwitchingSystem, with a format version.
//
// An affine state-space model is an object with nested row-major arrays
//   {"format": "slds.affine_state_space", "format_version": 1,
//    "A": [[..n..] x n], "b": [..n..], "B": [[..p..] x n], "C": [[..n..] x m],
//    "D": [[..p..] x m], "K": [[..m..] x n], "R": [[..m..] x m]}
// (B and D may be omitted when p = 0). A switching system is
//   {"format": "slds.switching_system", "format_version": 1,
//    "modes": [{"model": {...}, "initial_states": [[..n..], ...],
//               "length_mean": 67.5, "length_stddev": 2.3,
//               "reset_matrix": [[..n_l..] x n_next], "reset_offset": [..n_next..]}, ...]}
// (the reset map is optional).
// Numbers are written with 17 significant digits, so writing then reading gives
// identical doubles. Reading a bad file fails naming the field ("modes[1].model.A
// row 2: expected 4 numbers, found 3").
//
// The *Json functions let a program embed a model in a larger file (e.g. with its PCA
// basis and preprocessing) and still use the same validated format.
//
//   slds::Status status = slds::WriteSwitchingSystem(system, "walk_model.json");
//   slds::SwitchingSystem loaded;
//   status = slds::ReadSwitchingSystem("walk_model.json", &loaded);
#ifndef SLDS_MODELS_MODEL_IO_H_
#define SLDS_MODELS_MODEL_IO_H_

#include <cstdint>
#include <string>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "slds/base/status.h"
#include "slds/models/affine_state_space.h"
#include "slds/models/switching_system.h"

namespace slds {

constexpr int kModelFormatVersion = 1;

// Matrices as nested row-major arrays and vectors as flat arrays.
nlohmann::json MatrixToJson(const Eigen::MatrixXd& matrix);
nlohmann::json VectorToJson(const Eigen::VectorXd& vector);
// field names the JSON path for messages ("modes[0].model.A").
Status MatrixFromJson(const nlohmann::json& json, const std::string& field,
                      Eigen::MatrixXd* matrix);
Status VectorFromJson(const nlohmann::json& json, const std::string& field,
                      Eigen::VectorXd* vector);

nlohmann::json AffineStateSpaceToJson(const AffineStateSpace& model);
// context prefixes field names in messages ("" at top level).
Status AffineStateSpaceFromJson(const nlohmann::json& json, const std::string& context,
                                AffineStateSpace* model);
nlohmann::json SwitchingSystemToJson(const SwitchingSystem& system);
Status SwitchingSystemFromJson(const nlohmann::json& json, const std::string& context,
                               SwitchingSystem* system);

// Files (written atomically; errors are prefixed with the path).
Status WriteAffineStateSpace(const AffineStateSpace& model, const std::string& path);
Status ReadAffineStateSpace(const std::string& path, AffineStateSpace* model);
Status WriteSwitchingSystem(const SwitchingSystem& system, const std::string& path);
Status ReadSwitchingSystem(const std::string& path, SwitchingSystem* system);

// Parses a JSON file; fails with "PATH: not valid JSON: ..." on a syntax error.
Status ReadJsonFile(const std::string& path, nlohmann::json* json);
// Parses text as JSON; every parse error (syntax, numbers out of the double range)
// becomes "PATH: not valid JSON: ..." with non-printable bytes escaped.
// JSON inputs are bounded before parsing: at most kMaxJsonBytes (128 MB; a model of
// 1000 PCA components of 62 channels is about 2 MB) and nested at most kMaxJsonDepth
// levels (every file the programs write nests fewer than 10).
constexpr std::int64_t kMaxJsonBytes = std::int64_t{128} << 20;
constexpr int kMaxJsonDepth = 64;
Status ParseJson(const std::string& text, const std::string& path, nlohmann::json* json);
// The nesting check of ParseJson alone: "PATH line N: JSON nested deeper than 64 levels".
Status CheckJsonNesting(const std::string& text, const std::string& path);

// Model files must say which format version they are at the top level: a missing or
// unknown "format_version" is refused ("PATH: field format_version: ...").
Status CheckTopLevelFormatVersion(const nlohmann::json& json, const std::string& path,
                                  int max_version = kModelFormatVersion);

}  // namespace slds

#endif  // SLDS_MODELS_MODEL_IO_H_
