#include "experiments/common/ablation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <set>
#include <sstream>

#include <glog/logging.h>

#include "experiments/common/ablation_figures.h"
#include "slds/base/enum_names.h"
#include "slds/base/file_util.h"
#include "slds/base/gnuplot.h"
#include "slds/base/string_printf.h"
#include "slds/gait/paired_bootstrap.h"
#include "slds/mocap/kinematics.h"

namespace slds {
namespace {

constexpr const char* kFigure5 = "figure5";

std::string Key(const std::string& variant, const std::string& gait, const std::string& predictor) {
  return variant + "|" + gait + "|" + predictor;
}

std::vector<std::string> Split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, separator)) parts.push_back(part);
  return parts;
}

std::string Format(double value, int precision = 3) {
  if (!std::isfinite(value)) return "-";
  return StringPrintf("%.*f", precision, value);
}

struct Job {
  std::string gait;
  std::string variant;        // or kFigure5
  std::vector<int> held_out;  // clip indices (one clip, or every clip of a subject); empty for figure5
  std::string label;          // the held-out clip or subject ("" for figure5)
};

// The differences the report states, each with a 95 % paired-bootstrap interval over
// the held-out clips (two-stage over subjects when the gait has several): per variant,
// switching minus linear and switching minus the lead variant's VAR; each variant's
// switching minus the lead variant's. Degrees; "n.s." where the interval contains 0.
Status ComparisonIntervals(const PredictionErrors& errors, const std::string& gait,
                           const std::vector<std::string>& variants, const std::string& lead,
                           const std::vector<int>& horizons, const nlohmann::json& clips,
                           std::ostringstream* md, nlohmann::json* out) {
  std::vector<std::string> names, subjects;
  for (const nlohmann::json& clip : clips) {
    if (clip["gait"] != gait) continue;
    names.push_back(clip["clip"].get<std::string>());
    subjects.push_back(ClipSubject(names.back()));
  }
  struct Comparison {
    std::string variant, label, a, b;
  };
  std::vector<Comparison> comparisons;
  for (const std::string& variant : variants) {
    comparisons.push_back({variant, "switching - linear", Key(variant, gait, "switching"),
                           Key(variant, gait, "linear")});
    comparisons.push_back({variant, "switching - var (" + lead + ")", Key(variant, gait, "switching"),
                           Key(lead, gait, "var")});
    if (variant != lead) {
      comparisons.push_back({variant, "switching - switching (" + lead + ")",
                             Key(variant, gait, "switching"), Key(lead, gait, "switching")});
    }
  }
  *md << "Differences of RMS errors (degrees) with 95 % paired-bootstrap intervals over the "
         "held-out clips (clips drawn within subjects drawn, when there are several; 2000 "
         "replicates); n.s.: the interval contains 0.\n\n| variant | difference |";
  for (int k : horizons) *md << " k=" << k << " |";
  *md << "\n|---|---|";
  for (size_t h = 0; h < horizons.size(); ++h) *md << "---|";
  *md << "\n";
  for (const Comparison& c : comparisons) {
    *md << "| " << c.variant << " | " << c.label << " |";
    for (int k : horizons) {
      std::vector<PairedNames> pairs;
      for (size_t i = 0; i < names.size(); ++i) {
        pairs.push_back({c.a + "|" + names[i], c.b + "|" + names[i], subjects[i]});
      }
      const std::vector<PairedUnit> units = PairedUnits(errors, pairs, k, false);
      if (units.size() < 2) {
        *md << " - |";
        continue;
      }
      BootstrapInterval ci;
      SLDS_RETURN_IF_ERROR(PairedBootstrapRmsDifference(units, PairedBootstrapOptions(), &ci));
      *md << " " << Format(ci.estimate) << " [" << Format(ci.lo) << ", " << Format(ci.hi) << "]"
          << (ci.Significant() ? "" : " n.s.") << " |";
      out->push_back({{"gait", gait}, {"variant", c.variant}, {"difference", c.label},
                      {"frames", k}, {"estimate", ci.estimate}, {"ci", {ci.lo, ci.hi}},
                      {"clips", ci.units}, {"subjects", ci.groups}, {"significant", ci.Significant()}});
    }
    *md << "\n";
  }
  *md << "\n";
  return Status::Ok();
}

// A held-out job's scores: every held-out clip's errors under "VARIANT|GAIT|p" and
// "VARIANT|GAIT|p|CLIP"; the default variant also scores its intervals, and the gait's
// first clip gives the held-out Figure 5 (experiments/common/ablation_figures.h).
Status EvaluateHeldOutJob(const Job& job, const std::vector<GaitClip>& clips, int first_clip, const GaitModel& model,
                          GaitEvaluateOptions evaluate, PredictionErrors* errors, IntervalScores* intervals,
                          nlohmann::json* traces) {
  const bool is_default = job.variant == "default";
  if (is_default) evaluate.predictive_sds = true;
  for (int c : job.held_out) {
    PredictionErrors clip_errors;
    ClipPredictions predictions;
    SLDS_RETURN_IF_ERROR(EvaluateGaitClip(model, clips[c], evaluate, &clip_errors,
                                          is_default ? &predictions : nullptr));
    if (is_default) {
      const int first = FramesAtRate(evaluate.first_frame, clips[c].sample_rate_hz, 0);
      AddAblationIntervals(model, clips[c], predictions, evaluate.horizons, first, job.gait, intervals);
      if (c == first_clip) traces->push_back(HeldOutErrorTrace(clips[c], predictions, evaluate.horizons, job.gait, first));
    }
    // Rename predictor p to VARIANT|GAIT|p, and VARIANT|GAIT|p|CLIP per clip.
    errors->Merge(clip_errors.Renamed([&](const std::string& p) { return Key(job.variant, job.gait, p); }));
    errors->Merge(clip_errors.Renamed([&](const std::string& p) {
      return Key(job.variant, job.gait, p) + "|" + clips[c].name();
    }));
  }
  return Status::Ok();
}

}  // namespace

