// SwitchingSystem: the paper's gait model, L affine modes visited in a fixed cyclic
// order (L = 2: left stance, right stance; L = 4: double/single support alternating).
//
// Segment s runs mode l = (first_mode + s) mod L for T_s frames from its own initial
// state (the paper resets the state at each contact: x_tau = xbar_tau):
//
//   x[k+1] = A_l x[k] + b_l + K_l e[k],   y[k] = C_l x[k] + e[k],   x[start_s] = x0_s.
//
// Each mode keeps the bank of initial states estimated from its training segments and
// the mean and standard deviation of their lengths. Synthesis (paper section 4) repeats:
// pick an initial state from the mode's bank, run the mode for T ~ N(mu_l, sigma_l)
// frames, switch to the next mode.
//
// Shapes: every mode has the same output dimension m; state dimensions may differ.
//
//   slds::SwitchingSystem system;
//   system.modes.resize(2);                       // fill modes[l].model, banks, lengths
//   slds::SynthesisOptions options;
//   options.frames = 600;
//   options.seed = 7;
//   slds::SwitchingTrajectory motion;
//   slds::Status status = slds::Synthesize(system, options, &motion);  // motion.outputs m x 600
#ifndef SLDS_MODELS_SWITCHING_SYSTEM_H_
#define SLDS_MODELS_SWITCHING_SYSTEM_H_

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/models/affine_state_space.h"

namespace slds {

struct SwitchingMode {
  AffineStateSpace model;
  std::vector<Eigen::VectorXd> initial_states;  // bank of x0, each of size n_l
  double length_mean = 0.0;                     // frames
  double length_stddev = 0.0;                   // frames
  // Optional learned contact map (the paper's eq. 3, x(tau+) = g(x(tau-)), linearized):
  // the initial state of the next mode's segment from this mode's state at the switch,
  //   x0_next = reset_matrix * x_end + reset_offset,
  // with x_end = A x[last] + b the state one step past this segment's last frame.
  // reset_matrix is n_next x n_l; both empty when not learned (predictors then start
  // the next segment from the mean of the next mode's bank).
  Eigen::MatrixXd reset_matrix;
  Eigen::VectorXd reset_offset;

  bool has_reset_map() const { return reset_matrix.size() > 0; }
  // Mean of the initial-state bank (zero if the bank is empty).
  Eigen::VectorXd MeanInitialState() const;
};

// Sets mode->length_mean and length_stddev to the mean and sample standard deviation of
// the segment lengths (frames): 0 and 0 for none, spread 0 for one.
void SetLengthStatistics(const std::vector<double>& lengths, SwitchingMode* mode);

struct SwitchingSystem {
  std::vector<SwitchingMode> modes;

  int num_modes() const { return static_cast<int>(modes.size()); }
  int output_dim() const { return modes.empty() ? 0 : modes[0].model.output_dim(); }

  // At least one mode; every model valid; the same output dimension and input
  // dimension in every mode; initial states of the right size and finite; segment
  // length statistics finite and non-negative; reset maps (where present) of shape
  // n_next x n_l and n_next.
  bool IsValid(std::string* error) const;

  std::string ToString() const;
};

std::ostream& operator<<(std::ostream& os, const SwitchingSystem& system);

// One segment of a given schedule.
struct ScheduledSegment {
  int mode = 0;
  int length = 0;          // frames, >= 1
  Eigen::VectorXd x0;      // initial state, size n of that mode
};

// Output of a switching simulation.
struct SwitchingTrajectory {
  Eigen::MatrixXd outputs;          // m x T
  std::vector<int> segment_starts;  // first frame of each segment; starts with 0
  std::vector<int> modes;           // mode of each segment
  std::vector<int> initial_state_indices;  // bank index used per segment (-1: given)

  // The switch indices: first frame of every segment after the first.
  std::vector<int> Switches() const {
    return std::vector<int>(segment_starts.begin() + (segment_starts.empty() ? 0 : 1),
                            segment_starts.end());
  }
};

// Deterministic simulation (e = 0) of the schedule: segment s runs its mode from its x0
// for its length. Fails naming the first bad segment (unknown mode, length < 1, wrong
// x0 size).
Status SimulateSchedule(const SwitchingSystem& system,
                        const std::vector<ScheduledSegment>& schedule,
                        SwitchingTrajectory* trajectory);

struct SynthesisOptions {
  int frames = 600;           // total frames to generate, >= 1
  uint64_t seed = 1;          // same seed, bit-identical output
  int first_mode = 0;         // mode of the first segment
  int min_segment_length = 2; // lengths drawn below this are raised to it
  // Draw innovations e ~ N(0, R_l) in every step (false: the paper's deterministic
  // runs from the drawn initial states).
  bool add_innovations = false;

  bool IsValid(std::string* error) const;
};

// The paper's synthesis. Every mode needs a non-empty initial-state bank and a
// positive mean length.
Status Synthesize(const SwitchingSystem& system, const SynthesisOptions& options,
                  SwitchingTrajectory* trajectory);

}  // namespace slds

#endif  // SLDS_MODELS_SWITCHING_SYSTEM_H_
