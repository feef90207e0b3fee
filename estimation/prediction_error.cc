#include "slds/estimation/prediction_error.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <ceres/ceres.h>
#include <glog/logging.h>

#include "slds/estimation/initial_state.h"

namespace slds {
namespace {

// The one-step predictor recursion of one segment (see the header).
class SegmentResidual {
 public:
  SegmentResidual(const Eigen::MatrixXd* y, const Eigen::MatrixXd* u, int n)
      : y_(y), u_(u), n_(n), m_(static_cast<int>(y->rows())),
        p_(u == nullptr ? 0 : static_cast<int>(u->rows())),
        T_(static_cast<int>(y->cols())) {}

  template <typename T>
  bool operator()(T const* const* parameters, T* residuals) const {
    const int n = n_, m = m_, p = p_;
    const T* A = parameters[0];
    const T* b = parameters[1];
    const T* C = parameters[2];
    const T* K = parameters[3];
    const T* B = p > 0 ? parameters[4] : nullptr;
    const T* D = p > 0 ? parameters[5] : nullptr;
    const T* x0 = parameters[p > 0 ? 6 : 4];
    std::vector<T> x(x0, x0 + n), next(n), e(m);
    for (int k = 0; k < T_; ++k) {
      for (int r = 0; r < m; ++r) {
        T value = T((*y_)(r, k));
        for (int c = 0; c < n; ++c) value -= C[r + c * m] * x[c];
        for (int c = 0; c < p; ++c) value -= D[r + c * m] * (*u_)(c, k);
        e[r] = value;
        residuals[k * m + r] = value;
      }
      for (int r = 0; r < n; ++r) {
        T value = b[r];
        for (int c = 0; c < n; ++c) value += A[r + c * n] * x[c];
        for (int c = 0; c < m; ++c) value += K[r + c * n] * e[c];
        for (int c = 0; c < p; ++c) value += B[r + c * n] * (*u_)(c, k);
        next[r] = value;
      }
      std::swap(x, next);
    }
    using std::isfinite;
    for (int r = 0; r < n; ++r) {
      if (!isfinite(x[r])) return false;
    }
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::MatrixXd* y, const Eigen::MatrixXd* u,
                                     int n) {
    auto* cost = new ceres::DynamicAutoDiffCostFunction<SegmentResidual, 8>(
        new SegmentResidual(y, u, n));
    const int m = static_cast<int>(y->rows());
    const int p = u == nullptr ? 0 : static_cast<int>(u->rows());
    cost->AddParameterBlock(n * n);
    cost->AddParameterBlock(n);
    cost->AddParameterBlock(m * n);
    cost->AddParameterBlock(n * m);
    if (p > 0) {
      cost->AddParameterBlock(n * p);
      cost->AddParameterBlock(m * p);
    }
    cost->AddParameterBlock(n);
    cost->SetNumResiduals(m * static_cast<int>(y->cols()));
    return cost;
  }

 private:
  const Eigen::MatrixXd* y_;
  const Eigen::MatrixXd* u_;
  int n_, m_, p_, T_;
};

// Parameter blocks of one mode (column-major copies Ceres works on).
struct ModeBlocks {
  Eigen::MatrixXd A, C, K, B, D;
  Eigen::VectorXd b;
  std::vector<double*> pointers;  // A, b, C, K, [B, D]
  std::vector<int> sizes;
};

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
    if (SpectralRadiusOf(F) >= max_radius_) return false;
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

// Data cost for given x0.
double DataCost(const std::vector<PemSegment>& segments,
                const std::vector<AffineStateSpace>& models,
                const std::vector<Eigen::VectorXd>& x0) {
  double cost = 0.0;
  for (size_t s = 0; s < segments.size(); ++s) {
    const AffineStateSpace& model = models[segments[s].mode];
    cost += 0.5 * Predict(model, segments[s].y, x0[s],
                          model.input_dim() > 0 ? segments[s].u : Eigen::MatrixXd())
                      .innovations.squaredNorm();
  }
  return cost;
}

}  // namespace

bool PredictionErrorOptions::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  if (max_iterations < 0) {
    *error = "max_iterations must be >= 0";
    return false;
  }
  if (!(initial_trust_region_radius > 0.0)) {
    *error = "initial_trust_region_radius must be > 0";
    return false;
  }
  if (!(function_tolerance >= 0.0 && gradient_tolerance >= 0.0 && parameter_tolerance >= 0.0)) {
    *error = "tolerances must be >= 0";
    return false;
  }
  if (!(gauge_prior_weight >= 0.0)) {
    *error = "gauge_prior_weight must be >= 0";
    return false;
  }
  if (!(max_predictor_spectral_radius > 0.0)) {
    *error = "max_predictor_spectral_radius must be > 0";
    return false;
  }
  if (num_threads < 1) {
    *error = "num_threads must be >= 1";
    return false;
  }
  return true;
}

