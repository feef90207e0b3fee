#include "slds/gait/phase_template.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glog/logging.h>

#include "slds/models/model_io.h"

namespace slds {
namespace {

// The last switch known at frame t (switch + latency <= t) and the mode of the segment it
// starts; false before the first known switch.
class KnownContacts {
 public:
  KnownContacts(const std::vector<int>& switches, const std::vector<int>& segment_modes, int latency)
      : switches_(switches), modes_(segment_modes), latency_(latency) {}
  bool At(int t, int* start, int* mode) {
    while (next_ < switches_.size() && switches_[next_] + latency_ <= t) ++next_;
    if (next_ == 0) return false;
    *start = switches_[next_ - 1];
    *mode = modes_[next_];
    return *mode >= 0;
  }

 private:
  const std::vector<int>& switches_;
  const std::vector<int>& modes_;
  int latency_;
  size_t next_ = 0;
};

// M_l(tau) for any tau >= 0: beyond the template, one cycle earlier (the template was
// filled periodically where it is not averaged, so this is the same rule).
Eigen::MatrixXd::ConstColXpr TemplateAt(const PhaseTemplate& phase, int mode, int tau) {
  const Eigen::MatrixXd& mean = phase.mean[mode];
  const int F = static_cast<int>(mean.cols());
  if (tau >= F) {
    // The largest tau - j P inside the template (P = cycle_frames < F), or its last frame.
    const int P = phase.cycle_frames;
    tau = P > 0 ? tau - (tau - (F - 1) + P - 1) / P * P : F - 1;
  }
  return mean.col(tau);
}

Status CheckSegmentation(int frames, const std::vector<int>& switches,
                         const std::vector<int>& segment_modes, int num_modes, const std::string& what) {
  if (segment_modes.size() != switches.size() + 1) {
    return Status::Error(what + ": segment_modes needs switches.size() + 1 = " +
                         std::to_string(switches.size() + 1) + " entries, got " +
                         std::to_string(segment_modes.size()));
  }
  for (size_t s = 0; s < switches.size(); ++s) {
    if (switches[s] <= 0 || switches[s] >= frames || (s > 0 && switches[s] <= switches[s - 1])) {
      return Status::Error(what + ": switches must increase inside (0, " + std::to_string(frames) + ")");
    }
  }
  for (int mode : segment_modes) {
    if (mode < -1 || mode >= num_modes) {
      return Status::Error(what + ": segment mode " + std::to_string(mode) + " outside [-1, " +
                           std::to_string(num_modes) + ")");
    }
  }
  return Status::Ok();
}

}  // namespace

bool PhaseTemplateOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (max_frames < 2) return fail("max_frames must be >= 2");
  if (max_horizon < 1) return fail("max_horizon must be >= 1");
  if (min_contacts < 1) return fail("min_contacts must be >= 1");
  return true;
}

nlohmann::json PhaseTemplate::ToJson() const {
  nlohmann::json modes = nlohmann::json::array();
  for (const Eigen::MatrixXd& m : mean) modes.push_back(MatrixToJson(m));
  return {{"mean", modes}, {"deviation_gain", VectorToJson(deviation_gain)}, {"cycle_frames", cycle_frames}};
}

Status PhaseTemplate::FromJson(const nlohmann::json& json, const std::string& context, PhaseTemplate* phase) {
  CHECK(phase != nullptr);
  auto fail = [&](const std::string& message) { return Status::Error(context + ": " + message); };
  if (!json.is_object() || !json.contains("mean") || !json["mean"].is_array() || json["mean"].empty() ||
      !json.contains("deviation_gain") || !json.contains("cycle_frames") ||
      !json["cycle_frames"].is_number_integer()) {
    return fail("expected {\"mean\": [per-mode matrices], \"deviation_gain\": [...], \"cycle_frames\": n}");
  }
  PhaseTemplate result;
  result.cycle_frames = json["cycle_frames"].get<int>();
  for (size_t l = 0; l < json["mean"].size(); ++l) {
    Eigen::MatrixXd m;
    SLDS_RETURN_IF_ERROR(MatrixFromJson(json["mean"][l], context + ".mean[" + std::to_string(l) + "]", &m));
    if (!m.allFinite() || m.cols() < 2 || (l > 0 && (m.rows() != result.mean[0].rows() || m.cols() != result.mean[0].cols()))) {
      return fail("mean[" + std::to_string(l) + "]: expected a finite matrix of the first mode's shape, >= 2 frames");
    }
    result.mean.push_back(m);
  }
  SLDS_RETURN_IF_ERROR(VectorFromJson(json["deviation_gain"], context + ".deviation_gain", &result.deviation_gain));
  if (result.deviation_gain.size() < 2 || !result.deviation_gain.allFinite()) {
    return fail("deviation_gain: expected >= 2 finite values");
  }
  if (result.cycle_frames < 0 || result.cycle_frames >= result.mean[0].cols()) {
    return fail("cycle_frames must be in [0, template frames)");
  }
  *phase = std::move(result);
  return Status::Ok();
}

