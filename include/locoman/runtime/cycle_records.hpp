#pragma once
/// @file
/// The two records that cross the controller boundary once per 1 kHz tick.
/// Everything the controller knows of the world arrives in a CycleInput;
/// everything it does leaves in a CycleOutput. Both are fixed-size (no heap),
/// so the 1 kHz path never allocates and a log of inputs replays bit for bit.

#include <array>
#include <cstdint>

#include "locoman/arm/arm_driver.hpp"  // ArmCommand
#include "locoman/can/can_frame.hpp"
#include "locoman/core/fixed_vector.hpp"
#include "locoman/core/robot_state.hpp"  // BaseStateEstimate, JointCommand, observations, GripperCommand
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

struct CycleInput {
  std::uint64_t tick = 0;                 ///< 1 kHz tick index
  LegJointArray q_rad{};                  ///< leg joints, leg-major (FR hip, thigh, calf, FL ...)
  LegJointArray qd_radps{};
  ImuReading imu;
  BaseStateEstimate base;
  std::array<bool, kNumLegs> foot_contact{};
  CanFrameList can_rx;                    ///< frames received since the last tick, in order
  OperatorCommand command;
  /// Objects (boxes) and the door as observed. In simulation these are the
  /// simulator's ground truth (source = kGroundTruth), as `base` is; an
  /// ObservationEstimator (runtime/controller.hpp) may replace them. Entries
  /// past the world's objects have valid = false.
  ObjectObservationList objects{};
  DoorObservation door;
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

}  // namespace locoman
