#include "slds/models/predictive_covariance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include <glog/logging.h>

#include "slds/base/option_checks.h"

namespace slds {
namespace {

// Probabilists' Gauss-Hermite rules (nodes z, weights w) for E f(z), z ~ N(0, 1).
void HermiteRule(int nodes, std::vector<double>* z, std::vector<double>* w) {
  if (nodes == 1) {
    *z = {0.0};
    *w = {1.0};
  } else if (nodes == 3) {
    const double a = std::sqrt(3.0);
    *z = {0.0, -a, a};
    *w = {2.0 / 3.0, 1.0 / 6.0, 1.0 / 6.0};
  } else {
    CHECK_EQ(nodes, 5);
    *z = {0.0, -1.3556261799742659, 1.3556261799742659, -2.8569700138728056,
          2.8569700138728056};
    *w = {8.0 / 15.0, 0.22207592200561266, 0.22207592200561266, 0.011257411327720691,
          0.011257411327720691};
  }
}

// Sample covariance of a mode's initial-state bank (zero with fewer than 2 states):
// the state uncertainty of a segment that restarts from the bank mean.
Eigen::MatrixXd BankCovariance(const SwitchingMode& mode) {
  const int n = mode.model.state_dim();
  const int count = static_cast<int>(mode.initial_states.size());
  Eigen::MatrixXd cov = Eigen::MatrixXd::Zero(n, n);
  if (count < 2) return cov;
  const Eigen::VectorXd mean = mode.MeanInitialState();
  for (const Eigen::VectorXd& x0 : mode.initial_states) cov += (x0 - mean) * (x0 - mean).transpose();
  return cov / (count - 1);
}

// Output covariances at the horizons for a prediction that starts in `mode` with
// P = 0 and crosses its first contact at step first_switch (later contacts at the
// assumed lengths); first_switch > max horizon: no contact. The data do not enter, and
// the recursion is linear in P, so it is precomputed once:
//   before the contact (mode l, steps 1..s): P_j, P_1 = 0, P_{j+1} = A P_j A' + K R K';
//   at the contact X = G P_s G' (or the next mode's bank covariance);
//   j steps after it (the schedule after a contact is fixed: mean lengths), with the
//   transition Phi_j (products of A and contact maps) and accumulated noise N_j,
//   P = Phi_j X Phi_j' + N_j, so Sigma = (C Phi_j) X (C Phi_j)' + C N_j C' + R.
// Entries are cached per (mode, step of the first contact).
class CovarianceTable {
 public:
  CovarianceTable(const SwitchingSystem& system, const std::vector<int>& horizons,
                  bool predict_switches)
      : system_(system), horizons_(horizons), predict_switches_(predict_switches) {
    max_horizon_ = *std::max_element(horizons.begin(), horizons.end());
    const int L = system.num_modes();
    for (const SwitchingMode& mode : system.modes) {
      bank_.push_back(BankCovariance(mode));
      KRK_.push_back(mode.model.K * mode.model.R * mode.model.K.transpose());
    }
    before_.resize(L);
    after_.resize(L);
    for (int l = 0; l < L; ++l) {
      const AffineStateSpace& model = system.modes[l].model;
      Eigen::MatrixXd P = Eigen::MatrixXd::Zero(model.state_dim(), model.state_dim());
      before_[l].push_back(P);  // index 0 unused: steps start at 1
      for (int step = 1; step <= max_horizon_; ++step) {
        before_[l].push_back(P);
        P = model.A * P * model.A.transpose() + KRK_[l];
      }
      BuildAfter(l, &after_[l]);
    }
  }

  const std::vector<Eigen::MatrixXd>& Get(int mode, int first_switch) {
    if (!predict_switches_) first_switch = max_horizon_ + 1;
    first_switch = std::min(first_switch, max_horizon_ + 1);
    const auto key = std::make_pair(mode, first_switch);
    auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
    return cache_.emplace(key, Compute(mode, first_switch)).first->second;
  }

 private:
  // j steps after a contact into mode `entered`: mode, C Phi_j and C N_j C' + R.
  struct After {
    std::vector<int> mode;
    std::vector<Eigen::MatrixXd> CPhi, CNC;
  };

