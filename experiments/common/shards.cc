#include "experiments/common/shards.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "slds/base/file_util.h"

namespace slds {
namespace {

class Fnv1a {
 public:
  void Add(const char* data, size_t size) {
    for (size_t i = 0; i < size; ++i) {
      hash_ ^= static_cast<unsigned char>(data[i]);
      hash_ *= 1099511628211ULL;
    }
  }
  void Add(const std::string& text) { Add(text.data(), text.size() + 1); }
  std::string Hex() const {
    char text[17];
    std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(hash_));
    return text;
  }

 private:
  uint64_t hash_ = 14695981039346656037ULL;
};

void AddInput(const std::string& item, Fnv1a* hash) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (fs::is_regular_file(item, error)) {
    std::ifstream in(item, std::ios::binary);
    char buffer[65536];
    while (in.read(buffer, sizeof(buffer)) || in.gcount() > 0) {
      hash->Add(buffer, static_cast<size_t>(in.gcount()));
    }
  } else if (fs::is_directory(item, error)) {
    std::vector<std::string> entries;
    for (const fs::directory_entry& entry : fs::directory_iterator(item, error)) {
      std::error_code size_error;
      const auto size = entry.is_regular_file(size_error) ? entry.file_size(size_error) : 0;
      entries.push_back(entry.path().filename().string() + ":" + std::to_string(size));
    }
    std::sort(entries.begin(), entries.end());
    for (const std::string& entry : entries) hash->Add(entry);
  }
}

int IntegerField(const nlohmann::json& shard, const char* key) {
  if (!shard.contains(key) || !shard[key].is_number_integer()) return -1;
  const int64_t value = shard[key].get<int64_t>();
  return value < 0 || value > 1000000 ? -1 : static_cast<int>(value);
}

}  // namespace

std::string RunIdFromFlags(const std::vector<std::string>& excluded_flags) {
  std::vector<gflags::CommandLineFlagInfo> flags;
  gflags::GetAllFlags(&flags);  // sorted by name
  Fnv1a hash;
  for (const gflags::CommandLineFlagInfo& info : flags) {
    if (info.filename.find("experiments/") == std::string::npos) continue;
    if (std::find(excluded_flags.begin(), excluded_flags.end(), info.name) !=
        excluded_flags.end()) {
      continue;
    }
    hash.Add(info.name + "=" + info.current_value);
    if (info.type != "string") continue;
    std::stringstream stream(info.current_value);
    std::string item;
    while (std::getline(stream, item, ',')) {
      if (!item.empty()) AddInput(item, &hash);
    }
  }
  return hash.Hex();
}

Status CheckShardSet(const std::vector<nlohmann::json>& shards,
                     const std::vector<std::string>& paths, const std::string& program) {
  CHECK_EQ(shards.size(), paths.size());
  for (size_t s = 0; s < shards.size(); ++s) {
    const nlohmann::json& shard = shards[s];
    if (!shard.is_object() || !shard.contains("program") || !shard["program"].is_string()) {
      return Status::Error(paths[s] + ": not a shard of " + program +
                           " (no \"program\" field; rerun the shard)");
    }
    if (shard["program"] != program) {
      return Status::Error(paths[s] + ": a shard of " +
                           PrintableExcerpt(shard["program"].get<std::string>()) +
                           ", expected one of " + program);
    }
  }
  std::map<int, std::string> seen;
  std::map<std::string, std::string> files;
  for (size_t s = 0; s < shards.size(); ++s) {
    const std::string& path = paths[s];
    const nlohmann::json& shard = shards[s];
    std::error_code error;
    const std::string canonical = std::filesystem::weakly_canonical(path, error).string();
    if (files.count(canonical)) {
      return Status::Error(path + ": given twice (also as " + files[canonical] + ")");
    }
    files[canonical] = path;
    if (!shard.is_object() || !shard.contains("run_id") || !shard["run_id"].is_string()) {
      return Status::Error(path + ": no \"run_id\" (not a shard summary of this version; "
                                  "rerun the shard)");
    }
    if (shard["run_id"] != shards[0]["run_id"]) {
      return Status::Error(path + ": run_id " + shard["run_id"].get<std::string>() +
                           " differs from " + paths[0] + "'s " +
                           shards[0]["run_id"].get<std::string>() +
                           " (shards of different runs: model, clips or options differ)");
    }
    const int index = IntegerField(shard, "shard_index");
    const int count = IntegerField(shard, "num_shards");
    if (index < 0 || count < 1 || index >= count) {
      return Status::Error(path + ": expected integers 0 <= shard_index < num_shards");
    }
    if (count != IntegerField(shards[0], "num_shards")) {
      return Status::Error(path + ": num_shards " + std::to_string(count) + " differs from " +
                           paths[0] + "'s");
    }
    if (seen.count(index)) {
      return Status::Error(path + ": shard_index " + std::to_string(index) +
                           " given twice (also in " + seen[index] + ")");
    }
    seen[index] = path;
  }
  const int count = shards.empty() ? 0 : IntegerField(shards[0], "num_shards");
  if (static_cast<int>(seen.size()) != count) {
    std::string missing;
    for (int i = 0; i < count; ++i) {
      if (!seen.count(i)) missing += (missing.empty() ? "" : ",") + std::to_string(i);
    }
    return Status::Error(paths[0] + ": incomplete shard set: " + std::to_string(seen.size()) +
                         " of " + std::to_string(count) + " shards given, missing shard_index " +
                         missing);
  }
  return Status::Ok();
}

