#include "experiments/common/shards.h"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <gflags/gflags.h>
#include <glog/logging.h>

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
                     const std::vector<std::string>& paths) {
  CHECK_EQ(shards.size(), paths.size());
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

}  // namespace slds
