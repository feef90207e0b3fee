#include "slds/estimation/parameter_covariance.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <ceres/ceres.h>
#include <ceres/covariance.h>
#include <ceres/dynamic_autodiff_cost_function.h>
#include <glog/logging.h>

#include "slds/base/option_checks.h"
#include "slds/estimation/invariants.h"

namespace slds {
namespace {

// Parameter blocks of one mode, in this order: A, b (if free), C, K, B, D (with
// inputs); each row-major.
struct ModeBlocks {
  std::vector<std::vector<double>> blocks;
  bool has_b = false;
};

template <typename M>
std::vector<double> RowMajor(const M& matrix) {
  std::vector<double> out(matrix.size());
  for (int r = 0; r < matrix.rows(); ++r) {
    for (int c = 0; c < matrix.cols(); ++c) out[r * matrix.cols() + c] = matrix(r, c);
  }
  return out;
}

ModeBlocks Flatten(const AffineStateSpace& model, bool estimate_b) {
  ModeBlocks mode;
  mode.has_b = estimate_b;
  mode.blocks.push_back(RowMajor(model.A));
  if (estimate_b) mode.blocks.push_back(RowMajor(Eigen::MatrixXd(model.b)));
  mode.blocks.push_back(RowMajor(model.C));
  mode.blocks.push_back(RowMajor(model.K));
  if (model.input_dim() > 0) {
    mode.blocks.push_back(RowMajor(model.B));
    mode.blocks.push_back(RowMajor(model.D));
  }
  return mode;
}

// The model with its free blocks read from theta (blocks concatenated, as Flatten).
AffineStateSpace Unflatten(const AffineStateSpace& base, bool estimate_b, const double* theta) {
  AffineStateSpace model = base;
  auto read = [&](Eigen::MatrixXd* matrix) {
    for (int r = 0; r < matrix->rows(); ++r) {
      for (int c = 0; c < matrix->cols(); ++c) (*matrix)(r, c) = *theta++;
    }
  };
  read(&model.A);
  if (estimate_b) {
    for (int i = 0; i < model.b.size(); ++i) model.b(i) = *theta++;
  }
  read(&model.C);
  read(&model.K);
  if (model.input_dim() > 0) {
    read(&model.B);
    read(&model.D);
  }
  return model;
}

// Whitened one-step residuals L^-1 e[k] of one segment; parameters as ModeBlocks,
// then x0.
class WhitenedResidual {
 public:
  WhitenedResidual(const Eigen::MatrixXd& y, const Eigen::MatrixXd& u, const AffineStateSpace& model,
                   bool has_b, const Eigen::MatrixXd& L_inverse)
      : y_(y), u_(u), n_(model.state_dim()), m_(model.output_dim()), p_(model.input_dim()),
        has_b_(has_b), b_fixed_(model.b), L_inverse_(L_inverse) {}

  template <typename T>
  bool operator()(T const* const* parameters, T* residuals) const {
    using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    using Vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
    int index = 0;
    const Eigen::Map<const Matrix> A(parameters[index++], n_, n_);
    Vector b = b_fixed_.cast<T>();
    if (has_b_) b = Eigen::Map<const Vector>(parameters[index++], n_);
    const Eigen::Map<const Matrix> C(parameters[index++], m_, n_);
    const Eigen::Map<const Matrix> K(parameters[index++], n_, m_);
    Matrix B = Matrix::Zero(n_, p_), D = Matrix::Zero(m_, p_);
    if (p_ > 0) {
      B = Eigen::Map<const Matrix>(parameters[index++], n_, p_);
      D = Eigen::Map<const Matrix>(parameters[index++], m_, p_);
    }
    Vector x = Eigen::Map<const Vector>(parameters[index], n_);
    const Matrix L_inverse = L_inverse_.cast<T>();
    for (int k = 0; k < y_.cols(); ++k) {
      Vector e = y_.col(k).cast<T>() - C * x;
      Vector bu = b;
      if (p_ > 0) {
        const Vector u = u_.col(k).cast<T>();
        e -= D * u;
        bu += B * u;
      }
      Eigen::Map<Vector>(residuals + k * m_, m_) = L_inverse * e;
      x = A * x + bu + K * e;
    }
    return true;
  }