  void BuildAfter(int entered, After* after) const {
    int mode = entered;
    const int n = system_.modes[entered].model.state_dim();
    Eigen::MatrixXd Phi = Eigen::MatrixXd::Identity(n, n), N = Eigen::MatrixXd::Zero(n, n);
    int next_switch = AssumedSegmentLength(system_.modes[mode]);
    for (int j = 0; j < max_horizon_; ++j) {
      if (j > 0 && predict_switches_ && j == next_switch) {
        const SwitchingMode& current = system_.modes[mode];
        const int next = (mode + 1) % system_.num_modes();
        if (current.has_reset_map()) {
          Phi = current.reset_matrix * Phi;
          N = current.reset_matrix * N * current.reset_matrix.transpose();
        } else {
          Phi = Eigen::MatrixXd::Zero(system_.modes[next].model.state_dim(), n);
          N = bank_[next];
        }
        mode = next;
        next_switch = j + AssumedSegmentLength(system_.modes[mode]);
      }
      const AffineStateSpace& model = system_.modes[mode].model;
      after->mode.push_back(mode);
      after->CPhi.push_back(model.C * Phi);
      after->CNC.push_back(model.C * N * model.C.transpose() + model.R);
      Phi = model.A * Phi;
      N = model.A * N * model.A.transpose() + KRK_[mode];
    }
  }

  std::vector<Eigen::MatrixXd> Compute(int mode, int first_switch) const {
    std::vector<Eigen::MatrixXd> out(horizons_.size());
    const AffineStateSpace& model = system_.modes[mode].model;
    Eigen::MatrixXd X;
    if (first_switch <= max_horizon_) {
      const SwitchingMode& current = system_.modes[mode];
      const int next = (mode + 1) % system_.num_modes();
      const Eigen::MatrixXd& P = before_[mode][first_switch];
      X = current.has_reset_map()
              ? Eigen::MatrixXd(current.reset_matrix * P * current.reset_matrix.transpose())
              : bank_[next];
    }
    for (size_t h = 0; h < horizons_.size(); ++h) {
      const int step = horizons_[h];
      if (step < first_switch) {
        out[h] = model.C * before_[mode][step] * model.C.transpose() + model.R;
      } else {
        const After& after = after_[(mode + 1) % system_.num_modes()];
        const int j = step - first_switch;
        out[h] = after.CPhi[j] * X * after.CPhi[j].transpose() + after.CNC[j];
      }
    }
    return out;
  }

  const SwitchingSystem& system_;
  const std::vector<int>& horizons_;
  const bool predict_switches_;
  int max_horizon_ = 0;
  std::vector<Eigen::MatrixXd> bank_, KRK_;
  std::vector<std::vector<Eigen::MatrixXd>> before_;
  std::vector<After> after_;
  std::map<std::pair<int, int>, std::vector<Eigen::MatrixXd>> cache_;
};

// Open-loop predictions from the filter state at t whose first contact comes at step
// first_switch (later ones at the assumed lengths): (*means)[h] predicts t + horizons[h].
void OpenLoopMeans(const SwitchingSystem& system, SwitchingFilterState state, int t,
                   int first_switch, bool predict_switches, const std::vector<int>& horizons,
                   int steps, std::vector<Eigen::VectorXd>* means) {
  means->assign(horizons.size(), Eigen::VectorXd());
  bool crossed_first = false;
  for (int step = 1; step <= steps; ++step) {
    const int frame = t + step;
    if (predict_switches) {
      const bool due = crossed_first ? frame - state.segment_start >=
                                           AssumedSegmentLength(system.modes[state.mode])
                                     : step >= first_switch;
      if (due) {
        CrossContact(system, frame, &state);
        crossed_first = true;
      }
    }
    const AffineStateSpace& model = system.modes[state.mode].model;
    for (size_t h = 0; h < horizons.size(); ++h) {
      if (horizons[h] == step) (*means)[h] = model.C * state.x;
    }
    state.x = model.A * state.x + model.b;
  }
}

}  // namespace

std::vector<Eigen::MatrixXd> LinearPredictiveCovariances(const AffineStateSpace& model,
                                                         const std::vector<int>& horizons) {
  const int max_horizon = horizons.empty() ? 0 : *std::max_element(horizons.begin(), horizons.end());
  std::vector<Eigen::MatrixXd> out(horizons.size());
  const Eigen::MatrixXd KRK = model.K * model.R * model.K.transpose();
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(model.state_dim(), model.state_dim());
  for (int step = 1; step <= max_horizon; ++step) {
    for (size_t h = 0; h < horizons.size(); ++h) {
      if (horizons[h] == step) out[h] = model.C * P * model.C.transpose() + model.R;
    }
    P = model.A * P * model.A.transpose() + KRK;
  }
  return out;
}

bool SwitchingMomentOptions::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  if (!predictor.IsValid(error)) return false;
  if (length_nodes != 1 && length_nodes != 3 && length_nodes != 5) {
    return InvalidOption(error,
                         "length_nodes must be 1, 3 or 5, got " + std::to_string(length_nodes));
  }
  return true;
}

