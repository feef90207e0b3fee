#include "slds/detection/switch_detector.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <glog/logging.h>

#include "slds/base/enum_names.h"
#include "slds/base/option_checks.h"
#include "slds/detection/peaks.h"

namespace slds {
namespace {

// Peaks closer than min_separation: keep the larger (clusters from one contact).
std::vector<int> MergeClusters(const std::vector<int>& peaks, const Eigen::VectorXd& signal,
                               int min_separation) {
  std::vector<int> merged;
  for (int p : peaks) {
    if (!merged.empty() && p - merged.back() < min_separation) {
      if (signal(p) > signal(merged.back())) merged.back() = p;
      continue;
    }
    merged.push_back(p);
  }
  return merged;
}

// Median and MAD (median absolute deviation) of some columns' norms.
struct MedianAndMad {
  double median = 0.0;
  double mad = 0.0;
};

// Robust threshold of the columns not excluded (their median and MAD in *spread).
// `scratch` is reused between calls (it holds up to one value per column).
double CleanThreshold(const Eigen::VectorXd& norms, const std::vector<bool>& excluded, double k,
                      double relative_floor, double* floor_level, MedianAndMad* spread,
                      std::vector<double>* scratch) {
  std::vector<double>& clean = *scratch;
  clean.clear();
  for (int c = 0; c < norms.size(); ++c) {
    if (excluded.empty() || !excluded[c]) clean.push_back(norms(c));
  }
  spread->median = SelectMedian(&clean);
  for (double& v : clean) v = std::abs(v - spread->median);  // the deviations, in place
  spread->mad = SelectMedian(&clean);
  *floor_level = spread->median + k * spread->mad;
  return std::max(*floor_level, relative_floor * norms.maxCoeff());
}

// One switch per step of a periodic record: the chain of candidates (local maxima of
// the impulse energy g) with consecutive spacings in [1 - slack, 1 + slack] periods
// that maximizes sum (g - level). Returns the chosen candidates.
std::vector<int> CadenceChain(const Eigen::VectorXd& g, const std::vector<int>& candidates,
                              double period, double slack, double level) {
  const int n = static_cast<int>(candidates.size());
  std::vector<double> score(n);
  std::vector<int> previous(n, -1);
  int best = -1;
  for (int a = 0; a < n; ++a) {
    score[a] = g(candidates[a]) - level;
    for (int b = a - 1; b >= 0; --b) {
      const double spacing = candidates[a] - candidates[b];
      if (spacing > (1.0 + slack) * period) break;
      if (spacing < (1.0 - slack) * period) continue;
      if (score[b] + g(candidates[a]) - level > score[a]) {
        score[a] = score[b] + g(candidates[a]) - level;
        previous[a] = b;
      }
    }
    if (best < 0 || score[a] > score[best]) best = a;
  }
  std::vector<int> chain;
  for (int a = best; a >= 0; a = previous[a]) chain.push_back(candidates[a]);
  std::reverse(chain.begin(), chain.end());
  return chain;
}

// What the refit stage hands to the stages after it.
struct RefitOutcome {
  bool refitted = false;       // the final fit is the refit (else the plain residual)
  std::vector<bool> excluded;  // the final fit's excluded columns (empty: none)
  double floor_level = 0.0;    // median + robust_mad_k MAD of its columns not excluded
  double threshold = 0.0;      // the robust threshold of the final fit
  MedianAndMad plain_spread;   // median and MAD of the plain residual's columns
  int refits = 0;              // refits computed
  int refits_downdated = 0;    // of which downdated from the plain fit
};

// The columns left out of a refit: every column straddling a switch whose impulse
// reaches a column above `level` (a column c above it straddles a switch in
// (c, c + 2i - 1], and every column straddling such a switch lies in
// [c - 2i + 2, c + 2i - 2]).
std::vector<bool> ExclusionMask(const Eigen::VectorXd& norms, double level, int i) {
  const int j = static_cast<int>(norms.size());
  std::vector<bool> mask(j, false);
  for (int c = 0; c < j; ++c) {
    if (norms(c) <= level) continue;
    for (int u = std::max(0, c - 2 * i + 2); u <= std::min(j - 1, c + 2 * i - 2); ++u) {
      mask[u] = true;
    }
  }
  return mask;
}

// Stage 1, the iterative robust refit: columns above the robust threshold, widened by
// the 2i - 1 columns an impulse spans, are left out of the fit of M_hat, which is
// re-fitted and the residual recomputed; the switches then stand out of a clean floor.
// The plain residual stays in `plain` (the fallback reads it); refits alternate
// between two buffers, and the cache lets a refit re-factor only the segments whose
// exclusions changed. The final refit, if any, is left in *refitted.
void RobustRefit(const Eigen::MatrixXd& y, const SwitchDetectorOptions& options,
                 const ProjectionResidual& plain, ProjectionResidualCache* cache,
                 ProjectionResidual* refitted, RefitOutcome* outcome) {
  const int j = static_cast<int>(plain.column_norms.size());
  const ProjectionResidual* current = &plain;
  ProjectionResidual spare;
  std::vector<bool>& excluded = outcome->excluded;
  std::vector<double> scratch;
  scratch.reserve(j);
  bool threshold_of_current = false;  // outcome's threshold and floor belong to *current
  MedianAndMad spread;                // the latest
  for (int iteration = 0; iteration < options.refit_iterations; ++iteration) {
    outcome->threshold =
        CleanThreshold(current->column_norms, excluded, options.robust_mad_k,
                       options.robust_relative_floor, &outcome->floor_level, &spread, &scratch);
    if (iteration == 0) outcome->plain_spread = spread;
    threshold_of_current = true;
    // Never below a fraction of the largest column: on data that one model cannot
    // explain exactly, a rounding-level floor would otherwise exclude everything.
    const double exclusion_level = std::max(
        outcome->threshold, options.exclusion_relative_level * current->column_norms.maxCoeff());
    std::vector<bool> mask =
        ExclusionMask(current->column_norms, exclusion_level, options.residual.block_rows);
    if (mask == excluded) break;
    if (std::count(mask.begin(), mask.end(), true) > options.max_excluded_fraction * j) break;
    ProjectionResidualOptions refit_options = options.residual;
    refit_options.excluded_columns = mask;
    const int downdates_before = cache->downdates;
    if (!ComputeProjectionResidual(y, refit_options, &spare, cache).ok()) break;  // too few left
    ++outcome->refits;
    outcome->refits_downdated += cache->downdates - downdates_before;
    std::swap(*refitted, spare);
    current = refitted;
    outcome->refitted = true;
    threshold_of_current = false;
    excluded = std::move(mask);
  }
  if (!threshold_of_current) {
    outcome->threshold =
        CleanThreshold(current->column_norms, excluded, options.robust_mad_k,
                       options.robust_relative_floor, &outcome->floor_level, &spread, &scratch);
    if (options.refit_iterations <= 0) outcome->plain_spread = spread;
  }
}

// Stage 2 (noisy periodic data): the impulse energy g, |E_hat|^2 summed over its 2i - 1
// columns, and one switch per period along the cadence chain. Empty when the energy
// is not periodic enough (or no period is found).
std::vector<int> CadenceSwitches(const Eigen::VectorXd& signal,
                                 const SwitchDetectorOptions& options) {
  const int i = options.residual.block_rows;
  std::vector<int> peaks;
  Eigen::VectorXd energy = signal.array().square();
  const Eigen::VectorXd g = MovingAverage(energy, 2 * i - 1);
  const int T = static_cast<int>(signal.size());
  // The autocorrelation costs O(window * max lag): read the period from the first
  // cadence_window samples (a few dozen steps) so the whole detector stays O(T).
  const int window = std::min(T, options.cadence_window);
  const double period = EstimatePeriod(g.head(window), 4 * i, window / 2);
  if (period <= 0.0) return peaks;
  const Eigen::VectorXd centered = g.array() - g.mean();
  const double lag_value =
      centered.head(T - static_cast<int>(period))
          .dot(centered.tail(T - static_cast<int>(period))) /
      std::max(1e-300, centered.squaredNorm());
  if (lag_value < options.min_periodicity) return peaks;
  std::vector<int> candidates = WindowMaxima(g, i);
  std::vector<double> energies_copy(g.data(), g.data() + g.size());
  const double level = SelectMedian(&energies_copy);
  std::vector<int> chain = CadenceChain(g, candidates, period, options.cadence_slack, level);
  // The chain's ends have a neighbour on one side only, so a transient at the
  // record's start or end joins it cheaply: an end whose energy is below
  // chain_end_fraction of the chain's median energy is dropped.
  if (chain.size() >= 3) {
    std::vector<double> energies;
    for (int c : chain) energies.push_back(g(c));
    const double typical = Median(energies);
    while (chain.size() >= 3 && g(chain.front()) < options.chain_end_fraction * typical) {
      chain.erase(chain.begin());
    }
    while (chain.size() >= 3 && g(chain.back()) < options.chain_end_fraction * typical) {
      chain.pop_back();
    }
  }
  for (int c : chain) {
    if (options.cadence_localization == CadenceLocalization::kEnergy) {
      // The impulse of a switch at tau covers samples tau - i + 1 .. tau + i - 1,
      // so the centred (2i - 1)-sample energy is a matched filter peaking at tau.
      // Sub-sample: the energy-weighted centroid of the impulse samples.
      double weight = 0.0, moment = 0.0;
      for (int u = std::max(0, c - i + 1); u <= std::min(T - 1, c + i - 1); ++u) {
        weight += energy(u);
        moment += energy(u) * u;
      }
      peaks.push_back(weight > 0.0 ? static_cast<int>(std::lround(moment / weight)) : c);
      continue;
    }
    int best = c;
    for (int u = std::max(0, c - i); u <= std::min(T - 1, c + i); ++u) {
      if (signal(u) > signal(best)) best = u;
    }
    peaks.push_back(best);
  }
  // An end of the chain is held by one spacing only, so noise (or a record edge that
  // cuts an impulse) joins it within the interior's slack: an end whose spacing to its
  // neighbour differs from the chain's median spacing by more than chain_end_slack of
  // it is dropped, until the ends agree with the cadence.
  if (options.chain_end_slack > 0.0 && peaks.size() >= 3) {
    std::vector<double> spacings;
    for (size_t k = 1; k < peaks.size(); ++k) spacings.push_back(peaks[k] - peaks[k - 1]);
    const double typical = Median(spacings);
    const double limit = options.chain_end_slack * typical;
    while (peaks.size() >= 3 && std::abs(peaks[1] - peaks[0] - typical) > limit) {
      peaks.erase(peaks.begin());
    }
    while (peaks.size() >= 3 &&
           std::abs(peaks[peaks.size() - 1] - peaks[peaks.size() - 2] - typical) > limit) {
      peaks.pop_back();
    }
  }
  return peaks;
}

// Stage 3 (exact data): the switch of the impulse peaking at sample s, from its onset
// or its last column; -1 when its onset is not observed (the record's first column).
// The impulse occupies columns tau - 2i + 1 .. tau - 1; its onset (first column above
// the level) is exact even when the largest column is not tau - i.
int LocateExactSwitch(const ProjectionResidual& fit, double floor_level,
                      const SwitchDetectorOptions& options, int s) {
  const int i = options.residual.block_rows;
  const int j = static_cast<int>(fit.column_norms.size());
  const Eigen::VectorXd& signal = fit.signal;
  // Onset level: a quarter of the way from the floor to the peak in log scale, which
  // separates the rounding-level tails of an exact refit (1e-8 of the peak, a few
  // times the floor) from the first impulse column (one future sample past the switch,
  // 1e-2 to 1e-5 of the peak).
  const double base = std::max(floor_level, 1e-3 * options.exact_floor_ratio * signal(s));
  const double level = std::pow(base, 0.75) * std::pow(signal(s), 0.25);
  const int peak_column = s - i;
  const int search_begin = std::max(0, peak_column - 2 * i);
  int onset = -1;
  for (int c = search_begin; c <= peak_column && c < j; ++c) {
    if (fit.column_norms(c) > level) {
      onset = c;
      break;
    }
  }
  // An impulse already present in the first column cannot be told from the unexcited
  // start of the record (its onset is not observed): not reported.
  if (onset == 0) return -1;
  // The last impulse column is tau - 1: the fallback when the onset is not separated
  // from what precedes it (an ill-conditioned fit leaves tails above the level on one
  // side).
  const int search_end = std::min(j - 1, peak_column + 2 * i);
  int last = -1;
  for (int c = search_end; c >= peak_column; --c) {
    if (fit.column_norms(c) > level) {
      last = c;
      break;
    }
  }
  if (onset > search_begin) return onset + 2 * i - 1;
  if (last >= 0 && last < search_end) return last + 1;
  return s;
}

// Stage 4 (noisy data): when the impulse test finds much less than the paper's peak
// picking on the plain residual, the noise has buried the impulses' structure (no
// cadence, nothing above the robust threshold); the paper's low threshold still hits
// switches, so its peaks are reported instead, and the detection says so.
Status PaperFallback(const SwitchDetectorOptions& options, const MedianAndMad& plain_spread,
                     std::vector<int>* switches, SwitchDetection* detection) {
  PeakOptions paper_options;
  paper_options.window = options.window;
  // RobustThreshold of the plain signal reads its nonzero samples: when no column is
  // exactly zero those are the plain columns, whose median and MAD the first clean
  // threshold already found (the same numbers, so the same threshold).
  const Eigen::VectorXd& plain_norms = detection->residual.column_norms;
  paper_options.threshold =
      (plain_norms.array() != 0.0).all()
          ? std::max(plain_spread.median + options.paper_mad_k * plain_spread.mad, 0.0)
          : RobustThreshold(detection->residual.signal, options.paper_mad_k, 0.0);
  std::vector<int> paper;
  SLDS_RETURN_IF_ERROR(FindWindowPeaks(detection->residual.signal, paper_options, &paper));
  if (static_cast<double>(switches->size()) < options.fallback_fraction * paper.size()) {
    detection->note = "robust impulse test found " + std::to_string(switches->size()) +
                      " switches, the paper's peak picking " + std::to_string(paper.size()) +
                      ": fell back to the paper's peaks (noise too strong for the refit)";
    detection->fell_back = true;
    detection->threshold = paper_options.threshold;
    *switches = std::move(paper);
  }
  return Status::Ok();
}

// The robust residual path (docs/detection.md, section 3): refit, then cadence chain or
// window peaks, exact localization, the record's ends, and the fallback.
Status RobustResidualSwitches(const Eigen::MatrixXd& y, const SwitchDetectorOptions& options,
                              ProjectionResidualCache* cache, SwitchDetection* detection) {
  const int i = options.residual.block_rows;
  const int min_separation = options.min_separation > 0 ? options.min_separation : 2 * i;
  ProjectionResidual refitted;
  RefitOutcome refit;
  RobustRefit(y, options, detection->residual, cache, &refitted, &refit);
  detection->refits = refit.refits;
  detection->refits_downdated = refit.refits_downdated;
  const ProjectionResidual& fit = refit.refitted ? refitted : detection->residual;
  detection->threshold = options.automatic_threshold ? refit.threshold : options.threshold;
  const Eigen::VectorXd& signal = fit.signal;
  const bool exact = refit.floor_level <= options.exact_floor_ratio * fit.column_norms.maxCoeff();

  std::vector<int> peaks;
  if (!exact && options.use_cadence) peaks = CadenceSwitches(signal, options);
  if (peaks.empty()) {
    PeakOptions peak_options;
    peak_options.window = std::max(options.window, 2 * i + 1) | 1;
    peak_options.threshold = detection->threshold;
    SLDS_RETURN_IF_ERROR(FindWindowPeaks(signal, peak_options, &peaks));
    peaks = MergeClusters(peaks, signal, min_separation);
  }
  std::vector<int> switches;
  for (int s : peaks) {
    const int located = exact ? LocateExactSwitch(fit, refit.floor_level, options, s) : s;
    if (located >= 0) switches.push_back(located);
  }
  // A switch at s leaves an impulse on samples s - i + 1 .. s + i - 1 of the signal,
  // which exists on samples i .. T - i: a switch is reported only when its whole
  // impulse and one sample past it are inside the record (2i <= s <= T - 2i); nearer the
  // ends the record's own start or end cannot be told from a switch.
  const int T = static_cast<int>(signal.size());
  switches.erase(std::remove_if(switches.begin(), switches.end(),
                                [&](int s) { return s < 2 * i || s > T - 2 * i; }),
                 switches.end());
  std::sort(switches.begin(), switches.end());
  switches.erase(std::unique(switches.begin(), switches.end()), switches.end());
  if (!exact && options.fallback_fraction > 0.0) {
    SLDS_RETURN_IF_ERROR(PaperFallback(options, refit.plain_spread, &switches, detection));
  }
  if (refit.refitted) detection->residual = std::move(refitted);
  detection->switches = std::move(switches);
  return Status::Ok();
}

Status SelectGaitAngles(const Sequence& sequence, const SwitchDetectorOptions& options,
                        Eigen::MatrixXd* angles) {
  if (options.gait_channels.size() != 4) {
    return Status::Error("gait_channels must name 4 channels (left hip, right hip, left "
                         "knee, right knee)");
  }
  Sequence selected;
  SLDS_RETURN_IF_ERROR(sequence.SelectChannels(options.gait_channels, &selected));
  *angles = selected.samples;
  for (int i = 0; i < 4; ++i) {
    if (options.gait_signs[i] != 1.0) angles->row(i) *= options.gait_signs[i];
  }
  return Status::Ok();
}

bool HasChannels(const Sequence& sequence, const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    if (sequence.ChannelIndex(name) < 0) return false;
  }
  return !names.empty();
}

}  // namespace

