#pragma once
/// @file
/// Typed configuration of the locomotion layer (config/controller/locomotion.yaml):
/// gait patterns, swing-leg trajectories and footholds, 1 kHz leg-control
/// gains, and the walking controller's start-up sequence. Loaded strictly:
/// every error names file:line:key, unknown keys are errors.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "locoman/config/config_node.hpp"

#include "locoman/core/enum_names.hpp"
#include "locoman/core/types.hpp"

namespace locoman {

class RobotModel;

/// The gaits the scheduler knows. kStand keeps all four feet on the ground.
enum class GaitType : int { kStand = 0, kTrot = 1, kWalk = 2, kPace = 3 };
constexpr int kNumGaitTypes = 4;

/// Name used in config files and on the command line ("stand", "trot", ...).
const char* gaitName(GaitType type);
/// The names gaitName gives (core/enum_names.hpp).
EnumNames enumNames(GaitType);
/// Parses a gait name; throws locoman::Error listing the valid names.
GaitType gaitFromName(const std::string& name);

/// One periodic gait. A leg's phase runs over [0, 1) once per period; the leg
/// is in stance while its phase is below the duty factor, in swing after.
struct GaitPattern {
  std::int64_t period_ticks = 500;               ///< gait cycle, in 1 kHz ticks
  std::int64_t stance_ticks = 250;               ///< duty factor * period, whole ticks
  std::array<std::int64_t, kNumLegs> offset_ticks{};  ///< phase offset of each leg (FR, FL, RR, RL)
};

/// Swing trajectory and foothold (Raibert heuristic) settings.
struct SwingConfig {
  double height_m = 0.08;            ///< apex height above the higher of lift-off and touch-down
  double velocity_gain_s = 0.03;     ///< k in k (v - v_cmd), the Raibert velocity feedback
  bool centrifugal_term = true;      ///< add 0.5 h/g (v x omega_cmd)
  double max_step_offset_m = 0.25;   ///< clamp of the foothold's horizontal offset from the shoulder
  double touchdown_depth_m = 0.0;    ///< aim this far below the ground so the foot lands firmly
};

/// 1 kHz leg-control gains. Cartesian gains act on the foot in the body frame.
struct LegControlConfig {
  Vec3 swing_kp_npm = Vec3(500.0, 500.0, 500.0);
  Vec3 swing_kd_nspm = Vec3(10.0, 10.0, 10.0);
  double swing_feedforward_mass_kg = 0.0;  ///< lumped distal leg mass for the a_des feed-forward
  bool gravity_compensation = true;        ///< add the leg links' gravity torques (stance and swing)
  Vec3 stance_kd_nspm = Vec3::Zero();      ///< Cartesian damping of the foot velocity in stance
  double joint_kd_nms = 0.0;               ///< joint damping added to every joint (JointCommand.kd)
};

/// Start-up and commands of the walking controller.
struct WalkStartConfig {
  double default_height_m = 0.38;         ///< trunk-centre height above the ground
  std::string default_height_where;       ///< "file:line: key 'start.default_height_m': " (messages)
  std::int64_t stand_up_ticks = 1000;     ///< joint-PD interpolation to the nominal stance (0: skip)
  double stand_up_kp_nm_per_rad = 120.0;
  double stand_up_kd_nms_per_rad = 3.0;
  std::int64_t balance_ticks = 500;       ///< all-stance MPC balance before the gait starts
  std::int64_t height_ramp_ticks = 500;   ///< reference height ramps from measured to target
  double nominal_foot_x_m = 0.0;          ///< nominal foot offset from the shoulder, body x
  double max_speed_mps = 1.5;             ///< commands beyond this are clamped
  double max_yaw_rate_radps = 2.0;
  double max_accel_mps2 = 1.0;            ///< rate limit of the velocity command
  double max_yaw_accel_radps2 = 2.0;      ///< rate limit of the yaw-rate command
  double max_position_lag_m = 0.1;        ///< the integrated reference stays this close to the base
  double max_yaw_lag_rad = 0.2;
 double height_integral_gain_per_s = 0.0;  ///< integral action on the trunk height (reference offset rate per metre of error)
  double height_integral_limit_m = 0.0;    ///< bound of that reference offset
  bool com_offset = true;                 ///< MPC body at the whole-robot CoM (else the trunk centre)
  double com_arm_q_rad = 0.0;             ///< arm angle assumed for the CoM when no arm driver reports one
};

/// Limits of a LocomotionGoal and the walk-to-pose controller (section `goal:`).
struct GoalConfig {
  double min_height_m = 0.15;             ///< height references are clamped to [min, max]
  double max_height_m = 0.6;
  double max_body_angle_rad = 0.4;        ///< |roll| and |pitch| references are clamped to this
  double max_body_offset_m = 0.1;         ///< norm bound of the horizontal body offset
  double position_gain_per_s = 1.0;       ///< walk to pose: commanded speed per metre of error
  double yaw_gain_per_s = 1.0;            ///< walk to pose: commanded yaw rate per radian of error
  /// Following a plan (door push): commanded speed per metre of the estimated trunk's horizontal
  /// error from the planned trunk, on top of the path's velocity (0: the reference alone).
  double plan_tracking_gain_per_s = 0.0;
};

/// Arm setpoint defaults of the core (section `arm:`), used when the goal does
/// not hold and gives no gains.
struct ArmSetpointConfig {
  double kp_nm_per_rad = 60.0;
  double kd_nms_per_rad = 2.0;
  bool gravity_feedforward = true;        ///< add the link's own weight torque at the target angle
};

struct LocomotionConfig {
  double tick_s = 0.001;                  ///< the base tick the gait counts
  std::array<GaitPattern, kNumGaitTypes> gaits{};
  GaitType walking_gait = GaitType::kTrot;  ///< gait used after the balance phase
  SwingConfig swing;
  LegControlConfig leg;
  WalkStartConfig start;
  GoalConfig goal;
  ArmSetpointConfig arm;
};

/// The one range of a velocity command to the walking controller (component
/// 0: vx, 1: vy in m/s, 2: yaw rate in rad/s, yaw-aligned frame), shared by
/// `walk --vx/--vy/--yaw-rate` and a mission's walk phase: within
/// start.max_speed_mps / start.max_yaw_rate_radps (the controller would
/// clamp anything beyond, silently), and zero for the stand gait (it never
/// steps: a command would only tip the robot over).
struct VelocityCommandLimit {
  double max = 0.0;  ///< the component must lie in [-max, max]
  std::string why;   ///< where max comes from, e.g. "start.max_speed_mps in FILE"
};
/// The limit of `component` for `gait`; `source` (the locomotion file) goes into `why`.
VelocityCommandLimit velocityCommandLimit(const LocomotionConfig& c, GaitType gait, int component,
                                          const std::string& source);

/// Throws Error naming start.default_height_m unless the robot's legs reach
/// that height (RobotModel::standJoints, the one reach check of every stand
/// height): the controller would stand up toward a height it never gets to.
void checkStandHeightWithinReach(const LocomotionConfig& c, const RobotModel& model);

/// Loads and validates a locomotion file; errors name file, line and key.
LocomotionConfig loadLocomotionConfig(const std::string& path);
/// Same with `--set` overrides applied to the file's tree first (ConfigNode::loadFile).
LocomotionConfig loadLocomotionConfig(const std::string& path, const std::vector<ConfigOverride>& overrides);
/// Same from YAML text (tests); `source_name` stands in for the file name.
LocomotionConfig loadLocomotionConfigFromString(const std::string& text, const std::string& source_name);

}  // namespace locoman
