#include "slds/estimation/prediction_error.h"
#include "slds/estimation/internal/prediction_error_internal.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <thread>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <ceres/ceres.h>
#include <glog/logging.h>

#include "slds/base/enum_names.h"
#include "slds/base/numerics.h"
#include "slds/base/option_checks.h"
#include "slds/estimation/initial_state.h"

namespace slds {
namespace {

using pem_internal::DataCost;

struct ModeBlocks {
  std::vector<double*> pointers;  // A, b, C, K, [B, D]
  std::vector<int> sizes;
};

// Every parameter block of a problem in one array, in the order they are added. Ceres
// orders the blocks of an elimination group by address, so separate allocations (whose
// relative addresses change from run to run) would change the order of its sums and the
// last bits of the result; one array makes that order the order of addition.
class ParameterArray {
 public:
  explicit ParameterArray(size_t size) { values_.reserve(size); }
  double* Add(const double* data, int size) {
    CHECK_LE(values_.size() + size, values_.capacity());
    double* block = values_.data() + values_.size();
    values_.insert(values_.end(), data, data + size);
    return block;
  }

 private:
  std::vector<double> values_;
};

// Runs every segment's residual block at each new point before Ceres asks for it, the
// blocks spread over num_threads threads (block j on thread j mod num_threads), each
// into its own buffers: a block's values do not depend on the thread that computed it,
// and Ceres (single-threaded) reads them in its fixed order, so a refinement gives the
// same bits for every thread count. Ceres's own threads would not: its per-thread cost
// sums and the locked accumulation of the Schur complement follow the schedule.
class ParallelSegmentEvaluation : public ceres::EvaluationCallback {
 public:
  explicit ParallelSegmentEvaluation(int num_threads) : num_threads_(num_threads) {}

  // Wraps function (owned by the wrapper) for the blocks at parameters; constant[k]:
  // Ceres never asks for block k's Jacobian.
  ceres::CostFunction* Wrap(ceres::CostFunction* function, const std::vector<double*>& parameters,
                            const std::vector<bool>& constant);

  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override;

 private:
  struct Slot {
    std::unique_ptr<ceres::CostFunction> function;
    std::vector<double*> parameters;
    std::vector<bool> constant;
    Eigen::VectorXd residuals;
    std::vector<Eigen::VectorXd> jacobians;  // row-major, empty for constant blocks
    bool ok = false;
    bool has_jacobians = false;
    void Evaluate(bool jacobians);
  };
  class Stored;
  int num_threads_;
  std::vector<std::unique_ptr<Slot>> slots_;
  bool valid_ = false;
};

void ParallelSegmentEvaluation::Slot::Evaluate(bool with_jacobians) {
  residuals.resize(function->num_residuals());
  std::vector<double*> jacobian_pointers(parameters.size(), nullptr);
  if (with_jacobians) {
    jacobians.resize(parameters.size());
    for (size_t k = 0; k < parameters.size(); ++k) {
      if (constant[k]) continue;
      jacobians[k].resize(static_cast<Eigen::Index>(function->num_residuals()) *
                          function->parameter_block_sizes()[k]);
      jacobian_pointers[k] = jacobians[k].data();
    }
  }
  ok = function->Evaluate(parameters.data(), residuals.data(),
                          with_jacobians ? jacobian_pointers.data() : nullptr);
  has_jacobians = with_jacobians;
}

// What Ceres sees: the stored values of its slot (evaluated directly when a request
// does not match what was stored).
class ParallelSegmentEvaluation::Stored : public ceres::CostFunction {
 public:
  Stored(const ParallelSegmentEvaluation* owner, Slot* slot) : owner_(owner), slot_(slot) {
    *mutable_parameter_block_sizes() = slot->function->parameter_block_sizes();
    set_num_residuals(slot->function->num_residuals());
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    // Ceres passes its own copy of the point (the callback saw it in the user's blocks).
    bool stored = owner_->valid_ && (jacobians == nullptr || slot_->has_jacobians);
    for (size_t k = 0; stored && k < slot_->parameters.size(); ++k) {
      const int size = parameter_block_sizes()[k];
      stored = std::equal(parameters[k], parameters[k] + size, slot_->parameters[k]) &&
               (jacobians == nullptr || jacobians[k] == nullptr || !slot_->constant[k]);
    }
    if (!stored) return slot_->function->Evaluate(parameters, residuals, jacobians);
    if (!slot_->ok) return false;
    std::copy(slot_->residuals.data(), slot_->residuals.data() + slot_->residuals.size(), residuals);
    if (jacobians == nullptr) return true;
    for (size_t k = 0; k < slot_->parameters.size(); ++k) {
      if (jacobians[k] == nullptr) continue;
      const Eigen::VectorXd& J = slot_->jacobians[k];
      std::copy(J.data(), J.data() + J.size(), jacobians[k]);
    }
    return true;
  }

