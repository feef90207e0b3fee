// Sharded sweeps: a run id that every shard of one run shares, and the checks a merge
// makes before it adds shard sums together.
//
// A run id is a 64-bit FNV-1a hash (16 hex digits) of the program's own flags (all but
// the shard index and the output paths) and of the inputs they name (file contents;
// for a folder, the names and sizes of its files). Shards of the same sweep run as
// separate processes (a Slurm array, GNU parallel) and still agree on it; shards of a
// different model, clip list or option differ.
//
//   summary["run_id"] = slds::RunIdFromFlags({"shard_index", "summary_json"});
//   ...
//   slds::ExitIfError(slds::CheckShardSet(shards, paths));   // in the merge
#ifndef SLDS_EXPERIMENTS_COMMON_SHARDS_H_
#define SLDS_EXPERIMENTS_COMMON_SHARDS_H_

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "slds/models/status.h"

namespace slds {

// The run id of this process (flags defined in experiments/ sources, minus excluded).
std::string RunIdFromFlags(const std::vector<std::string>& excluded_flags);

// Checks that the shards (read from paths) come from the same run (equal "run_id"),
// are distinct (no shard_index twice, no file twice) and complete (every index of
// 0 .. num_shards - 1, one num_shards for all). The message names the file.
Status CheckShardSet(const std::vector<nlohmann::json>& shards,
                     const std::vector<std::string>& paths);

}  // namespace slds

#endif  // SLDS_EXPERIMENTS_COMMON_SHARDS_H_
