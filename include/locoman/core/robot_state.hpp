#pragma once
/// @file
/// The values every layer from locomotion up shares: the base state estimate,
/// the object / door measurements as a sensor delivers them and the object /
/// door observations the controller tracks from them, one leg joint's
/// command, the gripper command. runtime/cycle_records.hpp
/// carries them in the cycle records; they live here so that the layers below
/// runtime (locomotion, mission) can use them too.

#include <cstdint>

#include "locoman/core/enum_names.hpp"
#include "locoman/core/types.hpp"

namespace locoman {

/// Base state: the controller's estimate (its state estimator, from the IMU
/// and the legs), or the simulator's truth in a SimTruth record.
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
  kGroundTruth = 1,  ///< the simulator's ground truth (a SimTruth record, the ideal sensor profile)
  kEstimate = 2,     ///< an estimator (runtime ObservationEstimator)
  kPerception = 3,   ///< a perception model / camera / motion capture (late, noisy, may drop out)
  kKinematics = 4,   ///< held: the pose from the arm's kinematics and the grasp (runtime/observation_tracker.hpp)
};
/// "none", "ground_truth", "estimate", "perception", "kinematics" (core/enum_names.hpp; src/core/robot_state.cpp).
EnumNames enumNames(ObservationSource);

/// Capacity of the object observations in a CycleInput.
constexpr int kMaxObservedObjects = 4;

/// One object (box) as a sensor measured it: a pose captured at `capture_tick`
/// (before the tick it is delivered in: perception latency), with its
/// standard deviations. No velocity: a camera gives poses.
struct ObjectMeasurement {
  bool valid = false;                   ///< false: no measurement delivered this tick
  ObservationSource source = ObservationSource::kNone;
  std::int32_t index = -1;              ///< index into the mission's object list
  std::uint64_t capture_tick = 0;       ///< the tick the pose was captured at
  Vec3 position_m = Vec3::Zero();       ///< centre, world
  Quat orientation = Quat::Identity();  ///< object-to-world
  double sigma_position_m = 0.0;        ///< per axis
  double sigma_angle_rad = 0.0;
};

/// The door as a sensor measured it (angles only; capture tick, sigma).
struct DoorMeasurement {
  bool valid = false;                   ///< false: no measurement delivered this tick
  ObservationSource source = ObservationSource::kNone;
  std::uint64_t capture_tick = 0;
  double angle_rad = 0.0;               ///< > 0: open (swung away from the robot side)
  double handle_angle_rad = 0.0;        ///< > 0: turned
  double sigma_angle_rad = 0.0;
};

/// One object (box) as the controller tracks it (runtime/observation_tracker.hpp
/// from the measurements; in a SimTruth record the simulator's truth).
struct ObjectObservation {
  bool valid = false;
  ObservationSource source = ObservationSource::kNone;
  std::int32_t index = -1;              ///< index into the world's object list (names live in the world description)
  Vec3 position_m = Vec3::Zero();       ///< centre, world
  Quat orientation = Quat::Identity();  ///< object-to-world
  Vec3 velocity_mps = Vec3::Zero();     ///< world frame
  Vec3 omega_radps = Vec3::Zero();      ///< world frame
  bool attached = false;                ///< held by the gripper
  std::uint64_t age_ticks = 0;          ///< ticks since the pose was captured (0 in a truth record)
};

/// The door as the controller tracks it (in a SimTruth record the simulator's truth).
struct DoorObservation {
  bool valid = false;                   ///< false: no door (or not observed)
  ObservationSource source = ObservationSource::kNone;
  double angle_rad = 0.0;               ///< > 0: open (swung away from the robot side)
  double rate_radps = 0.0;
  double handle_angle_rad = 0.0;        ///< > 0: turned
  bool latched = false;
  bool handle_attached = false;         ///< the gripper holds the handle
  std::uint64_t age_ticks = 0;          ///< ticks since the angles were captured (0 in a truth record)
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