 private:
  const ParallelSegmentEvaluation* owner_;
  Slot* slot_;
};

ceres::CostFunction* ParallelSegmentEvaluation::Wrap(ceres::CostFunction* function,
                                                     const std::vector<double*>& parameters,
                                                     const std::vector<bool>& constant) {
  slots_.emplace_back(new Slot);
  Slot& slot = *slots_.back();
  slot.function.reset(function);
  slot.parameters = parameters;
  slot.constant = constant;
  return new Stored(this, &slot);
}

void ParallelSegmentEvaluation::PrepareForEvaluation(bool evaluate_jacobians,
                                                     bool new_evaluation_point) {
  if (!new_evaluation_point && valid_ && (!evaluate_jacobians || slots_.empty() ||
                                          slots_[0]->has_jacobians)) {
    return;
  }
  const int threads = std::max(1, std::min<int>(num_threads_, static_cast<int>(slots_.size())));
  auto work = [&](int thread) {
    for (size_t j = thread; j < slots_.size(); j += threads) slots_[j]->Evaluate(evaluate_jacobians);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (std::thread& thread : pool) thread.join();
  valid_ = true;
}

// Per mode: the gauge prior w U' (theta - theta0) and the stability guard.
class ModeGuard : public ceres::CostFunction {
 public:
  ModeGuard(int n, int m, int p, Eigen::MatrixXd weighted_basis, Eigen::VectorXd theta0,
            double max_radius)
      : n_(n), m_(m), p_(p), U_(std::move(weighted_basis)), theta0_(std::move(theta0)),
        max_radius_(max_radius) {
    mutable_parameter_block_sizes()->assign({n * n, n, m * n, n * m});
    if (p > 0) {
      mutable_parameter_block_sizes()->push_back(n * p);
      mutable_parameter_block_sizes()->push_back(m * p);
    }
    set_num_residuals(std::max<int>(1, static_cast<int>(U_.cols())));
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int n = n_, m = m_;
    const Eigen::Map<const Eigen::MatrixXd> A(parameters[0], n, n);
    const Eigen::Map<const Eigen::MatrixXd> C(parameters[2], m, n);
    const Eigen::Map<const Eigen::MatrixXd> K(parameters[3], n, m);
    if (!A.allFinite() || !C.allFinite() || !K.allFinite()) return false;
    const Eigen::MatrixXd F = A - K * C;
    if (SpectralRadius(F) >= max_radius_) return false;
    const int blocks = static_cast<int>(parameter_block_sizes().size());
    const int rows = num_residuals();
    Eigen::Map<Eigen::VectorXd> r(residuals, rows);
    if (U_.cols() == 0) {
      r.setZero();
      for (int k = 0; k < blocks; ++k) {
        if (jacobians != nullptr && jacobians[k] != nullptr) {
          Eigen::Map<Eigen::MatrixXd>(jacobians[k], rows, parameter_block_sizes()[k])
              .setZero();
        }
      }
      return true;
    }
    r.setZero();
    int offset = 0;
    for (int k = 0; k < blocks; ++k) {
      const int size = parameter_block_sizes()[k];
      const Eigen::Map<const Eigen::VectorXd> theta(parameters[k], size);
      r += U_.middleRows(offset, size).transpose() * (theta - theta0_.segment(offset, size));
      if (jacobians != nullptr && jacobians[k] != nullptr) {
        // Row-major rows x size Jacobian.
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
            jacobians[k], rows, size) = U_.middleRows(offset, size).transpose();
      }
      offset += size;
    }
    return true;
  }

 private:
  int n_, m_, p_;
  Eigen::MatrixXd U_;  // parameters x gauge directions, already multiplied by w
  Eigen::VectorXd theta0_;
  double max_radius_;
};

// Orthonormal basis of the gauge directions of one mode that move only free blocks.
// theta = [vec A; b; vec C; vec K; vec B; vec D].
Eigen::MatrixXd GaugeBasis(const AffineStateSpace& model, bool b_free, bool C_free,
                           bool K_free) {
  const int n = model.state_dim(), m = model.output_dim(), p = model.input_dim();
  const int P = n * n + n + 2 * m * n + n * p + m * p;
  const int oA = 0, ob = n * n, oC = ob + n, oK = oC + m * n, oB = oK + n * m;
  std::vector<Eigen::VectorXd> directions;
  for (int a = 0; a < n; ++a) {
    for (int c = 0; c < n; ++c) {
      Eigen::MatrixXd Delta = Eigen::MatrixXd::Zero(n, n);
      Delta(a, c) = 1.0;
      Eigen::VectorXd g = Eigen::VectorXd::Zero(P);
      const Eigen::MatrixXd dA = Delta * model.A - model.A * Delta;
      const Eigen::MatrixXd dC = -model.C * Delta;
      const Eigen::MatrixXd dK = Delta * model.K;
      g.segment(oA, n * n) = Eigen::Map<const Eigen::VectorXd>(dA.data(), n * n);
      g.segment(ob, n) = Delta * model.b;
      g.segment(oC, m * n) = Eigen::Map<const Eigen::VectorXd>(dC.data(), m * n);
      g.segment(oK, n * m) = Eigen::Map<const Eigen::VectorXd>(dK.data(), n * m);
      if (p > 0) {
        const Eigen::MatrixXd dB = Delta * model.B;
        g.segment(oB, n * p) = Eigen::Map<const Eigen::VectorXd>(dB.data(), n * p);
      }
      directions.push_back(g);
    }
  }
  if (b_free) {
    Eigen::FullPivLU<Eigen::MatrixXd> lu(model.C);
    const Eigen::MatrixXd kernel = lu.kernel();
    if (lu.rank() < n) {
      for (Eigen::Index k = 0; k < kernel.cols(); ++k) {
        Eigen::VectorXd g = Eigen::VectorXd::Zero(P);
        g.segment(ob, n) = (Eigen::MatrixXd::Identity(n, n) - model.A) * kernel.col(k);
        directions.push_back(g);
      }
    }
  }
  Eigen::MatrixXd G(P, static_cast<Eigen::Index>(directions.size()));
  for (size_t k = 0; k < directions.size(); ++k) G.col(k) = directions[k];
  // Rows of fixed blocks must not move: restrict to combinations alpha with G_X alpha = 0.
  std::vector<int> fixed_rows;
  auto add_fixed = [&fixed_rows](int offset, int size) {
    for (int k = 0; k < size; ++k) fixed_rows.push_back(offset + k);
  };
  if (!b_free) add_fixed(ob, n);
  if (!C_free) add_fixed(oC, m * n);
  if (!K_free) add_fixed(oK, n * m);
  if (!fixed_rows.empty()) {
    Eigen::MatrixXd GX(static_cast<Eigen::Index>(fixed_rows.size()), G.cols());
    for (size_t k = 0; k < fixed_rows.size(); ++k) GX.row(k) = G.row(fixed_rows[k]);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(GX, Eigen::ComputeFullV);
    const double largest = svd.singularValues().size() > 0 ? svd.singularValues()(0) : 0.0;
    int rank = 0;
    for (Eigen::Index k = 0; k < svd.singularValues().size(); ++k) {
      if (svd.singularValues()(k) > 1e-9 * std::max(1.0, largest)) ++rank;
    }
    G = (G * svd.matrixV().rightCols(G.cols() - rank)).eval();
    for (int row : fixed_rows) G.row(row).setZero();
  }
  if (G.cols() == 0) return Eigen::MatrixXd(P, 0);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(G, Eigen::ComputeThinU);
  const double largest = svd.singularValues()(0);
  int rank = 0;
  for (Eigen::Index k = 0; k < svd.singularValues().size(); ++k) {
    if (svd.singularValues()(k) > 1e-9 * std::max(1.0, largest)) ++rank;
  }
  return svd.matrixU().leftCols(rank);
}

class ProgressLogger : public ceres::IterationCallback {
 public:
  ProgressLogger(bool log, std::vector<double>* costs) : log_(log), costs_(costs) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    costs_->push_back(summary.cost);
    if (log_) {
      LOG(INFO) << "PEM iteration " << summary.iteration << ": cost " << summary.cost
                << ", change " << summary.cost_change << ", |gradient| "
                << summary.gradient_max_norm << ", radius " << summary.trust_region_radius
                << (summary.step_is_successful ? "" : " (step rejected)") << ", "
                << summary.iteration_time_in_seconds * 1e3 << " ms";
    }
    return ceres::SOLVER_CONTINUE;
  }

