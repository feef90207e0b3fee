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
//   contact fraction: contact frames / frames
//   skate ratio:  the share of frames in which some foot joint (ankle = end of the
//                tibia, toe tip = end of the toes, either foot) is below skate_height_m
//                above the floor and moves horizontally faster than skate_speed_mps:
//                the foot-skating ratio of motion-generation papers (Karunratanakul et
//                al. 2023, "Guided Motion Diffusion", ICCV: a foot below 5 cm that
//                slides more than 2.5 cm per frame at 20 fps, i.e. 0.5 m/s)
//   foot speed:   the 3-D speed (central differences) of the four foot points over
//                every frame; its 99th percentile and maximum (pops: a foot jumping
//                to or from a plant shows as a maximum far above the training clips')
//   landing ankle: mean height of the ankle (end of the tibia) above the floor at the
//                heel strikes of the kinematic contact reference (mocap/
//                contact_reference.h, default options); NaN without heel strikes
//
// Gait statistics (ComputeGaitStatistics): heel strikes of the kinematic contact
// reference (mocap/contact_reference.h, both feet); step time = mean time between
// consecutive heel strikes, step length = mean horizontal distance between the two
// ankles at a heel strike, speed = the root's horizontal path length over the
// duration; per channel (every non-root channel) the mean and range (max - min).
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
#include <vector>

#include <Eigen/Core>

#include "slds/base/status.h"
#include "slds/mocap/contact_reference.h"
#include "slds/mocap/kinematics.h"
#include "slds/mocap/motion.h"
#include "slds/mocap/skeleton.h"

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
  // Skate ratio (above).
  double skate_height_m = 0.05;
  double skate_speed_mps = 0.5;
  std::string left_ankle_bone = "ltibia";
  std::string right_ankle_bone = "rtibia";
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
  double contact_fraction = 0.0;     // contact_frames / frames
  double skate_ratio = 0.0;          // share of frames with a skating foot joint
  double foot_speed_p99_mps = 0.0;   // 3-D speed of the four foot points, every frame
  double foot_speed_max_mps = 0.0;
  int heel_strikes = 0;              // of the contact reference
  double landing_ankle_height_m = 0.0;  // mean at the heel strikes; NaN without any
  // "skating 0.051 m/s (p95 0.160), penetration mean 0.0012 m max 0.0100 m, 310 contact
  // frames of 316"
  std::string BriefReport() const;
};

Status ComputeRealism(const Skeleton& skeleton, const JointPositions& joints,
                      double sample_rate_hz, const RealismOptions& options,
                      RealismSummary* summary);
Status ComputeRealism(const Skeleton& skeleton, const Motion& motion,
                      const RealismOptions& options, RealismSummary* summary);

struct GaitStatistics {
  int heel_strikes = 0;
  double step_time_s = 0.0;     // NaN with fewer than 2 heel strikes
  double step_length_m = 0.0;   // NaN without heel strikes
  double speed_mps = 0.0;
  std::vector<std::string> channel_names;  // non-root channels
  Eigen::VectorXd channel_mean;            // degrees
  Eigen::VectorXd channel_range;
  // "6 heel strikes: step 0.55 s, 0.68 m, speed 1.24 m/s"
  std::string BriefReport() const;
};

// reference_options names the feet (mocap/skeleton_map.h ApplySkeletonMap); CMU's by default.
Status ComputeGaitStatistics(const Skeleton& skeleton, const Motion& motion,
                             GaitStatistics* statistics,
                             const ContactReferenceOptions& reference_options = ContactReferenceOptions());

}  // namespace slds

#endif  // SLDS_MOCAP_REALISM_H_
