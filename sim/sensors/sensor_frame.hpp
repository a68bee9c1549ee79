#pragma once
/// @file
/// What the robot's sensors deliver in one 1 kHz tick, as the simulator's
/// sensor models (sensor_model.hpp) make it from the truth (sim/world.hpp
/// Sensors). It is the simulator's side of the record: the IO backend maps it
/// into the controller's CycleInput. Fixed size, no heap.
///
/// Frames: REP-103. Body quantities are in the trunk frame (x forward, y
/// left, z up); positions and orientations of observed objects in the world
/// frame; orientations are body-to-world.

#include <array>
#include <cstdint>

#include "locoman/config/world_config.hpp"  // kMaxBoxes
#include "locoman/core/field_visitor.hpp"
#include "locoman/core/types.hpp"

namespace locoman::sim {

/// One box as the perception system last reported it. Between deliveries the
/// last report is held (capture_tick tells its age, `fresh` whether it arrived
/// in this tick, as a message from the device would); valid = false until the
/// first report arrives.
struct BoxObservationMeasurement {
  bool valid = false;
  bool fresh = false;                   ///< this report arrived in this tick (false: held from an earlier one)
  std::uint64_t capture_tick = 0;       ///< tick the image was taken (delivery is later by the latency)
  Vec3 position_m = Vec3::Zero();       ///< centre, world
  Quat orientation = Quat::Identity();  ///< box-to-world
  double position_sigma_m = 0.0;        ///< 1-sigma per axis of position_m (the model's noise)
  double angle_sigma_rad = 0.0;         ///< 1-sigma per axis of the orientation's rotation error
};

/// The door as the perception system last reported it (held like a box's).
struct DoorObservationMeasurement {
  bool valid = false;
  bool fresh = false;                   ///< this report arrived in this tick
  std::uint64_t capture_tick = 0;
  double angle_rad = 0.0;               ///< > 0: open
  double rate_radps = 0.0;
  double handle_angle_rad = 0.0;        ///< > 0: turned
  double angle_sigma_rad = 0.0;         ///< 1-sigma of angle_rad and handle_angle_rad
};

struct SensorFrame {
  std::uint64_t tick = 0;               ///< the tick this frame is delivered in

  // IMU (at the trunk centre, axes along the trunk's).
  Quat imu_orientation = Quat::Identity();  ///< the IMU's own attitude estimate, body-to-world, with its error
  Vec3 imu_gyro_radps = Vec3::Zero();       ///< body frame
  Vec3 imu_accel_mps2 = Vec3::Zero();       ///< specific force, body frame
  bool imu_valid = true;                    ///< false: no sample this tick (the values are the last valid ones)
  bool imu_saturated = false;               ///< an axis of gyro or accelerometer is at its range (clipped)

  // Joint encoders and the motors' torque estimate, leg-major (FR hip, thigh, calf, FL ...).
  LegJointArray q_rad{};
  LegJointArray qd_radps{};
  LegJointArray tau_est_nm{};

  /// One scalar per foot (FR, FL, RR, RL), like Aliengo's foot force sensors: the
  /// normal (world z on the level ground) component of the contact force, with the sensor's errors.
  std::array<double, kNumLegs> foot_force_n{};
  /// The sensor's own contact flag: foot_force_n above the foot's threshold
  /// (which differs per foot and from the nominal: not exact).
  std::array<bool, kNumLegs> foot_contact{};

  /// What the gripper reports: something is held (a box or the door handle).
  bool gripper_holding = false;

  /// Perception: entries past the world's boxes stay invalid.
  std::array<BoxObservationMeasurement, kMaxBoxes> boxes{};
  DoorObservationMeasurement door;
};

// --- The fields, once each (core/field_visitor.hpp): for a log, a printer, a diff or a hash.

inline void visit(FieldVisitor& v, BoxObservationMeasurement& r) {
  v.field({"valid"}, r.valid);
  v.field({"fresh"}, r.fresh);
  v.field({"capture_tick"}, r.capture_tick);
  visitVec3(v, "position_m", r.position_m);
  visitQuat(v, "orientation", r.orientation);
  v.field({"position_sigma_m"}, r.position_sigma_m);
  v.field({"angle_sigma_rad"}, r.angle_sigma_rad);
}

inline void visit(FieldVisitor& v, DoorObservationMeasurement& r) {
  v.field({"valid"}, r.valid);
  v.field({"fresh"}, r.fresh);
  v.field({"capture_tick"}, r.capture_tick);
  v.field({"angle_rad"}, r.angle_rad);
  v.field({"rate_radps"}, r.rate_radps);
  v.field({"handle_angle_rad"}, r.handle_angle_rad);
  v.field({"angle_sigma_rad"}, r.angle_sigma_rad);
}

inline void visit(FieldVisitor& v, SensorFrame& r) {
  v.field({"tick"}, r.tick);
  visitQuat(v, "imu_orientation", r.imu_orientation);
  visitVec3(v, "imu_gyro_radps", r.imu_gyro_radps);
  visitVec3(v, "imu_accel_mps2", r.imu_accel_mps2);
  v.field({"imu_valid"}, r.imu_valid);
  v.field({"imu_saturated"}, r.imu_saturated);
  visitArray(v, "q_rad", r.q_rad);
  visitArray(v, "qd_radps", r.qd_radps);
  visitArray(v, "tau_est_nm", r.tau_est_nm);
  visitArray(v, "foot_force_n", r.foot_force_n);
  visitArray(v, "foot_contact", r.foot_contact);
  v.field({"gripper_holding"}, r.gripper_holding);
  visitStructArray(v, "boxes", r.boxes);
  visitStruct(v, "door", r.door);
}

}  // namespace locoman::sim