constexpr EnumName<DetectionMethod> kDetectionMethodNames[] = {
    {DetectionMethod::kRobust, "robust"},
    {DetectionMethod::kPaper, "paper"},
    {DetectionMethod::kHipExtremum, "hip_extremum"}};

const char* DetectionMethodName(DetectionMethod method) {
  return NameOf(kDetectionMethodNames, method, "robust");
}

bool ParseDetectionMethod(const std::string& name, DetectionMethod* method) {
  return ParseName(kDetectionMethodNames, name, method);
}

bool SwitchDetectorOptions::IsValid(std::string* error) const {
  if (!residual.IsValid(error)) return false;
  if (window < 1 || window % 2 == 0) {
    return InvalidOption(
        error, "window must be an odd number of frames >= 1, got " + std::to_string(window));
  }
  if (!std::isfinite(threshold) || threshold < 0.0) {
    return InvalidOption(error, "threshold must be a finite number >= 0");
  }
  if (!(paper_mad_k >= 0.0) || !(robust_mad_k >= 0.0)) {
    return InvalidOption(error, "MAD multipliers must be >= 0");
  }
  if (cadence_window < 16) return InvalidOption(error, "cadence_window must be >= 16 samples");
  if (!(fallback_fraction >= 0.0 && fallback_fraction <= 1.0)) {
    return InvalidOption(error, "fallback_fraction must be in [0, 1]");
  }
  if (!(chain_end_slack >= 0.0)) {
    return InvalidOption(error, "chain_end_slack must be >= 0 (0 = off)");
  }
  if (min_separation < 0) return InvalidOption(error, "min_separation must be >= 0 (0 = 2 i)");
  return gait.IsValid(error);
}