 private:
  const Eigen::MatrixXd y_, u_;
  const int n_, m_, p_;
  const bool has_b_;
  const Eigen::VectorXd b_fixed_;
  const Eigen::MatrixXd L_inverse_;
};

Status CheckInputs(const std::vector<PemSegment>& segments, const std::vector<AffineStateSpace>& models,
                   const std::vector<Eigen::VectorXd>& x0) {
  if (models.empty()) return Status::Error("no models");
  if (segments.empty()) return Status::Error("no segments");
  if (x0.size() != segments.size()) {
    return Status::Error("need one initial state per segment (" + std::to_string(segments.size()) +
                         "), got " + std::to_string(x0.size()));
  }
  std::string error;
  for (size_t l = 0; l < models.size(); ++l) {
    if (!models[l].IsValid(&error)) return Status::Error("mode " + std::to_string(l) + ": " + error);
  }
  for (size_t s = 0; s < segments.size(); ++s) {
    const PemSegment& segment = segments[s];
    const std::string where = "segment " + std::to_string(s);
    if (segment.mode < 0 || segment.mode >= static_cast<int>(models.size())) {
      return Status::Error(where + ": mode " + std::to_string(segment.mode) + " does not exist");
    }
    const AffineStateSpace& model = models[segment.mode];
    if (segment.y.rows() != model.output_dim() || segment.y.cols() < 1 ||
        x0[s].size() != model.state_dim() ||
        (model.input_dim() > 0 && (segment.u.rows() != model.input_dim() ||
                                   segment.u.cols() != segment.y.cols()))) {
      return Status::Error(where + ": y, u or x0 shape disagrees with mode " +
                           std::to_string(segment.mode));
    }
  }
  return Status::Ok();
}

// F = d f / d theta by central differences over the model parameters.
Eigen::MatrixXd InvariantJacobian(const std::vector<AffineStateSpace>& models, bool estimate_b,
                                  const std::vector<ModeBlocks>& flat,
                                  const InvariantFunction& invariants, double relative_step,
                                  int values) {
  std::vector<std::vector<double>> theta(models.size());
  int total = 0;
  for (size_t l = 0; l < models.size(); ++l) {
    for (const std::vector<double>& block : flat[l].blocks) {
      theta[l].insert(theta[l].end(), block.begin(), block.end());
    }
    total += static_cast<int>(theta[l].size());
  }
  Eigen::MatrixXd F(values, total);
  int column = 0;
  for (size_t l = 0; l < models.size(); ++l) {
    for (size_t i = 0; i < theta[l].size(); ++i, ++column) {
      const double h = relative_step * std::max(1.0, std::abs(theta[l][i]));
      std::vector<AffineStateSpace> plus = models, minus = models;
      std::vector<double> perturbed = theta[l];
      perturbed[i] += h;
      plus[l] = Unflatten(models[l], estimate_b, perturbed.data());
      perturbed[i] -= 2.0 * h;
      minus[l] = Unflatten(models[l], estimate_b, perturbed.data());
      F.col(column) = (invariants.evaluate(plus) - invariants.evaluate(minus)) / (2.0 * h);
    }
  }
  return F;
}

}  // namespace

InvariantFunction StandardInvariants(const std::vector<AffineStateSpace>& reference,
                                     int markov_count, bool with_steady_output) {
  std::vector<Eigen::VectorXcd> eigenvalues;
  InvariantFunction f;
  for (size_t l = 0; l < reference.size(); ++l) {
    Eigen::VectorXcd e = Eigen::EigenSolver<Eigen::MatrixXd>(reference[l].A, false).eigenvalues();
    std::vector<std::complex<double>> sorted(e.data(), e.data() + e.size());
    std::sort(sorted.begin(), sorted.end(), [](const std::complex<double>& a, const std::complex<double>& b) {
      if (std::abs(std::abs(a) - std::abs(b)) > 1e-12) return std::abs(a) > std::abs(b);
      return a.imag() > b.imag();
    });
    eigenvalues.push_back(Eigen::Map<Eigen::VectorXcd>(sorted.data(), sorted.size()));
    const std::string mode = "mode " + std::to_string(l) + " ";
    for (size_t i = 0; i < sorted.size(); ++i) {
      for (const char* part : {"re", "im", "abs"}) {
        f.names.push_back(mode + "eig " + std::to_string(i) + " " + part);
      }
    }
    const AffineStateSpace& model = reference[l];
    for (int k = 0; k < markov_count; ++k) {
      for (int r = 0; r < model.output_dim(); ++r) {
        for (int c = 0; c < model.output_dim(); ++c) {
          f.names.push_back(mode + "CA^kK[" + std::to_string(k) + "](" + std::to_string(r) + "," +
                            std::to_string(c) + ")");
        }
      }
    }
    if (with_steady_output) {
      for (int r = 0; r < model.output_dim(); ++r) {
        f.names.push_back(mode + "steady output " + std::to_string(r));
      }
    }
  }
  const int count = static_cast<int>(f.names.size());
  f.evaluate = [eigenvalues, markov_count, with_steady_output, count](
                   const std::vector<AffineStateSpace>& models) {
    Eigen::VectorXd out(count);
    int i = 0;
    for (size_t l = 0; l < models.size(); ++l) {
      const Eigen::VectorXcd e = MatchedEigenvalues(models[l].A, eigenvalues[l]);
      for (int j = 0; j < e.size(); ++j) {
        out(i++) = e(j).real();
        out(i++) = e(j).imag();
        out(i++) = std::abs(e(j));
      }
      const Eigen::MatrixXd markov = MarkovParameters(models[l].A, models[l].C, models[l].K, markov_count);
      for (int r = 0; r < markov.rows(); ++r) {
        for (int c = 0; c < markov.cols(); ++c) out(i++) = markov(r, c);
      }
      if (with_steady_output) {
        const Eigen::VectorXd steady = SteadyOutput(models[l]);
        for (int r = 0; r < steady.size(); ++r) out(i++) = steady(r);
      }
    }
    CHECK_EQ(i, count);
    return out;
  };
  return f;
}

bool ParameterCovarianceOptions::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  if (!(min_reciprocal_condition_number > 0.0 && min_reciprocal_condition_number < 1.0)) {
    return InvalidOption(error, "min_reciprocal_condition_number must lie in (0, 1)");
  }
  if (!(difference_step > 0.0 && difference_step < 1e-2)) {
    return InvalidOption(error, "difference_step must lie in (0, 1e-2)");
  }
  return true;
}