Status FitPhaseTemplate(const std::vector<Eigen::MatrixXd>& y,
                        const std::vector<std::vector<int>>& switches,
                        const std::vector<std::vector<int>>& segment_modes, int num_modes,
                        int switch_latency, const PhaseTemplateOptions& options,
                        PhaseTemplate* phase, PhaseTemplateSummary* summary) {
  CHECK(phase != nullptr);
  CHECK(summary != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("PhaseTemplateOptions: " + error);
  if (y.empty() || y.size() != switches.size() || y.size() != segment_modes.size()) {
    return Status::Error("phase template: need one segmentation per clip (and at least one clip)");
  }
  if (num_modes < 1 || switch_latency < 0) return Status::Error("phase template: need num_modes >= 1, latency >= 0");
  const int q = static_cast<int>(y[0].rows());
  const int F = options.max_frames;
  for (size_t c = 0; c < y.size(); ++c) {
    if (y[c].rows() != q || !y[c].allFinite()) {
      return Status::Error("phase template: clip " + std::to_string(c) + " has a different row count or a non-finite value");
    }
    SLDS_RETURN_IF_ERROR(CheckSegmentation(static_cast<int>(y[c].cols()), switches[c], segment_modes[c],
                                           num_modes, "phase template: clip " + std::to_string(c)));
  }
  // Means aligned at each contact, and the step lengths for the cycle.
  std::vector<Eigen::MatrixXd> sums(num_modes, Eigen::MatrixXd::Zero(q, F));
  std::vector<Eigen::VectorXi> counts(num_modes, Eigen::VectorXi::Zero(F));
  std::vector<double> length_sum(num_modes, 0.0), length_count(num_modes, 0.0);
  PhaseTemplateSummary result;
  result.contacts.assign(num_modes, 0);
  for (size_t c = 0; c < y.size(); ++c) {
    const int T = static_cast<int>(y[c].cols());
    for (size_t s = 0; s < switches[c].size(); ++s) {
      const int mode = segment_modes[c][s + 1];
      if (mode < 0) continue;
      const int start = switches[c][s];
      const int frames = std::min(F, T - start);
      sums[mode].leftCols(frames) += y[c].middleCols(start, frames);
      counts[mode].head(frames).array() += 1;
      ++result.contacts[mode];
      if (s + 1 < switches[c].size()) {
        length_sum[mode] += switches[c][s + 1] - start;
        length_count[mode] += 1.0;
      }
    }
  }
  PhaseTemplate fitted;
  double cycle = 0.0;
  for (int l = 0; l < num_modes; ++l) {
    if (length_count[l] == 0.0) {
      return Status::Error("phase template: mode " + std::to_string(l) + " has no complete step in the clips");
    }
    cycle += length_sum[l] / length_count[l];
  }
  fitted.cycle_frames = std::min(F - 1, static_cast<int>(std::lround(cycle)));
  for (int l = 0; l < num_modes; ++l) {
    int averaged = 0;
    while (averaged < F && counts[l](averaged) >= options.min_contacts) ++averaged;
    if (averaged == 0) {
      return Status::Error("phase template: mode " + std::to_string(l) + " starts " +
                           std::to_string(result.contacts[l]) + " contacts, fewer than min_contacts " +
                           std::to_string(options.min_contacts));
    }
    result.averaged_frames.push_back(averaged);
    Eigen::MatrixXd mean(q, F);
    for (int tau = 0; tau < F; ++tau) {
      if (tau < averaged) {
        mean.col(tau) = sums[l].col(tau) / counts[l](tau);
      } else if (tau - fitted.cycle_frames >= 0 && fitted.cycle_frames > 0) {
        mean.col(tau) = mean.col(tau - fitted.cycle_frames);
      } else {
        mean.col(tau) = mean.col(averaged - 1);
      }
    }
    fitted.mean.push_back(mean);
  }
  // Deviation gains alpha_k from every causal (t, k) of the training clips.
  const int K = options.max_horizon;
  Eigen::VectorXd numerator = Eigen::VectorXd::Zero(K + 1), denominator = Eigen::VectorXd::Zero(K + 1);
  for (size_t c = 0; c < y.size(); ++c) {
    const int T = static_cast<int>(y[c].cols());
    KnownContacts known(switches[c], segment_modes[c], switch_latency);
    for (int t = 0; t + 1 < T; ++t) {
      int start = 0, mode = 0;
      if (!known.At(t, &start, &mode)) continue;
      const Eigen::VectorXd d0 = y[c].col(t) - TemplateAt(fitted, mode, t - start);
      for (int k = 1; k <= K && t + k < T; ++k) {
        numerator(k) += d0.dot(y[c].col(t + k) - TemplateAt(fitted, mode, t - start + k));
        denominator(k) += d0.squaredNorm();
      }
    }
  }
  fitted.deviation_gain = Eigen::VectorXd::Zero(K + 1);
  fitted.deviation_gain(0) = 1.0;
  for (int k = 1; k <= K; ++k) {
    // No pair at k (clips shorter than k frames after a known contact): the previous gain.
    fitted.deviation_gain(k) = denominator(k) > 0.0 ? numerator(k) / denominator(k) : fitted.deviation_gain(k - 1);
  }
  *phase = std::move(fitted);
  *summary = std::move(result);
  return Status::Ok();
}

Status PredictAheadPhaseTemplate(const PhaseTemplate& phase, const Eigen::MatrixXd& y,
                                 const std::vector<int>& switches,
                                 const std::vector<int>& segment_modes,
                                 const std::vector<int>& horizons, int switch_latency,
                                 const std::vector<Eigen::MatrixXd>& fallback,
                                 std::vector<Eigen::MatrixXd>* predictions) {
  CHECK(predictions != nullptr);
  if (phase.empty()) return Status::Error("phase template: empty (not learned)");
  const int q = phase.components();
  const int T = static_cast<int>(y.cols());
  if (y.rows() != q) {
    return Status::Error("phase template: y has " + std::to_string(y.rows()) + " rows, the template " +
                         std::to_string(q));
  }
  SLDS_RETURN_IF_ERROR(CheckSegmentation(T, switches, segment_modes, phase.num_modes(), "phase template"));
  if (fallback.size() != horizons.size()) return Status::Error("phase template: one fallback per horizon needed");
  for (size_t h = 0; h < horizons.size(); ++h) {
    if (horizons[h] < 1) return Status::Error("phase template: horizons must be >= 1");
    if (fallback[h].rows() != q || fallback[h].cols() != T) {
      return Status::Error("phase template: fallback " + std::to_string(h) + " must be " + std::to_string(q) +
                           " x " + std::to_string(T));
    }
  }
  const int K = static_cast<int>(phase.deviation_gain.size()) - 1;
  predictions->assign(horizons.size(), Eigen::MatrixXd::Constant(q, T, std::numeric_limits<double>::quiet_NaN()));
  KnownContacts known(switches, segment_modes, switch_latency);
  for (int t = 0; t < T; ++t) {
    int start = 0, mode = 0;
    const bool has_phase = known.At(t, &start, &mode);
    Eigen::VectorXd d0;
    if (has_phase) d0 = y.col(t) - TemplateAt(phase, mode, t - start);
    for (size_t h = 0; h < horizons.size(); ++h) {
      const int k = horizons[h];
      if (t + k >= T) continue;
      if (!has_phase) {
        (*predictions)[h].col(t) = fallback[h].col(t);
      } else {
        (*predictions)[h].col(t) = TemplateAt(phase, mode, t - start + k) + phase.deviation_gain(std::min(k, K)) * d0;
      }
    }
  }
  return Status::Ok();
}

}  // namespace slds
