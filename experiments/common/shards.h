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

#include "slds/base/status.h"

namespace slds {

// The run id of this process (flags defined in experiments/ sources, minus excluded).
std::string RunIdFromFlags(const std::vector<std::string>& excluded_flags);

// Checks that the shards (read from paths) come from the same run (equal "run_id"),
// are distinct (no shard_index twice, no file twice) and complete (every index of
// 0 .. num_shards - 1, one num_shards for all). The message names the file.
// Each shard must also say it was written by program ("program": "slds_evaluate"),
// so that one program's merge refuses another's shards.
Status CheckShardSet(const std::vector<nlohmann::json>& shards,
                     const std::vector<std::string>& paths, const std::string& program);

// Checks what is merged, not just where it comes from (a shard edited by hand keeps
// its run id): "errors" is a non-empty list; counts are whole numbers of at most 1e15
// and near-switch parts at most the whole; the shard's own "horizons" table (if any)
// equals sqrt(squared_error / count) of its sums to 1e-9; "intervals" (if any) count
// no more inside than in all. With same_entries, every shard holds the same
// (predictor, horizon) entries and the same keys that are not per-shard (model,
// bootstrap settings, ...), as shards of one run do.
Status CheckShardErrors(const std::vector<nlohmann::json>& shards,
                        const std::vector<std::string>& paths, bool same_entries);

}  // namespace slds

#endif  // SLDS_EXPERIMENTS_COMMON_SHARDS_H_