Status EstimateInvariantCovariance(const std::vector<PemSegment>& segments,
                                   const std::vector<AffineStateSpace>& models,
                                   const std::vector<Eigen::VectorXd>& x0,
                                   const InvariantFunction& invariants,
                                   const ParameterCovarianceOptions& options,
                                   InvariantCovariance* result) {
  CHECK(result != nullptr);
  const auto start = std::chrono::steady_clock::now();
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("ParameterCovarianceOptions: " + error);
  SLDS_RETURN_IF_ERROR(CheckInputs(segments, models, x0));
  std::vector<ModeBlocks> flat;
  std::vector<Eigen::MatrixXd> L_inverse;
  int gauge = 0;
  for (size_t l = 0; l < models.size(); ++l) {
    flat.push_back(Flatten(models[l], options.estimate_b));
    Eigen::LLT<Eigen::MatrixXd> llt(models[l].R);
    if (llt.info() != Eigen::Success) {
      return Status::Error("mode " + std::to_string(l) + ": R is not positive definite");
    }
    L_inverse.push_back(llt.matrixL().solve(
        Eigen::MatrixXd::Identity(models[l].output_dim(), models[l].output_dim())));
    const int n = models[l].state_dim(), m = models[l].output_dim();
    gauge += n * n + (options.estimate_b ? std::max(0, n - m) : 0);
  }
  std::vector<std::vector<double>> x0_blocks;
  for (const Eigen::VectorXd& x : x0) x0_blocks.emplace_back(x.data(), x.data() + x.size());

  ceres::Problem::Options problem_options;
  ceres::Problem problem(problem_options);
  InvariantCovariance out;
  for (size_t s = 0; s < segments.size(); ++s) {
    const PemSegment& segment = segments[s];
    const int l = segment.mode;
    auto* cost = new ceres::DynamicAutoDiffCostFunction<WhitenedResidual, 8>(
        new WhitenedResidual(segment.y, segment.u, models[l], options.estimate_b, L_inverse[l]));
    std::vector<double*> blocks;
    for (std::vector<double>& block : flat[l].blocks) {
      cost->AddParameterBlock(static_cast<int>(block.size()));
      blocks.push_back(block.data());
    }
    cost->AddParameterBlock(static_cast<int>(x0_blocks[s].size()));
    blocks.push_back(x0_blocks[s].data());
    const int residuals = static_cast<int>(segment.y.size());
    cost->SetNumResiduals(residuals);
    out.residuals += residuals;
    problem.AddResidualBlock(cost, nullptr, blocks);
  }
  std::vector<const double*> model_blocks;
  for (ModeBlocks& mode : flat) {
    for (std::vector<double>& block : mode.blocks) {
      if (problem.HasParameterBlock(block.data())) model_blocks.push_back(block.data());
    }
  }
  if (model_blocks.size() != flat.size() * flat[0].blocks.size()) {
    return Status::Error("every mode needs at least one segment");
  }
  out.parameters = problem.NumParameters();
  out.gauge_dimension = gauge;

  ceres::Covariance::Options covariance_options;
  covariance_options.algorithm_type = ceres::DENSE_SVD;
  covariance_options.null_space_rank = gauge;
  covariance_options.min_reciprocal_condition_number = options.min_reciprocal_condition_number;
  covariance_options.apply_loss_function = false;
  ceres::Covariance covariance(covariance_options);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (size_t i = 0; i < model_blocks.size(); ++i) {
    for (size_t j = i; j < model_blocks.size(); ++j) pairs.push_back({model_blocks[i], model_blocks[j]});
  }
  if (!covariance.Compute(pairs, &problem)) {
    return Status::Error("parameter covariance: J'J is singular beyond the " + std::to_string(gauge) +
                         " gauge directions (a parameter the data do not determine)");
  }
  int total = 0;
  for (const double* block : model_blocks) total += problem.ParameterBlockSize(block);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> theta_cov(total, total);
  if (!covariance.GetCovarianceMatrix(model_blocks, theta_cov.data())) {
    return Status::Error("parameter covariance: Ceres could not return the covariance");
  }
  out.names = invariants.names;
  out.values = invariants.evaluate(models);
  const Eigen::MatrixXd F = InvariantJacobian(models, options.estimate_b, flat, invariants,
                                              options.difference_step, static_cast<int>(out.values.size()));
  out.covariance = F * theta_cov * F.transpose();
  out.covariance = 0.5 * (out.covariance + out.covariance.transpose());
  out.sd = out.covariance.diagonal().cwiseMax(0.0).cwiseSqrt();
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  *result = std::move(out);
  return Status::Ok();
}

