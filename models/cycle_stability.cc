#include "slds/models/cycle_stability.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <glog/logging.h>

#include "slds/base/numerics.h"

namespace slds {
namespace {

Eigen::MatrixXd MatrixPower(const Eigen::MatrixXd& A, int power) {
  Eigen::MatrixXd result = Eigen::MatrixXd::Identity(A.rows(), A.cols());
  Eigen::MatrixXd base = A;
  for (int p = power; p > 0; p >>= 1) {
    if (p & 1) result = result * base;
    if (p > 1) base = base * base;
  }
  return result;
}

double CycleRadius(const SwitchingSystem& system, const std::vector<int>& lengths) {
  const int L = system.num_modes();
  Eigen::MatrixXd M = Eigen::MatrixXd::Identity(system.modes[0].model.state_dim(),
                                                system.modes[0].model.state_dim());
  for (int l = 0; l < L; ++l) {
    const SwitchingMode& mode = system.modes[l];
    const Eigen::MatrixXd run = MatrixPower(mode.model.A, lengths[l]) * M;
    const int next_dim = system.modes[(l + 1) % L].model.state_dim();
    M = mode.has_reset_map() ? Eigen::MatrixXd(mode.reset_matrix * run)
                             : Eigen::MatrixXd(Eigen::MatrixXd::Zero(next_dim, run.cols()));
  }
  return SpectralRadius(M);
}

// Every combination of round(mu - sd), round(mu), round(mu + sd) per mode.
std::vector<std::vector<int>> LengthGrid(const SwitchingSystem& system) {
  std::vector<std::vector<int>> grid = {{}};
  for (const SwitchingMode& mode : system.modes) {
    std::vector<int> choices;
    for (double delta : {-1.0, 0.0, 1.0}) {
      const int length = std::max(1, static_cast<int>(std::lround(mode.length_mean + delta * mode.length_stddev)));
      if (std::find(choices.begin(), choices.end(), length) == choices.end()) choices.push_back(length);
    }
    std::vector<std::vector<int>> next;
    for (const std::vector<int>& prefix : grid) {
      for (int length : choices) {
        std::vector<int> extended = prefix;
        extended.push_back(length);
        next.push_back(std::move(extended));
      }
    }
    grid = std::move(next);
  }
  return grid;
}

Status CheckRadius(double max_cycle_radius) {
  if (!(max_cycle_radius > 0.0 && max_cycle_radius <= 1.0)) {
    return Status::Error("max_cycle_radius must be in (0, 1], got " + std::to_string(max_cycle_radius));
  }
  return Status::Ok();
}

}  // namespace

std::string CycleStability::BriefReport() const {
  std::ostringstream out;
  out << "cycle radius " << cycle_radius << " at " << cycle_frames << " frames (worst over +-1 sd "
      << worst_cycle_radius << "); mode radii";
  for (double r : mode_radius) out << " " << r;
  return out.str();
}

Status AnalyzeCycleStability(const SwitchingSystem& system, CycleStability* stability) {
  CHECK(stability != nullptr);
  std::string error;
  if (!system.IsValid(&error)) return Status::Error("cycle stability: " + error);
  CycleStability result;
  for (const SwitchingMode& mode : system.modes) {
    result.mode_radius.push_back(mode.model.SpectralRadius());
    result.mean_lengths.push_back(std::max(1, static_cast<int>(std::lround(mode.length_mean))));
    result.cycle_frames += result.mean_lengths.back();
  }
  result.cycle_radius = CycleRadius(system, result.mean_lengths);
  result.worst_cycle_radius = result.cycle_radius;
  for (const std::vector<int>& lengths : LengthGrid(system)) {
    result.worst_cycle_radius = std::max(result.worst_cycle_radius, CycleRadius(system, lengths));
  }
  *stability = std::move(result);
  return Status::Ok();
}

double LinearCycleRadius(const AffineStateSpace& model, int frames) {
  return std::pow(model.SpectralRadius(), std::max(1, frames));
}

Status ContractSwitchingSystem(const std::vector<Eigen::VectorXd>& mean_states,
                               double max_cycle_radius, SwitchingSystem* system,
                               double* gamma) {
  CHECK(system != nullptr);
  CHECK(gamma != nullptr);
  SLDS_RETURN_IF_ERROR(CheckRadius(max_cycle_radius));
  std::string error;
  if (!system->IsValid(&error)) return Status::Error("cycle stability: " + error);
  if (static_cast<int>(mean_states.size()) != system->num_modes()) {
    return Status::Error("cycle stability: need one mean state per mode");
  }
  for (int l = 0; l < system->num_modes(); ++l) {
    if (mean_states[l].size() != system->modes[l].model.state_dim()) {
      return Status::Error("cycle stability: mean state " + std::to_string(l) + " has the wrong size");
    }
  }
  // gamma^N_c rho_c <= max for every length combination c.
  double factor = 1.0;
  for (const std::vector<int>& lengths : LengthGrid(*system)) {
    const double rho = CycleRadius(*system, lengths);
    int frames = 0;
    for (int n : lengths) frames += n;
    if (rho > max_cycle_radius) factor = std::min(factor, std::pow(max_cycle_radius / rho, 1.0 / frames));
  }
  *gamma = factor;
  if (factor >= 1.0) return Status::Ok();
  // A hair below the bound so that rounding cannot leave it just above.
  factor *= 1.0 - 1e-12;
  *gamma = factor;
  for (int l = 0; l < system->num_modes(); ++l) {
    AffineStateSpace& model = system->modes[l].model;
    model.b += (1.0 - factor) * model.A * mean_states[l];
    model.A *= factor;
  }
  return Status::Ok();
}

Status ContractLinearModel(const Eigen::VectorXd& mean_state, double max_cycle_radius,
                           int frames, AffineStateSpace* model, double* gamma) {
  CHECK(model != nullptr);
  CHECK(gamma != nullptr);
  SLDS_RETURN_IF_ERROR(CheckRadius(max_cycle_radius));
  if (frames < 1) return Status::Error("cycle stability: frames must be >= 1");
  if (mean_state.size() != model->state_dim()) {
    return Status::Error("cycle stability: mean state has the wrong size");
  }
  const double rho = model->SpectralRadius();
  const double bound = std::pow(max_cycle_radius, 1.0 / frames);
  *gamma = 1.0;
  if (rho <= bound) return Status::Ok();
  *gamma = bound / rho * (1.0 - 1e-12);
  model->b += (1.0 - *gamma) * model->A * mean_state;
  model->A *= *gamma;
  return Status::Ok();
}

}  // namespace slds
