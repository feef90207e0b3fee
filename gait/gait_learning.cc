// LearnGaitModel: stages 1-2 (segments, PCA), the calls of stages 3-5 (linear model,
// switching modes: linear_model_cache.cc, mode_learning.cc) and stage 6 (the model).
#include "slds/gait/gait_learning.h"

#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>
#include <sstream>

#include <glog/logging.h>

#include "slds/base/enum_names.h"
#include "slds/estimation/autoregressive.h"
#include "slds/estimation/pca.h"
#include "slds/estimation/switching_autoregressive.h"
#include "slds/gait/full_var_baseline.h"
#include "slds/gait/held_out_blend.h"
#include "slds/gait/held_out_intervals.h"
#include "slds/gait/internal/gait_learning_stages.h"
#include "slds/gait/predictive_intervals.h"
#include "slds/gait/root_motion.h"
#include "slds/models/cycle_stability.h"

namespace slds {

using gait_internal::CyclicRuns;
using gait_internal::LearnAutoregressiveModes;
using gait_internal::LearnLinearGaitModel;
using gait_internal::LearnStateSpaceModes;
using gait_internal::MeanFilteredStates;
using gait_internal::MeanLinearState;
using gait_internal::Run;

namespace {

int AutomaticBlockRows(int q, int n) {
  int i = 2;
  while ((i - 1) * q < n + 1) ++i;
  return i;
}

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// GaitLearnSummary::stage_seconds: the process CPU time since the previous mark.
class StageClock {
 public:
  explicit StageClock(GaitLearnSummary* summary) : summary_(summary), last_(std::clock()) {}
  void Mark(const char* stage) {
    const std::clock_t now = std::clock();
    summary_->stage_seconds.emplace_back(stage, static_cast<double>(now - last_) / CLOCKS_PER_SEC);
    last_ = now;
  }

