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
  /// Stance torque plus the leg-gravity compensation (if configured) and a
  /// 1 kHz damping of the base motion through the planted foot: the foot's
  /// velocity relative to the body, J qd, is pulled towards the one a fixed
  /// ground point has when the base moves with the reference velocity
  /// `v_ref_world` and angular velocity `omega_ref_world`,
  /// R^T (-(v_ref + omega_ref x r)), with gains stance_kd_nspm.
  Vec3 stanceTorqueDamped(int leg, const Vec3& q, const Vec3& qd, const BaseKinematics& base,
                          const Vec3& v_ref_world, const Vec3& omega_ref_world, const Vec3& f_world_n) const;
  /// Swing torque (unclamped): J^T [Kp (p_des - p) + Kd (v_des - v) + m R^T a_des]
  /// plus the leg-gravity compensation (if configured), with the reference
  /// converted from world to the body frame.
  Vec3 swingTorque(int leg, const Vec3& q, const Vec3& qd, const BaseKinematics& base,
                   const FootReference& ref) const;
  /// Joint torques that hold the leg's own links against gravity (thigh and
  /// calf at mid-link, foot mass at the foot; the hip link's mass sits on the
  /// hip axis). Added to stance and swing torques when gravity_compensation is on,
  /// so that stance feet exert the planned force and the SRB model's lumped
  /// mass matches the robot.
  Vec3 gravityTorque(int leg, const Vec3& q, const Mat3& R) const;
  /// Whole-robot centre of mass in the body frame (trunk at its centre, hip
  /// link on the hip axis, thigh and calf at mid-link, foot mass at the foot,
  /// arm link at mid-link for the arm angle `arm_q_rad`). The MPC's single
  /// rigid body sits here rather than at the trunk centre.
  Vec3 centerOfMassInBody(const LegJointArray& q_rad, double arm_q_rad) const;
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
  /// A point on the leg at distance a2 along the thigh and a3 along the calf
  /// (hip frame) and its Jacobian.
  void legPoint(int leg, const Vec3& q, double a2, double a3, Vec3& p, Mat3& J) const;

  Vec3 torque_limit_;
};

}  // namespace locoman