std::string PredictionErrorSummary::BriefReport() const {
  std::ostringstream os;
  os << "Prediction-error refinement: cost " << initial_cost << " -> " << final_cost
     << " (gauge prior " << final_prior_cost << "), " << iterations << " iterations ("
     << successful_steps << " successful, " << unsuccessful_steps << " rejected), "
     << residual_blocks << " segments, " << parameters << " parameters, "
     << gauge_directions << " gauge directions, " << seconds << " s; " << termination;
  return os.str();
}

ceres::CostFunction* CreateSegmentResidual(const Eigen::MatrixXd* y, const Eigen::MatrixXd* u,
                                           int n) {
  CHECK(y != nullptr);
  return SegmentResidual::Create(y, (u != nullptr && u->rows() > 0) ? u : nullptr, n);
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
  const int L = static_cast<int>(models->size());
  const int S = static_cast<int>(segments.size());
  std::vector<AffineStateSpace> start = *models;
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
  std::vector<Eigen::VectorXd> x0;
  if (options.refit_initial_states || static_cast<int>(initial_states->size()) != S) {
    double cost = 0.0;
    SLDS_RETURN_IF_ERROR(PredictionErrorCost(segments, start, &cost, &x0));
  } else {
    x0 = *initial_states;
    for (int s = 0; s < S; ++s) {
      if (x0[s].size() != start[segments[s].mode].state_dim() || !x0[s].allFinite()) {
        std::ostringstream message;
        message << "prediction error: initial state " << s << " has the wrong size or a "
                << "non-finite entry";
        return Status::Error(message.str());
      }
    }
  }
  summary->initial_cost = DataCost(segments, start, x0);

  std::vector<ModeBlocks> blocks(L);
  ceres::Problem::Options problem_options;
  ceres::Problem problem(problem_options);
  auto* ordering = new ceres::ParameterBlockOrdering;
  std::vector<int> residuals_per_mode(L, 0);
  for (int s = 0; s < S; ++s) {
    residuals_per_mode[segments[s].mode] += static_cast<int>(segments[s].y.size());
  }
  for (int l = 0; l < L; ++l) {
    ModeBlocks& mode = blocks[l];
    const AffineStateSpace& model = start[l];
    const int n = model.state_dim(), m = model.output_dim(), p = model.input_dim();
    mode.A = model.A;
    mode.b = model.b;
    mode.C = model.C;
    mode.K = model.K;
    mode.B = model.B;
    mode.D = model.D;
    mode.pointers = {mode.A.data(), mode.b.data(), mode.C.data(), mode.K.data()};
    mode.sizes = {n * n, n, m * n, n * m};
    if (p > 0) {
      mode.pointers.push_back(mode.B.data());
      mode.pointers.push_back(mode.D.data());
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
  }
  std::vector<std::unique_ptr<Eigen::VectorXd>> x0_blocks;
  for (int s = 0; s < S; ++s) {
    const ModeBlocks& mode = blocks[segments[s].mode];
    const int n = static_cast<int>(mode.A.rows());
    x0_blocks.emplace_back(new Eigen::VectorXd(x0[s]));
    std::vector<double*> pointers = mode.pointers;
    pointers.push_back(x0_blocks.back()->data());
    problem.AddResidualBlock(
        CreateSegmentResidual(&segments[s].y,
                              segments[s].u.rows() > 0 ? &segments[s].u : nullptr, n),
        nullptr, pointers);
    ordering->AddElementToGroup(x0_blocks.back()->data(), 0);
  }

  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::DENSE_SCHUR;
  solver_options.linear_solver_ordering.reset(ordering);
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.initial_trust_region_radius = options.initial_trust_region_radius;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.gradient_tolerance = options.gradient_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.num_threads = options.num_threads;
  solver_options.minimizer_progress_to_stdout = false;
  solver_options.logging_type = ceres::SILENT;
  ProgressLogger logger(options.log_progress, &summary->cost_per_iteration);
  solver_options.callbacks.push_back(&logger);
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver_options, &problem, &ceres_summary);
  if (ceres_summary.termination_type == ceres::FAILURE ||
      !std::isfinite(ceres_summary.final_cost)) {
    return Status::Error("prediction error: Ceres failed: " + ceres_summary.message);
  }
  std::vector<AffineStateSpace> refined = start;
  std::vector<Eigen::VectorXd> refined_x0(S);
  for (int l = 0; l < L; ++l) {
    refined[l].A = blocks[l].A;
    refined[l].b = blocks[l].b;
    refined[l].C = blocks[l].C;
    refined[l].K = blocks[l].K;
    refined[l].B = blocks[l].B;
    refined[l].D = blocks[l].D;
  }
  for (int s = 0; s < S; ++s) refined_x0[s] = *x0_blocks[s];
  summary->final_cost = DataCost(segments, refined, refined_x0);
  summary->final_prior_cost = std::max(0.0, ceres_summary.final_cost - summary->final_cost);
  // R of each mode: covariance of its final innovations.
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