Status PredictSwitchingMoments(const SwitchingSystem& system, const Eigen::MatrixXd& y,
                               const std::vector<int>& switches,
                               const std::vector<int>& segment_modes,
                               const std::vector<int>& horizons,
                               const SwitchingMomentOptions& options,
                               PredictiveMoments* moments) {
  CHECK(moments != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error(error);
  if (horizons.empty()) return Status::Error("no horizons");
  for (int k : horizons) {
    if (k < 1) return Status::Error("horizons must be >= 1, got " + std::to_string(k));
  }
  std::vector<SwitchingFilterState> states;
  SLDS_RETURN_IF_ERROR(FilterSwitchingCausally(system, y, switches, segment_modes,
                                               options.predictor, &states));
  const int T = static_cast<int>(y.cols());
  const int m = static_cast<int>(y.rows());
  const int max_horizon = *std::max_element(horizons.begin(), horizons.end());
  const bool predict_switches = options.predictor.predict_switches;
  std::vector<double> z, w;
  HermiteRule(options.length_nodes, &z, &w);
  CovarianceTable table(system, horizons, predict_switches);

  PredictiveMoments result;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  result.mean.assign(horizons.size(), Eigen::MatrixXd::Constant(m, T, nan));
  result.covariance.assign(horizons.size(), std::vector<Eigen::MatrixXd>(T));
  std::vector<std::vector<Eigen::VectorXd>> node_means(z.size());
  for (int t = 0; t + 1 < T; ++t) {
    const SwitchingFilterState& state = states[t];
    const SwitchingMode& mode = system.modes[state.mode];
    const int steps = std::min(max_horizon, T - 1 - t);
    std::vector<int> first_switch(z.size());
    for (size_t j = 0; j < z.size(); ++j) {
      const int length = j == 0 ? AssumedSegmentLength(mode)
                                : std::max(1, static_cast<int>(std::lround(
                                                  mode.length_mean + z[j] * mode.length_stddev)));
      first_switch[j] = std::max(1, state.segment_start + length - t);
      // Same contact time, or both beyond the horizon: the same prediction.
      if (j > 0 && (first_switch[j] == first_switch[0] ||
                    std::min(first_switch[j], first_switch[0]) > steps)) {
        node_means[j] = node_means[0];  // same contact time: same prediction
      } else {
        OpenLoopMeans(system, state, t, first_switch[j], predict_switches, horizons, steps,
                      &node_means[j]);
      }
    }
    for (size_t h = 0; h < horizons.size(); ++h) {
      if (horizons[h] > steps) continue;
      const Eigen::VectorXd& m0 = node_means[0][h];
      result.mean[h].col(t) = m0;
      Eigen::MatrixXd M = Eigen::MatrixXd::Zero(m, m);
      for (size_t j = 0; j < z.size(); ++j) {
        const Eigen::VectorXd d = node_means[j][h] - m0;
        M += w[j] * (table.Get(state.mode, first_switch[j])[h] + d * d.transpose());
      }
      result.covariance[h][t] = M;
    }
  }
  *moments = std::move(result);
  return Status::Ok();
}

}  // namespace slds
