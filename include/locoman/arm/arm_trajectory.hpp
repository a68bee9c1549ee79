#pragma once
/// @file
/// A joint trajectory for the arm bench (config/arm/trajectory.yaml):
/// waypoints (time, angle) joined by minimum-jerk segments
///   q(t) = q0 + (q1 - q0) s(tau), s = 10 tau^3 - 15 tau^4 + 6 tau^5,
/// so velocity and acceleration are zero at every waypoint. Angles are in the
/// motor's frame (relative to its zero). Loaded strictly; evaluate() does not
/// allocate.

#include <string>
#include <vector>

#include "locoman/config/robot_config.hpp"

namespace locoman {

struct ArmTrajectoryPoint {
  double time_s = 0.0;
  double q_rad = 0.0;
};

struct ArmTrajectory {
  double kp_nm_per_rad = 0.0;    ///< tracking gains sent with every command
  double kd_nms_per_rad = 0.0;
  double settle_s = 0.0;         ///< hold at the start angle after enable + zero, before t = 0
  double hold_s = 0.0;           ///< hold at the last angle after the end
  bool zero_first = true;        ///< run the set-zero procedure before the trajectory
  std::vector<ArmTrajectoryPoint> points;  ///< strictly increasing times, first at 0

  /// Desired angle and rate at time t (clamped to [0, duration]).
  void evaluate(double t_s, double& q_rad, double& qd_radps) const;
  double duration() const { return points.empty() ? 0.0 : points.back().time_s; }
};

/// Loads a trajectory file checked against the motor model's limits (its
/// MIT ranges, motor_model.hpp): every waypoint angle within the position
/// range, the peak speed of every segment (1.875 |dq| / dt, midway of a
/// minimum-jerk segment) within the velocity range, and the gains within the
/// kp / kd ranges (the protocol could not carry more: the motor would get
/// saturated values, not the trajectory). Errors name file:line:key.
ArmTrajectory loadArmTrajectory(const std::string& path, const ActuatorConfig& motor);
ArmTrajectory loadArmTrajectoryFromString(const std::string& text, const std::string& source_name,
                                          const ActuatorConfig& motor);
/// Without a motor model: `q_min`/`q_max` bound every waypoint angle, the
/// gains have the loader's own bounds (tests, fuzzing).
ArmTrajectory loadArmTrajectory(const std::string& path, double q_min_rad, double q_max_rad);
ArmTrajectory loadArmTrajectoryFromString(const std::string& text, const std::string& source_name, double q_min_rad,
                                          double q_max_rad);

}  // namespace locoman