constexpr EnumName<AblationProtocol> kAblationProtocolNames[] = {
    {AblationProtocol::kLeaveOneClipOut, "clip"},
    {AblationProtocol::kLeaveOneSubjectOut, "subject"}};

const char* AblationProtocolName(AblationProtocol protocol) {
  return NameOf(kAblationProtocolNames, protocol, "clip");
}

Status ParseAblationProtocol(const std::string& name, AblationProtocol* protocol) {
  CHECK(protocol != nullptr);
  if (!ParseName(kAblationProtocolNames, name, protocol)) {
    return Status::Error("protocol \"" + name + "\": expected " + NameList(kAblationProtocolNames));
  }
  return Status::Ok();
}

std::vector<AblationVariant> StandardVariants(const GaitLearnOptions& base) {
  std::vector<AblationVariant> variants;
  auto add = [&](const std::string& name, const std::string& description, auto change) {
    AblationVariant variant{name, description, base};
    change(&variant.learn);
    variants.push_back(variant);
  };
  add("default", std::string("robust contacts, 2 modes, ") +
                     (base.mode_family == ModeFamily::kAutoregressive
                          ? "switching VAR(" + std::to_string(base.var_order) + ") modes, tie weight " +
                                (base.tie_weight < 0 ? std::string("cross-validated") : std::to_string(base.tie_weight).substr(0, 4))
                          : "state-space modes, n = " + std::to_string(base.state_dim) + ", PEM"),
      [](GaitLearnOptions*) {});
  add("var_free", "switching VAR modes fitted freely (tie weight 0)", [](GaitLearnOptions* o) {
    o->mode_family = ModeFamily::kAutoregressive;
    o->tie_weight = 0.0;
  });
  variants.push_back({"offline_contacts",
                      "the default model, evaluated with the offline detector's contacts (delayed)",
                      base, true});
  variants.push_back({"no_carry",
                      "the default model, predictions inside the PCA subspace only (no residual carried)",
                      base, false, true});
  variants.push_back({"contact_clock",
                      "the default model, future contacts from the clip's own steps, expectation over the "
                      "next contact time (gait/contact_clock.h)",
                      base, false, false, true});
  add("phase_blend", "the default model blended per horizon with the phase template (weights by inner CV)",
      [](GaitLearnOptions* o) { o->phase_blend = true; });
  add("var_cv", "switching VAR modes, tie weight by nested leave-one-subject-out cross-validation",
      [](GaitLearnOptions* o) {
        o->mode_family = ModeFamily::kAutoregressive;
        o->tie_weight = -1.0;
      });
  // The tie weight and the stability margin around the defaults (choose them by the
  // leave-one-subject-out protocol).
  for (const char* weight : {"0.1", "0.3", "1", "3", "10"}) {
    add(std::string("var_tie") + weight, std::string("switching VAR modes, tie weight ") + weight,
        [weight](GaitLearnOptions* o) {
          o->mode_family = ModeFamily::kAutoregressive;
          o->tie_weight = std::stod(weight);
        });
  }
  for (const char* radius : {"0.8", "0.9", "0.99"}) {
    add(std::string("var_radius") + radius, std::string("switching VAR modes, worst cycle radius <= ") + radius,
        [radius](GaitLearnOptions* o) {
          o->mode_family = ModeFamily::kAutoregressive;
          o->max_cycle_radius = std::stod(radius);
        });
  }
  add("var_unstable", "switching VAR modes without the stability projection",
      [](GaitLearnOptions* o) {
        o->mode_family = ModeFamily::kAutoregressive;
        o->enforce_stability = false;
      });
  // The paper's state-space modes (the round-1 default: from the linear model, one Ceres
  // iteration of the joint problem) and their variants.
  auto state_space = [](GaitLearnOptions* o) { o->mode_family = ModeFamily::kStateSpace; };
  add("state_space", "state-space modes from the linear model, n = " + std::to_string(base.state_dim) +
                         ", PEM stopped after 1 joint iteration", state_space);
  add("no_refine", "state-space modes, subspace identification only (no PEM)", [&](GaitLearnOptions* o) {
    state_space(o);
    o->refine = false;
  });
  add("switching_iters10", "state-space modes, joint refinement run for 10 Ceres iterations",
      [&](GaitLearnOptions* o) {
        state_space(o);
        o->switching_max_iterations = 10;
      });
  add("subspace_per_mode", "state-space modes identified from their own segments (the paper's start)",
      [&](GaitLearnOptions* o) {
        state_space(o);
        o->mode_start = ModeStart::kSubspacePerMode;
        o->switching_max_iterations = 0;  // its start is not the linear model: refine fully
      });
  add("no_reset_map", "state-space modes, no learned contact reset map (state carries over)",
      [&](GaitLearnOptions* o) {
        state_space(o);
        o->reset_maps = false;
      });
  add("refine_switch_times", "state-space modes, PEM and switch times (+-3 frames)", [&](GaitLearnOptions* o) {
    state_space(o);
    o->refine_switch_times = true;
  });
  add("paper", "contacts from the paper's detector", [](GaitLearnOptions* o) {
    o->segmentation = SegmentationSource::kPaper;
  });
  add("hip_extremum", "contacts from the hip-extremum rule", [](GaitLearnOptions* o) {
    o->segmentation = SegmentationSource::kHipExtremum;
  });
  add("reference", "contacts from the kinematic reference (perfect segmentation)",
      [](GaitLearnOptions* o) { o->segmentation = SegmentationSource::kReference; });
  add("four_modes", "4 modes: heel strikes and toe-offs", [](GaitLearnOptions* o) { o->num_modes = 4; });
  for (int n : {4, 8, 16}) {
    add("n" + std::to_string(n), "state-space modes of dimension " + std::to_string(n),
        [&, n](GaitLearnOptions* o) {
          state_space(o);
          o->state_dim = n;
        });
  }
  return variants;
}

