// Stability of a gait model over its whole cycle, and the projection that enforces it.
//
// A switching model runs mode 0 for n_0 frames, crosses the contact by mode 0's reset
// map, runs mode 1 for n_1 frames, and so on around the cycle. The deviation of the state
// from the model's periodic orbit after one cycle is mapped by the linear part of the
// cycle map,
//
//   M(n_0, ..., n_{L-1}) = G_{L-1} A_{L-1}^{n_{L-1}} ... G_1 A_1^{n_1} G_0 A_0^{n_0},
//
// with G_l the reset matrix of mode l (a mode without a reset map restarts from a fixed
// state: G_l = 0). rho(M) < 1 means every open-loop prediction or synthesis converges
// to one periodic gait (the paper's "periodic motion without constraining the poles on
// the unit circle": single modes may be unstable); rho(M) > 1 means long predictions
// diverge. The analysis reports rho(M) at the mean segment lengths and its worst value
// over every combination of lengths round(mu_l - sigma_l), round(mu_l), round(mu_l +
// sigma_l). A single linear model is the cycle of one mode and G = I over the same
// number of frames.
//
// Enforcing it: scaling every A_l by gamma in (0, 1] scales M by exactly gamma^N, N =
// sum n_l, since the reset matrices are untouched. The projection picks the largest
// gamma with worst rho <= max_cycle_radius and moves each mode's offset so that its
// one-step prediction at the mode's mean training state xbar_l is unchanged:
//   A_l <- gamma A_l,   b_l <- b_l + (1 - gamma) A_l xbar_l.
// It is the smallest uniform contraction of the dynamics that makes the cycle stable.
//
//   slds::CycleStability stability;
//   SLDS_RETURN_IF_ERROR(slds::AnalyzeCycleStability(system, &stability));
//   if (stability.worst_cycle_radius > 0.95) {
//     double gamma = 1.0;
//     SLDS_RETURN_IF_ERROR(slds::ContractSwitchingSystem(mean_states, 0.95, &system, &gamma));
//   }
#ifndef SLDS_MODELS_CYCLE_STABILITY_H_
#define SLDS_MODELS_CYCLE_STABILITY_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/models/affine_state_space.h"
#include "slds/models/switching_system.h"

namespace slds {

// The default bound on the worst cycle radius for every model the library learns: a
// deviation from the periodic gait shrinks by at least 5 % per cycle.
constexpr double kDefaultMaxCycleRadius = 0.95;

struct CycleStability {
  std::vector<double> mode_radius;     // rho(A_l) per mode (may exceed 1)
  std::vector<int> mean_lengths;       // round(mu_l), at least 1
  double cycle_radius = 0.0;           // rho(M) at the mean lengths
  double worst_cycle_radius = 0.0;     // max over the +-1 sd length grid
  int cycle_frames = 0;                // N = sum of the mean lengths
  bool stable(double max_cycle_radius = kDefaultMaxCycleRadius) const {
    return worst_cycle_radius <= max_cycle_radius;
  }
  std::string BriefReport() const;
};

// Fails on an invalid system.
Status AnalyzeCycleStability(const SwitchingSystem& system, CycleStability* stability);

// rho(A)^frames: a linear model seen over a cycle of the given number of frames.
double LinearCycleRadius(const AffineStateSpace& model, int frames);

// The projection above. mean_states: one per mode (size n_l), the mode's mean training
// state. *gamma receives the factor (1 when already stable). Fails when the system is
// invalid or max_cycle_radius is not in (0, 1].
Status ContractSwitchingSystem(const std::vector<Eigen::VectorXd>& mean_states,
                               double max_cycle_radius, SwitchingSystem* system,
                               double* gamma);

// The same for one linear model over a cycle of `frames` frames:
// rho(A)^frames <= max_cycle_radius.
Status ContractLinearModel(const Eigen::VectorXd& mean_state, double max_cycle_radius,
                           int frames, AffineStateSpace* model, double* gamma);

}  // namespace slds

#endif  // SLDS_MODELS_CYCLE_STABILITY_H_