 private:
  GaitLearnSummary* summary_;
  std::clock_t last_;
};

}  // namespace

namespace gait_internal {

// Maximal runs of segments that are long enough and whose modes follow the cyclic
// order (a missed contact breaks the order; such segments are left out).
std::vector<Run> CyclicRuns(const std::vector<ClipSegmentation>& segmentations,
                            const std::vector<int>& frames, int num_modes, int min_length) {
  std::vector<Run> runs;
  for (size_t c = 0; c < segmentations.size(); ++c) {
    const ClipSegmentation& seg = segmentations[c];
    const int count = static_cast<int>(seg.segment_modes.size());
    Run run;
    bool open = false;
    for (int s = 0; s < count; ++s) {
      const int begin = s == 0 ? 0 : seg.switches[s - 1];
      const int end = s + 1 < count ? seg.switches[s] : frames[c];
      const bool usable = end - begin >= min_length && seg.segment_modes[s] >= 0;
      const bool continues = open && usable &&
                             (seg.segment_modes[s - 1] + 1) % num_modes == seg.segment_modes[s];
      if (continues) {
        run.end = end;
        ++run.segments;
        continue;
      }
      if (open) runs.push_back(run);
      open = usable;
      if (usable) run = {static_cast<int>(c), begin, end, s, 1};
    }
    if (open) runs.push_back(run);
  }
  return runs;
}

}  // namespace gait_internal

constexpr EnumName<ModeFamily> kModeFamilyNames[] = {{ModeFamily::kAutoregressive, "var"},
                                                     {ModeFamily::kStateSpace, "state_space"}};
constexpr EnumName<ModeStart> kModeStartNames[] = {
    {ModeStart::kFromLinear, "from_linear"}, {ModeStart::kSubspacePerMode, "subspace_per_mode"}};

bool ParseModeFamily(const std::string& name, ModeFamily* family) {
  return ParseName(kModeFamilyNames, name, family);
}

const char* ModeFamilyName(ModeFamily family) {
  return NameOf(kModeFamilyNames, family, "state_space");
}

bool ParseModeStart(const std::string& name, ModeStart* start) {
  return ParseName(kModeStartNames, name, start);
}

const char* ModeStartName(ModeStart start) {
  return NameOf(kModeStartNames, start, "subspace_per_mode");
}

bool GaitLearnOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (num_modes != 2 && num_modes != 4) return fail("modes must be 2 or 4");
  if (pca_components < 1) return fail("pca_components must be >= 1");
  if (state_dim < 1) return fail("state_dim must be >= 1");
  if (block_rows < 0 || block_rows == 1) return fail("block_rows must be 0 (automatic) or >= 2");
  if (block_rows > 0 && (block_rows - 1) * pca_components < state_dim) {
    return fail("block_rows " + std::to_string(block_rows) + " too small for state_dim " +
                std::to_string(state_dim) + ": need (block_rows - 1) * pca_components >= state_dim");
  }
  if (switch_window < 1) return fail("switch_window must be >= 1");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (switching_max_iterations < 0) return fail("switching_max_iterations must be >= 0");
  if (num_threads < 1) return fail("num_threads must be >= 1");
  if (var_order < 1) return fail("var_order must be >= 1");
  if (switch_latency < 0) return fail("switch_latency must be >= 0");
  if (!(max_cycle_radius > 0.0 && max_cycle_radius <= 1.0)) return fail("max_cycle_radius must be in (0, 1]");
  if (std::isnan(tie_weight)) return fail("tie_weight must be a number (negative: cross-validated)");
  for (double w : tie_weight_grid) {
    if (!(w >= 0.0)) return fail("tie_weight_grid entries must be >= 0");
  }
  for (size_t h = 0; h < cv_horizons.size(); ++h) {
    if (cv_horizons[h] < 1) return fail("cv_horizons must be >= 1");
    if (h > 0 && cv_horizons[h] <= cv_horizons[h - 1]) return fail("cv_horizons must increase");
  }
  if (blend_folds != "auto" && blend_folds != "clip" && blend_folds != "subject") {
    return fail("blend_folds must be auto, clip or subject, got \"" + blend_folds + "\"");
  }
  if (interval_folds != "auto" && interval_folds != "clip" && interval_folds != "subject") {
    return fail("interval_folds must be auto, clip or subject, got \"" + interval_folds + "\"");
  }
  if (interval_max_folds < 2) return fail("interval_max_folds must be >= 2");
  if (mode_family == ModeFamily::kAutoregressive && tie_weight < 0.0 && tie_weight_grid.empty()) {
    return fail("tie_weight_grid must not be empty when the tie weight is cross-validated");
  }
  return true;
}

std::string GaitLearnSummary::BriefReport() const {
  std::ostringstream out;
  out << clips.size() << " clips, PCA keeps " << 100.0 * pca_explained_variance
      << " % of the variance; linear model: cost " << linear_cost_initial << " -> "
      << linear_cost_final << " (" << linear_ceres_iterations << " Ceres iterations"
      << (linear_model_cached ? ", reused from the cache" : "") << "); switching model: ";
  if (mode_family == "state_space") {
    out << "state-space modes, i = " << block_rows << ", " << segments_used << "/" << segments_total
        << " segments in the joint problem, cost " << cost_initial << " -> " << cost_final << " ("
        << switching_ceres_iterations << " Ceres iterations, " << switches_moved << " switches moved)";
  } else {
    out << "VAR modes in closed form (no Ceres refinement), tie weight " << tie_weight << " ("
        << tie_weight_folds << ")";
  }
  out << "; " << seconds << " s";
  return out.str();
}

// A mode without a learned map has an infinite ridge (shrunk fully to its prior); JSON
// has no infinity, so it is written as "shrunk_fully" (docs/robustness.md).
static nlohmann::json ResetRidgeJson(const std::vector<double>& ridge) {
  nlohmann::json json = nlohmann::json::array();
  for (double r : ridge) json.push_back(std::isfinite(r) ? nlohmann::json(r) : "shrunk_fully");
  return json;
}

