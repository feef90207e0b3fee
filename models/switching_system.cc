#include "slds/models/switching_system.h"

#include <cmath>
#include <random>
#include <sstream>

#include <glog/logging.h>

#include "slds/base/numerics.h"
#include "slds/base/option_checks.h"
#include "slds/base/random.h"

namespace slds {

void SetLengthStatistics(const std::vector<double>& lengths, SwitchingMode* mode) {
  MeanAndStddev(lengths, &mode->length_mean, &mode->length_stddev);
}

Eigen::VectorXd SwitchingMode::MeanInitialState() const {
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(model.state_dim());
  for (const Eigen::VectorXd& x0 : initial_states) mean += x0;
  if (!initial_states.empty()) mean /= static_cast<double>(initial_states.size());
  return mean;
}

bool SwitchingSystem::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  if (modes.empty()) {
    return InvalidOption(error, "switching system has no modes, expected at least one");
  }
  for (int l = 0; l < num_modes(); ++l) {
    const std::string where = "mode " + std::to_string(l) + ": ";
    const SwitchingMode& mode = modes[l];
    if (!mode.model.IsValid(error)) return InvalidOption(error, where + *error);
    if (mode.model.output_dim() != modes[0].model.output_dim()) {
      return InvalidOption(error, where + "has " + std::to_string(mode.model.output_dim()) +
                                      " outputs, mode 0 has " +
                                      std::to_string(modes[0].model.output_dim()));
    }
    if (mode.model.input_dim() != modes[0].model.input_dim()) {
      return InvalidOption(error, where + "has " + std::to_string(mode.model.input_dim()) +
                                      " inputs, mode 0 has " +
                                      std::to_string(modes[0].model.input_dim()));
    }
    for (size_t i = 0; i < mode.initial_states.size(); ++i) {
      if (mode.initial_states[i].size() != mode.model.state_dim()) {
        return InvalidOption(error, where + "initial state " + std::to_string(i) + " has size " +
                                        std::to_string(mode.initial_states[i].size()) +
                                        ", expected " + std::to_string(mode.model.state_dim()));
      }
      if (!mode.initial_states[i].allFinite()) {
        return InvalidOption(
            error, where + "initial state " + std::to_string(i) + " has a non-finite entry");
      }
    }
    if (mode.reset_matrix.size() > 0 || mode.reset_offset.size() > 0) {
      const int next_dim = modes[(l + 1) % num_modes()].model.state_dim();
      if (mode.reset_matrix.rows() != next_dim ||
          mode.reset_matrix.cols() != mode.model.state_dim() ||
          mode.reset_offset.size() != next_dim) {
        return InvalidOption(error, where + "reset map must be " + std::to_string(next_dim) +
                                        " x " + std::to_string(mode.model.state_dim()) +
                                        " with an offset of size " + std::to_string(next_dim));
      }
      if (!mode.reset_matrix.allFinite() || !mode.reset_offset.allFinite()) {
        return InvalidOption(error, where + "reset map has a non-finite entry");
      }
    }
    if (!std::isfinite(mode.length_mean) || mode.length_mean < 0.0 ||
        !std::isfinite(mode.length_stddev) || mode.length_stddev < 0.0) {
      return InvalidOption(error,
                           where +
                               "segment length mean and standard deviation must be finite and "
                               "non-negative");
    }
  }
  return true;
}

std::string SwitchingSystem::ToString() const {
  std::ostringstream os;
  os << "SwitchingSystem(" << num_modes() << " modes, m = " << output_dim() << ")\n";
  for (int l = 0; l < num_modes(); ++l) {
    os << "mode " << l << ": " << modes[l].initial_states.size()
       << " initial states, segment length " << modes[l].length_mean << " +- "
       << modes[l].length_stddev << " frames\n"
       << modes[l].model.ToString() << "\n";
  }
  return os.str();
}

std::ostream& operator<<(std::ostream& os, const SwitchingSystem& system) {
  return os << system.ToString();
}

