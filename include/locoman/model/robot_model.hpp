#pragma once
/// @file
/// Immutable robot model built from RobotConfig: legs, arm, masses, and the
/// kinematics every layer uses. All positions in metres, body frame unless
/// named *_world. Leg joint order per leg: hip (about body x), thigh (about
/// y), calf (about y); q = 0 is a straight leg pointing down.

#include <array>

#include "locoman/config/robot_config.hpp"
#include "locoman/core/types.hpp"

namespace locoman {

/// A base pose: trunk-centre position in the world and ZYX Euler angles.
struct BasePose {
  Vec3 position_m = Vec3::Zero();
  Vec3 rpy_rad = Vec3::Zero();
};

class RobotModel {
 public:
  explicit RobotModel(const RobotConfig& config);

  const RobotConfig& config() const { return config_; }

  /// Trunk + legs + arm, in kg (the single-rigid-body mass of the MPC).
  double totalMass() const { return total_mass_kg_; }
  /// Body-frame inertia about the trunk centre used by the SRB model.
  const Mat3& bodyInertia() const { return body_inertia_; }
  double gravity() const { return config_.gravity_mps2; }

  // ---- legs ----
  /// Hip (abduction joint) position of a leg in the body frame.
  Vec3 hipOffset(int leg) const;
  /// Foot position relative to the leg's hip, body frame.
  Vec3 footPositionInHip(int leg, const Vec3& q) const;
  /// Foot position in the body frame.
  Vec3 footPositionInBody(int leg, const Vec3& q) const;
  /// The leg's chain in the body frame, for drawing: hip (abduction) joint,
  /// thigh joint (after the lateral hip link), knee (end of the thigh), foot.
  std::array<Vec3, 4> legChainInBody(int leg, const Vec3& q) const;
  /// d footPosition / dq (3x3), body frame.
  Mat3 footJacobian(int leg, const Vec3& q) const;
  /// Analytic inverse kinematics for a foot position relative to the hip
  /// (body frame), knee-backward branch (calf < 0). Returns false and the
  /// closest solution if the point is out of reach.
  bool inverseKinematics(int leg, const Vec3& foot_in_hip, Vec3& q) const;
  /// Joint angles of a leg standing with the trunk centre `height_m` above
  /// flat ground, level, the foot under its thigh joint (the hip link plus
  /// `stance_width_extra_m` out): false when the legs cannot reach that
  /// height or a joint would be outside its limits. The one reach check of
  /// every stand height (stand controller, mission stand phases).
  bool standJoints(int leg, double height_m, double stance_width_extra_m, Vec3& q) const;
  /// The trunk heights every leg can stand at (standJoints), to 1 mm; for
  /// messages. min > max when there is none.
  struct HeightRange {
    double min_m = 0.0;
    double max_m = 0.0;
  };
  HeightRange standHeightRange(double stance_width_extra_m) const;
  /// Hip positions in the world for a base pose.
  std::array<Vec3, kNumLegs> hipPositionsWorld(const BasePose& pose) const;
  Vec3 jointMin() const;
  Vec3 jointMax() const;
  Vec3 jointTorqueLimit() const;

  // ---- arm (one pitch joint; q = 0 points forward, q > 0 lowers the gripper) ----
  const Vec3& armMount() const { return config_.arm.mount_m; }
  /// Gripper point in the body frame.
  Vec3 gripperPositionInBody(double q_arm) const;
  /// d gripper / d q_arm, body frame.
  Vec3 armJacobianInBody(double q_arm) const;
  /// Gripper point in the world.
  Vec3 gripperPositionWorld(const BasePose& pose, double q_arm) const;
  /// d gripper_world / d q_arm.
  Vec3 armJacobianWorld(const BasePose& pose, double q_arm) const;
  /// The arm's hinge point in the world.
  Vec3 armHingeWorld(const BasePose& pose) const;
  /// Unit axis of positive q_arm in the world (the body y axis): a point r on
  /// the arm moves as d r / d q = axis x (r - hinge).
  Vec3 armAxisWorld(const BasePose& pose) const;
  /// Inverse kinematics of the one-joint arm: the angle whose gripper point is
  /// closest to `point_world` for this base pose (the point's direction from
  /// the hinge in the arm's plane), clamped to the joint limits.
  double armAngleToward(const BasePose& pose, const Vec3& point_world) const;
  /// Joint torque that applies `force_world_n` at `point_world`, a point rigidly
  /// on the arm (or on a held object): tau = axis . ((point - hinge) x f); for
  /// the gripper point this is J_arm^T f.
  double armTorqueForForceAt(const BasePose& pose, const Vec3& point_world, const Vec3& force_world_n) const;

 private:
  RobotConfig config_;
  double total_mass_kg_ = 0.0;
  Mat3 body_inertia_ = Mat3::Zero();
};

}  // namespace locoman