bool BootstrapOptions::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  if (replicates < 2) return InvalidOption(error, "replicates must be >= 2");
  return true;
}

Status ParametricBootstrap(const std::vector<PemSegment>& segments,
                           const std::vector<AffineStateSpace>& models,
                           const std::vector<Eigen::VectorXd>& x0,
                           const InvariantFunction& invariants, const IdentifyFunction& identify,
                           const BootstrapOptions& options, BootstrapResult* result) {
  CHECK(result != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("BootstrapOptions: " + error);
  SLDS_RETURN_IF_ERROR(CheckInputs(segments, models, x0));
  std::mt19937_64 generator(options.seed);
  std::vector<Eigen::VectorXd> values;
  BootstrapResult out;
  for (int r = 0; r < options.replicates; ++r) {
    std::vector<PemSegment> simulated = segments;
    for (size_t s = 0; s < segments.size(); ++s) {
      simulated[s].y = SimulateWithInnovations(models[segments[s].mode], x0[s],
                                               static_cast<int>(segments[s].y.cols()), &generator,
                                               segments[s].u);
    }
    std::vector<AffineStateSpace> estimate;
    bool same_shape = true;
    const bool identified = identify(simulated, &estimate).ok();
    for (size_t l = 0; identified && l < estimate.size() && l < models.size(); ++l) {
      // The invariants match eigenvalues one to one: a replicate identified at another
      // order (or output count) is a failed identification, not a crash.
      same_shape = same_shape && estimate[l].state_dim() == models[l].state_dim() &&
                   estimate[l].output_dim() == models[l].output_dim();
    }
    if (!identified || estimate.size() != models.size() || !same_shape) {
      ++out.failed;
      continue;
    }
    values.push_back(invariants.evaluate(estimate));
  }
  if (values.size() < 2) {
    return Status::Error("parametric bootstrap: " + std::to_string(out.failed) + " of " +
                         std::to_string(options.replicates) + " identifications failed");
  }
  out.replicates.resize(values[0].size(), values.size());
  for (size_t r = 0; r < values.size(); ++r) out.replicates.col(r) = values[r];
  out.mean = out.replicates.rowwise().mean();
  const Eigen::MatrixXd centred = out.replicates.colwise() - out.mean;
  out.sd = (centred.array().square().rowwise().sum() / (values.size() - 1.0)).sqrt().matrix();
  out.robust_sd.resize(out.mean.size());
  Eigen::VectorXd median(out.mean.size());
  for (int i = 0; i < out.mean.size(); ++i) {
    std::vector<double> row;
    for (int r = 0; r < out.replicates.cols(); ++r) row.push_back(out.replicates(i, r));
    std::sort(row.begin(), row.end());
    auto quantile = [&](double q) {
      const double position = q * (row.size() - 1);
      const size_t below = static_cast<size_t>(position);
      const size_t above = std::min(below + 1, row.size() - 1);
      return row[below] + (position - below) * (row[above] - row[below]);
    };
    out.robust_sd(i) = (quantile(0.75) - quantile(0.25)) / 1.3489795003921634;
    median(i) = quantile(0.5);
  }
  std::vector<int> inliers;
  for (int r = 0; r < out.replicates.cols(); ++r) {
    const Eigen::ArrayXd distance = (out.replicates.col(r) - median).array().abs();
    const bool outlier = (distance > 5.0 * out.robust_sd.array() && out.robust_sd.array() > 0.0).any();
    if (outlier) ++out.outliers;
    else inliers.push_back(r);
  }
  out.inlier_sd = out.sd;
  if (inliers.size() >= 2) {
    Eigen::MatrixXd kept(out.replicates.rows(), inliers.size());
    for (size_t r = 0; r < inliers.size(); ++r) kept.col(r) = out.replicates.col(inliers[r]);
    const Eigen::MatrixXd centred_kept = kept.colwise() - kept.rowwise().mean();
    out.inlier_sd = (centred_kept.array().square().rowwise().sum() / (inliers.size() - 1.0)).sqrt().matrix();
  }
  *result = std::move(out);
  return Status::Ok();
}

}  // namespace slds