 private:
  bool log_;
  std::vector<double>* costs_;
};

Status CheckSegments(const std::vector<PemSegment>& segments,
                     const std::vector<AffineStateSpace>& models) {
  if (segments.empty()) return Status::Error("prediction error: no segments");
  if (models.empty()) return Status::Error("prediction error: no models");
  for (size_t l = 0; l < models.size(); ++l) {
    std::string error;
    if (!models[l].IsValid(&error)) {
      std::ostringstream message;
      message << "prediction error: mode " << l << ": " << error;
      return Status::Error(message.str());
    }
  }
  for (size_t s = 0; s < segments.size(); ++s) {
    const PemSegment& segment = segments[s];
    std::ostringstream where;
    where << "prediction error: segment " << s;
    if (segment.mode < 0 || segment.mode >= static_cast<int>(models.size())) {
      std::ostringstream message;
      message << where.str() << ": mode " << segment.mode << " out of range [0, "
              << models.size() << ")";
      return Status::Error(message.str());
    }
    const AffineStateSpace& model = models[segment.mode];
    if (segment.y.rows() != model.output_dim() || segment.y.cols() < 1) {
      std::ostringstream message;
      message << where.str() << ": outputs are " << segment.y.rows() << " x "
              << segment.y.cols() << ", expected " << model.output_dim() << " x T, T >= 1";
      return Status::Error(message.str());
    }
    if (model.input_dim() > 0 &&
        (segment.u.rows() != model.input_dim() || segment.u.cols() != segment.y.cols())) {
      std::ostringstream message;
      message << where.str() << ": inputs are " << segment.u.rows() << " x "
              << segment.u.cols() << ", expected " << model.input_dim() << " x "
              << segment.y.cols();
      return Status::Error(message.str());
    }
    if (!segment.y.allFinite() || (model.input_dim() > 0 && !segment.u.allFinite())) {
      return Status::Error(where.str() + ": non-finite sample");
    }
  }
  return Status::Ok();
}

// Per mode: sqrt(lambda N_l) (theta - theta_tie) over the given blocks (identity
// Jacobian times the weight).
class TieResidual : public ceres::CostFunction {
 public:
  TieResidual(std::vector<Eigen::VectorXd> targets, double weight)
      : targets_(std::move(targets)), weight_(weight) {
    int rows = 0;
    for (const Eigen::VectorXd& target : targets_) {
      mutable_parameter_block_sizes()->push_back(static_cast<int>(target.size()));
      rows += static_cast<int>(target.size());
    }
    set_num_residuals(rows);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const int rows = num_residuals();
    int offset = 0;
    for (size_t k = 0; k < targets_.size(); ++k) {
      const int size = static_cast<int>(targets_[k].size());
      Eigen::Map<Eigen::VectorXd>(residuals + offset, size) =
          weight_ * (Eigen::Map<const Eigen::VectorXd>(parameters[k], size) - targets_[k]);
      if (jacobians != nullptr && jacobians[k] != nullptr) {
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(
            jacobians[k], rows, size);
        J.setZero();
        J.middleRows(offset, size).diagonal().setConstant(weight_);
      }
      offset += size;
    }
    return true;
  }

