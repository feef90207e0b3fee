#include "slds/gait/contact_clock.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glog/logging.h>

#include "slds/base/enum_names.h"
#include "slds/models/switching_predictor.h"

namespace slds {
namespace {

double NormalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

// x with NormalCdf(x) = p, by bisection (p in (0, 1); a few calls per frame).
double NormalQuantile(double p) {
  double lo = -12.0, hi = 12.0;
  for (int i = 0; i < 80; ++i) {
    const double mid = 0.5 * (lo + hi);
    (NormalCdf(mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

void FilterStep(const SwitchingSystem& system, const Eigen::VectorXd& y_k,
                SwitchingFilterState* state) {
  const AffineStateSpace& model = system.modes[state->mode].model;
  const Eigen::VectorXd e = y_k - model.C * state->x;
  state->x = model.A * state->x + model.b + model.K * e;
}

// Crosses into target by the contact maps of every mode on the way (more than one when the
// detector missed a contact: the state is carried, not restarted from a bank mean, which
// would cost the first frames after the contact); at least one crossing.
void CrossInto(const SwitchingSystem& system, int frame, int target, SwitchingFilterState* state) {
  do {
    CrossContact(system, frame, state);
  } while (state->mode != target);
}

struct Contact {
  int frame;
  int mode;  // the mode of the segment it starts
};

Status CheckContactClockInputs(const SwitchingSystem& system, const Eigen::MatrixXd& y,
                               const std::vector<int>& switches, const std::vector<int>& segment_modes,
                               const std::vector<int>& horizons, const ContactClockOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("ContactClockOptions: " + error);
  SLDS_RETURN_IF_ERROR(CheckSwitchingData(system, y, "contact-clock prediction"));
  for (int k : horizons) {
    if (k < 1) return Status::Error("horizons must be >= 1, got " + std::to_string(k));
  }
  SLDS_RETURN_IF_ERROR(CheckSwitchingSegments(system, static_cast<int>(y.cols()), switches, segment_modes));
  for (int l = 0; l < system.num_modes(); ++l) {
    if (!(system.modes[l].length_mean >= 1.0)) {
      return Status::Error("mode " + std::to_string(l) + " has no mean segment length (" +
                           std::to_string(system.modes[l].length_mean) + " frames)");
    }
  }
  return Status::Ok();
}

// The clip's segments and the options the stages below share.
struct ClockContext {
  const SwitchingSystem& system;
  const Eigen::MatrixXd& y;
  const std::vector<int>& switches;
  const std::vector<int>& segment_modes;
  const ContactClockOptions& options;
  int L = 0;             // modes
  bool oracle = false;   // ContactClockSource::kOracle
  int latency = 0;       // frames before a contact is known (0 for the oracle)
  double mean_mu = 0.0;  // mean of the modes' mean lengths

  int ModeOfSegment(int segment) const { return segment_modes.empty() ? segment % L : segment_modes[segment]; }
  int NumSwitches() const { return static_cast<int>(switches.size()); }
};

// committed[j]: the filter at the first frame of segment j, from filtering the known
// segments through their true ends (as models/switching_predictor.cc does, except that a
// skipped mode is crossed through rather than restarted).
std::vector<SwitchingFilterState> CommittedStates(const ClockContext& c) {
  std::vector<SwitchingFilterState> committed(c.switches.size() + 1);
  committed[0].mode = c.ModeOfSegment(0);
  committed[0].x = c.system.modes[committed[0].mode].MeanInitialState();
  committed[0].segment_start = 0;
  for (size_t j = 1; j <= c.switches.size(); ++j) {
    SwitchingFilterState state = committed[j - 1];
    for (int frame = j == 1 ? 0 : c.switches[j - 2]; frame < c.switches[j - 1]; ++frame) {
      FilterStep(c.system, c.y.col(frame), &state);
    }
    CrossInto(c.system, c.switches[j - 1], c.ModeOfSegment(static_cast<int>(j)), &state);
    committed[j] = state;
  }
  return committed;
}

// The step scale r from the complete known segments 1 .. known - 1 (1 unless kClipSteps).
double StepScale(const ClockContext& c, int known) {
  double r = 1.0;
  if (c.options.source == ContactClockSource::kClipSteps) {
    double d_sum = c.options.prior_steps * c.mean_mu, mu_sum = c.options.prior_steps * c.mean_mu;
    for (int j = std::max(1, known - c.options.recent_steps); j < known; ++j) {
      d_sum += c.switches[j] - c.switches[j - 1];
      mu_sum += c.system.modes[c.ModeOfSegment(j)].length_mean;
    }
    if (mu_sum > 0.0) r = d_sum / mu_sum;
  }
  return r;
}

// The first contact after s* = start (the segment in mode current): weights over its
// frame at t (INT_MAX: the oracle has no more).
void FirstContacts(const ClockContext& c, int t, int known, int start, int current, double r,
                   std::vector<std::pair<int, double>>* firsts) {
  firsts->clear();
  if (c.oracle) {
    if (known < c.NumSwitches()) firsts->push_back({c.switches[known], 1.0});
  } else {
    const int earliest = std::max(start + 1, t - c.latency + 1);  // not yet known at t
    const double m = r * c.system.modes[current].length_mean;
    const double sd = c.options.spread_scale * r * c.system.modes[current].length_stddev;
    const double lower = (earliest - start) - 0.5;
    const double p0 = sd > 0.0 ? NormalCdf((lower - m) / sd) : (m > lower ? 0.0 : 1.0);
    const int M = c.options.quadrature_points;
    if (sd <= 0.0 || p0 > 1.0 - 1e-9) {
      firsts->push_back({std::max(earliest, start + static_cast<int>(std::lround(m))), 1.0});
    } else {
      for (int i = 0; i < M; ++i) {
        const double u = p0 + (1.0 - p0) * (i + 0.5) / M;
        const int frame = std::max(earliest, start + static_cast<int>(std::lround(m + sd * NormalQuantile(u))));
        if (!firsts->empty() && firsts->back().first == frame) {
          firsts->back().second += 1.0 / M;
        } else {
          firsts->push_back({frame, 1.0 / M});
        }
      }
    }
  }
  if (firsts->empty()) firsts->push_back({std::numeric_limits<int>::max(), 1.0});  // oracle: no more
}

// The contact schedule of the branch whose first contact is first, far enough to cover
// t + max_horizon (later contacts r mu_l apart).
void BranchContacts(const ClockContext& c, int t, int known, int current, double r, int first, int max_horizon,
                    std::vector<Contact>* contacts) {
  contacts->clear();
  if (c.oracle) {
    for (size_t j = known; j < c.switches.size(); ++j) {
      contacts->push_back({c.switches[j], c.ModeOfSegment(static_cast<int>(j) + 1)});
    }
  } else if (first != std::numeric_limits<int>::max()) {
    int frame = first, mode = (current + 1) % c.L;
    while (frame <= t + max_horizon) {
      contacts->push_back({frame, mode});
      frame += std::max(1, static_cast<int>(std::lround(r * c.system.modes[mode].length_mean)));
      mode = (mode + 1) % c.L;
    }
  }
}

// Adds weight times the branch's predictions made at t: filters from prefix (the known
// segment from start) to t, re-filtering after a contact that happened but is not
// reported, then runs open loop crossing the branch's contacts.
void AddBranchPredictions(const ClockContext& c, const std::vector<SwitchingFilterState>& prefix, int start, int t,
                          int first, double weight, const std::vector<Contact>& contacts,
                          const std::vector<int>& horizons, int max_horizon,
                          std::vector<Eigen::MatrixXd>* predictions) {
  const int T = static_cast<int>(c.y.cols());
  const int branch_frame = std::min(first, t + 1);
  SwitchingFilterState state = prefix[branch_frame - start];
  size_t next = 0;
  for (int frame = branch_frame; frame <= t;) {
    if (next < contacts.size() && contacts[next].frame == frame) {
      CrossInto(c.system, frame, contacts[next].mode, &state);
      ++next;
      continue;
    }
    FilterStep(c.system, c.y.col(frame), &state);
    ++frame;
  }
  for (int step = 1; step <= max_horizon && t + step < T; ++step) {
    const int frame = t + step;
    while (next < contacts.size() && contacts[next].frame <= frame) {
      CrossInto(c.system, frame, contacts[next].mode, &state);
      ++next;
    }
    const AffineStateSpace& model = c.system.modes[state.mode].model;
    for (size_t h = 0; h < horizons.size(); ++h) {
      if (horizons[h] != step) continue;
      Eigen::MatrixXd& p = (*predictions)[h];
      if (std::isnan(p(0, t))) p.col(t).setZero();
      p.col(t) += weight * (model.C * state.x);
    }
    state.x = model.A * state.x + model.b;
  }
}

}  // namespace

constexpr EnumName<ContactClockSource> kContactClockSourceNames[] = {
    {ContactClockSource::kTrainingMean, "training_mean"},
    {ContactClockSource::kClipSteps, "clip_steps"},
    {ContactClockSource::kOracle, "oracle"}};

bool ParseContactClockSource(const std::string& name, ContactClockSource* source) {
  return ParseName(kContactClockSourceNames, name, source);
}

const char* ContactClockSourceName(ContactClockSource source) {
  return NameOf(kContactClockSourceNames, source, "clip_steps");
}

bool ContactClockOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& message) {
    if (error) *error = message;
    return false;
  };
  if (switch_latency < 0) return fail("switch_latency must be >= 0");
  if (recent_steps < 1) return fail("recent_steps must be >= 1");
  if (!(prior_steps >= 0.0) || !std::isfinite(prior_steps)) return fail("prior_steps must be finite and >= 0");
  if (quadrature_points < 1 || quadrature_points > 64) return fail("quadrature_points must be in [1, 64]");
  if (!(spread_scale >= 0.0) || !std::isfinite(spread_scale)) return fail("spread_scale must be finite and >= 0");
  return true;
}

Status PredictAheadContactClock(const SwitchingSystem& system, const Eigen::MatrixXd& y,
                                const std::vector<int>& switches,
                                const std::vector<int>& segment_modes,
                                const std::vector<int>& horizons,
                                const ContactClockOptions& options,
                                std::vector<Eigen::MatrixXd>* predictions,
                                ContactClockSummary* summary) {
  CHECK(predictions != nullptr);
  SLDS_RETURN_IF_ERROR(CheckContactClockInputs(system, y, switches, segment_modes, horizons, options));
  const int T = static_cast<int>(y.cols());
  ClockContext c{system, y, switches, segment_modes, options};
  c.L = system.num_modes();
  c.oracle = options.source == ContactClockSource::kOracle;
  c.latency = c.oracle ? 0 : options.switch_latency;
  for (const SwitchingMode& mode : system.modes) c.mean_mu += mode.length_mean / c.L;
  const std::vector<SwitchingFilterState> committed = CommittedStates(c);

  const double nan = std::numeric_limits<double>::quiet_NaN();
  predictions->assign(horizons.size(), Eigen::MatrixXd::Constant(y.rows(), T, nan));
  const int max_horizon = horizons.empty() ? 0 : *std::max_element(horizons.begin(), horizons.end());

  // prefix[i]: the filter in the known segment's mode at frame s* + i (frames s* .. s* + i - 1
  // filtered); rebuilt when a new contact becomes known, extended as t advances.
  std::vector<SwitchingFilterState> prefix;
  int prefix_segment = -1;
  double scale_sum = 0.0, branch_sum = 0.0;
  int predicted = 0;
  std::vector<Contact> contacts;
  std::vector<std::pair<int, double>> firsts;  // first contact frame, weight
  for (int t = 0; t + 1 < T; ++t) {
    int known = 0;
    while (known < c.NumSwitches() && switches[known] + c.latency <= t) ++known;
    const int start = known == 0 ? 0 : switches[known - 1];
    if (known != prefix_segment) {
      prefix.assign(1, committed[known]);
      prefix_segment = known;
    }
    while (static_cast<int>(prefix.size()) <= t + 1 - start) {
      SwitchingFilterState next = prefix.back();
      FilterStep(system, y.col(start + static_cast<int>(prefix.size()) - 1), &next);
      prefix.push_back(next);
    }
    const int current = committed[known].mode;
    const double r = StepScale(c, known);
    FirstContacts(c, t, known, start, current, r, &firsts);
    for (const auto& [first, weight] : firsts) {
      BranchContacts(c, t, known, current, r, first, max_horizon, &contacts);
      AddBranchPredictions(c, prefix, start, t, first, weight, contacts, horizons, max_horizon, predictions);
    }
    scale_sum += r;
    branch_sum += firsts.size();
    ++predicted;
  }
  if (summary != nullptr) {
    summary->mean_step_scale = predicted > 0 ? scale_sum / predicted : 1.0;
    summary->mean_branches = predicted > 0 ? branch_sum / predicted : 0.0;
  }
  return Status::Ok();
}

}  // namespace slds
