#include "slds/models/switching_predictor.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glog/logging.h>

#include "slds/base/option_checks.h"

namespace slds {
namespace {

using FilterState = SwitchingFilterState;

// One filter step with measurement y_k at frame k: state becomes xhat[k+1|k].
void FilterStep(const SwitchingSystem& system, const Eigen::VectorXd& y_k,
                FilterState* state) {
  const AffineStateSpace& model = system.modes[state->mode].model;
  const Eigen::VectorXd e = y_k - model.C * state->x;
  state->x = model.A * state->x + model.b + model.K * e;
}

Status CheckPredictorInputs(const SwitchingSystem& system, const Eigen::MatrixXd& y,
                            const std::vector<int>& switches,
                            const std::vector<int>& segment_modes,
                            const SwitchingPredictorOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  SLDS_RETURN_IF_ERROR(CheckSwitchingData(system, y, "switching prediction"));
  SLDS_RETURN_IF_ERROR(CheckSwitchingSegments(system, static_cast<int>(y.cols()), switches, segment_modes));
  if (segment_modes.empty() && options.first_mode >= system.num_modes()) {
    return Status::Error("first_mode " + std::to_string(options.first_mode) +
                         " does not exist");
  }
  return Status::Ok();
}

}  // namespace

Status CheckSwitchingData(const SwitchingSystem& system, const Eigen::MatrixXd& y, const std::string& predictor) {
  std::string error;
  if (!system.IsValid(&error)) return Status::Error(error);
  if (system.modes[0].model.input_dim() != 0) {
    return Status::Error(predictor + " needs models without exogenous inputs");
  }
  if (y.rows() != system.output_dim()) {
    return Status::Error("data have " + std::to_string(y.rows()) + " channels, the model " +
                         std::to_string(system.output_dim()));
  }
  if (!y.allFinite()) return Status::Error("data have a non-finite sample");
  return Status::Ok();
}

Status CheckSwitchingSegments(const SwitchingSystem& system, int T, const std::vector<int>& switches,
                              const std::vector<int>& segment_modes) {
  for (size_t j = 0; j < switches.size(); ++j) {
    if (switches[j] <= 0 || switches[j] >= T || (j > 0 && switches[j] <= switches[j - 1])) {
      return Status::Error("switch " + std::to_string(j) + " (frame " +
                           std::to_string(switches[j]) +
                           ") must increase strictly and lie inside (0, T)");
    }
  }
  if (!segment_modes.empty() && segment_modes.size() != switches.size() + 1) {
    return Status::Error("segment_modes needs one mode per segment (" +
                         std::to_string(switches.size() + 1) + "), got " +
                         std::to_string(segment_modes.size()));
  }
  for (int mode : segment_modes) {
    if (mode < 0 || mode >= system.num_modes()) {
      return Status::Error("segment mode " + std::to_string(mode) + " does not exist");
    }
  }
  return Status::Ok();
}

int AssumedSegmentLength(const SwitchingMode& mode) {
  return std::max(1, static_cast<int>(std::lround(mode.length_mean)));
}

void CrossContact(const SwitchingSystem& system, int frame, SwitchingFilterState* state) {
  const SwitchingMode& current = system.modes[state->mode];
  const int next = (state->mode + 1) % system.num_modes();
  if (current.has_reset_map()) {
    state->x = current.reset_matrix * state->x + current.reset_offset;
  } else {
    state->x = system.modes[next].MeanInitialState();
  }
  state->mode = next;
  state->segment_start = frame;
}

bool SwitchingPredictorOptions::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  if (switch_latency < 0) return InvalidOption(error, "switch_latency must be >= 0");
  if (first_mode < 0) return InvalidOption(error, "first_mode must be >= 0");
  return true;
}