 private:
  std::vector<Eigen::VectorXd> targets_;
  double weight_;
};

}  // namespace

bool PredictionErrorOptions::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  if (max_iterations < 0) return InvalidOption(error, "max_iterations must be >= 0");
  if (!(initial_trust_region_radius > 0.0)) {
    return InvalidOption(error, "initial_trust_region_radius must be > 0");
  }
  if (!(function_tolerance >= 0.0 && gradient_tolerance >= 0.0 && parameter_tolerance >= 0.0)) {
    return InvalidOption(error, "tolerances must be >= 0");
  }
  if (!(gauge_prior_weight >= 0.0)) return InvalidOption(error, "gauge_prior_weight must be >= 0");
  if (!(max_predictor_spectral_radius > 0.0)) {
    return InvalidOption(error, "max_predictor_spectral_radius must be > 0");
  }
  if (num_threads < 1) return InvalidOption(error, "num_threads must be >= 1");
  if (multi_step_horizon < 1 || multi_step_stride < 1) {
    return InvalidOption(error, "multi_step_horizon and multi_step_stride must be >= 1");
  }
  if (linear_solver != LinearSolverChoice::kAutomatic && linear_solver != LinearSolverChoice::kDenseSchur &&
      linear_solver != LinearSolverChoice::kDenseNormalCholesky) {
    return InvalidOption(error,
                         "linear_solver must be kAutomatic, kDenseSchur or kDenseNormalCholesky");
  }
  if (!(tie_weight >= 0.0) || !std::isfinite(tie_weight)) {
    return InvalidOption(error, "tie_weight must be finite and >= 0");
  }
  return true;
}

constexpr EnumName<JacobianMethod> kJacobianMethodNames[] = {
    {JacobianMethod::kAutodiff, "autodiff"},
    {JacobianMethod::kAnalytic, "analytic"},
    {JacobianMethod::kAnalyticCompressed, "compressed"}};

bool ParseJacobianMethod(const std::string& name, JacobianMethod* method) {
  return ParseName(kJacobianMethodNames, name, method);
}


std::string PredictionErrorSummary::BriefReport() const {
  std::ostringstream os;
  os << "Prediction-error refinement: cost " << initial_cost << " -> " << final_cost
     << " (gauge prior " << final_prior_cost << "), " << iterations << " iterations ("
     << successful_steps << " successful, " << unsuccessful_steps << " rejected), "
     << residual_blocks << " segments, " << parameters << " parameters, "
     << gauge_directions << " gauge directions, " << linear_solver << ", " << seconds << " s; "
     << termination;
  return os.str();
}

