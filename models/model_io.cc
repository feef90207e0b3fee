#include "slds/models/model_io.h"

#include <cmath>

#include <glog/logging.h>

#include "slds/base/file_util.h"

namespace slds {
namespace {

constexpr double kMaxModelMagnitude = 1e12;

std::string Join(const std::string& context, const std::string& field) {
  return context.empty() ? field : context + "." + field;
}

Status ReadNumber(const nlohmann::json& json, const std::string& field, double* value) {
  if (!json.is_number()) {
    return Status::Error("field " + field + ": expected a number, found " +
                         std::string(json.type_name()));
  }
  *value = json.get<double>();
  if (!std::isfinite(*value)) return Status::Error("field " + field + ": not finite");
  // Model coefficients beyond 1e12 overflow a few hundred frames of simulation or
  // their covariances (docs/robustness.md); learned models stay far below.
  if (std::abs(*value) > kMaxModelMagnitude) {
    return Status::Error("field " + field + ": out of range (expected |value| <= 1e12)");
  }
  return Status::Ok();
}

Status CheckFormat(const nlohmann::json& json, const std::string& context,
                   const std::string& expected) {
  if (!json.is_object()) {
    return Status::Error("field " + (context.empty() ? std::string("(top level)") : context) +
                         ": expected a JSON object");
  }
  if (json.contains("format")) {
    if (!json["format"].is_string() || json["format"].get<std::string>() != expected) {
      return Status::Error("field " + Join(context, "format") + ": expected \"" + expected +
                           "\"");
    }
  }
  if (json.contains("format_version")) {
    if (!json["format_version"].is_number_integer() ||
        json["format_version"].get<int>() > kModelFormatVersion ||
        json["format_version"].get<int>() < 1) {
      return Status::Error("field " + Join(context, "format_version") +
                           ": expected an integer from 1 to " +
                           std::to_string(kModelFormatVersion));
    }
  }
  return Status::Ok();
}

}  // namespace

nlohmann::json MatrixToJson(const Eigen::MatrixXd& matrix) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index r = 0; r < matrix.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < matrix.cols(); ++c) row.push_back(matrix(r, c));
    rows.push_back(std::move(row));
  }
  return rows;
}

nlohmann::json VectorToJson(const Eigen::VectorXd& vector) {
  nlohmann::json values = nlohmann::json::array();
  for (Eigen::Index i = 0; i < vector.size(); ++i) values.push_back(vector(i));
  return values;
}

Status MatrixFromJson(const nlohmann::json& json, const std::string& field,
                      Eigen::MatrixXd* matrix) {
  CHECK(matrix != nullptr);
  if (!json.is_array()) {
    return Status::Error("field " + field + ": expected an array of rows, found " +
                         std::string(json.type_name()));
  }
  const Eigen::Index rows = static_cast<Eigen::Index>(json.size());
  Eigen::Index cols = -1;
  Eigen::MatrixXd result;
  for (Eigen::Index r = 0; r < rows; ++r) {
    const nlohmann::json& row = json[r];
    const std::string where = field + " row " + std::to_string(r);
    if (!row.is_array()) {
      return Status::Error("field " + where + ": expected an array of numbers");
    }
    if (cols < 0) {
      cols = static_cast<Eigen::Index>(row.size());
      result.resize(rows, cols);
    }
    if (static_cast<Eigen::Index>(row.size()) != cols) {
      return Status::Error("field " + where + ": expected " + std::to_string(cols) +
                           " numbers, found " + std::to_string(row.size()));
    }
    for (Eigen::Index c = 0; c < cols; ++c) {
      SLDS_RETURN_IF_ERROR(ReadNumber(row[c], where + " column " + std::to_string(c),
                                      &result(r, c)));
    }
  }
  if (rows == 0) result.resize(0, 0);
  *matrix = std::move(result);
  return Status::Ok();
}

Status VectorFromJson(const nlohmann::json& json, const std::string& field,
                      Eigen::VectorXd* vector) {
  CHECK(vector != nullptr);
  if (!json.is_array()) {
    return Status::Error("field " + field + ": expected an array of numbers, found " +
                         std::string(json.type_name()));
  }
  Eigen::VectorXd result(json.size());
  for (size_t i = 0; i < json.size(); ++i) {
    SLDS_RETURN_IF_ERROR(ReadNumber(json[i], field + "[" + std::to_string(i) + "]",
                                    &result(i)));
  }
  *vector = std::move(result);
  return Status::Ok();
}

nlohmann::json AffineStateSpaceToJson(const AffineStateSpace& model) {
  nlohmann::json json;
  json["format"] = "slds.affine_state_space";
  json["format_version"] = kModelFormatVersion;
  json["A"] = MatrixToJson(model.A);
  json["b"] = VectorToJson(model.b);
  json["B"] = MatrixToJson(model.B);
  json["C"] = MatrixToJson(model.C);
  json["D"] = MatrixToJson(model.D);
  json["K"] = MatrixToJson(model.K);
  json["R"] = MatrixToJson(model.R);
  return json;
}

