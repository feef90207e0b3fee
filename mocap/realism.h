// Realism of a motion from its kinematics: foot skating and ground penetration, for
// any motion on an Acclaim skeleton (captured or synthesized), so both can be compared.
//
// Foot points: for each foot the ball (end of lfoot / rfoot) and the toe tip (end of
// ltoes / rtoes). At frame t the support point is the lowest of the four.
//
// Floor: a plane y = f0 + f1 x + f2 z. By default it is fitted (least squares, QR) to
// the support point of every frame where it is slow (3-D speed below floor_speed_mps,
// i.e. standing on the floor), tilting only along the horizontal principal directions
// those points span by at least min_floor_span_m; or it is given (fit_floor = false),
// e.g. the floor of the clip a model was learned from.
//
//   contact:     the support point is less than contact_height_m above the floor
//   skating:     mean over contact frames of the support point's horizontal (x, z)
//                speed, m/s (central differences); also the 95th percentile
//   penetration: per frame, depth of the support point below the floor,
//                max(0, floor(x, z) - y); mean over all frames and max, m
//
// Only the lowest point counts because a swinging toe passes 1-2 cm above the floor
// (subject 35 in 35_01), as low as a standing one: a height threshold per foot would
// call mid-swing a contact and report 4 m/s of skating on captured walking.
//
//   slds::RealismSummary summary;
//   SLDS_RETURN_IF_ERROR(slds::ComputeRealism(skeleton, motion, slds::RealismOptions(),
//                                             &summary));
//   std::cout << summary.BriefReport() << "\n";
#ifndef SLDS_MOCAP_REALISM_H_
#define SLDS_MOCAP_REALISM_H_

#include <string>

#include <Eigen/Core>

#include "slds/mocap/kinematics.h"
#include "slds/mocap/motion.h"
#include "slds/mocap/skeleton.h"
#include "slds/models/status.h"

namespace slds {

struct RealismOptions {
  std::string left_ball_bone = "lfoot";   // Its end is the ball of the foot.
  std::string left_toe_bone = "ltoes";    // Its end is the toe tip.
  std::string right_ball_bone = "rfoot";
  std::string right_toe_bone = "rtoes";
  bool fit_floor = true;
  Eigen::Vector3d floor = Eigen::Vector3d::Zero();  // (f0, f1, f2) when !fit_floor.
  double floor_speed_mps = 0.3;
  // The floor tilts only along horizontal directions in which the standing points have
  // a standard deviation of at least this (m); across a straight walk it stays level.
  double min_floor_span_m = 0.25;
  double contact_height_m = 0.02;
  bool IsValid(std::string* error) const;
};

struct RealismSummary {
  Eigen::Vector3d floor = Eigen::Vector3d::Zero();  // The plane used.
  int frames = 0;
  int contact_frames = 0;            // Frames with the support point on the floor.
  double skating_mean_mps = 0.0;
  double skating_p95_mps = 0.0;
  double penetration_mean_m = 0.0;
  double penetration_max_m = 0.0;
  // "skating 0.051 m/s (p95 0.160), penetration mean 0.0012 m max 0.0100 m, 310 contact
  // frames of 316"
  std::string BriefReport() const;
};

Status ComputeRealism(const Skeleton& skeleton, const JointPositions& joints,
                      double sample_rate_hz, const RealismOptions& options,
                      RealismSummary* summary);
Status ComputeRealism(const Skeleton& skeleton, const Motion& motion,
                      const RealismOptions& options, RealismSummary* summary);

}  // namespace slds

#endif  // SLDS_MOCAP_REALISM_H_
