// Joint identification and refinement of a switching system (paper section 3.2): every
// mode, every segment and, optionally, the switch times in one prediction-error problem.
//
// A record y (m x T) is cut at its switches tau_1 < ... < tau_q into segments
// [tau_s, tau_{s+1}); segment s runs mode (first_mode + s) mod L from its own initial
// state. The cost is the one-step predictor cost of estimation/prediction_error.h,
//
//   V = 1/2 sum_records sum_s sum_{k in segment s} |e_s[k]|^2 .
//
// Switch times are discrete, so the refinement alternates (docs/design.md, "Measured facts"):
//   1. continuous: Ceres refines all modes' A, b, C, K and all x0 (RefinePredictionError);
//   2. discrete: for each switch tau in turn, every tau' in [tau - w, tau + w] (both
//      neighbours keeping >= min_segment_length frames) is scored with the two
//      neighbouring segments' initial states re-fitted in closed form; the best tau'
//      is taken only if it lowers V;
// until a discrete pass moves no switch (or max_rounds). Every step lowers V or keeps
// it, so the final cost never exceeds the start. With pem.criterion = kMultiStep the
// continuous step minimizes the multi-step criterion (its summaries report that cost);
// the switch search and initial_cost / final_cost stay one-step.
//
// Tie prior (tie_weight = lambda > 0): the continuous step adds, per mode l, the residuals
// sqrt(lambda N_l) (theta_l - theta_shared) on the free blocks among A, b, K, N_l the
// number of scalar residuals of mode l's segments (so lambda is a penalty per residual
// term, comparable across data sizes); theta_shared is shared_model, which must be in the
// modes' coordinates (the default gait start: every mode = the refined linear model, C
// held shared). lambda = 0 gives the free modes, lambda -> infinity every mode equal to
// shared_model.
//
// InitializeSwitchingSystem gives the start: one subspace identification per mode from
// all of its segments (segments shorter than 2 i are left out of that step).
//
//   std::vector<slds::SwitchedRecord> records = {{y, switches, 0}};
//   slds::SwitchingSystem system;
//   slds::Status status = slds::InitializeSwitchingSystem(records, 2, subspace_options, &system);
//   slds::SwitchingRefinementOptions options;
//   options.refine_switch_times = true;
//   slds::SwitchingRefinementSummary summary;
//   status = slds::RefineSwitchingSystem(records, options, &system, &summary);
//   // summary.switches[r]: refined switches; system.modes[l]: model, x0 bank, lengths.
#ifndef SLDS_ESTIMATION_SWITCHING_REFINEMENT_H_
#define SLDS_ESTIMATION_SWITCHING_REFINEMENT_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/estimation/prediction_error.h"
#include "slds/estimation/subspace_identification.h"
#include "slds/models/switching_system.h"

namespace slds {

struct SwitchedRecord {
  Eigen::MatrixXd y;          // m x T
  std::vector<int> switches;  // first frame of each new segment, increasing, in (0, T)
  int first_mode = 0;         // mode of segment 0
};

struct SwitchingRefinementOptions {
  PredictionErrorOptions pem;  // the continuous step
  bool refine_switch_times = false;
  int switch_window = 3;       // w: candidates tau - w .. tau + w
  // Shortest segment a switch move may leave; 0 means max over modes of (n + 1).
  int min_segment_length = 0;
  int max_rounds = 10;         // continuous + discrete rounds
  // Segment-length statistics from segments that touch neither end of their record
  // (the first and last are cut by the recording), when the mode has any.
  bool lengths_from_interior_segments = true;
  // Tie prior towards shared_model (see the header comment); overrides pem.tie_weight
  // and pem.tie_model.
  double tie_weight = 0.0;
  AffineStateSpace shared_model;

  bool IsValid(std::string* error) const;
};

struct SwitchingRefinementSummary {
  double initial_cost = 0.0;  // V at the start (closed-form x0)
  double final_cost = 0.0;
  int rounds = 0;
  int switches_moved = 0;     // total accepted moves
  int ceres_iterations = 0;
  double seconds = 0.0;
  std::vector<std::vector<int>> switches;  // final switches per record
  std::vector<PredictionErrorSummary> continuous_steps;
  std::string BriefReport() const;
};

// One subspace identification per mode l from the segments of mode l of all records.
// The system gets L modes with models, initial-state banks and length statistics.
Status InitializeSwitchingSystem(const std::vector<SwitchedRecord>& records, int num_modes,
                                 const SubspaceOptions& options, SwitchingSystem* system);

// Refines system (in: the start models; out: refined models with R, banks of initial
// states, segment-length mean and standard deviation per mode). Fails on bad records
// (named by index: switches not increasing or outside (0, T), a segment shorter than
// the minimum, non-finite samples, output size mismatch) or a failing continuous step.
Status RefineSwitchingSystem(const std::vector<SwitchedRecord>& records,
                             const SwitchingRefinementOptions& options,
                             SwitchingSystem* system, SwitchingRefinementSummary* summary);

}  // namespace slds

#endif  // SLDS_ESTIMATION_SWITCHING_REFINEMENT_H_