Status SimulateSchedule(const SwitchingSystem& system,
                        const std::vector<ScheduledSegment>& schedule,
                        SwitchingTrajectory* trajectory) {
  CHECK(trajectory != nullptr);
  std::string error;
  if (!system.IsValid(&error)) return Status::Error(error);
  if (system.modes[0].model.input_dim() != 0) {
    return Status::Error("SimulateSchedule: models with exogenous inputs need the input");
  }
  int total = 0;
  for (size_t s = 0; s < schedule.size(); ++s) {
    const ScheduledSegment& segment = schedule[s];
    const std::string where = "schedule segment " + std::to_string(s) + ": ";
    if (segment.mode < 0 || segment.mode >= system.num_modes()) {
      return Status::Error(where + "mode " + std::to_string(segment.mode) +
                           " does not exist (" + std::to_string(system.num_modes()) +
                           " modes)");
    }
    if (segment.length < 1) return Status::Error(where + "length must be >= 1");
    if (segment.x0.size() != system.modes[segment.mode].model.state_dim()) {
      return Status::Error(where + "initial state has size " +
                           std::to_string(segment.x0.size()) + ", expected " +
                           std::to_string(system.modes[segment.mode].model.state_dim()));
    }
    total += segment.length;
  }
  SwitchingTrajectory result;
  result.outputs.resize(system.output_dim(), total);
  int start = 0;
  for (const ScheduledSegment& segment : schedule) {
    result.segment_starts.push_back(start);
    result.modes.push_back(segment.mode);
    result.initial_state_indices.push_back(-1);
    result.outputs.middleCols(start, segment.length) =
        Simulate(system.modes[segment.mode].model, segment.x0, segment.length);
    start += segment.length;
  }
  *trajectory = std::move(result);
  return Status::Ok();
}

bool SynthesisOptions::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  if (frames < 1) return InvalidOption(error, "synthesis frames must be >= 1");
  if (first_mode < 0) return InvalidOption(error, "synthesis first_mode must be >= 0");
  if (min_segment_length < 1) {
    return InvalidOption(error, "synthesis min_segment_length must be >= 1");
  }
  return true;
}

Status Synthesize(const SwitchingSystem& system, const SynthesisOptions& options,
                  SwitchingTrajectory* trajectory) {
  CHECK(trajectory != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (!system.IsValid(&error)) return Status::Error(error);
  if (options.first_mode >= system.num_modes()) {
    return Status::Error("synthesis first_mode " + std::to_string(options.first_mode) +
                         " does not exist (" + std::to_string(system.num_modes()) +
                         " modes)");
  }
  if (system.modes[0].model.input_dim() != 0) {
    return Status::Error("synthesis needs models without exogenous inputs");
  }
  for (int l = 0; l < system.num_modes(); ++l) {
    if (system.modes[l].initial_states.empty()) {
      return Status::Error("synthesis: mode " + std::to_string(l) +
                           " has an empty initial-state bank");
    }
    if (!(system.modes[l].length_mean > 0.0)) {
      return Status::Error("synthesis: mode " + std::to_string(l) +
                           " has no positive mean segment length");
    }
  }
  std::mt19937_64 generator(options.seed);
  SwitchingTrajectory result;
  result.outputs.resize(system.output_dim(), options.frames);
  int start = 0;
  int mode = options.first_mode;
  while (start < options.frames) {
    const SwitchingMode& current = system.modes[mode];
    const int bank_index = DrawIndex(static_cast<int>(current.initial_states.size()),
                                     &generator);
    const double drawn =
        current.length_mean + current.length_stddev * DrawStandardNormal(&generator);
    int length = static_cast<int>(std::lround(drawn));
    length = std::max(length, options.min_segment_length);
    length = std::min(length, options.frames - start);
    const Eigen::VectorXd& x0 = current.initial_states[bank_index];
    result.segment_starts.push_back(start);
    result.modes.push_back(mode);
    result.initial_state_indices.push_back(bank_index);
    if (options.add_innovations) {
      result.outputs.middleCols(start, length) =
          SimulateWithInnovations(current.model, x0, length, &generator);
    } else {
      result.outputs.middleCols(start, length) = Simulate(current.model, x0, length);
    }
    start += length;
    mode = (mode + 1) % system.num_modes();
  }
  *trajectory = std::move(result);
  return Status::Ok();
}

}  // namespace slds