Status AffineStateSpaceFromJson(const nlohmann::json& json, const std::string& context,
                                AffineStateSpace* model) {
  CHECK(model != nullptr);
  SLDS_RETURN_IF_ERROR(CheckFormat(json, context, "slds.affine_state_space"));
  AffineStateSpace result;
  for (const char* required : {"A", "b", "C", "K", "R"}) {
    if (!json.contains(required)) {
      return Status::Error("field " + Join(context, required) + ": missing");
    }
  }
  SLDS_RETURN_IF_ERROR(MatrixFromJson(json["A"], Join(context, "A"), &result.A));
  SLDS_RETURN_IF_ERROR(VectorFromJson(json["b"], Join(context, "b"), &result.b));
  SLDS_RETURN_IF_ERROR(MatrixFromJson(json["C"], Join(context, "C"), &result.C));
  SLDS_RETURN_IF_ERROR(MatrixFromJson(json["K"], Join(context, "K"), &result.K));
  SLDS_RETURN_IF_ERROR(MatrixFromJson(json["R"], Join(context, "R"), &result.R));
  const Eigen::Index n = result.A.rows(), m = result.C.rows();
  result.B = Eigen::MatrixXd::Zero(n, 0);
  result.D = Eigen::MatrixXd::Zero(m, 0);
  if (json.contains("B")) {
    SLDS_RETURN_IF_ERROR(MatrixFromJson(json["B"], Join(context, "B"), &result.B));
    // An n x 0 matrix is written as n empty rows; zero rows means n = 0 columns too.
    if (result.B.rows() == 0) result.B.resize(n, 0);
  }
  if (json.contains("D")) {
    SLDS_RETURN_IF_ERROR(MatrixFromJson(json["D"], Join(context, "D"), &result.D));
    if (result.D.rows() == 0) result.D.resize(m, 0);
  }
  std::string error;
  if (!result.IsValid(&error)) {
    return Status::Error((context.empty() ? std::string() : context + ": ") + error);
  }
  *model = std::move(result);
  return Status::Ok();
}

nlohmann::json SwitchingSystemToJson(const SwitchingSystem& system) {
  nlohmann::json json;
  json["format"] = "slds.switching_system";
  json["format_version"] = kModelFormatVersion;
  json["modes"] = nlohmann::json::array();
  for (const SwitchingMode& mode : system.modes) {
    nlohmann::json entry;
    entry["model"] = AffineStateSpaceToJson(mode.model);
    entry["initial_states"] = nlohmann::json::array();
    for (const Eigen::VectorXd& x0 : mode.initial_states) {
      entry["initial_states"].push_back(VectorToJson(x0));
    }
    entry["length_mean"] = mode.length_mean;
    entry["length_stddev"] = mode.length_stddev;
    if (mode.has_reset_map()) {
      entry["reset_matrix"] = MatrixToJson(mode.reset_matrix);
      entry["reset_offset"] = VectorToJson(mode.reset_offset);
    }
    json["modes"].push_back(std::move(entry));
  }
  return json;
}

Status SwitchingSystemFromJson(const nlohmann::json& json, const std::string& context,
                               SwitchingSystem* system) {
  CHECK(system != nullptr);
  SLDS_RETURN_IF_ERROR(CheckFormat(json, context, "slds.switching_system"));
  const std::string modes_field = Join(context, "modes");
  if (!json.contains("modes") || !json["modes"].is_array()) {
    return Status::Error("field " + modes_field + ": expected an array of modes");
  }
  SwitchingSystem result;
  for (size_t l = 0; l < json["modes"].size(); ++l) {
    const nlohmann::json& entry = json["modes"][l];
    const std::string where = modes_field + "[" + std::to_string(l) + "]";
    if (!entry.is_object()) return Status::Error("field " + where + ": expected an object");
    for (const char* required : {"model", "initial_states", "length_mean", "length_stddev"}) {
      if (!entry.contains(required)) {
        return Status::Error("field " + where + "." + required + ": missing");
      }
    }
    SwitchingMode mode;
    SLDS_RETURN_IF_ERROR(AffineStateSpaceFromJson(entry["model"], where + ".model", &mode.model));
    if (!entry["initial_states"].is_array()) {
      return Status::Error("field " + where + ".initial_states: expected an array");
    }
    for (size_t i = 0; i < entry["initial_states"].size(); ++i) {
      Eigen::VectorXd x0;
      SLDS_RETURN_IF_ERROR(VectorFromJson(entry["initial_states"][i],
                                          where + ".initial_states[" + std::to_string(i) + "]",
                                          &x0));
      mode.initial_states.push_back(std::move(x0));
    }
    SLDS_RETURN_IF_ERROR(ReadNumber(entry["length_mean"], where + ".length_mean",
                                    &mode.length_mean));
    SLDS_RETURN_IF_ERROR(ReadNumber(entry["length_stddev"], where + ".length_stddev",
                                    &mode.length_stddev));
    if (entry.contains("reset_matrix") != entry.contains("reset_offset")) {
      return Status::Error("field " + where +
                           ": reset_matrix and reset_offset go together");
    }
    if (entry.contains("reset_matrix")) {
      SLDS_RETURN_IF_ERROR(MatrixFromJson(entry["reset_matrix"], where + ".reset_matrix",
                                          &mode.reset_matrix));
      SLDS_RETURN_IF_ERROR(VectorFromJson(entry["reset_offset"], where + ".reset_offset",
                                          &mode.reset_offset));
    }
    result.modes.push_back(std::move(mode));
  }
  std::string error;
  if (!result.IsValid(&error)) {
    return Status::Error((context.empty() ? std::string() : context + ": ") + error);
  }
  *system = std::move(result);
  return Status::Ok();
}

