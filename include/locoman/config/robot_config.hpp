#pragma once
/// @file
/// Typed robot configuration (config/robot/*.yaml), loaded strictly.

#include <array>
#include <string>
#include <vector>

#include "locoman/core/types.hpp"

namespace locoman {

struct LinkConfig {
  double mass_kg = 0.0;
  Vec3 inertia_kgm2 = Vec3::Zero();     ///< principal moments about the link CoM
  double joint_min_rad = 0.0;
  double joint_max_rad = 0.0;
  double torque_limit_nm = 0.0;
};

struct LegConfig {
  Vec3 hip_offset_m = Vec3::Zero();     ///< front-right hip in the body frame
  double hip_link_m = 0.0;
  double thigh_length_m = 0.0;
  double calf_length_m = 0.0;
  double foot_radius_m = 0.0;
  double foot_mass_kg = 0.0;
  double joint_damping_nms = 0.0;
  LinkConfig hip, thigh, calf;
};

/// MIT-protocol ranges of one motor model; values are packed over these.
struct ActuatorConfig {
  std::string model;
  int can_id = 1;
  int master_id = 0;
  double torque_limit_nm = 0.0;
  double p_min_rad = -12.5, p_max_rad = 12.5;
  double v_min_radps = -50.0, v_max_radps = 50.0;
  double t_min_nm = -65.0, t_max_nm = 65.0;
  double kp_min = 0.0, kp_max = 500.0;
  double kd_min = 0.0, kd_max = 5.0;
};

struct ArmConfig {
  Vec3 mount_m = Vec3::Zero();
  double link_length_m = 0.0;
  double link_mass_kg = 0.0;
  double link_radius_m = 0.0;
  double joint_min_rad = 0.0;
  double joint_max_rad = 0.0;
  double joint_damping_nms = 0.0;
  ActuatorConfig actuator;
};

/// The gripper at the arm's tip (section `gripper:`). In simulation a close
/// command attaches an object whose grasp point is within grasp_distance_m of
/// the gripper point (docs/simulator.md).
struct GraspConfig {
  double grasp_distance_m = 0.04;       ///< gripper point -> object grasp point, for a close to grasp
};

struct RobotConfig {
  std::string name;
  double gravity_mps2 = 9.81;
  double trunk_mass_kg = 0.0;
  Vec3 trunk_inertia_kgm2 = Vec3::Zero();
  Vec3 trunk_size_m = Vec3::Zero();
  LegConfig legs;
  ArmConfig arm;
  GraspConfig gripper;
};

class ConfigNode;
struct ConfigOverride;

/// Loads and validates a robot file; errors name file, line and key.
RobotConfig loadRobotConfig(const std::string& path);
/// Same with `--set` overrides applied first (config_node.hpp), e.g. the
/// mission's config_overrides for "robot".
RobotConfig loadRobotConfig(const std::string& path, const std::vector<ConfigOverride>& overrides);
/// Same from YAML text (for tests); `source_name` stands in for the file.
RobotConfig loadRobotConfigFromString(const std::string& text, const std::string& source_name);
/// Parses an `actuator:` block (shared with the motor model files).
ActuatorConfig parseActuatorConfig(const ConfigNode& node);

}  // namespace locoman
