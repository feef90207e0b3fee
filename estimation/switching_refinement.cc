#include "slds/estimation/switching_refinement.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include <glog/logging.h>

#include "slds/base/numerics.h"
#include "slds/base/option_checks.h"
#include "slds/estimation/initial_state.h"

namespace slds {
namespace {

struct SegmentIndex {
  int record = 0;
  int begin = 0;
  int end = 0;  // exclusive
  int mode = 0;
  bool interior = false;
};

std::vector<SegmentIndex> SegmentsOf(const std::vector<SwitchedRecord>& records,
                                     const std::vector<std::vector<int>>& switches,
                                     int num_modes) {
  std::vector<SegmentIndex> segments;
  for (size_t r = 0; r < records.size(); ++r) {
    const int T = static_cast<int>(records[r].y.cols());
    const std::vector<int>& cuts = switches[r];
    const int count = static_cast<int>(cuts.size()) + 1;
    for (int s = 0; s < count; ++s) {
      SegmentIndex segment;
      segment.record = static_cast<int>(r);
      segment.begin = s == 0 ? 0 : cuts[s - 1];
      segment.end = s + 1 < count ? cuts[s] : T;
      segment.mode = (records[r].first_mode + s) % num_modes;
      segment.interior = s > 0 && s + 1 < count;
      segments.push_back(segment);
    }
  }
  return segments;
}

Status CheckRecords(const std::vector<SwitchedRecord>& records, int num_modes,
                    int min_length) {
  if (records.empty()) return Status::Error("switching refinement: no records");
  const Eigen::Index m = records[0].y.rows();
  for (size_t r = 0; r < records.size(); ++r) {
    const SwitchedRecord& record = records[r];
    std::ostringstream where;
    where << "record " << r << ": ";
    if (record.y.rows() != m || m < 1) {
      std::ostringstream message;
      message << where.str() << record.y.rows() << " output rows, expected " << m;
      return Status::Error(message.str());
    }
    if (!record.y.allFinite()) return Status::Error(where.str() + "non-finite sample");
    if (record.first_mode < 0 || record.first_mode >= num_modes) {
      std::ostringstream message;
      message << where.str() << "first_mode " << record.first_mode << " out of range [0, "
              << num_modes << ")";
      return Status::Error(message.str());
    }
    const int T = static_cast<int>(record.y.cols());
    int previous = 0;
    for (size_t q = 0; q <= record.switches.size(); ++q) {
      const int next = q < record.switches.size() ? record.switches[q] : T;
      if (q < record.switches.size() && (next <= previous || next >= T)) {
        std::ostringstream message;
        message << where.str() << "switch " << q << " at frame " << next
                << " is not increasing inside (0, " << T << ")";
        return Status::Error(message.str());
      }
      if (next - previous < min_length) {
        std::ostringstream message;
        message << where.str() << "segment " << q << " has " << next - previous
                << " frames, fewer than the minimum " << min_length;
        return Status::Error(message.str());
      }
      previous = next;
    }
  }
  return Status::Ok();
}

// Closed-form cost of frames [begin, end) of y under model.
double SegmentCost(const AffineStateSpace& model, const Eigen::MatrixXd& y, int begin,
                   int end) {
  InitialStateResult fit;
  const Status status =
      EstimateInitialState(model, y.middleCols(begin, end - begin), Eigen::MatrixXd(), true,
                           &fit);
  return status.ok() ? fit.cost : std::numeric_limits<double>::infinity();
}

void LengthStatistics(const std::vector<SegmentIndex>& segments, int mode, bool interior,
                      double* mean, double* stddev) {
  std::vector<double> lengths;
  for (const SegmentIndex& segment : segments) {
    if (segment.mode == mode && (!interior || segment.interior)) {
      lengths.push_back(segment.end - segment.begin);
    }
  }
  if (lengths.empty() && interior) {
    LengthStatistics(segments, mode, false, mean, stddev);
    return;
  }
  MeanAndStddev(lengths, mean, stddev);
}

}  // namespace

bool SwitchingRefinementOptions::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  if (!pem.IsValid(error)) return false;
  if (switch_window < 0) return InvalidOption(error, "switch_window must be >= 0");
  if (min_segment_length < 0) return InvalidOption(error, "min_segment_length must be >= 0");
  if (max_rounds < 1) return InvalidOption(error, "max_rounds must be >= 1");
  if (!(tie_weight >= 0.0) || !std::isfinite(tie_weight)) {
    return InvalidOption(error, "tie_weight must be finite and >= 0");
  }
  return true;
}

