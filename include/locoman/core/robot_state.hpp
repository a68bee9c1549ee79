#pragma once
/// @file
/// The values every layer from locomotion up shares: the base state and the
/// object / door observations as an IO backend or an estimator provides them,
/// one leg joint's command, the gripper command. runtime/cycle_records.hpp
/// carries them in the cycle records; they live here so that the layers below
/// runtime (locomotion, mission) can use them too.

#include <cstdint>

#include "locoman/core/enum_names.hpp"
#include "locoman/core/types.hpp"

namespace locoman {

/// Base state as the IO backend provides it (in simulation: ground truth).
struct BaseStateEstimate {
  Vec3 position_m = Vec3::Zero();       ///< trunk centre, world
  Vec3 rpy_rad = Vec3::Zero();          ///< ZYX Euler angles
  Vec3 velocity_mps = Vec3::Zero();     ///< world frame
  Vec3 omega_radps = Vec3::Zero();      ///< world frame
  bool valid = false;
};

/// Per-joint command: tau = tau_ff + kp (q_des - q) + kd (qd_des - qd).
struct JointCommand {
  double tau_ff_nm = 0.0;
  double q_des_rad = 0.0;
  double qd_des_radps = 0.0;
  double kp_nm_per_rad = 0.0;
  double kd_nms_per_rad = 0.0;
};

/// Who produced an observation.
enum class ObservationSource : std::int32_t {
  kNone = 0,         ///< not observed (valid = false)
  kGroundTruth = 1,  ///< the simulator's ground truth
  kEstimate = 2,     ///< an estimator (runtime ObservationEstimator)
};
/// "none", "ground_truth", "estimate" (core/enum_names.hpp; src/core/robot_state.cpp).
EnumNames enumNames(ObservationSource);

/// Capacity of the object observations in a CycleInput.
constexpr int kMaxObservedObjects = 4;

/// One object (box) as observed. In simulation: the simulator's ground truth.
struct ObjectObservation {
  bool valid = false;
  ObservationSource source = ObservationSource::kNone;
  std::int32_t index = -1;              ///< index into the world's object list (names live in the world description)
  Vec3 position_m = Vec3::Zero();       ///< centre, world
  Quat orientation = Quat::Identity();  ///< object-to-world
  Vec3 velocity_mps = Vec3::Zero();     ///< world frame
  Vec3 omega_radps = Vec3::Zero();      ///< world frame
  bool attached = false;                ///< held by the gripper
};

/// The door as observed. In simulation: the simulator's ground truth.
struct DoorObservation {
  bool valid = false;                   ///< false: no door (or not observed)
  ObservationSource source = ObservationSource::kNone;
  double angle_rad = 0.0;               ///< > 0: open (swung away from the robot side)
  double rate_radps = 0.0;
  double handle_angle_rad = 0.0;        ///< > 0: turned
  bool latched = false;
  bool handle_attached = false;         ///< the gripper holds the handle
  std::uint64_t frame_contact_count = 0;  ///< ticks with a robot part touching the door frame, since start
};

/// The gripper command of a cycle (a level: the gripper keeps the last state).
enum class GripperCommand : std::int32_t {
  kKeep = 0,   ///< do not drive the gripper this tick
  kOpen = 1,   ///< open: release what is held
  kClose = 2,  ///< close: grasp an object within reach (simulation: docs/simulator.md)
};
/// "keep", "open", "close" (core/enum_names.hpp; src/core/robot_state.cpp).
EnumNames enumNames(GripperCommand);

}  // namespace locoman
