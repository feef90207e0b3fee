// Internal to estimation/ (not installed): what prediction_error.cc needs of
// segment_residuals.cc, the residual functors' file.
#ifndef SLDS_ESTIMATION_INTERNAL_PREDICTION_ERROR_INTERNAL_H_
#define SLDS_ESTIMATION_INTERNAL_PREDICTION_ERROR_INTERNAL_H_

#include <vector>

#include <Eigen/Core>

#include "slds/estimation/prediction_error.h"
#include "slds/models/affine_state_space.h"

namespace slds {
namespace pem_internal {

// Data cost of the options' criterion for given x0 (the one-step cost through Predict,
// the multi-step one through the residual functor evaluated on doubles).
double DataCost(const std::vector<PemSegment>& segments,
                const std::vector<AffineStateSpace>& models,
                const std::vector<Eigen::VectorXd>& x0, const PredictionErrorOptions& options);

// Frees the calling thread's Jacobian copies kept between evaluations of the Gram-compressed
// segment blocks (segment_residuals.cc); called when a refinement ends.
void ReleaseGramScratch();

}  // namespace pem_internal
}  // namespace slds

#endif  // SLDS_ESTIMATION_INTERNAL_PREDICTION_ERROR_INTERNAL_H_