std::string SwitchingRefinementSummary::BriefReport() const {
  std::ostringstream os;
  os << "Switching refinement: cost " << initial_cost << " -> " << final_cost << ", "
     << rounds << " rounds, " << switches_moved << " switch moves, " << ceres_iterations
     << " Ceres iterations, " << seconds << " s";
  return os.str();
}

Status InitializeSwitchingSystem(const std::vector<SwitchedRecord>& records, int num_modes,
                                 const SubspaceOptions& options, SwitchingSystem* system) {
  CHECK(system != nullptr);
  if (num_modes < 1) return Status::Error("switching initialization: num_modes must be >= 1");
  SLDS_RETURN_IF_ERROR(CheckRecords(records, num_modes, 1).WithContext("switching initialization"));
  std::vector<std::vector<int>> switches;
  for (const SwitchedRecord& record : records) switches.push_back(record.switches);
  const std::vector<SegmentIndex> segments = SegmentsOf(records, switches, num_modes);
  SwitchingSystem result;
  result.modes.resize(num_modes);
  for (int l = 0; l < num_modes; ++l) {
    std::vector<Eigen::MatrixXd> outputs;
    int longest = 0;
    for (const SegmentIndex& segment : segments) {
      if (segment.mode == l) longest = std::max(longest, segment.end - segment.begin);
    }
    // The block rows every kept segment must allow.
    SubspaceOptions mode_options = options;
    if (mode_options.block_rows == 0) {
      const int m = static_cast<int>(records[0].y.rows());
      const int target = std::max(1, options.order > 0 ? options.order
                                       : options.max_order > 0 ? options.max_order : 10);
      mode_options.block_rows = std::max(2, (target + 1 + m - 1) / m + 1);
    }
    for (const SegmentIndex& segment : segments) {
      if (segment.mode == l && segment.end - segment.begin >= 2 * mode_options.block_rows) {
        outputs.push_back(records[segment.record].y.middleCols(segment.begin,
                                                               segment.end - segment.begin));
      }
    }
    if (outputs.empty()) {
      std::ostringstream message;
      message << "switching initialization: mode " << l << " has no segment of at least 2 i = "
              << 2 * mode_options.block_rows << " frames (longest " << longest << ")";
      return Status::Error(message.str());
    }
    SubspaceResult identified;
    const Status status = IdentifySubspace(outputs, {}, mode_options, &identified);
    if (!status.ok()) {
      return status.WithContext("switching initialization: mode " + std::to_string(l));
    }
    result.modes[l].model = identified.model;
    result.modes[l].initial_states = identified.initial_states;
    LengthStatistics(segments, l, true, &result.modes[l].length_mean,
                     &result.modes[l].length_stddev);
  }
  *system = std::move(result);
  return Status::Ok();
}