Status CriterionCost(const std::vector<PemSegment>& segments,
                     const std::vector<AffineStateSpace>& models,
                     const std::vector<Eigen::VectorXd>& initial_states,
                     const PredictionErrorOptions& options, double* cost) {
  CHECK(cost != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("prediction error options: " + error);
  SLDS_RETURN_IF_ERROR(CheckSegments(segments, models));
  if (initial_states.size() != segments.size()) {
    return Status::Error("prediction error: " + std::to_string(initial_states.size()) +
                         " initial states for " + std::to_string(segments.size()) +
                         " segments");
  }
  for (size_t s = 0; s < segments.size(); ++s) {
    if (initial_states[s].size() != models[segments[s].mode].state_dim()) {
      return Status::Error("prediction error: initial state " + std::to_string(s) +
                           " has the wrong size");
    }
  }
  *cost = DataCost(segments, models, initial_states, options);
  return Status::Ok();
}

Status PredictionErrorCost(const std::vector<PemSegment>& segments,
                           const std::vector<AffineStateSpace>& models, double* cost,
                           std::vector<Eigen::VectorXd>* x0, std::vector<double>* costs) {
  CHECK(cost != nullptr);
  SLDS_RETURN_IF_ERROR(CheckSegments(segments, models));
  *cost = 0.0;
  if (x0 != nullptr) x0->resize(segments.size());
  if (costs != nullptr) costs->resize(segments.size());
  for (size_t s = 0; s < segments.size(); ++s) {
    const AffineStateSpace& model = models[segments[s].mode];
    InitialStateResult fit;
    const Status status = EstimateInitialState(model, segments[s].y, segments[s].u,
                                               /*use_gain=*/true, &fit);
    if (!status.ok()) {
      std::ostringstream context;
      context << "prediction error: segment " << s;
      return status.WithContext(context.str());
    }
    *cost += fit.cost;
    if (x0 != nullptr) (*x0)[s] = fit.x0;
    if (costs != nullptr) (*costs)[s] = fit.cost;
  }
  return Status::Ok();
}

namespace {

// The start of a refinement: the models (K held at zero if asked), every predictor
// stable, the tie model matching, and the initial states (refitted, or the given ones
// checked).
Status RefinementStart(const std::vector<PemSegment>& segments, const PredictionErrorOptions& options,
                       const std::vector<AffineStateSpace>& models,
                       const std::vector<Eigen::VectorXd>& initial_states,
                       std::vector<AffineStateSpace>* start_out, std::vector<Eigen::VectorXd>* x0_out) {
  const int L = static_cast<int>(models.size());
  const int S = static_cast<int>(segments.size());
  std::vector<AffineStateSpace> start = models;
  for (int l = 0; l < L; ++l) {
    if (options.hold_K_zero) start[l].K.setZero();
    const double radius = start[l].PredictorSpectralRadius();
    if (!(radius < options.max_predictor_spectral_radius)) {
      std::ostringstream message;
      message << "prediction error: mode " << l << ": the initial predictor is unstable "
              << "(spectral radius of A - K C = " << radius << " >= "
              << options.max_predictor_spectral_radius << ")";
      return Status::Error(message.str());
    }
  }
  if (options.tie_weight > 0.0) {
    const AffineStateSpace& tie = options.tie_model;
    for (int l = 0; l < L; ++l) {
      if (tie.state_dim() != start[l].state_dim() || tie.output_dim() != start[l].output_dim() ||
          tie.b.size() != start[l].state_dim() || tie.K.rows() != start[l].state_dim() ||
          tie.K.cols() != start[l].output_dim() || !tie.A.allFinite() || !tie.b.allFinite() ||
          !tie.K.allFinite()) {
        std::ostringstream message;
        message << "prediction error: tie_model (n = " << tie.state_dim() << ", m = "
                << tie.output_dim() << ") does not match mode " << l << " (n = "
                << start[l].state_dim() << ", m = " << start[l].output_dim()
                << ") or is not finite";
        return Status::Error(message.str());
      }
    }
  }
  std::vector<Eigen::VectorXd> x0;
  if (options.refit_initial_states || static_cast<int>(initial_states.size()) != S) {
    double cost = 0.0;
    SLDS_RETURN_IF_ERROR(PredictionErrorCost(segments, start, &cost, &x0));
  } else {
    x0 = initial_states;
    for (int s = 0; s < S; ++s) {
      if (x0[s].size() != start[segments[s].mode].state_dim() || !x0[s].allFinite()) {
        std::ostringstream message;
        message << "prediction error: initial state " << s << " has the wrong size or a "
                << "non-finite entry";
        return Status::Error(message.str());
      }
    }
  }
  *start_out = std::move(start);
  *x0_out = std::move(x0);
  return Status::Ok();
}

// The Ceres problem of a refinement, and what the linear solver's cost model counts:
// free model parameters per mode, residual rows, initial-state columns.
struct RefinementProblem {
  RefinementProblem(size_t parameter_count, int num_threads)
      : parameters(parameter_count), parallel(num_threads) {}
  ParameterArray parameters;
  // Threads run the segment blocks (ParallelSegmentEvaluation), Ceres one thread.
  ParallelSegmentEvaluation parallel;
  std::unique_ptr<ceres::Problem> problem;
  std::shared_ptr<ceres::ParameterBlockOrdering> ordering =
      std::make_shared<ceres::ParameterBlockOrdering>();
  std::vector<ModeBlocks> blocks;
  std::vector<double*> x0_blocks;
  std::vector<double> free_per_mode;
  double model_free = 0.0, x0_columns = 0.0, rows_total = 0.0, schur_cost = 0.0;
};

// Every model and initial-state parameter, for the one array that holds them.
size_t CountParameters(const std::vector<PemSegment>& segments,
                       const std::vector<AffineStateSpace>& start) {
  size_t parameter_count = 0;
  const int S = static_cast<int>(segments.size());
  for (const AffineStateSpace& model : start) {
    parameter_count += model.A.size() + model.b.size() + model.C.size() + model.K.size() +
                       model.B.size() + model.D.size();
  }
  for (int s = 0; s < S; ++s) parameter_count += start[segments[s].mode].state_dim();
  return parameter_count;
}

// Each mode's parameter blocks (group 1 of the elimination order), its gauge prior and
// stability guard, and its tie to options.tie_model.
void AddModeBlocks(const std::vector<PemSegment>& segments, const PredictionErrorOptions& options,
                   const std::vector<AffineStateSpace>& start, RefinementProblem* refinement,
                   PredictionErrorSummary* summary) {
  const int L = static_cast<int>(start.size());
  const int S = static_cast<int>(segments.size());
  ceres::Problem& problem = *refinement->problem;
  ParameterArray& parameters = refinement->parameters;
  std::shared_ptr<ceres::ParameterBlockOrdering>& ordering = refinement->ordering;
  std::vector<ModeBlocks>& blocks = refinement->blocks;
  blocks.resize(L);
  std::vector<int> residuals_per_mode(L, 0);
  const bool multi_step = options.criterion == PredictionCriterion::kMultiStep;
  for (int s = 0; s < S; ++s) {
    const int T = static_cast<int>(segments[s].y.cols());
    residuals_per_mode[segments[s].mode] +=
        static_cast<int>(segments[s].y.rows()) *
        (multi_step ? MultiStepResiduals(T, options.multi_step_horizon, options.multi_step_stride)
                    : T);
  }
  for (int l = 0; l < L; ++l) {
    ModeBlocks& mode = blocks[l];
    const AffineStateSpace& model = start[l];
    const int n = model.state_dim(), m = model.output_dim(), p = model.input_dim();
    mode.pointers = {parameters.Add(model.A.data(), n * n), parameters.Add(model.b.data(), n),
                     parameters.Add(model.C.data(), m * n), parameters.Add(model.K.data(), n * m)};
    mode.sizes = {n * n, n, m * n, n * m};
    if (p > 0) {
      mode.pointers.push_back(parameters.Add(model.B.data(), n * p));
      mode.pointers.push_back(parameters.Add(model.D.data(), m * p));
      mode.sizes.push_back(n * p);
      mode.sizes.push_back(m * p);
    }
    for (size_t k = 0; k < mode.pointers.size(); ++k) {
      problem.AddParameterBlock(mode.pointers[k], mode.sizes[k]);
      ordering->AddElementToGroup(mode.pointers[k], 1);
    }
    if (!options.estimate_b) problem.SetParameterBlockConstant(mode.pointers[1]);
    if (options.hold_C) problem.SetParameterBlockConstant(mode.pointers[2]);
    if (options.hold_K_zero) problem.SetParameterBlockConstant(mode.pointers[3]);
    // Gauge prior and stability guard.
    Eigen::MatrixXd basis(0, 0);
    Eigen::VectorXd theta0;
    int P = 0;
    for (int size : mode.sizes) P += size;
    theta0.resize(P);
    int offset = 0;
    for (size_t k = 0; k < mode.pointers.size(); ++k) {
      theta0.segment(offset, mode.sizes[k]) =
          Eigen::Map<const Eigen::VectorXd>(mode.pointers[k], mode.sizes[k]);
      offset += mode.sizes[k];
    }
    if (options.gauge == GaugeHandling::kPrior && options.gauge_prior_weight > 0.0) {
      basis = GaugeBasis(model, options.estimate_b, !options.hold_C, !options.hold_K_zero) *
              std::sqrt(options.gauge_prior_weight * std::max(1, residuals_per_mode[l]));
    } else {
      basis.resize(P, 0);
    }
    summary->gauge_directions += static_cast<int>(basis.cols());
    problem.AddResidualBlock(
        new ModeGuard(n, m, p, basis, theta0, options.max_predictor_spectral_radius),
        nullptr, mode.pointers);
    if (options.tie_weight > 0.0) {
      // The free blocks among A, b, K, tied to tie_model.
      const AffineStateSpace& tie = options.tie_model;
      std::vector<double*> tied = {mode.pointers[0]};
      std::vector<Eigen::VectorXd> targets = {
          Eigen::Map<const Eigen::VectorXd>(tie.A.data(), n * n)};
      if (options.estimate_b) {
        tied.push_back(mode.pointers[1]);
        targets.push_back(tie.b);
      }
      if (!options.hold_K_zero) {
        tied.push_back(mode.pointers[3]);
        targets.push_back(Eigen::Map<const Eigen::VectorXd>(tie.K.data(), n * m));
      }
      const double weight =
          std::sqrt(options.tie_weight * std::max(1, residuals_per_mode[l]));
      problem.AddResidualBlock(new TieResidual(std::move(targets), weight), nullptr, tied);
    }
  }
}

// The cost model's counts of the mode blocks and their priors (the only residuals yet).
void CountModeColumns(RefinementProblem* refinement) {
  ceres::Problem& problem = *refinement->problem;
  const std::vector<ModeBlocks>& blocks = refinement->blocks;
  const int L = static_cast<int>(blocks.size());
  std::vector<double>& free_per_mode = refinement->free_per_mode;
  free_per_mode.assign(L, 0.0);
  double& model_free = refinement->model_free;
  double& rows_total = refinement->rows_total;
  double& schur_cost = refinement->schur_cost;
  // Free model parameters per mode, residual rows and initial-state columns, for the
  // linear solver's cost model.
  for (int l = 0; l < L; ++l) {
    for (size_t k = 0; k < blocks[l].pointers.size(); ++k) {
      if (!problem.IsParameterBlockConstant(blocks[l].pointers[k])) free_per_mode[l] += blocks[l].sizes[k];
    }
    model_free += free_per_mode[l];
  }
  {
    std::vector<ceres::ResidualBlockId> prior_blocks;  // only the priors are added yet
    problem.GetResidualBlocks(&prior_blocks);
    for (ceres::ResidualBlockId id : prior_blocks) {
      const double rows = problem.GetCostFunctionForResidualBlock(id)->num_residuals();
      rows_total += rows;
      schur_cost += 3.0 * rows * (model_free / L) * (model_free / L);  // modes alike
    }
  }
}

// One residual block per segment over its mode's blocks and its initial state (group 0,
// eliminated first), counted for the cost model.
void AddSegmentBlocks(const std::vector<PemSegment>& segments, const PredictionErrorOptions& options,
                      const std::vector<AffineStateSpace>& start, std::vector<Eigen::VectorXd>& x0,
                      RefinementProblem* refinement) {
  const int S = static_cast<int>(segments.size());
  ceres::Problem& problem = *refinement->problem;
  ParameterArray& parameters = refinement->parameters;
  std::shared_ptr<ceres::ParameterBlockOrdering>& ordering = refinement->ordering;
  const std::vector<ModeBlocks>& blocks = refinement->blocks;
  std::vector<double*>& x0_blocks = refinement->x0_blocks;
  const std::vector<double>& free_per_mode = refinement->free_per_mode;
  double& rows_total = refinement->rows_total;
  double& x0_columns = refinement->x0_columns;
  double& schur_cost = refinement->schur_cost;
  ParallelSegmentEvaluation& parallel = refinement->parallel;
  for (int s = 0; s < S; ++s) {
    const ModeBlocks& mode = blocks[segments[s].mode];
    const int n = start[segments[s].mode].state_dim();
    x0_blocks.push_back(parameters.Add(x0[s].data(), n));
    std::vector<double*> pointers = mode.pointers;
    pointers.push_back(x0_blocks.back());
    ceres::CostFunction* residual = CreateSegmentResidual(
        &segments[s].y, segments[s].u.rows() > 0 ? &segments[s].u : nullptr, n, options);
    {
      const double rows = residual->num_residuals();
      const double columns = free_per_mode[segments[s].mode] + n;
      rows_total += rows;
      x0_columns += n;
      schur_cost += 3.0 * rows * columns * columns;
    }
    if (options.num_threads > 1) {
      std::vector<bool> constant(pointers.size(), false);  // x0 is free
      for (size_t k = 0; k + 1 < pointers.size(); ++k) {
        constant[k] = problem.IsParameterBlockConstant(pointers[k]);
      }
      residual = parallel.Wrap(residual, pointers, constant);
    }
    problem.AddResidualBlock(residual, nullptr, pointers);
    ordering->AddElementToGroup(x0_blocks.back(), 0);
  }

}

// The linear solver by the cost model (or as asked) and the minimizer's settings.
void ConfigureSolver(const PredictionErrorOptions& options, const RefinementProblem& refinement,
                     ceres::Solver::Options* solver, PredictionErrorSummary* summary) {
  ceres::Solver::Options& solver_options = *solver;
  const double model_free = refinement.model_free, x0_columns = refinement.x0_columns;
  const double rows_total = refinement.rows_total, schur_cost = refinement.schur_cost;
  const std::shared_ptr<ceres::ParameterBlockOrdering>& ordering = refinement.ordering;
  const double columns = model_free + x0_columns;
  const double dense_cost = 0.5 * rows_total * columns * columns;
  // Dense only while the initial states are at most half the columns: the dense
  // Jacobian (rows x columns doubles) then stays linear in the frames.
  const bool dense = options.linear_solver == LinearSolverChoice::kDenseNormalCholesky ||
                     (options.linear_solver == LinearSolverChoice::kAutomatic &&
                      dense_cost < schur_cost && x0_columns <= model_free);
  if (dense) {
    solver_options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  } else {
    solver_options.linear_solver_type = ceres::DENSE_SCHUR;
    solver_options.linear_solver_ordering = ordering;
  }
  summary->linear_solver = dense ? "dense_normal_cholesky" : "dense_schur";
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.initial_trust_region_radius = options.initial_trust_region_radius;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.num_threads = 1;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.logging_type = ceres::SILENT;
}

// The refined models and initial states, read back from the parameter blocks.
void ReadRefined(const std::vector<PemSegment>& segments, const std::vector<AffineStateSpace>& start,
                 const RefinementProblem& refinement, std::vector<AffineStateSpace>* refined_out,
                 std::vector<Eigen::VectorXd>* refined_x0_out) {
  const int L = static_cast<int>(start.size());
  const int S = static_cast<int>(segments.size());
  const std::vector<ModeBlocks>& blocks = refinement.blocks;
  const std::vector<double*>& x0_blocks = refinement.x0_blocks;
  std::vector<AffineStateSpace>& refined = *refined_out;
  std::vector<Eigen::VectorXd>& refined_x0 = *refined_x0_out;
  refined = start;
  refined_x0.assign(S, Eigen::VectorXd());
  for (int l = 0; l < L; ++l) {
    const int n = start[l].state_dim(), m = start[l].output_dim(), p = start[l].input_dim();
    const std::vector<double*>& block = blocks[l].pointers;
    refined[l].A = Eigen::Map<const Eigen::MatrixXd>(block[0], n, n);
    refined[l].b = Eigen::Map<const Eigen::VectorXd>(block[1], n);
    refined[l].C = Eigen::Map<const Eigen::MatrixXd>(block[2], m, n);
    refined[l].K = Eigen::Map<const Eigen::MatrixXd>(block[3], n, m);
    if (p > 0) {
      refined[l].B = Eigen::Map<const Eigen::MatrixXd>(block[4], n, p);
      refined[l].D = Eigen::Map<const Eigen::MatrixXd>(block[5], m, p);
    }
  }
  for (int s = 0; s < S; ++s) {
    refined_x0[s] = Eigen::Map<const Eigen::VectorXd>(x0_blocks[s], start[segments[s].mode].state_dim());
  }
}

// R of each mode: the covariance of its final innovations.
void SetInnovationCovariances(const std::vector<PemSegment>& segments,
                              const std::vector<Eigen::VectorXd>& refined_x0,
                              std::vector<AffineStateSpace>* refined_models) {
  const int L = static_cast<int>(refined_models->size());
  const int S = static_cast<int>(segments.size());
  std::vector<AffineStateSpace>& refined = *refined_models;
  for (int l = 0; l < L; ++l) {
    const int m = refined[l].output_dim();
    Eigen::MatrixXd covariance = Eigen::MatrixXd::Zero(m, m);
    int frames = 0;
    for (int s = 0; s < S; ++s) {
      if (segments[s].mode != l) continue;
      const Eigen::MatrixXd e =
          Predict(refined[l], segments[s].y, refined_x0[s],
                  refined[l].input_dim() > 0 ? segments[s].u : Eigen::MatrixXd())
              .innovations;
      covariance += e * e.transpose();
      frames += static_cast<int>(e.cols());
    }
    if (frames > 0) refined[l].R = 0.5 * (covariance + covariance.transpose()) / frames;
  }
}

}  // namespace

Status RefinePredictionError(const std::vector<PemSegment>& segments,
                             const PredictionErrorOptions& options,
                             std::vector<AffineStateSpace>* models,
                             std::vector<Eigen::VectorXd>* initial_states,
                             PredictionErrorSummary* summary) {
  CHECK(models != nullptr && initial_states != nullptr && summary != nullptr);
  const auto start_time = std::chrono::steady_clock::now();
  *summary = PredictionErrorSummary();
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("prediction error options: " + error);
  SLDS_RETURN_IF_ERROR(CheckSegments(segments, *models));
  const int S = static_cast<int>(segments.size());
  std::vector<AffineStateSpace> start;
  std::vector<Eigen::VectorXd> x0;
  SLDS_RETURN_IF_ERROR(RefinementStart(segments, options, *models, *initial_states, &start, &x0));
  summary->initial_cost = DataCost(segments, start, x0, options);

  RefinementProblem refinement(CountParameters(segments, start), options.num_threads);
  ceres::Problem::Options problem_options;
  if (options.num_threads > 1) problem_options.evaluation_callback = &refinement.parallel;
  refinement.problem = std::make_unique<ceres::Problem>(problem_options);
  AddModeBlocks(segments, options, start, &refinement, summary);
  CountModeColumns(&refinement);
  AddSegmentBlocks(segments, options, start, x0, &refinement);

  ceres::Solver::Options solver_options;
  ConfigureSolver(options, refinement, &solver_options, summary);
  ProgressLogger logger(options.log_progress, &summary->cost_per_iteration);
  solver_options.callbacks.push_back(&logger);
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver_options, refinement.problem.get(), &ceres_summary);
  pem_internal::ReleaseGramScratch();
  if (ceres_summary.termination_type == ceres::FAILURE ||
      !std::isfinite(ceres_summary.final_cost)) {
    return Status::Error("prediction error: Ceres failed: " + ceres_summary.message);
  }
  std::vector<AffineStateSpace> refined;
  std::vector<Eigen::VectorXd> refined_x0;
  ReadRefined(segments, start, refinement, &refined, &refined_x0);
  summary->final_cost = DataCost(segments, refined, refined_x0, options);
  summary->final_prior_cost = std::max(0.0, ceres_summary.final_cost - summary->final_cost);
  SetInnovationCovariances(segments, refined_x0, &refined);
  *models = std::move(refined);
  *initial_states = std::move(refined_x0);
  summary->iterations = static_cast<int>(ceres_summary.iterations.size()) - 1;
  summary->successful_steps = ceres_summary.num_successful_steps;
  summary->unsuccessful_steps = ceres_summary.num_unsuccessful_steps;
  summary->termination = std::string(ceres::TerminationTypeToString(
                             ceres_summary.termination_type)) + ": " + ceres_summary.message;
  summary->converged = ceres_summary.termination_type == ceres::CONVERGENCE;
  summary->residual_blocks = S;
  summary->parameters = ceres_summary.num_parameters;
  summary->seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return Status::Ok();
}

}  // namespace slds
