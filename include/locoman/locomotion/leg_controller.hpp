#pragma once
/// @file
/// 1 kHz leg control: stance legs turn the planned ground reaction force into
/// joint torques, swing legs track a world-frame foot reference with a
/// Cartesian PD (body frame) mapped through J^T plus a feed-forward, and every
/// joint torque is clamped to its limit. Allocation-free (fixed-size Eigen).

#include "locoman/core/types.hpp"
#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/locomotion/swing_trajectory.hpp"
#include "locoman/model/robot_model.hpp"

namespace locoman {

/// Base state the leg controller needs: world position and velocities, and R (body to world).
struct BaseKinematics {
  Vec3 position_m = Vec3::Zero();
  Vec3 velocity_mps = Vec3::Zero();   ///< world frame
  Vec3 omega_radps = Vec3::Zero();    ///< world frame
  Mat3 R = Mat3::Identity();          ///< body to world
};

class LegController {
 public:
  LegController(const RobotModel& model, const LegControlConfig& config);

  /// Stance torque tau = J^T (R^T (-f)) (unclamped): f is the ground reaction
  /// force on the robot in the world frame; the foot pushes the ground with -f.
  Vec3 stanceTorque(int leg, const Vec3& q, const Mat3& R, const Vec3& f_world_n) const;
  /// Stance torque plus the configured Cartesian damping of the foot velocity
  /// relative to the ground (a stance foot should not move in the world).
  Vec3 stanceTorqueDamped(int leg, const Vec3& q, const Vec3& qd, const BaseKinematics& base,
                          const Vec3& f_world_n) const;
  /// Swing torque (unclamped): J^T [Kp (p_des - p) + Kd (v_des - v) + m (a_des - R^T g)],
  /// with the reference converted from world to the body frame.
  Vec3 swingTorque(int leg, const Vec3& q, const Vec3& qd, const BaseKinematics& base,
                   const FootReference& ref) const;
  /// Clamps each joint torque to the model's limit (a non-finite one becomes 0); returns true if any changed.
  bool clampTorque(Vec3& tau) const;

  /// Foot position / velocity in the world from joint state and base state.
  Vec3 footPositionWorld(int leg, const Vec3& q, const BaseKinematics& base) const;
  Vec3 footVelocityWorld(int leg, const Vec3& q, const Vec3& qd, const BaseKinematics& base) const;
  /// Point under the thigh joint in the body frame (hip + lateral hip link): the
  /// foot's nominal horizontal position for a vertical leg.
  Vec3 shoulderInBody(int leg) const;

  const RobotModel& model() const { return model_; }
  const LegControlConfig& config() const { return config_; }

 private:
  const RobotModel& model_;
  LegControlConfig config_;
  Vec3 torque_limit_;
};

}  // namespace locoman