static nlohmann::json StageSecondsJson(const std::vector<std::pair<std::string, double>>& stages) {
  nlohmann::json json = nlohmann::json::object();
  for (const auto& stage : stages) json[stage.first] = stage.second;
  return json;
}

nlohmann::json GaitLearnSummary::ToJson() const {
  nlohmann::json switches = nlohmann::json::object();
  nlohmann::json events = nlohmann::json::object();
  for (size_t c = 0; c < clips.size(); ++c) {
    switches[clips[c]] = segmentations[c].switches;
    nlohmann::json list = nlohmann::json::array();
    for (const GaitEvent& e : segmentations[c].events) {
      list.push_back({{"frame", e.frame}, {"kind", EventKindName(e.kind)}, {"side", EventSideName(e.side)}});
    }
    events[clips[c]] = list;
  }
  return {{"switches", switches},
          {"events", events},
          {"cost_initial", cost_initial},
          {"cost_final", cost_final},
          {"linear_cost_initial", linear_cost_initial},
          {"linear_cost_final", linear_cost_final},
          {"ceres_iterations", ceres_iterations},
          {"linear_ceres_iterations", linear_ceres_iterations},
          {"switching_ceres_iterations", switching_ceres_iterations},
          {"mode_family", mode_family},
          {"switches_moved", switches_moved},
          {"segments_used", segments_used},
          {"segments_total", segments_total},
          {"block_rows", block_rows},
          {"pca_explained_variance", pca_explained_variance},
          {"reset_ridge", ResetRidgeJson(reset_ridge)},
          {"tie_weight", std::isinf(tie_weight) ? nlohmann::json("infinity") : nlohmann::json(tie_weight)},
          {"tie_weight_folds", tie_weight_folds},
          {"tie_weight_scores", tie_weight_scores},
          {"switching_contraction", switching_contraction},
          {"linear_contraction", linear_contraction},
          {"linear_model_cached", linear_model_cached},
          {"phase_template_contacts", phase_template_contacts},
          {"phase_template_error", phase_template_error},
          {"blend_folds", blend_folds},
          {"blend_weights", blend_weights},
          {"blend_switching_sse", blend_switching_sse},
          {"blend_template_sse", blend_template_sse},
          {"blend_sse", blend_sse},
          {"blend_error", blend_error},
          {"interval_folds", interval_folds},
          {"interval_fold_count", interval_fold_count},
          {"interval_seconds", interval_seconds},
          {"interval_cpu_seconds", interval_cpu_seconds},
          {"interval_error", interval_error},
          {"seconds", seconds},
          {"stage_cpu_seconds", StageSecondsJson(stage_seconds)}};
}

