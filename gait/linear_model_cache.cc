// LinearModelCache and stage 3 of LearnGaitModel, the single linear model.
#include "slds/gait/linear_model_cache.h"

#include <sstream>

#include <glog/logging.h>

#include "slds/estimation/prediction_error.h"
#include "slds/estimation/subspace_identification.h"
#include "slds/gait/internal/gait_learning_stages.h"

namespace slds {
namespace {

std::vector<PemSegment> ClipSegmentsForPem(const std::vector<Eigen::MatrixXd>& y) {
  std::vector<PemSegment> segments;
  for (const Eigen::MatrixXd& clip : y) segments.push_back({clip, Eigen::MatrixXd(), 0});
  return segments;
}

// Stage 3 computed: subspace identification then prediction-error refinement.
Status LearnLinearGaitModelUncached(const std::vector<Eigen::MatrixXd>& y, const SubspaceOptions& subspace,
                                    const GaitLearnOptions& options, std::vector<AffineStateSpace>* models,
                                    std::vector<Eigen::VectorXd>* x0, GaitLearnSummary* result) {
  SubspaceResult linear;
  SLDS_RETURN_IF_ERROR(IdentifySubspace(y, {}, subspace, &linear).WithContext("linear model"));
  *models = {linear.model};
  *x0 = linear.initial_states;
  const std::vector<PemSegment> clip_segments = ClipSegmentsForPem(y);
  if (!options.refine) {
    SLDS_RETURN_IF_ERROR(PredictionErrorCost(clip_segments, *models, &result->linear_cost_initial, x0));
    result->linear_cost_final = result->linear_cost_initial;
    return Status::Ok();
  }
  PredictionErrorOptions pem;
  pem.max_iterations = options.max_iterations;
  pem.log_progress = options.log_progress;
  pem.num_threads = options.num_threads;
  pem.jacobian = options.jacobian;
  PredictionErrorSummary refined;
  SLDS_RETURN_IF_ERROR(RefinePredictionError(clip_segments, pem, models, x0, &refined)
                           .WithContext("linear model, refinement"));
  result->linear_cost_initial = refined.initial_cost;
  result->linear_cost_final = refined.final_cost;
  result->ceres_iterations += refined.iterations;
  return Status::Ok();
}

// What reaches stage 3 besides the data (the LinearModelCache key).
std::string LinearStageKey(const SubspaceOptions& subspace, const GaitLearnOptions& options) {
  std::ostringstream key;
  key << "q " << options.pca_components << " n " << subspace.order << " i " << subspace.block_rows
      << " stable " << subspace.enforce_stability << " refine " << options.refine << " iterations "
      << options.max_iterations << " jacobian " << static_cast<int>(options.jacobian);
  return key.str();
}

}  // namespace

// Equal shapes and entries, clip by clip.
static bool SameComponents(const std::vector<Eigen::MatrixXd>& a, const std::vector<Eigen::MatrixXd>& b) {
  if (a.size() != b.size()) return false;
  for (size_t c = 0; c < a.size(); ++c) {
    if (a[c].rows() != b[c].rows() || a[c].cols() != b[c].cols() || a[c] != b[c]) return false;
  }
  return true;
}

const LinearModelCache::Entry* LinearModelCache::Lookup(const std::string& key,
                                                        const std::vector<Eigen::MatrixXd>& y) const {
  for (const Entry& stored : entries_) {
    if (stored.key == key && SameComponents(stored.y, y)) return &stored;
  }
  return nullptr;
}

bool LinearModelCache::Find(const std::string& key, const std::vector<Eigen::MatrixXd>& y,
                            Result* result) const {
  CHECK(result != nullptr);
  std::lock_guard<std::mutex> lock(mutex_);
  const Entry* stored = Lookup(key, y);
  if (stored == nullptr) {
    ++misses_;
    return false;
  }
  *result = stored->result;
  ++hits_;
  return true;
}

void LinearModelCache::Store(const std::string& key, const std::vector<Eigen::MatrixXd>& y,
                             Result result) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (Lookup(key, y) != nullptr) return;  // stored meanwhile by a concurrent learner; equal
  entries_.push_back({key, y, std::move(result)});
}

int LinearModelCache::hits() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return hits_;
}

int LinearModelCache::misses() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return misses_;
}

namespace gait_internal {

// Mean one-step predictor state of the linear model over every clip.
Eigen::VectorXd MeanLinearState(const AffineStateSpace& model, const std::vector<Eigen::MatrixXd>& y,
                                const std::vector<Eigen::VectorXd>& x0) {
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(model.state_dim());
  double count = 0.0;
  for (size_t c = 0; c < y.size(); ++c) {
    const Prediction filtered = Predict(model, y[c], x0[c]);
    sum += filtered.states.leftCols(y[c].cols()).rowwise().sum();
    count += static_cast<double>(y[c].cols());
  }
  return count > 0 ? Eigen::VectorXd(sum / count) : sum;
}

// Stage 3: the single linear model on whole clips, subspace identification then
// prediction-error refinement; *x0 receives each clip's initial state.
Status LearnLinearGaitModel(const std::vector<Eigen::MatrixXd>& y, const SubspaceOptions& subspace,
                            const GaitLearnOptions& options, std::vector<AffineStateSpace>* models,
                            std::vector<Eigen::VectorXd>* x0, GaitLearnSummary* result,
                            LinearModelCache* cache) {
  LinearModelCache::Result cached;
  const std::string key = cache != nullptr ? LinearStageKey(subspace, options) : std::string();
  if (cache != nullptr && cache->Find(key, y, &cached)) {
    *models = {cached.model};
    *x0 = cached.x0;
    result->linear_cost_initial = cached.cost_initial;
    result->linear_cost_final = cached.cost_final;
    result->ceres_iterations += cached.ceres_iterations;
    result->linear_model_cached = true;
    return Status::Ok();
  }
  const int iterations_before = result->ceres_iterations;
  SLDS_RETURN_IF_ERROR(LearnLinearGaitModelUncached(y, subspace, options, models, x0, result));
  if (cache != nullptr) {
    cached.model = (*models)[0];
    cached.x0 = *x0;
    cached.cost_initial = result->linear_cost_initial;
    cached.cost_final = result->linear_cost_final;
    cached.ceres_iterations = result->ceres_iterations - iterations_before;
    cache->Store(key, y, std::move(cached));
  }
  return Status::Ok();
}

}  // namespace gait_internal
}  // namespace slds