Status RefineSwitchingSystem(const std::vector<SwitchedRecord>& records,
                             const SwitchingRefinementOptions& options,
                             SwitchingSystem* system, SwitchingRefinementSummary* summary) {
  CHECK(system != nullptr && summary != nullptr);
  const auto start_time = std::chrono::steady_clock::now();
  *summary = SwitchingRefinementSummary();
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("switching refinement options: " + error);
  if (!system->IsValid(&error)) return Status::Error("switching refinement: " + error);
  if (system->modes[0].model.input_dim() != 0) {
    return Status::Error("switching refinement: models with exogenous inputs are not "
                         "supported");
  }
  const int L = system->num_modes();
  int min_length = options.min_segment_length;
  if (min_length == 0) {
    for (const SwitchingMode& mode : system->modes) {
      min_length = std::max(min_length, mode.model.state_dim() + 1);
    }
  }
  SLDS_RETURN_IF_ERROR(CheckRecords(records, L, 1).WithContext("switching refinement"));
  if (records[0].y.rows() != system->output_dim()) {
    std::ostringstream message;
    message << "switching refinement: records have " << records[0].y.rows()
            << " outputs, the system " << system->output_dim();
    return Status::Error(message.str());
  }
  std::vector<AffineStateSpace> models;
  for (const SwitchingMode& mode : system->modes) models.push_back(mode.model);
  std::vector<std::vector<int>> switches;
  for (const SwitchedRecord& record : records) switches.push_back(record.switches);

  auto build = [&](std::vector<SegmentIndex>* index) {
    *index = SegmentsOf(records, switches, L);
    std::vector<PemSegment> segments;
    for (const SegmentIndex& segment : *index) {
      segments.push_back({records[segment.record].y.middleCols(segment.begin,
                                                              segment.end - segment.begin),
                          Eigen::MatrixXd(), segment.mode});
    }
    return segments;
  };
  std::vector<SegmentIndex> index;
  std::vector<PemSegment> segments = build(&index);
  SLDS_RETURN_IF_ERROR(PredictionErrorCost(segments, models, &summary->initial_cost));
  PredictionErrorOptions pem = options.pem;
  pem.tie_weight = options.tie_weight;
  pem.tie_model = options.shared_model;
  std::vector<Eigen::VectorXd> x0;
  for (int round = 0; round < options.max_rounds; ++round) {
    ++summary->rounds;
    PredictionErrorSummary step;
    const Status status = RefinePredictionError(segments, pem, &models, &x0, &step);
    if (!status.ok()) return status.WithContext("switching refinement");
    summary->ceres_iterations += step.iterations;
    summary->continuous_steps.push_back(step);
    if (!options.refine_switch_times) break;
    int moved = 0;
    for (size_t r = 0; r < records.size(); ++r) {
      const Eigen::MatrixXd& y = records[r].y;
      const int T = static_cast<int>(y.cols());
      std::vector<int>& cuts = switches[r];
      for (size_t q = 0; q < cuts.size(); ++q) {
        const int previous = q == 0 ? 0 : cuts[q - 1];
        const int next = q + 1 < cuts.size() ? cuts[q + 1] : T;
        const AffineStateSpace& left = models[(records[r].first_mode + q) % L];
        const AffineStateSpace& right = models[(records[r].first_mode + q + 1) % L];
        const int tau = cuts[q];
        double best = SegmentCost(left, y, previous, tau) + SegmentCost(right, y, tau, next);
        int best_tau = tau;
        for (int candidate = tau - options.switch_window;
             candidate <= tau + options.switch_window; ++candidate) {
          if (candidate == tau || candidate - previous < min_length ||
              next - candidate < min_length) {
            continue;
          }
          const double cost = SegmentCost(left, y, previous, candidate) +
                              SegmentCost(right, y, candidate, next);
          if (cost < best * (1.0 - 1e-12)) {
            best = cost;
            best_tau = candidate;
          }
        }
        if (best_tau != tau) {
          cuts[q] = best_tau;
          ++moved;
        }
      }
    }
    summary->switches_moved += moved;
    if (moved == 0) break;
    segments = build(&index);
  }
  std::vector<double> costs;
  SLDS_RETURN_IF_ERROR(PredictionErrorCost(segments, models, &summary->final_cost, &x0));
  SwitchingSystem refined = *system;
  for (int l = 0; l < L; ++l) {
    refined.modes[l].model = models[l];
    refined.modes[l].initial_states.clear();
  }
  for (size_t s = 0; s < index.size(); ++s) {
    refined.modes[index[s].mode].initial_states.push_back(x0[s]);
  }
  for (int l = 0; l < L; ++l) {
    LengthStatistics(index, l, options.lengths_from_interior_segments,
                     &refined.modes[l].length_mean, &refined.modes[l].length_stddev);
  }
  *system = std::move(refined);
  summary->switches = switches;
  summary->seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return Status::Ok();
}

}  // namespace slds
