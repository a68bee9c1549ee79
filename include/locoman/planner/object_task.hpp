#pragma once
/// @file
/// The object manipulation planner's inputs (paper section "object
/// manipulation planner", eq:obj_dyn): one task per mission phase, each
/// naming the object's current state, its command and what the object is,
/// and the door's physical model. Plain fixed-size values (no heap).
///
/// Conventions: world frame REP-103 (z up), SI units. A task's reference is a
/// function of the time since its motion began (`elapsed_s`), so replanning
/// every cycle follows one profile: the reference of horizon step k is taken
/// at t_{k+1} = elapsed_s + (k + 1) dt (the same instant as the robot MPC's
/// reference[k], include/locoman/mpc/convex_mpc.hpp).
///
/// Motion profile (lift, handle, door): minimum jerk from the start value q_s
/// to the target q_t over the motion time T,
///   q(t) = q_s + (q_t - q_s) s(tau),  s = 10 tau^3 - 15 tau^4 + 6 tau^5,
///   tau = clamp(t / T, 0, 1);  peak speed 1.875 |q_t - q_s| / T at tau = 1/2.

#include <array>

#include "locoman/config/world_config.hpp"
#include "locoman/core/enum_names.hpp"
#include "locoman/core/types.hpp"

namespace locoman {

/// Largest horizon a planner may be built for (the MPC's kMpcMaxHorizon).
constexpr int kPlannerMaxHorizon = 16;
/// Largest number of generalized coordinates of one task (carry: x, y, z).
constexpr int kObjectMaxDofs = 3;

enum class ObjectTaskKind : int { kLift = 0, kCarry = 1, kDoor = 2 };
const char* objectTaskKindName(ObjectTaskKind kind);
/// The names objectTaskKindName gives (core/enum_names.hpp).
EnumNames enumNames(ObjectTaskKind);

/// How a lift is commanded: by its duration or by the profile's peak speed
/// (then T = 1.875 |target - start| / v).
enum class LiftCommand : int { kTime = 0, kVelocity = 1 };

/// Lift a grasped object vertically. Generalized coordinate: the grasp
/// point's height z (state [z, z_dot]); x and y stay at the start position.
/// Model (eq:obj_dyn): m z_ddot = -m g + f_z.
struct LiftTask {
  double mass_kg = 0.0;                    ///< declared object mass (> 0)
  Vec3 start_position_world_m = Vec3::Zero();  ///< grasp point when the lift began (profile start height)
  double target_height_m = 0.0;            ///< grasp point height (world z) at the end of the lift
  LiftCommand command = LiftCommand::kTime;
  double lift_time_s = 2.0;                ///< kTime: T (> 0)
  double lift_velocity_mps = 0.2;          ///< kVelocity: peak speed (> 0)
  double elapsed_s = 0.0;                  ///< time since the lift began (>= 0)
  double height_m = 0.0;                   ///< x_0: current grasp point height
  double velocity_mps = 0.0;               ///< x_0: current vertical speed
  /// > 0: what the arm can lift (its torque limit over the load's lever); the
  /// vertical force bound is at most this (never below the lower bound). 0: config only.
  double vertical_force_limit_n = 0.0;
};

/// Carry a held object with the gripper while walking. Generalized
/// coordinates: the grasp point x, y, z (states position and velocity);
/// the reference is the gripper's planned path. Model: m p_ddot = -m g e_z + f,
/// so the plan's force is about m (a + g e_z) with a the planned acceleration.
struct CarryTask {
  double mass_kg = 0.0;
  Vec3 position_world_m = Vec3::Zero();    ///< x_0: the held grasp point
  Vec3 velocity_world_mps = Vec3::Zero();  ///< x_0
  /// The gripper's planned positions at t_{k+1}, k = 0..N-1 (from the body's
  /// planned motion); reference velocities are their backward differences
  /// (step 0 against position_world_m).
  std::array<Vec3, kPlannerMaxHorizon> gripper_target_world_m{};
  double vertical_force_limit_n = 0.0;     ///< as LiftTask::vertical_force_limit_n
};

/// The door's sub-phases: turn the latched handle, then push the door open.
enum class DoorPhase : int { kTurnHandle = 0, kPushDoor = 1 };

/// Open a hinged door. Generalized coordinates: handle angle (index 0) and
/// door angle (index 1), states angle and rate of each. In kTurnHandle the
/// door is latched (its states are held) and the gripper pushes the lever tip
/// along its circle; in kPushDoor the handle is held (the latch is open) and
/// the gripper pushes the door surface along its normal.
///
/// With `grasp_on_lever` the gripper holds the lever (a fixed grasp): the
/// planned grasp point (ObjectPlan::object_position_world_m) is the lever
/// point at lever_grasp_along_m / lever_grasp_standoff_m (door_kinematics.hpp)
/// at the planned angles, and in kPushDoor the push acts through it: its lever
/// arm is that point's distance from the hinge (push_distance_from_hinge_m is
/// then ignored). Without it the planned point is the lever tip (turn) or the
/// push point on the surface, push_depth_m behind it (push).
struct DoorTask {
  DoorPhase phase = DoorPhase::kTurnHandle;
  double handle_angle_rad = 0.0;           ///< x_0
  double handle_rate_radps = 0.0;          ///< x_0
  double door_angle_rad = 0.0;             ///< x_0
  double door_rate_radps = 0.0;            ///< x_0
  double start_angle_rad = 0.0;            ///< the phase's coordinate when the phase began (profile start)
  double target_angle_rad = 0.0;           ///< its target (handle: past the latch; door: the opening angle)
  double motion_time_s = 1.0;              ///< profile duration T (> 0)
  double elapsed_s = 0.0;                  ///< time since the phase began
  /// kPushDoor: the push point on the robot-side surface, as distance from the
  /// hinge axis along the door width (> 0) and height above the hinge base
  /// point along the hinge axis.
  double push_distance_from_hinge_m = 0.7;
  double push_height_m = 0.6;
  /// kPushDoor without the lever: the planned gripper point lies this far
  /// behind the surface along n(theta) (a position-controlled push presses by it), m, >= 0.
  double push_depth_m = 0.0;
  bool grasp_on_lever = false;
  double lever_grasp_along_m = 0.06;      ///< from the pivot toward the tip, in [0, handle_length_m]
  double lever_grasp_standoff_m = 0.0;    ///< from the lever's axis toward the robot, >= 0
};

/// One task for the planner: `kind` selects which member is read.
struct ObjectTask {
  ObjectTaskKind kind = ObjectTaskKind::kLift;
  LiftTask lift;
  CarryTask carry;
  DoorTask door;
};

/// The door's physical model; the controller's is Mission::belief's (mission/belief.hpp), by default the world's.
/// doorModelFromWorld fills it from the world config's DoorConfig (world_config.hpp) field by field:
///   hinge_position_m, hinge_axis, closed_direction, width_m, thickness_m,
///   mass_kg, bottom_clearance_m, open_limit_rad, damping_nms_per_rad,
///   spring_nm_per_rad, coulomb_friction_nm   <- DoorConfig fields of the same name;
///   handle_position_on_door_m <- handle.position_on_door_m, handle_length_m <-
///   handle.length_m, handle_mass_kg <- handle.mass_kg, handle_spring_nm_per_rad
///   <- handle.spring_nm_per_rad, handle_spring_preload_nm <- handle.spring_preload_nm,
///   handle_damping_nms_per_rad <- handle.damping_nms_per_rad, handle_min_rad /
///   handle_max_rad <- handle.min_rad / max_rad, latch_angle_rad <- handle.latch_angle_rad.
///
/// Geometry (as the simulator builds it): u = closed_direction (hinge -> free
/// edge when closed), a = hinge_axis, n = a x u (the side the door opens
/// toward, away from the robot). At door angle theta the door's width
/// direction is u(theta) = cos u + sin n and its normal n(theta) = cos n - sin u.
/// Hinge resistance (sim/world.cpp): door torque -k theta - c theta_dot and a
/// dry friction up to coulomb_friction_nm; latched, the door cannot open.
/// Handle: hinge about -n at the pivot, lever toward the hinge, positive angle
/// moves the tip down; torque -(preload + k_h (phi - phi_min)) - c_h phi_dot.
/// Inertias: door about the hinge m (w^2/3 + t^2/12) plus the handle mass at
/// its distance; lever about its pivot m_h L^2 / 3 (the bar's 25 mm section,
/// about 1 %, is neglected).
struct DoorModelParams {
  bool enabled = false;                    ///< false: a door task is rejected
  Vec3 hinge_position_m = Vec3::Zero();    ///< point on the hinge axis at floor level, world
  Vec3 hinge_axis = Vec3::UnitZ();         ///< unit, world
  Vec3 closed_direction = Vec3::UnitY();   ///< unit, perpendicular to the axis
  double width_m = 0.9;
  double thickness_m = 0.04;
  double mass_kg = 15.0;
  double bottom_clearance_m = 0.01;
  double open_limit_rad = 1.9;
  double damping_nms_per_rad = 5.0;
  double spring_nm_per_rad = 0.0;
  double coulomb_friction_nm = 0.0;
  Vec3 handle_position_on_door_m = Vec3(0.8, 0.95, 0.05);  ///< (along width, above bottom edge, standoff)
  double handle_length_m = 0.12;
  double handle_mass_kg = 0.3;
  double handle_spring_nm_per_rad = 1.0;
  double handle_spring_preload_nm = 0.3;
  double handle_damping_nms_per_rad = 0.02;
  double handle_min_rad = 0.0;
  double handle_max_rad = 0.9;
  double latch_angle_rad = 0.5;
};

/// The door model of a world's door (the simulator's), field by field as above.
DoorModelParams doorModelFromWorld(const DoorConfig& door);

/// The minimum-jerk profile above: value and rate at time t.
void minimumJerkProfile(double start, double target, double duration_s, double t_s, double& value, double& rate);

}  // namespace locoman
