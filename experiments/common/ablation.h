// The ablation of linear vs switching models (the paper's Figure 5, and more).
//
// Clips are split by gait (walk or run: mean horizontal root speed below or above
// run_speed_mps). For every gait and every variant (what is changed from the default
// model: refinement, switch-time refinement, segmentation source, 2 or 4 modes, state
// dimension), each clip in turn is held out: the variant learns from the other clips of
// its gait and is scored on the held-out one (leave-one-clip-out); or, with
// AblationProtocol::kLeaveOneSubjectOut, each subject in turn (learning from the gait's
// other subjects, scored on every clip of the held-out one). Scores are kept as
// sums of squares in one PredictionErrors under the names "VARIANT|GAIT|PREDICTOR" (and
// "VARIANT|GAIT|PREDICTOR|CLIP" per held-out clip), so shards of the job list
// merge exactly (slds_merge, or AblationReport on the shard summaries).
// Figure 5 (training residuals): the default variant learned from every clip of the
// gait, one-step residuals on those same clips.
//
// Jobs: (gait, variant, held-out clip or subject) and one (gait, "figure5") per gait; job j runs
// on shard j mod num_shards.
//
//   slds::AblationOptions options;
//   nlohmann::json shard;
//   SLDS_RETURN_IF_ERROR(slds::RunAblationJobs(clips, options, 0, 1, &shard));
//   SLDS_RETURN_IF_ERROR(slds::WriteAblationReport({shard}, options, "results/ablation"));
#ifndef SLDS_EXPERIMENTS_COMMON_ABLATION_H_
#define SLDS_EXPERIMENTS_COMMON_ABLATION_H_

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "slds/base/status.h"
#include "slds/gait/gait_data.h"
#include "slds/gait/gait_pipeline.h"

namespace slds {

// A named change to the default learning options.
struct AblationVariant {
  std::string name;
  std::string description;
  GaitLearnOptions learn;
  bool offline_contacts = false;  // evaluate with the offline detector's contacts
  bool no_residual_carry = false; // evaluate without carrying the out-of-subspace residual
  bool contact_clock = false;     // evaluate with the gait's own clock (gait/contact_clock.h)
};

// default, var_free, offline_contacts, no_carry, contact_clock, phase_blend, var_cv, var_tie{0.1,0.3,1,3,10}, var_radius{0.8,0.9,0.99},
// var_unstable, state_space, no_refine, switching_iters10, subspace_per_mode, no_reset_map, refine_switch_times, paper, hip_extremum, reference, four_modes,
// n4, n8, n16 - each from base (the default model's options).
std::vector<AblationVariant> StandardVariants(const GaitLearnOptions& base);

// Which clips a job holds out. kLeaveOneClipOut: each clip of a gait in turn, learning
// from every other clip of the gait (the held-out clip's subject is in the training set).
// kLeaveOneSubjectOut: each subject of a gait in turn (the clip name's prefix before '_'),
// learning from the clips of the gait's other subjects and scoring every clip of the
// held-out subject - how the model does on a person it has never seen.
enum class AblationProtocol { kLeaveOneClipOut, kLeaveOneSubjectOut };

// "clip" / "subject".
const char* AblationProtocolName(AblationProtocol protocol);
Status ParseAblationProtocol(const std::string& name, AblationProtocol* protocol);

struct AblationOptions {
  GaitLearnOptions base;                // the default model
  AblationProtocol protocol = AblationProtocol::kLeaveOneClipOut;
  GaitEvaluateOptions evaluate;
  std::vector<std::string> variants;    // names from StandardVariants; empty: all
  double run_speed_mps = 2.2;           // walk/run split
  bool progress = true;                 // one line per job on stdout
  bool IsValid(std::string* error) const;
};

// "walk" or "run" from the clip's mean horizontal root speed.
Status ClassifyGait(const GaitClip& clip, double run_speed_mps, std::string* gait,
                    double* speed_mps);

// Runs this shard's jobs (the default variant's also with predictive intervals);
// *shard receives {"errors": ..., "intervals": ..., "held_out_traces": [...], "training": [...],
// "clips": [...], "jobs": n, "seconds": s, "learn_seconds": [...]}. The jobs of one
// training set share its linear model through cache (LinearModelCache: the same models
// as learning each alone); pass one cache to shards run in one process, or none for a
// cache of this call's own.
Status RunAblationJobs(const std::vector<GaitClip>& clips, const AblationOptions& options,
                       int shard_index, int num_shards, nlohmann::json* shard,
                       LinearModelCache* cache = nullptr);

// Merges shard summaries and writes DIR/ablation.csv, DIR/ablation.md and the figures
// (DIR/ablation_horizons_<gait>.png, DIR/ablation_variants_<gait>.png,
// DIR/figure5_<gait>.png, and from the default variant's held-out clips
// DIR/ablation_bands_<gait>.png, DIR/figure5_held_out_<gait>.png and the interval
// coverage table: experiments/common/ablation_figures.h). *merged (optional) receives the
// merged summary (with "intervals", "held_out_traces" and "horizon_bands").
Status WriteAblationReport(const std::vector<nlohmann::json>& shards,
                           const AblationOptions& options, const std::string& directory,
                           nlohmann::json* merged);

}  // namespace slds

#endif  // SLDS_EXPERIMENTS_COMMON_ABLATION_H_
