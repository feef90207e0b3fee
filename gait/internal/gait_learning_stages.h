// Internal to the gait layer (not installed): the stages of LearnGaitModel
// (gait/gait_learning.h) that live in separate files, declared for one another.
//   gait_learning.cc       stages 1-2 and 6 (segments, PCA, records; assembly)
//   linear_model_cache.cc  stage 3 (the linear model and its cache)
//   mode_learning.cc       stages 4-5 (switching modes, banks, reset maps)
#ifndef SLDS_GAIT_INTERNAL_GAIT_LEARNING_STAGES_H_
#define SLDS_GAIT_INTERNAL_GAIT_LEARNING_STAGES_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "slds/estimation/prediction_error.h"
#include "slds/estimation/subspace_identification.h"
#include "slds/estimation/switching_autoregressive.h"
#include "slds/estimation/switching_refinement.h"
#include "slds/gait/gait_learning.h"
#include "slds/models/affine_state_space.h"
#include "slds/models/switching_system.h"

namespace slds {
namespace gait_internal {

// A run of consecutive segments of one clip, usable in the joint problem.
struct Run {
  int clip = 0;
  int begin = 0;              // first frame
  int end = 0;                // one past the last frame
  int first_segment = 0;      // index into the clip's segments
  int segments = 0;
};

// Maximal runs of segments that are long enough and whose modes follow the cyclic
// order (a missed contact breaks the order; such segments are left out).
std::vector<Run> CyclicRuns(const std::vector<ClipSegmentation>& segmentations,
                            const std::vector<int>& frames, int num_modes, int min_length);

// The segments of each record, in order, with their cyclic modes.
std::vector<std::vector<PemSegment>> RecordSegments(const std::vector<SwitchedRecord>& records,
                                                    int num_modes);

// Stage 3: the single linear model on whole clips, subspace identification then
// prediction-error refinement; *x0 receives each clip's initial state.
Status LearnLinearGaitModel(const std::vector<Eigen::MatrixXd>& y, const SubspaceOptions& subspace,
                            const GaitLearnOptions& options, std::vector<AffineStateSpace>* models,
                            std::vector<Eigen::VectorXd>* x0, GaitLearnSummary* result,
                            LinearModelCache* cache);

// Mean one-step predictor state of the linear model over every clip.
Eigen::VectorXd MeanLinearState(const AffineStateSpace& model, const std::vector<Eigen::MatrixXd>& y,
                                const std::vector<Eigen::VectorXd>& x0);

// Stages 4-5 for switching VAR modes: the tie weight (given, or by nested
// cross-validation), then the fit on every clip.
Status LearnAutoregressiveModes(const std::vector<Eigen::MatrixXd>& y,
                                const std::vector<ClipSegmentation>& segmentations,
                                const std::vector<std::string>& clip_names,
                                const GaitLearnOptions& options, SwitchingSystem* system,
                                std::vector<Eigen::VectorXd>* mean_states, GaitLearnSummary* summary);

// Stages 4-5 for the paper's state-space modes (mode_learning.cc).
Status LearnStateSpaceModes(const GaitLearnOptions& options, const SubspaceOptions& subspace,
                            const std::vector<Run>& runs, int min_length,
                            const AffineStateSpace& linear_model,
                            std::vector<SwitchedRecord>* records_in, SwitchingSystem* system_out,
                            GaitLearnSummary* summary);

// Mean one-step predictor state of each mode over its records' frames, every segment
// from its least-squares initial state (the point the stability projection keeps fixed).
// Folds for nested cross-validation: by subject when the clips hold two or more, else by
// clip; *kind says which ("subject", "clip", or "none" for a single clip).
std::vector<std::vector<int>> CrossValidationFolds(const std::vector<std::string>& clip_names,
                                                   std::string* kind);

// Fits switching VAR modes at one tie weight and makes the cycle stable.
Status FitStableAutoregressive(const std::vector<SwitchedSeries>& series, int num_modes, int order,
                               double tie_weight, const GaitLearnOptions& options,
                               SwitchingSystem* system);

std::vector<Eigen::VectorXd> MeanFilteredStates(const SwitchingSystem& system,
                                                const std::vector<SwitchedRecord>& records);

}  // namespace gait_internal
}  // namespace slds

#endif  // SLDS_GAIT_INTERNAL_GAIT_LEARNING_STAGES_H_