namespace {

// Stage 1: contacts of every clip, the event that starts each mode, segments.
Status SegmentGaitClips(const std::vector<GaitClip>& clips, const GaitLearnOptions& options,
                        std::vector<std::string>* mode_events, GaitLearnSummary* result) {
  std::vector<std::vector<GaitEvent>> clip_events(clips.size());
  for (size_t c = 0; c < clips.size(); ++c) {
    SLDS_RETURN_IF_ERROR(DetectClipEvents(clips[c], options.segmentation, &clip_events[c]));
    result->clips.push_back(clips[c].name());
  }
  SLDS_RETURN_IF_ERROR(ChooseModeEvents(options.segmentation, options.num_modes, clip_events, mode_events));
  result->segmentations.resize(clips.size());
  for (size_t c = 0; c < clips.size(); ++c) {
    SLDS_RETURN_IF_ERROR(SegmentFromEvents(clip_events[c], *mode_events, clips[c].num_frames(),
                                           MinSegmentFrames(clips[c].sample_rate_hz),
                                           &result->segmentations[c]));
    result->segments_total += static_cast<int>(result->segmentations[c].segment_modes.size());
  }
  return Status::Ok();
}

// The records (runs of cyclic segments) of the joint state-space problem; every mode
// needs at least one segment in them.
Status BuildSwitchedRecords(const std::vector<Eigen::MatrixXd>& y, const std::vector<Run>& runs,
                            const std::vector<std::string>& mode_events, int min_length, int L,
                            std::vector<SwitchedRecord>* records, GaitLearnSummary* result) {
  std::vector<int> segments_per_mode(L, 0);
  for (const Run& run : runs) {
    SwitchedRecord record;
    record.y = y[run.clip].middleCols(run.begin, run.end - run.begin);
    const ClipSegmentation& seg = result->segmentations[run.clip];
    for (int s = 1; s < run.segments; ++s) {
      record.switches.push_back(seg.switches[run.first_segment + s - 1] - run.begin);
    }
    for (int s = 0; s < run.segments; ++s) ++segments_per_mode[seg.segment_modes[run.first_segment + s]];
    record.first_mode = seg.segment_modes[run.first_segment];
    records->push_back(std::move(record));
    result->segments_used += run.segments;
  }
  for (int l = 0; l < L; ++l) {
    if (segments_per_mode[l] == 0) {
      return Status::Error("mode " + std::to_string(l) + " (" + mode_events[l] +
                           ") has no segment of at least " + std::to_string(min_length) +
                           " frames in the clips");
    }
  }
  return Status::Ok();
}

// The learner's VAR modes at the tie weight, fitted on the clips given (indices into y).
SwitchingFitter VarModeFitter(const std::vector<Eigen::MatrixXd>& y, const std::vector<ClipSegmentation>& segmentations,
                              const GaitLearnOptions& options, double tie_weight) {
  std::vector<SwitchedSeries> series(y.size());
  for (size_t c = 0; c < y.size(); ++c) {
    series[c] = {y[c], FrameModesFromSegments(static_cast<int>(y[c].cols()), segmentations[c].switches,
                                              segmentations[c].segment_modes)};
  }
  return [series, options, tie_weight](const std::vector<int>& training, SwitchingSystem* system) {
    std::vector<SwitchedSeries> part;
    for (int c : training) part.push_back(series[c]);
    return gait_internal::FitStableAutoregressive(part, options.num_modes, options.var_order, tie_weight, options,
                                                  system);
  };
}

// The switching predictor's held-out interval calibration (GaitLearnOptions::
// interval_calibration); a calibration that cannot be made leaves the Gaussian intervals
// and says why in the summary.
void CalibrateModelIntervals(const std::vector<GaitClip>& clips, const std::vector<Eigen::MatrixXd>& y,
                             const GaitLearnOptions& options, GaitLearnSummary* result, GaitModel* model) {
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  std::vector<std::vector<int>> folds;
  std::string kind = options.interval_folds;
  if (options.interval_folds != "clip") {
    folds = gait_internal::CrossValidationFolds(result->clips, &kind);
    if (kind != "subject") folds.clear();
  }
  if (folds.empty() && options.interval_folds != "subject") {
    kind = "clip";
    folds = ClipFolds(static_cast<int>(clips.size()), options.interval_max_folds);
  }
  result->interval_folds = kind;
  result->interval_fold_count = static_cast<int>(folds.size());
  IntervalCalibration calibration;
  const Status status =
      folds.empty() ? Status::Error("no " + options.interval_folds + " folds in these clips")
                    : CalibrateIntervalsOnHeldOutClips(*model, clips, folds,
                                                       VarModeFitter(y, result->segmentations, options, result->tie_weight),
                                                       GaitEvaluateOptions(), options.cv_horizons, &calibration);
  if (status.ok()) {
    calibration.folds = kind;
    model->interval_calibration = std::move(calibration);
  } else {
    result->interval_error = status.message();
  }
  result->interval_seconds = Seconds(start);
  result->interval_cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
}

// Stage 6: the VAR baseline, the model's fields, the contact-phase template and the
// root motion.
Status AssembleGaitModel(const std::vector<GaitClip>& clips, const GaitLearnOptions& options,
                         const Pca& pca, const std::vector<Eigen::MatrixXd>& angles,
                         const std::vector<Eigen::MatrixXd>& y, const std::vector<std::string>& mode_events,
                         SwitchingSystem system, const std::vector<AffineStateSpace>& linear_models,
                         const std::vector<Eigen::VectorXd>& linear_x0, GaitLearnSummary* summary,
                         StageClock* clock, GaitModel* model) {
  const int L = options.num_modes;
  const int q = options.pca_components;
  const int n = options.state_dim;
  GaitLearnSummary& result = *summary;
  std::string error;
  Eigen::VectorXd mean_x0 = Eigen::VectorXd::Zero(n);
  for (const Eigen::VectorXd& x0 : linear_x0) mean_x0 += x0 / static_cast<double>(linear_x0.size());

  AutoregressiveOptions var_options;
  var_options.order = options.var_order;
  AffineStateSpace var;
  AutoregressiveSummary var_summary;
  SLDS_RETURN_IF_ERROR(FitAutoregressive(y, var_options, &var, &var_summary).WithContext("VAR baseline"));
  clock->Mark("var_baseline");

  GaitModel learned;
  learned.channels = clips[0].angle_names;
  learned.pca_mean = pca.mean;
  learned.pca_basis = pca.basis;
  SLDS_RETURN_IF_ERROR(LeaveOneClipOutPcaResidualVariance(angles, q, &learned.pca_residual_variance));
  clock->Mark("pca_floor");
  learned.switching = std::move(system);
  learned.mode_family = ModeFamilyName(options.mode_family);
  learned.tie_weight = options.mode_family == ModeFamily::kAutoregressive ? result.tie_weight : 0.0;
  learned.linear = linear_models[0];
  learned.linear_x0 = mean_x0;
  learned.var = var;
  learned.var_order = options.var_order;
  {
    FullVarOptions full_options;
    full_options.order = options.var_order;
    FullVarSummary full_summary;
    SLDS_RETURN_IF_ERROR(FitFullVar(angles, full_options, &learned.full_var, &full_summary));
  }
  clock->Mark("full_var");
  learned.segmentation = SegmentationSourceName(options.segmentation);
  learned.mode_events = mode_events;
  learned.switch_latency = options.switch_latency;
  learned.sample_rate_hz = clips[0].sample_rate_hz;
  for (const GaitClip& clip : clips) {
    learned.training_amc.push_back(clip.spec.amc_path);
    learned.training_asf.push_back(clip.spec.asf_path);
  }
  // The contact-phase template, a comparison predictor: too few contacts leave it out
  // (said in the summary), they do not stop the learning.
  {
    std::vector<std::vector<int>> switches, modes;
    for (const ClipSegmentation& s : result.segmentations) {
      switches.push_back(s.switches);
      modes.push_back(s.segment_modes);
    }
    PhaseTemplateSummary fitted;
    const Status phase = FitPhaseTemplate(y, switches, modes, L, options.switch_latency,
                                          PhaseTemplateOptions(), &learned.phase_template, &fitted);
    if (phase.ok()) {
      result.phase_template_contacts = fitted.contacts;
    } else {
      result.phase_template_error = phase.message();
    }
  }
  clock->Mark("phase_template");
  // The phase blend: switching VAR modes (the learned tie weight) and the template refitted
  // on each fold's training clips, scored on its held-out clips.
  if (options.phase_blend && options.mode_family == ModeFamily::kAutoregressive &&
      !learned.phase_template.empty()) {
    std::vector<std::vector<int>> switches, modes, folds;
    for (const ClipSegmentation& s : result.segmentations) {
      switches.push_back(s.switches);
      modes.push_back(s.segment_modes);
    }
    if (options.blend_folds == "clip" && clips.size() >= 2) {
      result.blend_folds = "clip";
      for (size_t c = 0; c < clips.size(); ++c) folds.push_back({static_cast<int>(c)});
    } else {
      folds = gait_internal::CrossValidationFolds(result.clips, &result.blend_folds);
      if (options.blend_folds == "subject" && result.blend_folds != "subject") folds.clear();
    }
    const SwitchingFitter fitter = VarModeFitter(y, result.segmentations, options, result.tie_weight);
    HeldOutBlendOptions blend_options;
    blend_options.horizons = options.cv_horizons;
    blend_options.clock.switch_latency = options.switch_latency;
    HeldOutBlendSummary blended;
    const Status blend = folds.empty() ? Status::Error("no " + options.blend_folds + " folds in these clips")
                                       : FitHeldOutBlend(y, switches, modes, folds, fitter, blend_options,
                                                         &learned.phase_blend, &blended);
    if (blend.ok()) {
      result.blend_weights = learned.phase_blend.weights;
      result.blend_switching_sse = blended.switching_sse;
      result.blend_template_sse = blended.template_sse;
      result.blend_sse = blended.blend_sse;
    } else {
      learned.phase_blend = HorizonBlend();
      result.blend_error = blend.message();
    }
  }
  clock->Mark("phase_blend");
  // Root outputs of the modes and the contact schedule, from every clip.
  RootMotionSummary root_summary;
  RootMotionOptions root_options;
  ApplySkeletonMap(clips[0].map, &root_options);
  SLDS_RETURN_IF_ERROR(LearnRootMotion(clips, result.segmentations, root_options,
                                       &learned, &root_summary)
                           .WithContext("root motion"));
  clock->Mark("root_motion");
  if (options.interval_calibration && options.mode_family == ModeFamily::kAutoregressive) {
    CalibrateModelIntervals(clips, y, options, &result, &learned);
  } else if (options.interval_calibration) {
    result.interval_error =
        "state-space modes: no held-out calibration (their fold refits are Ceres problems)";
  }
  clock->Mark("interval_calibration");
  if (!learned.IsValid(&error)) return Status::Error("learned model invalid: " + error);
  *model = std::move(learned);
  return Status::Ok();
}

}  // namespace