Status ReadJsonFile(const std::string& path, nlohmann::json* json) {
  CHECK(json != nullptr);
  std::string contents;
  SLDS_RETURN_IF_ERROR(ReadFileToString(path, kMaxJsonBytes, &contents));
  return ParseJson(contents, path, json);
}

Status CheckJsonNesting(const std::string& contents, const std::string& path) {
  // One pass over the bytes, outside strings: the depth of [ and { (no recursion, no
  // allocation), so that a file nested 1e6 deep is refused before the parser builds
  // (and later recursively destroys or dumps) a tree that deep.
  int depth = 0;
  int line = 1;
  bool in_string = false;
  for (size_t i = 0; i < contents.size(); ++i) {
    const char c = contents[i];
    if (c == '\n') ++line;
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) {
        return Status::Error(path + " line " + std::to_string(line) + ": JSON nested deeper than " +
                             std::to_string(kMaxJsonDepth) + " levels");
      }
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return Status::Ok();
}

Status ParseJson(const std::string& contents, const std::string& path, nlohmann::json* json) {
  CHECK(json != nullptr);
  if (static_cast<std::int64_t>(contents.size()) > kMaxJsonBytes) {
    return Status::Error(path + ": " + std::to_string(contents.size()) +
                         " bytes of JSON, above the " + std::to_string(kMaxJsonBytes) +
                         "-byte limit");
  }
  SLDS_RETURN_IF_ERROR(CheckJsonNesting(contents, path));
  try {
    *json = nlohmann::json::parse(contents);
  } catch (const nlohmann::json::exception& error) {
    // Syntax errors and numbers out of the double range (1e999) alike.
    return Status::Error(path + ": not valid JSON: " + PrintableExcerpt(error.what(), 160));
  }
  return Status::Ok();
}

Status WriteAffineStateSpace(const AffineStateSpace& model, const std::string& path) {
  std::string error;
  if (!model.IsValid(&error)) return Status::Error(path + ": " + error);
  return WriteFileAtomically(path, AffineStateSpaceToJson(model).dump(1) + "\n");
}

Status CheckTopLevelFormatVersion(const nlohmann::json& json, const std::string& path,
                                  int max_version) {
  if (!json.is_object()) return Status::Error(path + ": expected a JSON object");
  if (!json.contains("format_version")) {
    return Status::Error(path + ": field format_version: missing (expected an integer from 1 "
                                "to " + std::to_string(max_version) + ")");
  }
  const nlohmann::json& version = json["format_version"];
  // 2.0 is the integer 2 (some JSON writers print every number as a float).
  const bool integral =
      version.is_number_integer() ||
      (version.is_number_float() && std::isfinite(version.get<double>()) &&
       version.get<double>() == std::floor(version.get<double>()) &&
       std::abs(version.get<double>()) < 1e9);
  if (!integral || version.get<int64_t>() < 1 || version.get<int64_t>() > max_version) {
    return Status::Error(path + ": field format_version: expected an integer from 1 to " +
                         std::to_string(max_version) + ", found " +
                         PrintableExcerpt(version.dump()));
  }
  return Status::Ok();
}

Status ReadAffineStateSpace(const std::string& path, AffineStateSpace* model) {
  nlohmann::json json;
  SLDS_RETURN_IF_ERROR(ReadJsonFile(path, &json));
  SLDS_RETURN_IF_ERROR(CheckTopLevelFormatVersion(json, path));
  return AffineStateSpaceFromJson(json, "", model).WithContext(path);
}

Status WriteSwitchingSystem(const SwitchingSystem& system, const std::string& path) {
  std::string error;
  if (!system.IsValid(&error)) return Status::Error(path + ": " + error);
  return WriteFileAtomically(path, SwitchingSystemToJson(system).dump(1) + "\n");
}

Status ReadSwitchingSystem(const std::string& path, SwitchingSystem* system) {
  nlohmann::json json;
  SLDS_RETURN_IF_ERROR(ReadJsonFile(path, &json));
  SLDS_RETURN_IF_ERROR(CheckTopLevelFormatVersion(json, path));
  return SwitchingSystemFromJson(json, "", system).WithContext(path);
}

}  // namespace slds