bool AblationOptions::IsValid(std::string* error) const {
  if (!base.IsValid(error) || !evaluate.IsValid(error)) return false;
  const std::vector<AblationVariant> all = StandardVariants(base);
  for (const std::string& name : variants) {
    const bool known = std::any_of(all.begin(), all.end(),
                                   [&](const AblationVariant& v) { return v.name == name; });
    if (!known) {
      if (error) *error = "unknown variant \"" + name + "\"";
      return false;
    }
  }
  if (!(run_speed_mps > 0.0)) {
    if (error) *error = "run_speed_mps must be > 0";
    return false;
  }
  return true;
}

Status ClassifyGait(const GaitClip& clip, double run_speed_mps, std::string* gait,
                    double* speed_mps) {
  JointPositions joints;
  SLDS_RETURN_IF_ERROR(ComputeJointPositions(clip.skeleton, clip.motion, &joints));
  const Eigen::Matrix3Xd& root = joints.positions[0];
  const int T = static_cast<int>(root.cols());
  double path = 0.0;
  for (int t = 1; t < T; ++t) path += std::hypot(root(0, t) - root(0, t - 1), root(2, t) - root(2, t - 1));
  const double speed = T > 1 ? path * clip.sample_rate_hz / (T - 1) : 0.0;
  *gait = speed >= run_speed_mps ? "run" : "walk";
  if (speed_mps) *speed_mps = speed;
  return Status::Ok();
}

