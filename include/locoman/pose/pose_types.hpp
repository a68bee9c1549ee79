#pragma once
/// @file
/// Records of the pose optimisation (paper sec. "Pose optimization", eq.
/// nlp_cost - fm): what the object planner and the mission hand in per
/// horizon knot, and the robot reference that comes out per knot. Fixed size.
///
/// Frames and points: world is REP-103 (z up). p_r is the WHOLE-ROBOT centre
/// of mass in the world (the point the MPC's single rigid body sits at). The
/// trunk centre (the base frame origin of RobotModel / the simulator) is
///   trunk = p_r - R(Theta) c(q_arm),
///   c(q_arm) = c_legs + (m_arm / m_total) (arm_mount + L/2 [cos q, 0, -sin q]),
/// with c_legs (trunk + legs part, body frame) given in PoseInput; the
/// caller takes it as LegController::centerOfMassInBody(q_legs, q_arm) minus
/// armComOffsetInBody(model, q_arm) (pose_nlp.hpp).

#include <array>
#include <cstdint>

#include "locoman/core/enum_names.hpp"
#include "locoman/core/types.hpp"

namespace locoman {

constexpr int kPoseMaxKnots = 16;       ///< >= the MPC horizon
constexpr int kPoseMaxObstacles = 4;

/// One horizon knot: the planner's object state and force (eq. Xe, fm) and the
/// references of the cost (eq. nlp_cost).
struct PoseKnotInput {
  Vec3 gripper_target_m = Vec3::Zero();  ///< X_obj: planned gripper point, world (eq. Xe)
  /// f_m^plan, world (eq. fm): the force the gripper applies ON the object
  /// (the planner's f_m of eq. obj_dyn). The arm torque is tau = J_arm^T f_m;
  /// the robot feels -f_m at the gripper (MPC manipulation_force_world_n = -f_m).
  Vec3 force_n = Vec3::Zero();
  double com_height_ref_m = 0.0;          ///< p_rz^ref, world z of the CoM
  /// Theta_ref of the cost; the paper's ||Theta|| is Theta_ref = 0. Yaw = heading.
  Vec3 rpy_ref_rad = Vec3::Zero();
  double roll_target_rad = 0.0;           ///< body roll (eq. Xe orientation) if PoseInput::constrain_roll
  double pitch_target_rad = 0.0;          ///< body pitch if PoseInput::constrain_pitch_and_arm
  double arm_target_rad = 0.0;            ///< arm joint if PoseInput::constrain_pitch_and_arm
  double ground_height_m = 0.0;           ///< ground z below the hips (reference of eq. pz)
  /// Static balance (used if PoseInput::has_support): the horizontal centre of
  /// mass of robot and held object, world x and y, kept within [min, max]; with
  /// the held object at gripper_target_m + PoseInput::held_com_offset_m this is
  /// a range of p_r x, y, penalised outside by support_weight (a soft bound: a
  /// load too far out for it leaves the NLP feasible; docs/pose.md).
  double support_min_x_m = 0.0, support_max_x_m = 0.0;
  double support_min_y_m = 0.0, support_max_y_m = 0.0;
};

/// A vertical cylinder to keep clear of (a door-frame post): axis through
/// (x, y), radius in metres. Check points keep radius + clearance horizontally.
struct PoseObstacle {
  double x_m = 0.0;
  double y_m = 0.0;
  double radius_m = 0.0;
};

/// The two posts of a door frame as obstacles (the simulator's frame geometry,
/// sim/world.cpp): posts centred at hinge + u (-gap - w/2) and
/// hinge + u (width + gap + w/2), u the closed direction (hinge -> free edge),
/// radius 0.5 hypot(w, depth) (the circle around the post's rectangle).
/// Returns the number written (2).
int doorFramePostObstacles(const Vec3& hinge_m, const Vec3& closed_direction, double door_width_m, double gap_m,
                           double post_width_m, double post_depth_m, PoseObstacle* out);

struct PoseInput {
  int num_knots = 0;                                  ///< 1 .. kPoseMaxKnots
  std::array<PoseKnotInput, kPoseMaxKnots> knots{};
  /// Trunk + legs part of the CoM offset from the trunk centre, body frame (see above).
  Vec3 com_offset_legs_body_m = Vec3::Zero();
  /// Orientation part of eq. (Xe): roll = knots[k].roll_target_rad (door handle turned by rolling).
  bool constrain_roll = false;
  /// The static-balance bound of every knot (PoseKnotInput::support_*).
  bool has_support = false;
  double support_weight = 0.0;                        ///< Q_s, 1/m^2, on p_r x, y outside the range
  double held_mass_kg = 0.0;                          ///< object held at the gripper (0: none)
  Vec3 held_com_offset_m = Vec3::Zero();              ///< its centre of mass from the gripper point, world
  /// The rest of a rigid grasp's orientation (eq. Xe): pitch = knots[k].pitch_target_rad and
  /// q_arm = knots[k].arm_target_rad (a held door lever fixes the gripper link's attitude).
  bool constrain_pitch_and_arm = false;
  int num_obstacles = 0;                              ///< 0 without a door
  std::array<PoseObstacle, kPoseMaxObstacles> obstacles{};
};

enum class PoseStatus : std::uint8_t {
  kNotSolved = 0,    ///< no solve yet
  kOptimal,          ///< Ipopt converged (tol)
  kAcceptable,       ///< Ipopt stopped at its acceptable level
  kIterationLimit,   ///< max_iter reached: the last good solution is kept
  kFailed,           ///< Ipopt failed or the point violates a constraint: last good kept
};
const char* poseStatusName(PoseStatus s);
/// The names poseStatusName gives (core/enum_names.hpp).
EnumNames enumNames(PoseStatus);
inline bool poseStatusGood(PoseStatus s) { return s == PoseStatus::kOptimal || s == PoseStatus::kAcceptable; }

/// The robot reference at one horizon knot (eq. nlp_cost variables + derived).
struct PoseReference {
  Vec3 com_position_m = Vec3::Zero();    ///< p_r (whole-robot CoM), world
  Vec3 trunk_position_m = Vec3::Zero();  ///< trunk centre, world (= p_r - R c(q_arm))
  Vec3 rpy_rad = Vec3::Zero();           ///< Theta (ZYX)
  double arm_q_rad = 0.0;                ///< q_arm
  Vec3 force_n = Vec3::Zero();           ///< f_m (on the object), world
  double arm_torque_nm = 0.0;            ///< tau = J_arm^T f_m: arm feed-forward
  Vec3 gripper_m = Vec3::Zero();         ///< gripper point of this pose, world
  PoseStatus status = PoseStatus::kNotSolved;  ///< of the solve that produced this cycle's answer
  int iterations = 0;                    ///< Ipopt iterations of that solve
  bool fresh = false;                    ///< true: solved this cycle; false: kept from the last good cycle
  bool valid = false;                    ///< false: never solved (the values are the initial guess)
};

struct PosePlan {
  int num_knots = 0;
  std::array<PoseReference, kPoseMaxKnots> knots{};
  PoseStatus status = PoseStatus::kNotSolved;  ///< worst knot status of the cycle
  int iterations = 0;                          ///< Ipopt iterations of the cycle (sum over solves)
  int solves = 0;                              ///< Ipopt solves of the cycle (1 stacked, N per knot)
  double max_violation = 0.0;                  ///< largest constraint violation of the returned poses
};

}  // namespace locoman