namespace {

// Keys that differ from shard to shard by design.
bool IsPerShardKey(const std::string& key) {
  static const char* const kKeys[] = {"errors", "clips", "horizons", "horizons_near_switches",
                                      "shard_index", "intervals", "errors_by_clip", "seconds",
                                      "training", "learn_seconds", "failures", "jobs"};
  return std::find(std::begin(kKeys), std::end(kKeys), key) != std::end(kKeys);
}

bool Close(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b)) + 1e-300; }

}  // namespace

Status CheckShardErrors(const std::vector<nlohmann::json>& shards,
                        const std::vector<std::string>& paths, bool same_entries) {
  CHECK_EQ(shards.size(), paths.size());
  constexpr double kMaxCount = 1e15;
  std::set<std::pair<std::string, int64_t>> first_entries;
  for (size_t s = 0; s < shards.size(); ++s) {
    const std::string& path = paths[s];
    const nlohmann::json& shard = shards[s];
    if (!shard.contains("errors") || !shard["errors"].is_array() || shard["errors"].empty()) {
      return Status::Error(path + ": \"errors\" must be a non-empty list of sums");
    }
    std::set<std::pair<std::string, int64_t>> entries;
    for (const nlohmann::json& entry : shard["errors"]) {
      if (!entry.is_object() || !entry.contains("predictor") || !entry["predictor"].is_string() ||
          !entry.contains("frames") || !entry["frames"].is_number_integer()) {
        return Status::Error(path + ": errors: every entry needs a predictor and frames");
      }
      const std::string predictor = entry["predictor"].get<std::string>();
      const int64_t frames = entry["frames"].get<int64_t>();
      const std::string what = path + ": errors of " + PrintableExcerpt(predictor) + " k=" +
                               std::to_string(frames);
      if (!entries.insert({predictor, frames}).second) return Status::Error(what + ": given twice");
      double values[4];
      const char* const keys[4] = {"squared_error", "count", "near_squared_error", "near_count"};
      for (int k = 0; k < 4; ++k) {
        if (!entry.contains(keys[k]) || !entry[keys[k]].is_number()) {
          return Status::Error(what + ": '" + keys[k] + "' is missing or not a number");
        }
        values[k] = entry[keys[k]].get<double>();
        if (!std::isfinite(values[k]) || values[k] < 0.0) {
          return Status::Error(what + ": '" + keys[k] + "' must be a finite number >= 0");
        }
      }
      const double squared = values[0], count = values[1], near_squared = values[2],
                   near_count = values[3];
      if (count > kMaxCount || near_count > kMaxCount || count != std::floor(count) ||
          near_count != std::floor(near_count)) {
        return Status::Error(what + ": counts must be whole numbers of at most 1e15");
      }
      if (near_count > count || near_squared > squared * (1.0 + 1e-9) ||
          (count == 0.0 && squared > 0.0) || (near_count == 0.0 && near_squared > 0.0)) {
        return Status::Error(what + ": inconsistent sums (the near-switch part exceeds the "
                                    "whole, or a sum without a count)");
      }
      // The shard's own table was computed from these sums.
      if (shard.contains("horizons") && shard["horizons"].is_array() && count > 0.0) {
        bool found = false;
        for (const nlohmann::json& row : shard["horizons"]) {
          if (!row.is_object() || !row.contains("frames") || row["frames"] != frames) continue;
          found = row.contains(predictor) && row[predictor].is_number();
          if (found && !Close(row[predictor].get<double>(), std::sqrt(squared / count))) {
            return Status::Error(what + ": the sums give RMS " +
                                 std::to_string(std::sqrt(squared / count)) +
                                 " but the shard's horizons table says " +
                                 std::to_string(row[predictor].get<double>()) +
                                 " (edited or corrupt shard)");
          }
        }
        if (!found) {
          return Status::Error(what + ": missing from the shard's horizons table");
        }
      }
    }
    if (shard.contains("intervals")) {
      if (!shard["intervals"].is_array()) return Status::Error(path + ": intervals: expected a list");
      for (const nlohmann::json& entry : shard["intervals"]) {
        if (!entry.is_object() || !entry.contains("count") || !entry["count"].is_number() ||
            !entry.contains("inside") || !entry["inside"].is_array()) {
          return Status::Error(path + ": intervals: every entry needs count and inside");
        }
        const double count = entry["count"].get<double>();
        if (!(count >= 0.0 && count <= kMaxCount) || count != std::floor(count)) {
          return Status::Error(path + ": intervals: count must be a whole number in [0, 1e15]");
        }
        for (const nlohmann::json& inside : entry["inside"]) {
          if (!inside.is_number() || !(inside.get<double>() >= 0.0) ||
              inside.get<double>() > count) {
            return Status::Error(path + ": intervals: an inside count is negative or above "
                                        "its count");
          }
        }
      }
    }
    if (!same_entries) continue;
    if (s == 0) {
      first_entries = entries;
      continue;
    }
    if (entries != first_entries) {
      return Status::Error(path + ": its (predictor, horizon) entries differ from " + paths[0] +
                           "'s (renamed predictor or changed horizons: not one run)");
    }
    for (const auto& item : shard.items()) {
      if (IsPerShardKey(item.key())) continue;
      if (!shards[0].contains(item.key()) || shards[0][item.key()] != item.value()) {
        return Status::Error(path + ": field \"" + PrintableExcerpt(item.key()) +
                             "\" differs from " + paths[0] + "'s (not one run)");
      }
    }
    for (const auto& item : shards[0].items()) {
      if (!IsPerShardKey(item.key()) && !shard.contains(item.key())) {
        return Status::Error(path + ": field \"" + PrintableExcerpt(item.key()) +
                             "\" is missing (present in " + paths[0] + ")");
      }
    }
  }
  return Status::Ok();
}

}  // namespace slds
