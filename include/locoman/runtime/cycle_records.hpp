#pragma once
/// @file
/// The two records that cross the controller boundary once per 1 kHz tick.
/// Everything the controller knows of the world arrives in a CycleInput: what
/// the robot's sensors deliver (IMU, joint encoders and torque estimates, foot
/// force sensors, CAN frames, the gripper's state, the operator's commands,
/// time-stamped object / door measurements), never the simulator's truth
/// (runtime/sim_truth.hpp: a record for observers only). Everything it does
/// leaves in a CycleOutput. Both are fixed-size (no heap),
/// so the 1 kHz path never allocates and a log of inputs replays bit for bit.

#include <array>
#include <cstdint>

#include "locoman/arm/arm_command.hpp"
#include "locoman/can/can_frame.hpp"
#include "locoman/core/fixed_vector.hpp"
#include "locoman/core/robot_state.hpp"  // BaseStateEstimate, JointCommand, observations, GripperCommand
#include "locoman/core/types.hpp"
#include "locoman/runtime/diagnostics.hpp"

namespace locoman {

constexpr std::size_t kMaxCanFramesPerCycle = 16;
using CanFrameList = FixedVector<CanFrame, kMaxCanFramesPerCycle>;

struct ImuReading {
  Quat orientation = Quat::Identity();  ///< body-to-world, the device's own attitude estimate
  Vec3 gyro_radps = Vec3::Zero();       ///< body frame
  Vec3 accel_mps2 = Vec3::Zero();       ///< specific force, body frame
  bool valid = false;                   ///< false: no reading this tick (dropout; the values are the last valid ones)
  bool saturated = false;               ///< an axis of the gyro or accelerometer is at its range (clipped)
};

/// What the gripper reports of itself.
struct GripperReading {
  bool holding = false;  ///< closed on something (which object: the controller decides, observation_tracker.hpp)
};


/// Operator / mission-level commands.
struct OperatorCommand {
  double vx_mps = 0.0;         ///< forward speed, yaw-aligned frame
  double vy_mps = 0.0;         ///< lateral speed, yaw-aligned frame
  double yaw_rate_radps = 0.0;
  double height_m = 0.0;       ///< 0: use the configured default
  /// Operator abort / safe stop. Consumers latch it: once seen, a mission
  /// aborts to its safe stop even if the flag drops again.
  bool stop = false;
  /// Operator pause, a level: paused while set, resumed when cleared.
  bool pause = false;
};

using ObjectObservationList = std::array<ObjectObservation, kMaxObservedObjects>;
using ObjectMeasurementList = std::array<ObjectMeasurement, kMaxObservedObjects>;

struct CycleInput {
  std::uint64_t tick = 0;                 ///< 1 kHz tick index
  LegJointArray q_rad{};                  ///< leg joint encoders, leg-major (FR hip, thigh, calf, FL ...)
  LegJointArray qd_radps{};
  LegJointArray tau_est_nm{};             ///< the drives' torque estimates
  ImuReading imu;
  std::array<double, kNumLegs> foot_force_n{};  ///< foot force sensors (one normal force per foot)
  CanFrameList can_rx;                    ///< frames received since the last tick, in order
  OperatorCommand command;
  GripperReading gripper;
  /// Object (box) and door measurements delivered this tick (valid = false:
  /// none), each with its capture tick and sigma. Entry i is object i of the
  /// mission; the controller tracks them (runtime/observation_tracker.hpp).
  ObjectMeasurementList objects{};
  DoorMeasurement door;
};


struct CycleOutput {
  std::uint64_t tick = 0;
  std::array<JointCommand, kNumLegJoints> joints{};
  CanFrameList can_tx;                    ///< frames to send this tick, in order
  int phase = 0;                          ///< controller-defined phase index
  GripperCommand gripper = GripperCommand::kKeep;
  /// The command handed to the arm driver this tick (what the driver then
  /// sends depends on its state: diag.arm). All zero / disabled without an arm driver.
  ArmCommand arm_command;
  Diagnostics diag;
};

// --- The records' fields, once each, for the run-log codec, printer, diff and
// export (core/field_visitor.hpp). Adding a field to a record: one line in its
// visit function below (at the end of it), and bump the record's version in
// replay/log_format.hpp (kInputRecordVersion / kOutputRecordVersion).

inline void visit(FieldVisitor& v, ImuReading& r) {
  visitQuat(v, "orientation", r.orientation);
  visitVec3(v, "gyro_radps", r.gyro_radps);
  visitVec3(v, "accel_mps2", r.accel_mps2);
  v.field({"valid"}, r.valid);
  v.field({"saturated"}, r.saturated);
}

inline void visit(FieldVisitor& v, GripperReading& r) { v.field({"holding"}, r.holding); }

inline void visit(FieldVisitor& v, ObjectMeasurement& r) {
  v.field({"valid"}, r.valid);
  visitEnum(v, "source", r.source);
  v.field({"index"}, r.index);
  v.field({"capture_tick"}, r.capture_tick);
  visitVec3(v, "position_m", r.position_m);
  visitQuat(v, "orientation", r.orientation);
  v.field({"sigma_position_m"}, r.sigma_position_m);
  v.field({"sigma_angle_rad"}, r.sigma_angle_rad);
}

inline void visit(FieldVisitor& v, DoorMeasurement& r) {
  v.field({"valid"}, r.valid);
  visitEnum(v, "source", r.source);
  v.field({"capture_tick"}, r.capture_tick);
  v.field({"angle_rad"}, r.angle_rad);
  v.field({"handle_angle_rad"}, r.handle_angle_rad);
  v.field({"sigma_angle_rad"}, r.sigma_angle_rad);
}

inline void visit(FieldVisitor& v, BaseStateEstimate& r) {
  visitVec3(v, "position_m", r.position_m);
  visitVec3(v, "rpy_rad", r.rpy_rad);
  visitVec3(v, "velocity_mps", r.velocity_mps);
  visitVec3(v, "omega_radps", r.omega_radps);
  v.field({"valid"}, r.valid);
}

inline void visit(FieldVisitor& v, OperatorCommand& r) {
  v.field({"vx_mps"}, r.vx_mps);
  v.field({"vy_mps"}, r.vy_mps);
  v.field({"yaw_rate_radps"}, r.yaw_rate_radps);
  v.field({"height_m"}, r.height_m);
  v.field({"stop"}, r.stop);
  v.field({"pause"}, r.pause);
}

inline void visit(FieldVisitor& v, ObjectObservation& r) {
  v.field({"valid"}, r.valid);
  visitEnum(v, "source", r.source);
  v.field({"index"}, r.index);
  visitVec3(v, "position_m", r.position_m);
  visitQuat(v, "orientation", r.orientation);
  visitVec3(v, "velocity_mps", r.velocity_mps);
  visitVec3(v, "omega_radps", r.omega_radps);
  v.field({"attached"}, r.attached);
  v.field({"age_ticks"}, r.age_ticks);
}

inline void visit(FieldVisitor& v, DoorObservation& r) {
  v.field({"valid"}, r.valid);
  visitEnum(v, "source", r.source);
  v.field({"angle_rad"}, r.angle_rad);
  v.field({"rate_radps"}, r.rate_radps);
  v.field({"handle_angle_rad"}, r.handle_angle_rad);
  v.field({"latched"}, r.latched);
  v.field({"handle_attached"}, r.handle_attached);
  v.field({"age_ticks"}, r.age_ticks);
}

inline void visit(FieldVisitor& v, ArmCommand& r) {
  v.field({"enable"}, r.enable);
  v.field({"zero"}, r.zero);
  v.field({"clear_faults"}, r.clear_faults);
  v.field({"hold"}, r.hold);
  v.field({"q_des_rad"}, r.q_des_rad);
  v.field({"qd_des_radps"}, r.qd_des_radps);
  v.field({"kp_nm_per_rad"}, r.kp_nm_per_rad);
  v.field({"kd_nms_per_rad"}, r.kd_nms_per_rad);
  v.field({"tau_ff_nm"}, r.tau_ff_nm);
}

inline void visit(FieldVisitor& v, CycleInput& r) {
  v.field({"tick"}, r.tick);
  visitArray(v, "q_rad", r.q_rad);
  visitArray(v, "qd_radps", r.qd_radps);
  visitArray(v, "tau_est_nm", r.tau_est_nm);
  visitStruct(v, "imu", r.imu);
  visitArray(v, "foot_force_n", r.foot_force_n);
  visitList(v, "can_rx", r.can_rx);
  visitStruct(v, "command", r.command);
  visitStruct(v, "gripper", r.gripper);
  visitStructArray(v, "objects", r.objects);
  visitStruct(v, "door", r.door);
}

inline void visit(FieldVisitor& v, JointCommand& r) {
  v.field({"tau_ff_nm"}, r.tau_ff_nm);
  v.field({"q_des_rad"}, r.q_des_rad);
  v.field({"qd_des_radps"}, r.qd_des_radps);
  v.field({"kp_nm_per_rad"}, r.kp_nm_per_rad);
  v.field({"kd_nms_per_rad"}, r.kd_nms_per_rad);
}

inline void visit(FieldVisitor& v, CycleOutput& r) {
  v.field({"tick"}, r.tick);
  visitStructArray(v, "joints", r.joints);
  visitList(v, "can_tx", r.can_tx);
  field(v, {"phase"}, r.phase);
  visitStruct(v, "diag", r.diag);
  visitEnum(v, "gripper", r.gripper);
  visitStruct(v, "arm_command", r.arm_command);
}

}  // namespace locoman
