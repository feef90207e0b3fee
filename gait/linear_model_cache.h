// A memo of the gait learning's stage 3, the single linear model (gait/gait_learning.h).
//
// A memo of stage 3, the single linear model (subspace identification and its
// prediction-error refinement, most of the learning time), for sweeps that learn many
// models from the same clips: ablation variants that change only the switching model,
// its stability bound or the evaluation share one linear model per training set. An
// entry is reused only for the same PCA components of the training clips (compared
// exactly, not by a hash) and the same options that reach stage 3 (pca_components,
// state_dim, block_rows, refine, max_iterations, jacobian); the computation is
// deterministic, so a model learned through the cache equals one learned without it, bit
// for bit (tests/gait_pipeline_test.cc). Thread-safe: concurrent learners may share one
// cache (two that miss the same entry at once both compute it; the first stored wins,
// and both are equal). Entries live as long as the cache (about 8 q T bytes each).
//
//   slds::LinearModelCache cache;
//   for (const slds::GaitLearnOptions& variant : variants) {
//     SLDS_RETURN_IF_ERROR(slds::LearnGaitModel(clips, variant, &model, &summary, &cache));
//   }
#ifndef SLDS_GAIT_LINEAR_MODEL_CACHE_H_
#define SLDS_GAIT_LINEAR_MODEL_CACHE_H_

#include <mutex>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/models/affine_state_space.h"

namespace slds {

class LinearModelCache {
 public:
  // What stage 3 learned.
  struct Result {
    AffineStateSpace model;                // refined, before the cycle-stability contraction
    std::vector<Eigen::VectorXd> x0;       // per clip
    double cost_initial = 0.0, cost_final = 0.0;
    int ceres_iterations = 0;
  };
  // The result stored for key (the stage-3 options) and y (the PCA components), or false.
  bool Find(const std::string& key, const std::vector<Eigen::MatrixXd>& y, Result* result) const;
  void Store(const std::string& key, const std::vector<Eigen::MatrixXd>& y, Result result);
  int hits() const;
  int misses() const;

 private:
  struct Entry {
    std::string key;
    std::vector<Eigen::MatrixXd> y;
    Result result;
  };
  // The stored entry for key and y, or nullptr; the mutex held.
  const Entry* Lookup(const std::string& key, const std::vector<Eigen::MatrixXd>& y) const;

  mutable std::mutex mutex_;
  std::vector<Entry> entries_;
  mutable int hits_ = 0, misses_ = 0;
};

}  // namespace slds

#endif  // SLDS_GAIT_LINEAR_MODEL_CACHE_H_
