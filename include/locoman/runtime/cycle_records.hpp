#pragma once
/// @file
/// The two records that cross the controller boundary once per 1 kHz tick.
/// Everything the controller knows of the world arrives in a CycleInput;
/// everything it does leaves in a CycleOutput. Both are fixed-size (no heap),
/// so the 1 kHz path never allocates and a log of inputs replays bit for bit.

#include <array>
#include <cstdint>

#include "locoman/can/can_frame.hpp"
#include "locoman/core/fixed_vector.hpp"
#include "locoman/core/types.hpp"
#include "locoman/runtime/diagnostics.hpp"

namespace locoman {

constexpr std::size_t kMaxCanFramesPerCycle = 16;
using CanFrameList = FixedVector<CanFrame, kMaxCanFramesPerCycle>;

struct ImuReading {
  Quat orientation = Quat::Identity();  ///< body-to-world
  Vec3 gyro_radps = Vec3::Zero();       ///< body frame
  Vec3 accel_mps2 = Vec3::Zero();       ///< specific force, body frame
};

/// Base state as the IO backend provides it (in simulation: ground truth).
struct BaseStateEstimate {
  Vec3 position_m = Vec3::Zero();       ///< trunk centre, world
  Vec3 rpy_rad = Vec3::Zero();          ///< ZYX Euler angles
  Vec3 velocity_mps = Vec3::Zero();     ///< world frame
  Vec3 omega_radps = Vec3::Zero();      ///< world frame
  bool valid = false;
};

/// Operator / mission-level commands.
struct OperatorCommand {
  double vx_mps = 0.0;         ///< forward speed, yaw-aligned frame
  double vy_mps = 0.0;         ///< lateral speed, yaw-aligned frame
  double yaw_rate_radps = 0.0;
  double height_m = 0.0;       ///< 0: use the configured default
  bool stop = false;           ///< request a safe stop
};

struct CycleInput {
  std::uint64_t tick = 0;                 ///< 1 kHz tick index
  LegJointArray q_rad{};                  ///< leg joints, leg-major (FR hip, thigh, calf, FL ...)
  LegJointArray qd_radps{};
  ImuReading imu;
  BaseStateEstimate base;
  std::array<bool, kNumLegs> foot_contact{};
  CanFrameList can_rx;                    ///< frames received since the last tick, in order
  OperatorCommand command;
};

/// Per-joint command: tau = tau_ff + kp (q_des - q) + kd (qd_des - qd).
struct JointCommand {
  double tau_ff_nm = 0.0;
  double q_des_rad = 0.0;
  double qd_des_radps = 0.0;
  double kp_nm_per_rad = 0.0;
  double kd_nms_per_rad = 0.0;
};

struct CycleOutput {
  std::uint64_t tick = 0;
  std::array<JointCommand, kNumLegJoints> joints{};
  CanFrameList can_tx;                    ///< frames to send this tick, in order
  int phase = 0;                          ///< controller-defined phase index
  Diagnostics diag;
};

}  // namespace locoman