Status FilterSwitchingCausally(const SwitchingSystem& system, const Eigen::MatrixXd& y,
                               const std::vector<int>& switches,
                               const std::vector<int>& segment_modes,
                               const SwitchingPredictorOptions& options,
                               std::vector<SwitchingFilterState>* states) {
  CHECK(states != nullptr);
  SLDS_RETURN_IF_ERROR(CheckPredictorInputs(system, y, switches, segment_modes, options));
  const int T = static_cast<int>(y.cols());
  auto mode_of_segment = [&](int segment) {
    return segment_modes.empty() ? (options.first_mode + segment) % system.num_modes()
                                 : segment_modes[segment];
  };

  // committed[j]: the filter at the first frame of known segment j (j = 0: clip start).
  std::vector<FilterState> committed(switches.size() + 1);
  committed[0].mode = mode_of_segment(0);
  committed[0].x = system.modes[committed[0].mode].MeanInitialState();
  committed[0].segment_start = 0;
  // Segment j's start state follows from filtering segment j - 1 through its true end.
  for (size_t j = 1; j <= switches.size(); ++j) {
    FilterState state = committed[j - 1];
    const int start = j == 1 ? 0 : switches[j - 2];
    for (int frame = start; frame < switches[j - 1]; ++frame) {
      FilterStep(system, y.col(frame), &state);
    }
    // Cross the contact into the mode the segmentation says (it may skip a mode if the
    // detector missed a contact).
    const int target = mode_of_segment(static_cast<int>(j));
    if ((state.mode + 1) % system.num_modes() == target) {
      CrossContact(system, switches[j - 1], &state);
    } else {
      state.mode = target;
      state.x = system.modes[target].MeanInitialState();
      state.segment_start = switches[j - 1];
    }
    committed[j] = state;
  }

  states->clear();
  states->reserve(std::max(0, T - 1));
  int known = 0;  // number of known switches
  FilterState running = committed[0];
  int running_frame = 0;  // running holds xhat[running_frame | running_frame - 1]
  for (int t = 0; t + 1 < T; ++t) {
    while (known < static_cast<int>(switches.size()) &&
           switches[known] + options.switch_latency <= t) {
      ++known;
      running = committed[known];
      running_frame = switches[known - 1];
    }
    // Filter through frame t, assuming switches at mean lengths when none is known.
    while (running_frame <= t) {
      if (options.predict_switches &&
          running_frame - running.segment_start >=
              AssumedSegmentLength(system.modes[running.mode])) {
        CrossContact(system, running_frame, &running);
        continue;
      }
      FilterStep(system, y.col(running_frame), &running);
      ++running_frame;
    }
    states->push_back(running);
  }
  return Status::Ok();
}

Status PredictAheadSwitching(const SwitchingSystem& system, const Eigen::MatrixXd& y,
                             const std::vector<int>& switches,
                             const std::vector<int>& segment_modes,
                             const std::vector<int>& horizons,
                             const SwitchingPredictorOptions& options,
                             std::vector<Eigen::MatrixXd>* predictions) {
  CHECK(predictions != nullptr);
  for (int k : horizons) {
    if (k < 1) return Status::Error("horizons must be >= 1, got " + std::to_string(k));
  }
  std::vector<FilterState> states;
  SLDS_RETURN_IF_ERROR(FilterSwitchingCausally(system, y, switches, segment_modes, options,
                                               &states));
  const int T = static_cast<int>(y.cols());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  predictions->assign(horizons.size(), Eigen::MatrixXd::Constant(y.rows(), T, nan));
  const int max_horizon = horizons.empty() ? 0 : *std::max_element(horizons.begin(),
                                                                     horizons.end());
  for (int t = 0; t + 1 < T; ++t) {
    // Open loop from xhat[t+1|t].
    FilterState ahead = states[t];
    for (int step = 1; step <= max_horizon && t + step < T; ++step) {
      const int frame = t + step;
      if (options.predict_switches &&
          frame - ahead.segment_start >= AssumedSegmentLength(system.modes[ahead.mode])) {
        CrossContact(system, frame, &ahead);
      }
      const AffineStateSpace& model = system.modes[ahead.mode].model;
      for (size_t h = 0; h < horizons.size(); ++h) {
        if (horizons[h] == step) (*predictions)[h].col(t) = model.C * ahead.x;
      }
      ahead.x = model.A * ahead.x + model.b;
    }
  }
  return Status::Ok();
}

std::vector<Eigen::MatrixXd> PredictAheadLinear(const AffineStateSpace& model,
                                                const Eigen::MatrixXd& y,
                                                const Eigen::VectorXd& x0,
                                                const std::vector<int>& horizons) {
  const int T = static_cast<int>(y.cols());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::MatrixXd> predictions(horizons.size(),
                                           Eigen::MatrixXd::Constant(y.rows(), T, nan));
  const Prediction filtered = Predict(model, y, x0);
  const int max_horizon = horizons.empty() ? 0 : *std::max_element(horizons.begin(),
                                                                     horizons.end());
  for (int t = 0; t + 1 < T; ++t) {
    Eigen::VectorXd x = filtered.states.col(t + 1);
    for (int step = 1; step <= max_horizon && t + step < T; ++step) {
      for (size_t h = 0; h < horizons.size(); ++h) {
        if (horizons[h] == step) predictions[h].col(t) = model.C * x;
      }
      x = model.A * x + model.b;
    }
  }
  return predictions;
}

}  // namespace slds
