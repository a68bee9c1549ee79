#pragma once
/// @file
/// LocomotionGoal: the one value a controller above (walking controller,
/// mission controller, planning stack) hands to the 1 kHz LocomotionCore
/// every tick. Every field has a default; a default-constructed goal means
/// "stand still on four feet at the configured height, level trunk, arm
/// enabled and holding its position, no manipulation force".
///
/// Frames and units: world = REP-103 world frame (z up); "yaw-aligned" =
/// the frame of the trunk's current yaw (x forward, y left, horizontal).
/// Heights are trunk-centre heights above the ground the core estimated at the
/// start of its balance phase. Step k of a horizon array belongs to MPC step k
/// (the reference for x_{k+1}, eq:cost); only the first `horizon` entries of
/// the MPC configuration are read.
///
/// Modes:
///  - kStand: the stand gait (all four feet down) whatever `gait` says;
///    velocity commands are ignored; the MPC balances the trunk at the
///    reference pose over the feet.
///  - kVelocity: `gait` (trot by default) at the commanded yaw-aligned
///    velocity and yaw rate (rate-limited and clamped by the core's config).
///  - kWalkToPose: `gait` towards `pose` (world x, y, yaw): the core commands
///    v = clamp(k_p e) in the yaw-aligned frame and yaw rate = clamp(k_yaw
///    e_yaw) (gains in locomotion.yaml goal.walk_to_pose, limits in `pose`),
///    and once both errors are within their tolerances it switches to the
///    stand gait and reports reached (LocomotionCore::State::pose_reached,
///    LocomotionDiagnostics::goal_reached). Reached stays latched until the
///    target pose (x, y, yaw) changes or the mode is left.

#include <array>
#include <cstdint>

#include "locoman/core/enum_names.hpp"
#include "locoman/core/types.hpp"
#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/mpc/convex_mpc.hpp"  // kMpcMaxHorizon

namespace locoman {

enum class LocomotionMode : std::int32_t { kStand = 0, kVelocity = 1, kWalkToPose = 2 };
const char* locomotionModeName(LocomotionMode mode);
/// The names locomotionModeName gives (core/enum_names.hpp).
EnumNames enumNames(LocomotionMode);

/// Target of kWalkToPose (world frame).
struct PoseTarget {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
  double max_speed_mps = 0.3;          ///< bound of the commanded horizontal speed (also <= the config's max)
  double max_yaw_rate_radps = 0.5;
  double position_tolerance_m = 0.05;  ///< horizontal trunk-centre distance that counts as reached
  double yaw_tolerance_rad = 0.05;
};

/// The trunk's pose reference for one MPC step (used when has_body_reference).
struct BodyReference {
  double height_m = 0.38;              ///< trunk centre above the ground, m (clamped to goal.min/max_height_m)
  double roll_rad = 0.0;               ///< clamped to +-goal.max_body_angle_rad
  double pitch_rad = 0.0;              ///< > 0: nose down (ZYX Euler angles, REP-103)
  double yaw_offset_rad = 0.0;         ///< added to the path's yaw (0: heading of the path)
  /// Horizontal offset of the trunk centre from the walking path, in the
  /// yaw-aligned frame of this step's reference (x forward, y left), m;
  /// clamped to goal.max_body_offset_m in norm. Standing, it leans the trunk
  /// over the fixed feet (e.g. towards an object).
  double offset_x_m = 0.0;
  double offset_y_m = 0.0;
};

/// What the arm should do. The core resolves it into an ArmSetpoint (gains
/// and gravity feed-forward filled in) which the runtime forwards to the arm
/// driver; the core itself never touches the arm bus.
struct ArmGoal {
  bool enable = true;                  ///< arm powered (motor mode)
  /// true: hold the position measured when hold became true with the
  /// driver's hold gains (q, qd, tau_ff, gains below are ignored).
  bool hold = true;
  double q_rad = 0.0;                  ///< joint target (q = 0 forward, q > 0 lowers the gripper)
  double qd_radps = 0.0;
  double tau_ff_nm = 0.0;              ///< added to the core's link-gravity feed-forward (if configured)
  bool has_gains = false;              ///< false: kp / kd from locomotion.yaml arm
  double kp_nm_per_rad = 0.0;
  double kd_nms_per_rad = 0.0;
};

/// Where the manipulation force acts.
enum class ManipulationPoint : std::int32_t {
  kGripper = 0,  ///< at the gripper: arm FK at the measured arm angle on each step's reference trunk pose
  kGiven = 1,    ///< at manipulation_point_world_m[k]
};
/// "gripper", "given" (core/enum_names.hpp).
EnumNames enumNames(ManipulationPoint);

struct LocomotionGoal {
  LocomotionMode mode = LocomotionMode::kStand;
  /// Gait of kVelocity and kWalkToPose (kStand always uses the stand gait).
  GaitType gait = GaitType::kTrot;

  // kVelocity, yaw-aligned frame.
  double vx_mps = 0.0;
  double vy_mps = 0.0;
  double yaw_rate_radps = 0.0;

  PoseTarget pose;                     ///< kWalkToPose

  /// Constant trunk height when !has_body_reference, m; <= 0: the configured
  /// start.default_height_m. Roll = pitch = 0 then.
  double height_m = 0.0;
  /// true: body[k] gives height, roll, pitch, yaw offset and horizontal offset per step.
  bool has_body_reference = false;
  std::array<BodyReference, kMpcMaxHorizon> body{};

  ArmGoal arm;

  /// Loco-manipulation MPC (eq:fm_constr): the known force ON the robot at
  /// the gripper, world frame, per step (e.g. (0, 0, -m g) for a held mass
  /// m). false: the baseline MPC.
  bool has_manipulation_force = false;
  std::array<Vec3, kMpcMaxHorizon> manipulation_force_world_n{};
  ManipulationPoint manipulation_point = ManipulationPoint::kGripper;
  std::array<Vec3, kMpcMaxHorizon> manipulation_point_world_m{};  ///< kGiven only

  /// Horizontal shift of the footholds' neutral points (under the shoulders),
  /// body frame x, y (z ignored), m: walking with a heavy load ahead, the feet
  /// step around the CoM of robot and load instead of the trunk's. Zero: none.
  Vec3 foothold_shift_body_m = Vec3::Zero();

  /// Every vector zero (Eigen leaves a default-constructed vector uninitialised).
  LocomotionGoal() {
    for (Vec3& f : manipulation_force_world_n) f.setZero();
    for (Vec3& p : manipulation_point_world_m) p.setZero();
  }

  /// Fills body[0..kMpcMaxHorizon) with one reference and sets has_body_reference.
  void setBodyReference(const BodyReference& ref) {
    has_body_reference = true;
    body.fill(ref);
  }
  /// Same force (world) at every step; sets has_manipulation_force.
  void setManipulationForce(const Vec3& force_world_n) {
    has_manipulation_force = true;
    manipulation_force_world_n.fill(force_world_n);
  }
};

/// The arm command the core returns (the goal resolved; the runtime maps it
/// onto the arm driver's ArmCommand one to one).
struct ArmSetpoint {
  bool enable = true;
  bool hold = true;
  double q_rad = 0.0;
  double qd_radps = 0.0;
  double tau_ff_nm = 0.0;
  double kp_nm_per_rad = 0.0;
  double kd_nms_per_rad = 0.0;
};

}  // namespace locoman