Status RunAblationJobs(const std::vector<GaitClip>& clips, const AblationOptions& options,
                       int shard_index, int num_shards, nlohmann::json* shard,
                       LinearModelCache* cache) {
  CHECK(shard != nullptr);
  LinearModelCache own_cache;
  if (cache == nullptr) cache = &own_cache;
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("AblationOptions: " + error);
  if (num_shards < 1 || shard_index < 0 || shard_index >= num_shards) {
    return Status::Error("need 0 <= shard_index < num_shards");
  }
  const auto start = std::chrono::steady_clock::now();
  std::map<std::string, std::vector<int>> by_gait;
  nlohmann::json clip_list = nlohmann::json::array();
  for (size_t c = 0; c < clips.size(); ++c) {
    std::string gait;
    double speed = 0.0;
    SLDS_RETURN_IF_ERROR(ClassifyGait(clips[c], options.run_speed_mps, &gait, &speed));
    by_gait[gait].push_back(static_cast<int>(c));
    clip_list.push_back({{"clip", clips[c].name()}, {"gait", gait}, {"speed_mps", speed},
                         {"frames", clips[c].num_frames()}});
  }
  std::vector<AblationVariant> variants;
  for (const AblationVariant& v : StandardVariants(options.base)) {
    if (options.variants.empty() ||
        std::find(options.variants.begin(), options.variants.end(), v.name) != options.variants.end()) {
      variants.push_back(v);
    }
  }
  std::vector<Job> jobs;
  for (const auto& [gait, members] : by_gait) {
    jobs.push_back({gait, kFigure5, {}, ""});
    // The held-out groups: single clips, or the clips of each subject.
    std::vector<std::pair<std::string, std::vector<int>>> groups;
    for (int c : members) {
      const std::string label = options.protocol == AblationProtocol::kLeaveOneSubjectOut
                                    ? ClipSubject(clips[c].name()) : clips[c].name();
      auto group = std::find_if(groups.begin(), groups.end(),
                                [&](const auto& g) { return g.first == label; });
      if (group == groups.end()) {
        groups.push_back({label, {c}});
      } else {
        group->second.push_back(c);
      }
    }
    if (groups.size() < 2) continue;  // nothing to hold out
    for (const AblationVariant& v : variants) {
      for (const auto& [label, held_out] : groups) jobs.push_back({gait, v.name, held_out, label});
    }
  }
  // Without a held-out job the tables would be empty: refuse before any work.
  if (std::none_of(jobs.begin(), jobs.end(), [](const Job& job) { return !job.held_out.empty(); })) {
    const char* unit = options.protocol == AblationProtocol::kLeaveOneSubjectOut ? "subject" : "clip";
    return Status::Error(std::string("no ablation job: the ") + AblationProtocolName(options.protocol) +
                         " protocol holds out one " + unit + " of a gait and learns from the others, "
                         "so it needs at least two " + unit + "s of one gait (walk or run); got " +
                         std::to_string(clips.size()) + " clips");
  }
  PredictionErrors errors;
  IntervalScores intervals;
  nlohmann::json traces = nlohmann::json::array();
  nlohmann::json training = nlohmann::json::array();
  nlohmann::json learn_seconds = nlohmann::json::array();
  nlohmann::json failures = nlohmann::json::array();
  int done = 0;
  for (size_t j = 0; j < jobs.size(); ++j) {
    if (static_cast<int>(j % num_shards) != shard_index) continue;
    const Job& job = jobs[j];
    const std::vector<int>& members = by_gait[job.gait];
    std::vector<GaitClip> train;
    for (int c : members) {
      if (std::find(job.held_out.begin(), job.held_out.end(), c) == job.held_out.end()) {
        train.push_back(clips[c]);
      }
    }
    GaitLearnOptions learn = options.base;
    GaitEvaluateOptions evaluate = options.evaluate;
    if (job.variant != kFigure5) {
      const AblationVariant& variant = *std::find_if(
          variants.begin(), variants.end(), [&](const AblationVariant& v) { return v.name == job.variant; });
      learn = variant.learn;
      if (variant.offline_contacts) evaluate.online_contacts = false;
      if (variant.no_residual_carry) evaluate.residual_carry = ResidualCarry::kNone;
      if (variant.contact_clock) evaluate.contact_clock = true;
    }
    // Only the default variant's intervals are scored: the others skip the calibration's
    // fold refits (their predictions do not depend on it).
    if (job.variant != "default") learn.interval_calibration = false;
    if (options.progress) {
      std::cout << "[ablation " << j + 1 << "/" << jobs.size() << "] " << job.gait << " "
                << job.variant << (job.label.empty() ? "" : " held out " + job.label)
                << ": learning from " << train.size() << " clips" << std::endl;
    }
    GaitModel model;
    GaitLearnSummary learned;
    const Status status = LearnGaitModel(train, learn, &model, &learned, cache);
    if (!status.ok()) {
      // A variant that cannot learn from these clips (e.g. a mode without segments) is
      // reported in the table as failed, with the reason; the sweep goes on.
      failures.push_back({{"gait", job.gait}, {"variant", job.variant},
                          {"held_out", job.label},
                          {"error", status.message()}});
      if (options.progress) std::cout << "  failed: " << status.message() << std::endl;
      continue;
    }
    learn_seconds.push_back({{"gait", job.gait}, {"variant", job.variant},
                             {"frames", [&] { int f = 0; for (auto& c : train) f += c.num_frames(); return f; }()},
                             {"seconds", learned.seconds},
                             {"interval_seconds", learned.interval_seconds},
                             {"interval_cpu_seconds", learned.interval_cpu_seconds},
                             {"linear_model_cached", learned.linear_model_cached},
                             {"cost_initial", learned.cost_initial},
                             {"cost_final", learned.cost_final}});
    if (job.variant == kFigure5) {
      for (size_t k = 0; k < train.size(); ++k) {
        TrainingResiduals residuals;
        SLDS_RETURN_IF_ERROR(ComputeTrainingResiduals(model, train[k], learned.segmentations[k],
                                                      options.evaluate.near_radius, &residuals));
        const double channels = static_cast<double>(model.channels.size());
        std::vector<double> s_norm, l_norm;
        for (int t = 0; t < residuals.switching.cols(); ++t) {
          s_norm.push_back(std::sqrt(residuals.switching.col(t).squaredNorm() / channels));
          l_norm.push_back(std::sqrt(residuals.linear.col(t).squaredNorm() / channels));
        }
        training.push_back({{"gait", job.gait}, {"clip", train[k].name()},
                            {"switching_rms", residuals.switching_rms},
                            {"linear_rms", residuals.linear_rms},
                            {"switching_near_rms", residuals.switching_near_rms},
                            {"linear_near_rms", residuals.linear_near_rms},
                            {"switches", residuals.switches},
                            {"reference_heel_strikes", residuals.reference_heel_strikes},
                            {"switching_residual", s_norm},
                            {"linear_residual", l_norm}});
      }
    } else {
      SLDS_RETURN_IF_ERROR(EvaluateHeldOutJob(job, clips, members.front(), model, evaluate, &errors, &intervals,
                                              &traces));
    }
    ++done;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  *shard = {{"errors", errors.ToJson()}, {"intervals", intervals.ToJson()}, {"held_out_traces", traces},
            {"training", training}, {"clips", clip_list},
            {"learn_seconds", learn_seconds}, {"failures", failures},
            {"jobs", done}, {"jobs_total", jobs.size()}, {"shard_index", shard_index},
            {"num_shards", num_shards}, {"seconds", seconds},
            {"protocol", AblationProtocolName(options.protocol)}};
  return Status::Ok();
}

namespace {

// What the shards of one ablation hold together.
struct MergedAblation {
  PredictionErrors errors;
  IntervalScores intervals;
  nlohmann::json traces = nlohmann::json::array();
  nlohmann::json training = nlohmann::json::array();
  nlohmann::json learn_seconds = nlohmann::json::array();
  nlohmann::json failures = nlohmann::json::array();
  nlohmann::json clips;
  std::string protocol;
};

Status MergeAblationShards(const std::vector<nlohmann::json>& shards, MergedAblation* merged) {
  PredictionErrors& errors = merged->errors;
  nlohmann::json& training = merged->training;
  nlohmann::json& learn_seconds = merged->learn_seconds;
  nlohmann::json& failures = merged->failures;
  nlohmann::json& clips = merged->clips;
  std::string& protocol = merged->protocol;
  for (const nlohmann::json& shard : shards) {
    if (!shard.is_object() || !shard.contains("errors")) {
      return Status::Error("not an ablation shard summary (no \"errors\" field)");
    }
    PredictionErrors part;
    SLDS_RETURN_IF_ERROR(PredictionErrors::FromJson(shard["errors"], &part));
    errors.Merge(part);
    if (shard.contains("intervals")) {
      IntervalScores scores;
      SLDS_RETURN_IF_ERROR(IntervalScores::FromJson(shard["intervals"], &scores));
      merged->intervals.Merge(scores);
    }
    if (shard.contains("held_out_traces")) {
      for (const nlohmann::json& trace : shard["held_out_traces"]) merged->traces.push_back(trace);
    }
    for (const char* key : {"training", "learn_seconds", "failures"}) {
      if (!shard.contains(key)) continue;
      nlohmann::json& target = std::string(key) == "training" ? training
                               : std::string(key) == "learn_seconds" ? learn_seconds : failures;
      for (const nlohmann::json& item : shard[key]) target.push_back(item);
    }
    if (shard.contains("clips")) clips = shard["clips"];
    const std::string shard_protocol = shard.value("protocol", std::string("clip"));
    if (protocol.empty()) protocol = shard_protocol;
    if (shard_protocol != protocol) {
      return Status::Error("shards of different protocols (" + protocol + ", " + shard_protocol + ")");
    }
  }
  return Status::Ok();
}

// The report's index: variants in StandardVariants order, gaits and horizons as found,
// the predictors each "variant|gait" has.
struct AblationIndex {
  std::vector<std::string> variant_order;
  std::set<std::string> gaits;
  std::map<std::string, std::set<std::string>> predictors_of;
  std::vector<int> horizons;
};

AblationIndex IndexAblation(const PredictionErrors& errors, const AblationOptions& options) {
  AblationIndex index;
  std::vector<std::string>& variant_order = index.variant_order;
  std::set<std::string>& gaits = index.gaits;
  std::map<std::string, std::set<std::string>>& predictors_of = index.predictors_of;
  for (const AblationVariant& v : StandardVariants(options.base)) variant_order.push_back(v.name);
  for (const std::string& name : errors.Predictors()) {
    const std::vector<std::string> parts = Split(name, '|');
    if (parts.size() != 3) continue;
    gaits.insert(parts[1]);
    predictors_of[parts[0] + "|" + parts[1]].insert(parts[2]);
  }
  index.horizons = errors.Horizons();
  return index;
}

// ablation.csv: every (variant, gait, predictor, horizon).
Status WriteAblationCsv(const PredictionErrors& errors, const std::vector<int>& horizons,
                        const std::string& directory) {
  std::string csv = "variant,gait,predictor,horizon,rms_deg,rms_near_contacts_deg\n";
  for (const std::string& name : errors.Predictors()) {
    const std::vector<std::string> parts = Split(name, '|');
    if (parts.size() != 3) continue;
    for (int k : horizons) {
      const double all = errors.Rms(name, k, false);
      if (!std::isfinite(all)) continue;
      csv += parts[0] + "," + parts[1] + "," + parts[2] + "," + std::to_string(k) + "," +
             Format(all, 6) + "," + Format(errors.Rms(name, k, true), 6) + "\n";
    }
  }
  SLDS_RETURN_IF_ERROR(WriteFileAtomically(directory + "/ablation.csv", csv));

  return Status::Ok();
}

void WriteReportIntro(const AblationOptions& options, bool by_subject, std::ostringstream* report) {
  std::ostringstream& md = *report;
  md << "# Linear vs switching: ablation\n\n"
     << (by_subject ? "Leave-one-subject-out within each gait: every variant learns from the clips of "
                      "the gait's other subjects and predicts each clip of the held-out subject"
                    : "Leave-one-clip-out within each gait: every variant learns from the other clips "
                      "of the gait and predicts the held-out clip")
     << " causally (filter to frame t, predict t + k; "
        "contacts used " << options.base.switch_latency << " frames after they happen, the "
        "next ones predicted from the segment-length statistics). RMS joint-angle error in "
        "degrees over the 56 non-root angles; \"near\" = within +-" << options.evaluate.near_radius
     << " frames of the reference heel strikes. Plain predictors beside them: VAR(" << options.base.var_order
     << ") on the same PCA components, the contact-phase template (the mean trajectory after "
        "the last known contact plus the current deviation carried by a learned gain; "
        "gait/phase_template.h), the previous-stride copy, zero velocity, and the PCA floor "
        "(reconstruction error of the true components: no model of that size does better "
        "inside the subspace). The model predictors add the residual outside their subspace as "
        "the evaluation's residual_carry says (" << ResidualCarryName(options.evaluate.residual_carry)
     << "; variant no_carry: none); pca_floor_carried is the floor with that residual added.\n\n";
}

// The gait's error table (every variant's switching and linear rows, then the plain
// predictors of the lead variant); returns the lead variant: the default, or the first
// variant run when the default was not (the plain predictors and figures come from it).
std::string WriteErrorTable(const PredictionErrors& errors, const AblationIndex& index,
                            const std::string& gait, std::ostringstream* report) {
  std::ostringstream& md = *report;
  const std::vector<int>& horizons = index.horizons;
  const std::vector<std::string>& variant_order = index.variant_order;
  const std::map<std::string, std::set<std::string>>& predictors_of = index.predictors_of;
  const std::vector<std::string> plain = {"full_var",       "var",           "phase_template",
                                          "previous_stride", "zero_velocity", "pca_floor",
                                          "pca_floor_carried"};
  // The switching predictor with each contact schedule (GaitEvaluateOptions::clock_diagnostics).
  const std::vector<std::string> clocks = {"switching_mean_point", "switching_mean_expect",
                                           "switching_clip_point", "switching_clip_expect",
                                           "switching_oracle"};
  md << "## " << gait << "\n\n| variant | model |";
  for (int k : horizons) md << " k=" << k << " |";
  md << " near k=1 | near k=10 |\n|---|---|";
  for (size_t h = 0; h < horizons.size() + 2; ++h) md << "---|";
  md << "\n";
  auto row = [&](const std::string& variant, const std::string& label, const std::string& predictor) {
    const std::string name = Key(variant, gait, predictor);
    md << "| " << label << " | " << predictor << " |";
    for (int k : horizons) md << " " << Format(errors.Rms(name, k, false)) << " |";
    md << " " << Format(errors.Rms(name, 1, true)) << " | " << Format(errors.Rms(name, 10, true)) << " |\n";
  };
  // The plain predictors and the figures come from the default variant, or the first
  // variant run when the default was not.
  std::string lead;
  for (const std::string& variant : variant_order) {
    if (!predictors_of.count(variant + "|" + gait)) continue;
    if (lead.empty() || variant == "default") lead = variant;
    row(variant, variant, "switching");
    row(variant, variant, "linear");
  }
  if (!lead.empty()) {
    const std::set<std::string>& predictors = predictors_of.at(lead + "|" + gait);
    for (const std::string& p : clocks) {
      if (predictors.count(p)) row(lead, "(clock)", p);
    }
    for (const std::string& p : plain) {
      if (predictors.count(p)) row(lead, "(plain)", p);
    }
  }
  md << "\n";
  return lead;
}

// Per held-out clip (lead variant), switching / linear at one- and 40-step horizons.
void WritePerClipTable(const PredictionErrors& errors, const nlohmann::json& clips,
                       const std::string& gait, const std::string& lead, std::ostringstream* report) {
  std::ostringstream& md = *report;
  // Per held-out clip, default variant, one-step and 40-step.
  md << "Per held-out clip (" << lead << " variant), switching / linear:\n\n| clip | k=1 | k=10 | k=40 | near k=1 |\n|---|---|---|---|---|\n";
  for (const nlohmann::json& clip : clips) {
    if (clip["gait"] != gait) continue;
    const std::string c = clip["clip"];
    auto pair = [&](int k, bool near) {
      return Format(errors.Rms(Key(lead, gait, "switching") + "|" + c, k, near)) + " / " +
             Format(errors.Rms(Key(lead, gait, "linear") + "|" + c, k, near));
    };
    md << "| " << c << " | " << pair(1, false) << " | " << pair(10, false) << " | " << pair(40, false)
       << " | " << pair(1, true) << " |\n";
  }
}

// Per subject (lead variant): the margin of switching over the plain VAR and the
// linear model.
void WritePerSubjectTable(const PredictionErrors& errors, const nlohmann::json& clips,
                          const std::vector<int>& horizons, const std::string& gait,
                          const std::string& lead, std::ostringstream* report) {
  std::ostringstream& md = *report;
  std::vector<std::string> subjects;
  for (const nlohmann::json& clip : clips) {
    const std::string subject = ClipSubject(clip["clip"].get<std::string>());
    if (clip["gait"] == gait && std::find(subjects.begin(), subjects.end(), subject) == subjects.end()) {
      subjects.push_back(subject);
    }
  }
  // VARIANT|GAIT|PREDICTOR|CLIP -> VARIANT|GAIT|PREDICTOR|SUBJECT (clips of a subject summed).
  const PredictionErrors per_subject = errors.Renamed([](const std::string& name) {
    const std::vector<std::string> parts = Split(name, '|');
    if (parts.size() != 4) return std::string();
    return parts[0] + "|" + parts[1] + "|" + parts[2] + "|" + ClipSubject(parts[3]);
  });
  md << "\nPer subject (" << lead << " variant): RMS degrees switching / VAR / linear, and "
        "switching relative to VAR (negative: switching better):\n\n| subject |";
  for (int k : horizons) md << " k=" << k << " |";
  md << "\n|---|";
  for (size_t h = 0; h < horizons.size(); ++h) md << "---|";
  md << "\n";
  for (const std::string& subject : subjects) {
    md << "| " << subject << " |";
    for (int k : horizons) {
      auto rms = [&](const std::string& predictor) {
        return per_subject.Rms(Key(lead, gait, predictor) + "|" + subject, k, false);
      };
      const double sw = rms("switching"), var = rms("var"), lin = rms("linear");
      md << " " << Format(sw, 2) << " / " << Format(var, 2) << " / " << Format(lin, 2) << " ("
         << (sw >= var ? "+" : "") << Format(100.0 * (sw / var - 1.0), 1) << " %) |";
    }
    md << "\n";
  }
  md << "\n";

}

// The gait's figures: every predictor's error against the horizon (lead variant), and the
// variants at two horizons.
Status WriteGaitFigures(const PredictionErrors& errors, const AblationIndex& ablation,
                        const std::string& gait, const std::string& lead,
                        const std::string& directory) {
  const std::vector<int>& horizons = ablation.horizons;
  const std::vector<std::string>& variant_order = ablation.variant_order;
  const std::map<std::string, std::set<std::string>>& predictors_of = ablation.predictors_of;
  // Figure: default variant, error vs horizon for every predictor.
  std::ostringstream plot;
  std::vector<std::string> shown = {"switching", "linear", "var", "full_var", "phase_template",
                                    "previous_stride", "zero_velocity", "pca_floor"};
  std::vector<Eigen::VectorXd> columns;
  Eigen::VectorXd ks(horizons.size());
  for (size_t h = 0; h < horizons.size(); ++h) ks(h) = horizons[h];
  columns.push_back(ks);
  for (const std::string& p : shown) {
    Eigen::VectorXd v(horizons.size());
    for (size_t h = 0; h < horizons.size(); ++h) v(h) = errors.Rms(Key(lead, gait, p), horizons[h], false);
    columns.push_back(v);
  }
  plot << GnuplotDataBlock("errors", columns)
       << "set title " << GnuplotQuote("Held-out " + gait + "s: k-step prediction error (" + lead + " variant)") << "\n"
       << "set xlabel 'horizon k (frames at 120 Hz)'\nset ylabel 'RMS error (degrees, 56 angles)'\n"
       << "set logscale x\nset key top left\nset grid\nplot ";
  for (size_t p = 0; p < shown.size(); ++p) {
    plot << (p ? ", " : "") << "$errors using 1:" << p + 2 << " with linespoints lw 2 title "
         << GnuplotQuote(shown[p]);
  }
  plot << "\n";
  SLDS_RETURN_IF_ERROR(RenderGnuplotPng(plot.str(), directory + "/ablation_horizons_" + gait + ".png"));

  // Figure: variants at two horizons (10 and 40 frames when scored), switching vs linear.
  const int k_short = std::count(horizons.begin(), horizons.end(), 10) ? 10 : horizons.front();
  const int k_long = std::count(horizons.begin(), horizons.end(), 40) ? 40 : horizons.back();
  std::ostringstream bars;
  std::string block = "$v << EOD\n";
  int index = 0;
  for (const std::string& variant : variant_order) {
    if (!predictors_of.count(variant + "|" + gait)) continue;
    char line[256];
    std::snprintf(line, sizeof(line), "%d %s %.6g %.6g %.6g %.6g\n", index, variant.c_str(),
                  errors.Rms(Key(variant, gait, "switching"), k_short, false),
                  errors.Rms(Key(variant, gait, "linear"), k_short, false),
                  errors.Rms(Key(variant, gait, "switching"), k_long, false),
                  errors.Rms(Key(variant, gait, "linear"), k_long, false));
    block += line;
    ++index;
  }
  block += "EOD\n";
  const std::string ks_label = "k=" + std::to_string(k_short), kl_label = "k=" + std::to_string(k_long);
  bars << block << "set title " << GnuplotQuote("Held-out " + gait + "s: variants at " + ks_label + " and " + kl_label) << "\n"
       << "set style data histograms\nset style histogram clustered gap 1\nset style fill solid 0.8 border -1\n"
       << "set ylabel 'RMS error (degrees)'\nset xtics rotate by -30\nset key top left\nset grid ytics\n"
       << "plot $v using 3:xtic(2) title 'switching " << ks_label << "', '' using 4 title 'linear " << ks_label
       << "', '' using 5 title 'switching " << kl_label << "', '' using 6 title 'linear " << kl_label << "'\n";
  SLDS_RETURN_IF_ERROR(RenderGnuplotPng(bars.str(), directory + "/ablation_variants_" + gait + ".png"));
  return Status::Ok();
}

// The paper's Figure 5 section: training residuals of every clip of the gait, and the
// figure of the first.
Status WriteTrainingResiduals(const nlohmann::json& training, const std::string& gait,
                              const std::string& directory, std::ostringstream* report) {
  std::ostringstream& md = *report;
  // Figure 5: training residuals of the first clip of the gait.
  md << "### Training residuals (the paper's Figure 5)\n\nThe default model learned from every " << gait
     << " clip, one-step Kalman residuals on those same clips: the switching model starts every "
        "segment from its least-squares initial state, the linear model the whole clip from one. "
        "RMS degrees per angle (PCA part; the PCA floor is not included):\n\n"
        "| clip | switching | linear | ratio | switching near | linear near | ratio near |\n|---|---|---|---|---|---|---|\n";
  const nlohmann::json* first = nullptr;
  for (const nlohmann::json& t : training) {
    if (t["gait"] != gait) continue;
    if (!first) first = &t;
    const double s = t["switching_rms"], l = t["linear_rms"];
    const double sn = t["switching_near_rms"].is_number() ? t["switching_near_rms"].get<double>() : NAN;
    const double ln = t["linear_near_rms"].is_number() ? t["linear_near_rms"].get<double>() : NAN;
    md << "| " << t["clip"].get<std::string>() << " | " << Format(s) << " | " << Format(l) << " | "
       << Format(l / s, 2) << " | " << Format(sn) << " | " << Format(ln) << " | " << Format(ln / sn, 2) << " |\n";
  }
  if (first) {
    const std::vector<double> s = (*first)["switching_residual"], l = (*first)["linear_residual"];
    Eigen::VectorXd frame(s.size()), sv(s.size()), lv(s.size());
    for (size_t t = 0; t < s.size(); ++t) {
      frame(t) = t;
      sv(t) = s[t];
      lv(t) = l[t];
    }
    std::ostringstream fig;
    fig << GnuplotDataBlock("r", {frame, sv, lv});
    const std::vector<int> strikes = (*first)["reference_heel_strikes"];
    for (int h : strikes) fig << "set arrow from " << h << ", graph 0 to " << h << ", graph 1 nohead lc rgb '#bbbbbb'\n";
    fig << "set title " << GnuplotQuote("Figure 5 (" + gait + ", " + (*first)["clip"].get<std::string>() +
                                        "): one-step residuals on training data") << "\n"
        << "set xlabel 'frame (grey: reference heel strikes)'\nset ylabel 'residual (degrees per angle)'\nset grid\n"
        << "plot $r using 1:2 with lines lw 2 lc rgb '#1f77b4' title 'switching', "
           "$r using 1:3 with lines lw 2 dt 2 lc rgb '#d62728' title 'linear'\n";
    SLDS_RETURN_IF_ERROR(RenderGnuplotPng(fig.str(), directory + "/figure5_" + gait + ".png"));
    md << "\n![Figure 5](figure5_" << gait << ".png)\n\n";
  }
  return Status::Ok();
}

void WriteLearningTimeAndFailures(const nlohmann::json& learn_seconds, const nlohmann::json& failures,
                                  std::ostringstream* report) {
  std::ostringstream& md = *report;
  if (!learn_seconds.empty()) {
    md << "## Learning time\n\n| gait | variant | frames | seconds | of which interval calibration (CPU s) |\n"
          "|---|---|---|---|---|\n";
    for (const nlohmann::json& l : learn_seconds) {
      if (l["variant"] != "default" && l["variant"] != kFigure5) continue;
      md << "| " << l["gait"].get<std::string>() << " | " << l["variant"].get<std::string>() << " | "
         << l["frames"].get<int>() << " | " << Format(l["seconds"].get<double>(), 2) << " | "
         << Format(l.value("interval_cpu_seconds", NAN), 2) << " |\n";
    }
    md << "\n";
  }
  if (!failures.empty()) {
    md << "## Variants that could not be learned\n\n";
    for (const nlohmann::json& f : failures) {
      md << "- " << f["gait"].get<std::string>() << " " << f["variant"].get<std::string>() << " (held out "
         << f["held_out"].get<std::string>() << "): " << f["error"].get<std::string>() << "\n";
    }
    md << "\n";
  }
}

}  // namespace

Status WriteAblationReport(const std::vector<nlohmann::json>& shards,
                           const AblationOptions& options, const std::string& directory,
                           nlohmann::json* merged_out) {
  SLDS_RETURN_IF_ERROR(MakeDirectories(directory));
  MergedAblation merged;
  SLDS_RETURN_IF_ERROR(MergeAblationShards(shards, &merged));
  const PredictionErrors& errors = merged.errors;
  const nlohmann::json& clips = merged.clips;
  const nlohmann::json& training = merged.training;
  const nlohmann::json& learn_seconds = merged.learn_seconds;
  const nlohmann::json& failures = merged.failures;
  const std::string& protocol = merged.protocol;
  const bool by_subject = protocol == "subject";
  const AblationIndex index = IndexAblation(errors, options);
  const std::vector<int>& horizons = index.horizons;
  SLDS_RETURN_IF_ERROR(WriteAblationCsv(errors, horizons, directory));

  nlohmann::json comparison_intervals = nlohmann::json::array();
  nlohmann::json bands = nlohmann::json::array();
  std::ostringstream md;
  WriteReportIntro(options, by_subject, &md);
  for (const std::string& gait : index.gaits) {
    const std::string lead = WriteErrorTable(errors, index, gait, &md);
    WritePerClipTable(errors, clips, gait, lead, &md);
    WritePerSubjectTable(errors, clips, horizons, gait, lead, &md);
    const std::vector<std::string>& variant_order = index.variant_order;
    const std::map<std::string, std::set<std::string>>& predictors_of = index.predictors_of;
    std::vector<std::string> present;
    for (const std::string& variant : variant_order) {
      if (predictors_of.count(variant + "|" + gait)) present.push_back(variant);
    }
    if (!lead.empty()) {
      SLDS_RETURN_IF_ERROR(ComparisonIntervals(errors, gait, present, lead, horizons, clips, &md,
                                               &comparison_intervals));
    }
    md << "\n![horizons](ablation_horizons_" << gait << ".png)\n\n![variants](ablation_variants_" << gait
       << ".png)\n\n";

    SLDS_RETURN_IF_ERROR(WriteGaitFigures(errors, index, gait, lead, directory));
    if (!lead.empty()) {
      SLDS_RETURN_IF_ERROR(WriteHorizonBandFigure(errors, lead, gait, horizons, clips, directory, &md, &bands));
    }
    WriteIntervalTable(merged.intervals, gait, &md);
    SLDS_RETURN_IF_ERROR(WriteHeldOutFigure5(merged.traces, gait, directory, &md));
    SLDS_RETURN_IF_ERROR(WriteTrainingResiduals(training, gait, directory, &md));
  }
  WriteLearningTimeAndFailures(learn_seconds, failures, &md);
  SLDS_RETURN_IF_ERROR(WriteFileAtomically(directory + "/ablation.md", md.str()));
  if (merged_out) {
    *merged_out = {{"errors", errors.ToJson()}, {"training", training}, {"clips", clips},
                   {"protocol", protocol.empty() ? std::string("clip") : protocol},
                   {"learn_seconds", learn_seconds}, {"failures", failures},
                   {"comparison_intervals", comparison_intervals},
                   {"intervals", merged.intervals.ToJson()}, {"held_out_traces", merged.traces},
                   {"horizon_bands", bands}};
  }
  return Status::Ok();
}

}  // namespace slds