std::string SwitchDetection::BriefReport() const {
  std::ostringstream out;
  out << switches.size() << " switches, " << events.size() << " events; "
      << residual.BriefReport();
  if (!note.empty()) out << "; " << note;
  if (used_gait_cues) out << "; " << gait.BriefReport();
  return out.str();
}

Status DetectSwitches(const Sequence& sequence, const SwitchDetectorOptions& options,
                      SwitchDetection* detection) {
  CHECK(detection != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("switch detection: " + error);
  SwitchDetection result;
  // The residual's channels: the sequence itself unless some are chosen (no copy).
  const Sequence* residual_input = &sequence;
  Sequence selected;
  if (!options.channels.empty()) {
    SLDS_RETURN_IF_ERROR(sequence.SelectChannels(options.channels, &selected)
                             .WithContext("switch detection"));
    residual_input = &selected;
  }
  result.channels = residual_input->channel_names;
  // The robust path refits the same samples: the cache keeps the plain fit's segment
  // R factors for it.
  ProjectionResidualCache cache;
  SLDS_RETURN_IF_ERROR(
      ComputeProjectionResidual(residual_input->samples, options.residual, &result.residual,
                                &cache)
          .WithContext("switch detection"));
  // Values near the double range overflow the projection; no threshold exists then.
  if (!result.residual.signal.allFinite()) {
    return Status::Error("switch detection: the projection residual is not finite (input "
                         "values too large; expected |value| <= 1e12)");
  }

  const bool gait_data = HasChannels(sequence, options.gait_channels);
  if (options.method == DetectionMethod::kHipExtremum ||
      (options.method == DetectionMethod::kRobust && options.use_gait_cues && gait_data)) {
    Eigen::MatrixXd angles;
    SLDS_RETURN_IF_ERROR(SelectGaitAngles(sequence, options, &angles)
                             .WithContext("switch detection (" +
                                          std::string(DetectionMethodName(options.method)) +
                                          " needs the gait channels)"));
    const GaitMethod method = options.method == DetectionMethod::kHipExtremum
                                  ? GaitMethod::kHipExtremum
                                  : GaitMethod::kRobust;
    SLDS_RETURN_IF_ERROR(DetectGaitEvents(angles, sequence.sample_rate_hz, method,
                                          options.gait, &result.gait)
                             .WithContext("switch detection"));
    result.used_gait_cues = true;
    result.switches = result.gait.heel_strikes;
    result.events = result.gait.events;
  } else if (options.method == DetectionMethod::kPaper) {
    PeakOptions peak_options;
    peak_options.window = options.window;
    peak_options.threshold =
        options.automatic_threshold
            ? RobustThreshold(result.residual.signal, options.paper_mad_k, 0.0)
            : options.threshold;
    result.threshold = peak_options.threshold;
    SLDS_RETURN_IF_ERROR(FindWindowPeaks(result.residual.signal, peak_options, &result.switches));
  } else {
    SLDS_RETURN_IF_ERROR(
        RobustResidualSwitches(residual_input->samples, options, &cache, &result));
  }
  if (!result.used_gait_cues) {
    for (int s : result.switches) result.events.push_back({s, EventKind::kSwitch, EventSide::kUnknown});
  }
  *detection = std::move(result);
  return Status::Ok();
}

}  // namespace slds