Status LearnGaitModel(const std::vector<GaitClip>& clips, const GaitLearnOptions& raw_options,
                      GaitModel* model, GaitLearnSummary* summary, LinearModelCache* cache) {
  CHECK(model != nullptr);
  CHECK(summary != nullptr);
  const auto start = std::chrono::steady_clock::now();
  std::string error;
  if (!raw_options.IsValid(&error)) return Status::Error("GaitLearnOptions: " + error);
  if (clips.empty()) return Status::Error("no clips to learn from");
  for (const GaitClip& clip : clips) {
    if (clip.angle_names != clips[0].angle_names) {
      return Status::Error(clip.spec.amc_path + ": channels differ from " + clips[0].spec.amc_path +
                           " (every clip must use the same skeleton channels)");
    }
  }
  {
    std::vector<std::string> names;
    std::vector<double> rates;
    for (const GaitClip& clip : clips) {
      names.push_back(clip.spec.amc_path);
      rates.push_back(clip.sample_rate_hz);
    }
    SLDS_RETURN_IF_ERROR(CheckSameRate(names, rates));
  }
  // Frame counts of the options are frames at 120 Hz (CMU): the same times at this rate.
  GaitLearnOptions options = raw_options;
  options.switch_latency = FramesAtRate(raw_options.switch_latency, clips[0].sample_rate_hz, 0);
  options.switch_window = FramesAtRate(raw_options.switch_window, clips[0].sample_rate_hz, 1);
  const int L = options.num_modes;
  const int q = options.pca_components;
  const int n = options.state_dim;
  if (q > static_cast<int>(clips[0].angle_names.size())) {
    return Status::Error("pca_components " + std::to_string(q) + " exceeds the " +
                         std::to_string(clips[0].angle_names.size()) + " angle channels");
  }
  const int i = options.block_rows > 0 ? options.block_rows : AutomaticBlockRows(q, n);
  const int min_length = std::max(MinSegmentFrames(clips[0].sample_rate_hz), 2 * i + 2);

  GaitLearnSummary result;
  result.block_rows = i;
  StageClock clock(&result);
  // 1. Contacts.
  std::vector<std::string> mode_events;
  SLDS_RETURN_IF_ERROR(SegmentGaitClips(clips, options, &mode_events, &result));
  clock.Mark("segmentation");
  std::vector<int> frames;
  for (const GaitClip& clip : clips) frames.push_back(clip.num_frames());

  // 2. PCA.
  std::vector<Eigen::MatrixXd> angles;
  for (const GaitClip& clip : clips) angles.push_back(clip.angles);
  PcaOptions pca_options;
  pca_options.components = q;
  Pca pca;
  SLDS_RETURN_IF_ERROR(FitPca(angles, pca_options, &pca));
  result.pca_explained_variance = pca.explained_variance_ratio.sum();
  std::vector<Eigen::MatrixXd> y;
  for (const Eigen::MatrixXd& a : angles) y.push_back(pca.Project(a));
  clock.Mark("pca");

  // The runs of cyclic segments the state-space modes learn from.
  const std::vector<Run> runs = CyclicRuns(result.segmentations, frames, L, min_length);
  std::vector<SwitchedRecord> records;
  SLDS_RETURN_IF_ERROR(BuildSwitchedRecords(y, runs, mode_events, min_length, L, &records, &result));
  SubspaceOptions subspace;
  subspace.block_rows = i;
  subspace.order = n;
  // Gait modes have poles near the unit circle; an estimate just outside it would make
  // long open-loop predictions (and the initial-state fits over whole clips) explode.
  subspace.enforce_stability = true;

  // 3. The single linear model on whole clips.
  std::vector<AffineStateSpace> linear_models;
  std::vector<Eigen::VectorXd> linear_x0;
  SLDS_RETURN_IF_ERROR(
      LearnLinearGaitModel(y, subspace, options, &linear_models, &linear_x0, &result, cache));
  clock.Mark("linear_model");
  result.linear_ceres_iterations = result.ceres_iterations;
  result.mode_family = ModeFamilyName(options.mode_family);

  // 4-5. The switching model.
  SwitchingSystem system;
  std::vector<Eigen::VectorXd> mode_mean_states;
  if (options.mode_family == ModeFamily::kAutoregressive) {
    SLDS_RETURN_IF_ERROR(LearnAutoregressiveModes(y, result.segmentations, result.clips, options,
                                                  &system, &mode_mean_states, &result));
  } else {
    SLDS_RETURN_IF_ERROR(LearnStateSpaceModes(options, subspace, runs, min_length, linear_models[0],
                                              &records, &system, &result));
    mode_mean_states = MeanFilteredStates(system, records);
  }
  clock.Mark("switching_modes");
  result.switching_ceres_iterations = result.ceres_iterations - result.linear_ceres_iterations;
  double switching_gamma = 1.0, linear_gamma = 1.0;
  if (options.enforce_stability) {
    SLDS_RETURN_IF_ERROR(ContractSwitchingSystem(mode_mean_states, options.max_cycle_radius, &system,
                                                 &switching_gamma).WithContext("switching model"));
    CycleStability cycle;
    SLDS_RETURN_IF_ERROR(AnalyzeCycleStability(system, &cycle));
    SLDS_RETURN_IF_ERROR(ContractLinearModel(MeanLinearState(linear_models[0], y, linear_x0),
                                             options.max_cycle_radius, cycle.cycle_frames,
                                             &linear_models[0], &linear_gamma).WithContext("linear model"));
  }
  clock.Mark("stability");
  result.switching_contraction = switching_gamma;
  result.linear_contraction = linear_gamma;

  GaitModel learned;
  SLDS_RETURN_IF_ERROR(AssembleGaitModel(clips, options, pca, angles, y, mode_events, std::move(system),
                                         linear_models, linear_x0, &result, &clock, &learned));
  result.seconds = Seconds(start);
  *model = std::move(learned);
  *summary = std::move(result);
  return Status::Ok();
}

}  // namespace slds
