#include "slds/gait/held_out_blend.h"

#include <algorithm>
#include <cmath>

#include <glog/logging.h>

namespace slds {

bool HeldOutBlendOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (horizons.empty()) return fail("blend horizons must not be empty");
  for (size_t h = 0; h < horizons.size(); ++h) {
    if (horizons[h] < 1 || (h > 0 && horizons[h] <= horizons[h - 1])) {
      return fail("blend horizons must be increasing and >= 1");
    }
  }
  if (first_frame < 0) return fail("blend first_frame must be >= 0");
  if (!(subspace_offset_cycles >= 0.0) || subspace_offset_cycles > 1e3) {
    return fail("blend subspace_offset_cycles must be in [0, 1000]");
  }
  return clock.IsValid(error) && phase.IsValid(error);
}

Eigen::MatrixXd CausalCycleOffset(const Eigen::MatrixXd& y, double cycles, double cycle_frames) {
  const int T = static_cast<int>(y.cols());
  Eigen::MatrixXd offset = Eigen::MatrixXd::Zero(y.rows(), T);
  if (!(cycles > 0.0)) return offset;
  const int window = std::max(1, static_cast<int>(std::lround(cycles * cycle_frames)));
  if (window > T) return offset;
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(y.rows());
  for (int t = 0; t < T; ++t) {
    sum += y.col(t);
    if (t >= window) sum -= y.col(t - window);
    if (t >= window - 1) offset.col(t) = sum / static_cast<double>(window);
  }
  return offset;
}

Status FitHeldOutBlend(const std::vector<Eigen::MatrixXd>& y, const std::vector<std::vector<int>>& switches,
                       const std::vector<std::vector<int>>& segment_modes,
                       const std::vector<std::vector<int>>& folds, const SwitchingFitter& fitter,
                       const HeldOutBlendOptions& options, HorizonBlend* blend, HeldOutBlendSummary* summary) {
  CHECK(blend != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("HeldOutBlendOptions: " + error);
  if (y.size() != switches.size() || y.size() != segment_modes.size()) {
    return Status::Error("held-out blend: one segmentation per clip needed");
  }
  if (folds.empty()) return Status::Error("held-out blend: no folds (one clip cannot validate)");
  HorizonBlendFit fit;
  int used_folds = 0;
  for (const std::vector<int>& held_out : folds) {
    std::vector<int> training;
    for (int c = 0; c < static_cast<int>(y.size()); ++c) {
      if (std::find(held_out.begin(), held_out.end(), c) == held_out.end()) training.push_back(c);
    }
    if (training.empty()) continue;
    SwitchingSystem system;
    SLDS_RETURN_IF_ERROR(fitter(training, &system).WithContext("held-out blend"));
    std::vector<Eigen::MatrixXd> train_y;
    std::vector<std::vector<int>> train_switches, train_modes;
    for (int c : training) {
      train_y.push_back(y[c]);
      train_switches.push_back(switches[c]);
      train_modes.push_back(segment_modes[c]);
    }
    PhaseTemplate phase;
    PhaseTemplateSummary fitted;
    // Too few contacts in this fold's training clips: the fold says nothing about the blend.
    if (!FitPhaseTemplate(train_y, train_switches, train_modes, system.num_modes(), options.clock.switch_latency,
                          options.phase, &phase, &fitted).ok()) {
      continue;
    }
    double cycle = 0.0;
    for (const SwitchingMode& mode : system.modes) cycle += mode.length_mean;
    for (int c : held_out) {
      const Eigen::MatrixXd offset = CausalCycleOffset(y[c], options.subspace_offset_cycles, cycle);
      const Eigen::MatrixXd y_in = y[c] - offset;
      std::vector<Eigen::MatrixXd> model, templ;
      SLDS_RETURN_IF_ERROR(PredictAheadContactClock(system, y_in, switches[c], segment_modes[c], options.horizons,
                                                    options.clock, &model)
                               .WithContext("held-out blend"));
      SLDS_RETURN_IF_ERROR(PredictAheadPhaseTemplate(phase, y_in, switches[c], segment_modes[c], options.horizons,
                                                     options.clock.switch_latency, model, &templ)
                               .WithContext("held-out blend"));
      for (size_t h = 0; h < options.horizons.size(); ++h) {
        fit.Add(options.horizons[h], model[h] + offset, templ[h] + offset, y[c], options.first_frame);
      }
    }
    ++used_folds;
  }
  if (used_folds == 0) return Status::Error("held-out blend: no fold could fit a phase template");
  SLDS_RETURN_IF_ERROR(fit.Fit(blend));
  if (summary != nullptr) {
    summary->folds = used_folds;
    summary->switching_sse.clear();
    summary->template_sse.clear();
    summary->blend_sse.clear();
    for (int k : blend->horizons) {
      double a, b, w;
      fit.Scores(k, &a, &b, &w);
      summary->switching_sse.push_back(a);
      summary->template_sse.push_back(b);
      summary->blend_sse.push_back(w);
    }
  }
  return Status::Ok();
}

}  // namespace slds
