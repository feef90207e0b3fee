// Switching VAR(p) modes tied to one shared VAR(p): the contact-switched autoregressive
// model, written as a SwitchingSystem so that every predictor and synthesizer of the
// library runs it unchanged.
//
// Every frame t >= p of a series carries the mode of the contact phase it lies in
// (frame_modes[t], -1: not used). Mode l is a VAR(p) with a constant,
//
//   y[t] = c_l + A_l1 y[t-1] + ... + A_lp y[t-p] + e[t],   e ~ N(0, R_l),
//
// whose lags may reach back across the contact (the joint angles are continuous there;
// only the dynamics switch). The coefficients Theta_l = [A_l1 ... A_lp c_l] solve the
// ridge problem that ties them to the shared VAR Theta_s fitted on every frame,
//
//   min |Y_l - Theta_l Z_l|^2 + lambda sum_j w_lj |Theta_l(:, j) - Theta_s(:, j)|^2,
//   w_lj = (Z_l Z_l')_jj   (each coefficient's prior weight is lambda times its data weight),
//
// so lambda = 0 gives free modes and lambda = infinity the shared VAR in every mode. The
// problem is solved by column-pivoted Householder QR of the stacked [Z_l'; sqrt(lambda W_l)]
// (never the normal equations).
//
// State-space form (n = m (p + 1)): x[t] = [yhat[t]; y[t-1]; ...; y[t-p]] with
//   x[t+1] = A x[t] + b + K e[t],  y[t] = C x[t] + e[t],  C = [I 0 ... 0],
//   A = [A_l1 ... A_lp 0; I 0 ... 0; 0 I 0 ... 0; ...],  b = [c_l; 0; ...],  K = [A_l1; I; 0; ...].
// The extra lag y[t-p] makes the contact reset exact: crossing into mode l' recomputes the
// one-step prediction with the new mode's coefficients,
//   x0_next = G x_end + g,  G = [0 A_l'1 ... A_l'p; 0 I ...; ...],  g = [c_l'; 0; ...],
// so the mode's reset map carries the state across a contact without loss.
// Each mode's initial-state bank holds x at the first frame of every segment that has p
// frames before it; its length mean and spread come from the segments that touch neither
// end of their series.
//
//   std::vector<slds::SwitchedSeries> series = {{y, frame_modes}};
//   slds::SwitchingAutoregressiveOptions options;   // order 2, tie_weight 1
//   slds::SwitchingSystem system;
//   slds::SwitchingAutoregressiveSummary summary;
//   SLDS_RETURN_IF_ERROR(slds::FitSwitchingAutoregressive(series, 2, options, &system, &summary));
#ifndef SLDS_ESTIMATION_SWITCHING_AUTOREGRESSIVE_H_
#define SLDS_ESTIMATION_SWITCHING_AUTOREGRESSIVE_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/models/switching_system.h"

namespace slds {

// One series and the mode of each of its frames (-1: left out).
struct SwitchedSeries {
  Eigen::MatrixXd y;             // m x T
  std::vector<int> frame_modes;  // T entries in [-1, num_modes)
};

// Frame modes from a segmentation: switches[s] is the first frame of segment s + 1,
// segment_modes has one entry per segment.
std::vector<int> FrameModesFromSegments(int frames, const std::vector<int>& switches,
                                        const std::vector<int>& segment_modes);

struct SwitchingAutoregressiveOptions {
  int order = 2;             // p >= 1
  // lambda >= 0 (may be infinity): the weight of the tie to the shared VAR, relative to
  // each coefficient's data weight.
  double tie_weight = 1.0;
  bool IsValid(std::string* error) const;
};

struct SwitchingAutoregressiveSummary {
  std::vector<int> equations;           // per mode
  std::vector<double> residual_rms;     // per mode, one-step, in the data's units
  double shared_residual_rms = 0.0;     // the shared VAR on every frame
  std::vector<Eigen::VectorXd> mean_states;  // per mode, mean of x over its frames
  std::string BriefReport() const;
};

// Fails (a status) on mismatched channel counts, non-finite data, a mode with fewer
// equations than p m + 1, or rank-deficient regressors.
Status FitSwitchingAutoregressive(const std::vector<SwitchedSeries>& series, int num_modes,
                                  const SwitchingAutoregressiveOptions& options,
                                  SwitchingSystem* system,
                                  SwitchingAutoregressiveSummary* summary);

// The state x[0] of a mode in the form above for a predictor that starts at frame 0 of
// y, taking the unseen frames before it equal to y[0].
Eigen::VectorXd SwitchingAutoregressiveInitialState(const SwitchingSystem& system, int mode,
                                                    const Eigen::MatrixXd& y, int order);

}  // namespace slds

#endif  // SLDS_ESTIMATION_SWITCHING_AUTOREGRESSIVE_H_
