#include "slds/gait/foot_planting.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <glog/logging.h>

#include "slds/base/option_checks.h"
#include "slds/base/string_printf.h"
#include "slds/gait/root_motion.h"
#include "slds/mocap/kinematics.h"

namespace slds {
namespace {

struct Plant {
  int begin = 0, end = 0;  // contact frames [begin, end)
  int blend_in = 0, blend_out = 0;  // ramp frames before and after
  bool has_target = false;
  bool own = false;        // the raw foot already stands: left alone
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
};

// Smooth ramp 0 -> 1 for s in [0, 1].
double SmoothStep(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

// Runs of true of one mask row, at least min_length long.
std::vector<Plant> Runs(const ContactMask& mask, int row, int min_length) {
  std::vector<Plant> runs;
  for (const std::pair<int, int>& run : ContactRuns(mask, row, min_length)) {
    Plant plant;
    plant.begin = run.first;
    plant.end = run.second;
    runs.push_back(plant);
  }
  return runs;
}

// Weight of plant p at frame t (1 inside, ramps over its blend frames outside; 0 for
// a plant left alone).
double PlantWeight(const Plant& p, int t) {
  if (p.own) return 0.0;
  if (t >= p.begin && t < p.end) return 1.0;
  const int blend = t < p.begin ? p.blend_in : p.blend_out;
  const int distance = t < p.begin ? p.begin - t : t - p.end + 1;
  return distance > blend ? 0.0 : SmoothStep(1.0 - static_cast<double>(distance) / (blend + 1));
}

double FloorAt(const Eigen::Vector3d& floor, const Eigen::Vector3d& p) {
  return floor[0] + floor[1] * p[0] + floor[2] * p[2];
}

// The solver's view of the skeleton: which channels it may change and their weights.
struct Unknowns {
  std::vector<int> channels;   // root tx, ty, tz first, then leg rotation dofs
  std::vector<int> leg;        // per unknown: -1 root, 0 left leg, 1 right leg
  std::vector<int> bone;       // per unknown: its bone and the dof's place in the bone
  std::vector<int> dof;
  Eigen::VectorXd weights;
  int ball[2] = {-1, -1};
  int toe[2] = {-1, -1};
};

Status FindUnknowns(const Skeleton& skeleton, const FootPlantingOptions& options, Unknowns* unknowns) {
  std::vector<int> offsets(skeleton.num_bones());
  int channel = 0;
  for (int b = 0; b < skeleton.num_bones(); ++b) {
    offsets[b] = channel;
    channel += static_cast<int>(skeleton.bones[b].dofs.size());
  }
  Unknowns result;
  const Bone& root = skeleton.bones[0];
  for (int axis = 0; axis < 3; ++axis) {
    for (size_t i = 0; i < root.dofs.size(); ++i) {
      if (!IsRotation(root.dofs[i]) && DofAxis(root.dofs[i]) == axis) {
        result.channels.push_back(offsets[0] + static_cast<int>(i));
        result.leg.push_back(-1);
        result.bone.push_back(0);
        result.dof.push_back(static_cast<int>(i));
      }
    }
  }
  if (result.channels.size() != 3) return Status::Error("foot planting: the root needs tx, ty and tz");
  std::vector<double> weights(3, options.root_weight);
  const std::vector<std::string>* legs[2] = {&options.left_leg_bones, &options.right_leg_bones};
  for (int f = 0; f < 2; ++f) {
    for (const std::string& name : *legs[f]) {
      const int b = skeleton.BoneIndex(name);
      if (b < 0) return Status::Error("foot planting: the skeleton has no bone '" + name + "'");
      for (size_t i = 0; i < skeleton.bones[b].dofs.size(); ++i) {
        if (!IsRotation(skeleton.bones[b].dofs[i])) continue;
        result.channels.push_back(offsets[b] + static_cast<int>(i));
        result.leg.push_back(f);
        result.bone.push_back(b);
        result.dof.push_back(static_cast<int>(i));
        weights.push_back(1.0);
      }
    }
  }
  result.weights = Eigen::Map<Eigen::VectorXd>(weights.data(), weights.size());
  const std::string* balls[2] = {&options.left_ball_bone, &options.right_ball_bone};
  const std::string* toes[2] = {&options.left_toe_bone, &options.right_toe_bone};
  for (int f = 0; f < 2; ++f) {
    result.ball[f] = skeleton.BoneIndex(*balls[f]);
    result.toe[f] = skeleton.BoneIndex(*toes[f]);
    if (result.ball[f] < 0 || result.toe[f] < 0) {
      return Status::Error("foot planting: the skeleton has no bone '" +
                           (result.ball[f] < 0 ? *balls[f] : *toes[f]) + "'");
    }
  }
  *unknowns = std::move(result);
  return Status::Ok();
}

// A point of a foot held at a target: all three coordinates, or only the height.
struct Constraint {
  int foot = 0;
  int bone = 0;
  bool vertical = false;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
};

int Rows(const std::vector<Constraint>& constraints) {
  int rows = 0;
  for (const Constraint& c : constraints) rows += c.vertical ? 1 : 3;
  return rows;
}

// The constrained coordinates of a pose, stacked, and their targets.
Eigen::VectorXd Evaluate(const Skeleton& skeleton, const Eigen::VectorXd& channels,
                         const std::vector<Constraint>& constraints, Pose* pose,
                         Eigen::VectorXd* targets) {
  ComputePose(skeleton, channels, pose);
  Eigen::VectorXd g(Rows(constraints));
  if (targets != nullptr) targets->resize(g.size());
  int row = 0;
  for (const Constraint& c : constraints) {
    const Eigen::Vector3d& p = pose->end[c.bone];
    if (c.vertical) {
      g[row] = p[1];
      if (targets != nullptr) (*targets)[row] = c.target[1];
      row += 1;
    } else {
      g.segment<3>(row) = p;
      if (targets != nullptr) targets->segment<3>(row) = c.target;
      row += 3;
    }
  }
  return g;
}

// d(end of bone `point`) / d(dof `i` of bone b) in metres per degree, at the pose:
// w x (p - start_b) with w = R_parent C (R_last ... R_{i+1}) e_axis(i) the dof's world
// axis (the dofs after it in the bone's order act before it in the world), zero when
// the point is not below b.
Eigen::Vector3d RotationColumn(const Skeleton& skeleton, const Pose& pose,
                               const Eigen::VectorXd& channels, int b, int i, int first_channel,
                               int point) {
  int up = point;
  while (up >= 0 && up != b) up = skeleton.bones[up].parent;
  if (up != b) return Eigen::Vector3d::Zero();
  const Bone& bone = skeleton.bones[b];
  Eigen::Matrix3d after = Eigen::Matrix3d::Identity();
  for (size_t j = i + 1; j < bone.dofs.size(); ++j) {
    if (IsRotation(bone.dofs[j])) {
      after = AxisRotation(DofAxis(bone.dofs[j]), channels[first_channel + j] * M_PI / 180.0) * after;
    }
  }
  const Eigen::Matrix3d parent = bone.parent < 0 ? Eigen::Matrix3d::Identity() : pose.rotation[bone.parent];
  const Eigen::Vector3d start = bone.parent < 0 ? pose.end[b] : pose.end[bone.parent];
  const Eigen::Vector3d w = parent * EulerRotation(bone.axis, bone.axis_order) * after *
                            Eigen::Vector3d::Unit(DofAxis(bone.dofs[i]));
  return (M_PI / 180.0) * w.cross(pose.end[point] - start);
}

// Solves one frame (see the header): the weighted least change of the free unknowns
// (the root only when free_root; a leg only when one of its foot points is
// constrained) that meets the constraints. Returns the final constraint error.
double SolveFrame(const Skeleton& skeleton, const Unknowns& unknowns,
                  const std::vector<Constraint>& constraints, bool free_root,
                  const FootPlantingOptions& options, Eigen::VectorXd* channels) {
  if (constraints.empty()) return 0.0;
  bool leg_used[2] = {false, false};
  for (const Constraint& c : constraints) leg_used[c.foot] = true;
  std::vector<int> free;
  for (size_t j = 0; j < unknowns.channels.size(); ++j) {
    const int leg = unknowns.leg[j];
    if ((leg < 0 && free_root) || (leg >= 0 && leg_used[leg])) free.push_back(static_cast<int>(j));
  }
  const int k = static_cast<int>(free.size());
  Eigen::VectorXd z_ref(k), inverse_weight(k);
  for (int i = 0; i < k; ++i) {
    z_ref[i] = (*channels)[unknowns.channels[free[i]]];
    inverse_weight[i] = 1.0 / unknowns.weights[free[i]];
  }
  Eigen::VectorXd z = z_ref, q;
  Pose pose, moved_pose;
  Eigen::VectorXd g = Evaluate(skeleton, *channels, constraints, &pose, &q);
  const double scale = skeleton.MetresPerUnit();
  const double step = 1e-6;
  double error = (q - g).cwiseAbs().maxCoeff();
  double best_error = error;
  Eigen::VectorXd best = z;
  Eigen::MatrixXd J(g.size(), k);
  for (int iteration = 0; error > options.tolerance_m && iteration < options.max_iterations; ++iteration) {
    // The root translation moves every point by scale per unit; the leg angles turn
    // the points below them about their world axes (or, analytic_jacobian false, by
    // forward differences).
    for (int i = 0; i < k; ++i) {
      const int j = free[i];
      if (unknowns.leg[j] < 0) {
        int row = 0;
        for (const Constraint& c : constraints) {
          const Eigen::Vector3d column = scale * Eigen::Vector3d::Unit(j);
          if (c.vertical) {
            J(row++, i) = column[1];
          } else {
            J.block<3, 1>(row, i) = column;
            row += 3;
          }
        }
        continue;
      }
      if (!options.analytic_jacobian) {
        Eigen::VectorXd moved = *channels;
        moved[unknowns.channels[j]] += step;
        J.col(i) = (Evaluate(skeleton, moved, constraints, &moved_pose, nullptr) - g) / step;
        continue;
      }
      int row = 0;
      for (const Constraint& c : constraints) {
        const Eigen::Vector3d column =
            RotationColumn(skeleton, pose, *channels, unknowns.bone[j], unknowns.dof[j],
                           unknowns.channels[j] - unknowns.dof[j], c.bone);
        if (c.vertical) {
          J(row++, i) = column[1];
        } else {
          J.block<3, 1>(row, i) = column;
          row += 3;
        }
      }
    }
    const Eigen::MatrixXd A = J * inverse_weight.asDiagonal();
    const Eigen::VectorXd r = q - g + J * (z - z_ref);
    const Eigen::VectorXd u = Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(A).solve(r);
    // Near a straight knee the linearization is poor: no unknown moves by more than
    // max_step_deg (degrees, or ASF units for the root) per iteration.
    Eigen::VectorXd dz = z_ref + inverse_weight.asDiagonal() * u - z;
    const double largest = dz.cwiseAbs().maxCoeff();
    if (largest > options.max_step_deg) dz *= options.max_step_deg / largest;
    z += dz;
    for (int i = 0; i < k; ++i) (*channels)[unknowns.channels[free[i]]] = z[i];
    g = Evaluate(skeleton, *channels, constraints, &pose, nullptr);
    error = (q - g).cwiseAbs().maxCoeff();
    if (error < best_error) {
      best_error = error;
      best = z;
    }
  }
  // An unreachable target: the iterate that came nearest.
  for (int i = 0; i < k; ++i) (*channels)[unknowns.channels[free[i]]] = best[i];
  return best_error;
}

// Foot points of the pose below the floor that no constraint holds: the toes of every
// foot and the ball of a foot that is not planted, a swinging foot's below the floor
// plus its clearance[f]. Each becomes a height constraint at that level (active set).
bool AddFloorConstraints(const Skeleton& skeleton, const Unknowns& unknowns,
                         const Eigen::Vector3d& floor, const double clearance[2],
                         const bool planted[2], const Eigen::VectorXd& channels,
                         std::vector<Constraint>* constraints) {
  Pose pose;
  ComputePose(skeleton, channels, &pose);
  bool added = false;
  for (int f = 0; f < 2; ++f) {
    for (const int bone : {unknowns.ball[f], unknowns.toe[f]}) {
      bool held = false;
      for (const Constraint& c : *constraints) held = held || c.bone == bone;
      const Eigen::Vector3d& p = pose.end[bone];
      const double level = FloorAt(floor, p) + clearance[f];
      if (held || p[1] >= level) continue;
      Constraint c;
      c.foot = f;
      c.bone = bone;
      // A point of a swinging foot (no plant weight) is held in place horizontally too:
      // a height-only constraint lets the least-change leg solution swing the foot
      // forward or back (near a straight knee by decimetres in a frame), a pop of 20 m/s
      // where the raw foot grazes the floor. A planted foot's toe tip only lifts (its
      // ball is fixed already; fixing both could be out of the leg's reach), and so does
      // a second point of a swinging foot (two points lifted to one level at fixed
      // horizontal places would change their distance).
      bool fixed = false;
      for (const Constraint& other : *constraints) fixed = fixed || (other.foot == f && !other.vertical);
      c.vertical = planted[f] || fixed;
      c.target = Eigen::Vector3d(p[0], level, p[2]);
      constraints->push_back(c);
      added = true;
    }
  }
  return added;
}

// Centred Gaussian smoothing of each row (sigma in frames; 0: unchanged), the window
// renormalized at the ends.
Eigen::MatrixXd SmoothRows(const Eigen::MatrixXd& x, double sigma) {
  if (!(sigma > 0.0)) return x;
  const int T = static_cast<int>(x.cols());
  const int half = static_cast<int>(std::ceil(3.0 * sigma));
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(x.rows(), T);
  for (int t = 0; t < T; ++t) {
    double total = 0.0;
    for (int s = std::max(0, t - half); s <= std::min(T - 1, t + half); ++s) {
      const double w = std::exp(-0.5 * (s - t) * (s - t) / (sigma * sigma));
      y.col(t) += w * x.col(s);
      total += w;
    }
    y.col(t) /= total;
  }
  return y;
}

}  // namespace

bool FootPlantingOptions::IsValid(std::string* error) const {
  CHECK(error != nullptr);
  if (blend_frames < 0 || min_plant_frames < 1 || max_iterations < 1 || !(max_step_deg > 0.0)) {
    *error = "blend_frames must be >= 0, min_plant_frames and max_iterations >= 1, max_step_deg > 0";
    return false;
  }
  if (!(root_weight > 0.0) || !(tolerance_m > 0.0) || !(root_smoothing_frames >= 0.0) ||
      !(swing_clearance_m >= 0.0)) {
    return InvalidOption(error,
                         "root_weight and tolerance_m must be > 0, root_smoothing_frames and "
                         "swing_clearance_m >= 0");
  }
  if (plant_height != "landed" && plant_height != "stance") {
    return InvalidOption(
        error, "plant_height must be \"landed\" or \"stance\", got \"" + plant_height + "\"");
  }
  if (!(own_plant_height_m >= 0.0) || !(own_plant_speed_mps >= 0.0)) {
    return InvalidOption(error, "own_plant_height_m and own_plant_speed_mps must be >= 0");
  }
  if (left_ball_bone.empty() || right_ball_bone.empty() || left_toe_bone.empty() ||
      right_toe_bone.empty() || left_leg_bones.empty() ||
      right_leg_bones.empty()) {
    return InvalidOption(error, "ball bones and leg bones must be named");
  }
  return true;
}

std::string FootPlantingSummary::BriefReport() const {
  return StringPrintf(
      "%d plants (%d left alone) over %d frames; pose change %.2f deg RMS (max %.1f), "
      "root %.3f m RMS, constraint error %.1e m, %d unconverged frames",
      plants, own_plants, planted_frames, pose_change_rms_deg, pose_change_max_deg,
      root_change_rms_m, max_constraint_error_m, unconverged_frames);
}

namespace {

// A foot's plant at one frame: its target and blend weight.
struct ActivePlant {
  int foot = 0;
  double weight = 0.0;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
};

// The plant constraints of one frame against the reference pose `channels`:
// ball = w target + (1 - w) ball(reference).
std::vector<Constraint> PlantConstraints(const Skeleton& skeleton, const Unknowns& unknowns,
                                         const std::vector<ActivePlant>& plants,
                                         const Eigen::VectorXd& channels) {
  std::vector<Constraint> constraints;
  if (plants.empty()) return constraints;
  Pose pose;
  ComputePose(skeleton, channels, &pose);
  for (const ActivePlant& plant : plants) {
    Constraint c;
    c.foot = plant.foot;
    c.bone = unknowns.ball[plant.foot];
    c.target = plant.weight * plant.target + (1.0 - plant.weight) * pose.end[c.bone];
    constraints.push_back(c);
  }
  return constraints;
}

// The plant of foot f with the largest weight at frame t, as an ActivePlant (none: weight 0).
void ActivePlants(const std::vector<Plant> plants[2], int t, std::vector<ActivePlant>* active) {
  active->clear();
  for (int f = 0; f < 2; ++f) {
    const Plant* best = nullptr;
    double weight = 0.0;
    for (const Plant& p : plants[f]) {
      const double w = PlantWeight(p, t);
      if (w > weight) {
        weight = w;
        best = &p;
      }
    }
    if (best != nullptr) active->push_back(ActivePlant{f, weight, best->target});
  }
}

// Whether the raw foot already stands through plant p: its ball below own_plant_height_m
// above the floor and slower than own_plant_speed_mps (horizontal) in every frame.
bool AlreadyStands(const Eigen::Matrix3Xd& ball, const Plant& p, const Eigen::Vector3d& floor,
                   double rate, const FootPlantingOptions& options) {
  if (!(options.own_plant_height_m > 0.0) || !(options.own_plant_speed_mps > 0.0)) return false;
  const int T = static_cast<int>(ball.cols());
  for (int t = p.begin; t < p.end; ++t) {
    const int a = std::max(0, t - 1), c = std::min(T - 1, t + 1);
    const double speed = Eigen::Vector2d(ball(0, c) - ball(0, a), ball(2, c) - ball(2, a)).norm() *
                         rate / std::max(1, c - a);
    const double height = ball(1, t) - FloorAt(floor, ball.col(t));
    if (speed >= options.own_plant_speed_mps || height >= options.own_plant_height_m || height < 0.0) {
      return false;
    }
  }
  return true;
}

// The plants (targets fixed as the first pass reaches them) and the first pass's root
// corrections (3 x T, ASF units).
Status FirstPass(const Skeleton& skeleton, const Motion& raw, const Unknowns& unknowns,
                 const ContactMask& contacts, const Eigen::Vector3d& floor,
                 const Eigen::Vector2d& stance_height_m, const FootPlantingOptions& options,
                 std::vector<Plant> plants[2], Eigen::MatrixXd* corrections, int* own_plants) {
  const int T = raw.num_frames();
  *own_plants = 0;
  JointPositions joints;
  SLDS_RETURN_IF_ERROR(ComputeJointPositions(skeleton, raw, &joints));
  for (int f = 0; f < 2; ++f) {
    plants[f] = Runs(contacts, f, options.min_plant_frames);
    for (Plant& p : plants[f]) {
      p.blend_in = p.blend_out = options.blend_frames;
      p.own = AlreadyStands(joints.positions[unknowns.ball[f]], p, floor, raw.sample_rate_hz, options);
      *own_plants += p.own ? 1 : 0;
    }
  }
  corrections->setZero(3, T);
  const int tx = unknowns.channels[0], tz = unknowns.channels[2];
  Eigen::Vector2d delta = Eigen::Vector2d::Zero();  // carried horizontal root correction
  Pose pose;
  std::vector<ActivePlant> active;
  for (int t = 0; t < T; ++t) {
    Eigen::VectorXd channels = raw.values.col(t);
    channels[tx] += delta[0];
    channels[tz] += delta[1];
    for (int f = 0; f < 2; ++f) {
      for (Plant& p : plants[f]) {
        if (p.has_target || p.own || PlantWeight(p, t) <= 0.0) continue;
        // Where the ball touches down: the raw pose at the plant's first frame, moved
        // by the correction so far; its height as landed ("landed", not below the
        // stance height) or the stance height ("stance").
        Eigen::VectorXd touch = raw.values.col(p.begin);
        touch[tx] += delta[0];
        touch[tz] += delta[1];
        ComputePose(skeleton, touch, &pose);
        p.target = pose.end[unknowns.ball[f]];
        const double stance = FloorAt(floor, p.target) + stance_height_m[f];
        p.target[1] = options.plant_height == "stance" ? stance : std::max(p.target[1], stance);
        p.has_target = true;
      }
    }
    ActivePlants(plants, t, &active);
    const std::vector<Constraint> constraints = PlantConstraints(skeleton, unknowns, active, channels);
    SolveFrame(skeleton, unknowns, constraints, true, options, &channels);
    for (int a = 0; a < 3; ++a) {
      (*corrections)(a, t) = channels[unknowns.channels[a]] - raw.values(unknowns.channels[a], t);
    }
    delta = Eigen::Vector2d((*corrections)(0, t), (*corrections)(2, t));
  }
  return Status::Ok();
}

}  // namespace

std::vector<std::pair<int, int>> ContactRuns(const ContactMask& mask, int row, int min_length) {
  std::vector<std::pair<int, int>> runs;
  const int T = static_cast<int>(mask.cols());
  for (int t = 0; t < T;) {
    if (!mask(row, t)) {
      ++t;
      continue;
    }
    int e = t;
    while (e < T && mask(row, e)) ++e;
    if (e - t >= min_length) runs.emplace_back(t, e);
    t = e;
  }
  return runs;
}

void ApplySkeletonMap(const SkeletonMap& map, FootPlantingOptions* options) {
  options->left_ball_bone = map.left.ankle;
  options->right_ball_bone = map.right.ankle;
  options->left_toe_bone = map.left.toe;
  options->right_toe_bone = map.right.toe;
  options->left_leg_bones = {map.left.hip, map.left.knee, map.left.ankle, map.left.toe};
  options->right_leg_bones = {map.right.hip, map.right.knee, map.right.ankle, map.right.toe};
}

Status PlantFeet(const Skeleton& skeleton, const Motion& raw, const ContactMask& contacts,
                 const Eigen::Vector3d& floor, const Eigen::Vector2d& stance_height_m,
                 const FootPlantingOptions& options, Motion* planted,
                 FootPlantingSummary* summary) {
  CHECK(planted != nullptr && summary != nullptr);
  std::string error;
  if (!options.IsValid(&error)) return Status::Error("FootPlantingOptions: " + error);
  SLDS_RETURN_IF_ERROR(raw.Validate(skeleton));
  const int T = raw.num_frames();
  if (contacts.cols() != T) {
    return Status::Error("foot planting: the contact mask has " + std::to_string(contacts.cols()) +
                         " frames, the motion " + std::to_string(T));
  }
  if (!floor.allFinite() || !stance_height_m.allFinite()) {
    return Status::Error("foot planting: floor and stance heights must be finite");
  }
  Unknowns unknowns;
  SLDS_RETURN_IF_ERROR(FindUnknowns(skeleton, options, &unknowns));
  FootPlantingSummary result;
  std::vector<Plant> plants[2];
  Eigen::MatrixXd corrections;
  SLDS_RETURN_IF_ERROR(FirstPass(skeleton, raw, unknowns, contacts, floor, stance_height_m, options,
                                 plants, &corrections, &result.own_plants));
  result.plants = static_cast<int>(plants[0].size() + plants[1].size());
  // Second pass: the smoothed root correction, the legs alone meet the plants and keep
  // the other foot points above the floor.
  const Eigen::MatrixXd smooth = SmoothRows(corrections, options.root_smoothing_frames);
  Motion out = raw;
  std::vector<std::vector<ActivePlant>> frames(T);
  for (int t = 0; t < T; ++t) ActivePlants(plants, t, &frames[t]);
  for (int t = 0; t < T; ++t) {
    Eigen::VectorXd reference = raw.values.col(t);
    for (int a = 0; a < 3; ++a) reference[unknowns.channels[a]] += smooth(a, t);
    std::vector<Constraint> constraints = PlantConstraints(skeleton, unknowns, frames[t], reference);
    Eigen::VectorXd channels = reference;
    double residual = SolveFrame(skeleton, unknowns, constraints, false, options, &channels);
    // The swing clearance scales with 1 - w_f: it ramps in as a plant blends out and
    // out as the next blends in (a foot lifting off or landing is on the floor).
    double clearance[2] = {options.swing_clearance_m, options.swing_clearance_m};
    bool planted[2] = {false, false};
    for (const ActivePlant& plant : frames[t]) {
      clearance[plant.foot] *= 1.0 - plant.weight;
      planted[plant.foot] = plant.weight > 0.0;
    }
    for (int round = 0; options.keep_above_floor && round < 3 &&
                        AddFloorConstraints(skeleton, unknowns, floor, clearance, planted, channels,
                                            &constraints);
         ++round) {
      channels = reference;
      residual = SolveFrame(skeleton, unknowns, constraints, false, options, &channels);
    }
    result.max_constraint_error_m = std::max(result.max_constraint_error_m, residual);
    if (residual > options.tolerance_m) ++result.unconverged_frames;
    for (const ActivePlant& plant : frames[t]) {
      if (plant.weight == 1.0) {
        ++result.planted_frames;
        break;
      }
    }
    out.values.col(t) = channels;
  }
  // Pose change over the non-root channels, root change in metres.
  const std::vector<std::string> names = skeleton.ChannelNames();
  double sum = 0.0, root_sum = 0.0;
  int count = 0;
  for (size_t c = 0; c < names.size(); ++c) {
    const Eigen::ArrayXd d = (out.values.row(c) - raw.values.row(c)).transpose().array();
    if (names[c].rfind("root.", 0) == 0) {
      if (names[c][5] == 't') root_sum += d.square().sum();
      continue;
    }
    sum += d.square().sum();
    result.pose_change_max_deg = std::max(result.pose_change_max_deg, d.abs().maxCoeff());
    count += T;
  }
  result.pose_change_rms_deg = count > 0 ? std::sqrt(sum / count) : 0.0;
  result.root_change_rms_m = skeleton.MetresPerUnit() * std::sqrt(root_sum / std::max(1, T));
  *planted = std::move(out);
  *summary = result;
  return Status::Ok();
}

ContactMask ScheduleContacts(const GaitModel& model, const std::vector<int>& segment_starts,
                             const std::vector<int>& modes, int frames) {
  CHECK(model.root_motion.present);
  CHECK_EQ(segment_starts.size(), modes.size());
  const GaitRootModel& root = model.root_motion;
  ContactMask mask = ContactMask::Constant(2, frames, false);
  for (size_t s = 0; s < segment_starts.size(); ++s) {
    const int begin = segment_starts[s];
    const int end = s + 1 < segment_starts.size() ? segment_starts[s + 1] : frames;
    const int l = modes[s];
    double length = end - begin;
    if (s + 1 == segment_starts.size()) length = std::max(length, model.switching.modes[l].length_mean);
    for (int t = begin; t < end; ++t) {
      const int bin = PhaseBin(t - begin, length, root.phase_bins());
      for (int f = 0; f < 2; ++f) mask(f, t) = root.contact_phase[l](f, bin) > 0.5;
    }
  }
  return mask;
}

Status LowAndSlowContacts(const Skeleton& skeleton, const Motion& motion,
                          const GaitRootModel& root, const FootPlantingOptions& options,
                          ContactMask* contacts) {
  CHECK(contacts != nullptr);
  JointPositions joints;
  SLDS_RETURN_IF_ERROR(ComputeJointPositions(skeleton, motion, &joints));
  const int T = joints.num_frames();
  ContactMask mask = ContactMask::Constant(2, T, false);
  const std::string* balls[2] = {&options.left_ball_bone, &options.right_ball_bone};
  for (int f = 0; f < 2; ++f) {
    const int b = skeleton.BoneIndex(*balls[f]);
    if (b < 0) return Status::Error("low-and-slow contacts: the skeleton has no bone '" + *balls[f] + "'");
    const Eigen::Matrix3Xd& p = joints.positions[b];
    for (int t = 0; t < T; ++t) {
      const int a = std::max(0, t - 1), c = std::min(T - 1, t + 1);
      const double speed = Eigen::Vector2d(p(0, c) - p(0, a), p(2, c) - p(2, a)).norm() *
                           motion.sample_rate_hz / std::max(1, c - a);
      const double height = p(1, t) - FloorAt(root.floor, p.col(t));
      mask(f, t) = height < root.contact_height_m && speed < root.contact_speed_mps;
    }
  }
  *contacts = std::move(mask);
  return Status::Ok();
}

}  // namespace slds
