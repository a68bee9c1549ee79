#pragma once
/// @file
/// The simulator's sensor and perception models: from the truth of a tick
/// (sim/world.hpp Sensors) to what the robot's devices would deliver
/// (sensor_frame.hpp). Outside the controller; the only random numbers of a
/// run are drawn here, from the seed the caller passes (the mission's).
///
/// Models (parameters: sensor_profile.hpp, config/sensors/*.yaml; the
/// datasheet figures and their conversion: docs/sensors.md):
///  - IMU: gyro and accelerometer = truth + bias + white noise, the bias a
///    random walk from an initial draw, optional saturation; the IMU's own
///    attitude estimate = truth with a yaw drift and white error.
///  - Joints: encoder quantisation (counts per rev), velocity noise, torque
///    estimate = scale * applied torque + noise.
///  - Foot force: one scalar per foot (the contact force's normal, world-z
///    component) with gain, bias and
///    noise; the contact flag compares it with a per-foot threshold drawn
///    about the nominal.
///  - Latency: these proprioceptive readings of tick t arrive at t + latency_ticks.
///  - Perception (boxes, door): captures at capture_rate_hz, delivered
///    latency_ticks later; position/angle noise, dropouts per object, bursts
///    of lost captures, no view outside a cone about the trunk's x axis or
///    beyond range_m, none of a held box (occlude_held). Between deliveries
///    the last report is held with its capture_tick.
///  - Faults: IMU dropout, perception lost, perception bias, each in a tick window.
///
/// All state (delay lines, biases, generators, captures in flight) is one
/// copyable value of fixed size (SensorModelState); measure() allocates
/// nothing and is deterministic: same profile, seed and truth -> same bits.
/// A zero sigma reproduces the input exactly (the draw still happens, so the
/// streams keep their shape whatever is switched off).

#include <array>
#include <cstdint>

#include "locoman/config/world_config.hpp"
#include "sim/sensors/random.hpp"
#include "sim/sensors/sensor_frame.hpp"
#include "sim/sensors/sensor_profile.hpp"
#include "sim/world.hpp"

namespace locoman::sim {

/// The proprioceptive part of a frame, as measured in one tick (the delay line holds these).
struct ProprioceptiveSample {
  Quat imu_orientation = Quat::Identity();
  Vec3 imu_gyro_radps = Vec3::Zero();
  Vec3 imu_accel_mps2 = Vec3::Zero();
  bool imu_valid = true;
  bool imu_saturated = false;
  LegJointArray q_rad{};
  LegJointArray qd_radps{};
  LegJointArray tau_est_nm{};
  std::array<double, kNumLegs> foot_force_n{};
  std::array<bool, kNumLegs> foot_contact{};
  bool gripper_holding = false;
};

/// One perception capture on its way to delivery (entries valid = seen and not dropped).
struct PerceptionCapture {
  std::uint64_t tick = 0;
  std::array<BoxObservationMeasurement, kMaxBoxes> boxes{};
  DoorObservationMeasurement door;
};

struct SensorModelState {
  Rng imu_rng, joint_rng, foot_rng, perception_rng;
  Vec3 gyro_bias_radps = Vec3::Zero();
  Vec3 accel_bias_mps2 = Vec3::Zero();
  double yaw_error_rad = 0.0;                      ///< the IMU attitude's accumulated yaw drift
  std::array<double, kNumLegs> foot_bias_n{};      ///< per-foot offset (drawn at start)
  std::array<double, kNumLegs> foot_threshold_n{}; ///< per-foot contact threshold (drawn at start)
  /// The IMU's last valid values (held during a dropout).
  Quat held_orientation = Quat::Identity();
  Vec3 held_gyro_radps = Vec3::Zero();
  Vec3 held_accel_mps2 = Vec3::Zero();
  bool held_saturated = false;
  /// Delay line: sample k of the run at delay[k % size].
  std::array<ProprioceptiveSample, kMaxSensorLatencyTicks + 1> delay{};
  std::uint64_t samples = 0;                       ///< samples measured so far
  /// Captures in flight, oldest at pending_head.
  std::array<PerceptionCapture, kMaxPendingCaptures> pending{};
  int pending_head = 0;
  int pending_count = 0;
  /// What perception last delivered (held between deliveries).
  std::array<BoxObservationMeasurement, kMaxBoxes> delivered_boxes{};
  DoorObservationMeasurement delivered_door;
  std::int64_t last_capture_index = -1;            ///< floor(tick * rate * tick_s) of the last capture
  std::uint64_t burst_end_tick = 0;                ///< captures before this tick are lost (a burst)
};

// The state's fields, once each (core/field_visitor.hpp): snapshots, hashes, printing.
void visit(FieldVisitor& v, ProprioceptiveSample& r);
void visit(FieldVisitor& v, PerceptionCapture& r);
void visit(FieldVisitor& v, SensorModelState& r);

class SensorModel {
 public:
  /// `door`: where the door is (its panel centre is what must be in view); a
  /// disabled door (the default) is never observed. Draws the start biases and thresholds.
  SensorModel(const SensorProfile& profile, std::uint64_t seed, const DoorConfig& door = DoorConfig{});

  /// One tick: measures `truth`, delivers the frame of tick `tick` (the
  /// proprioceptive sample of tick - latency, the perception delivered by now).
  /// Call once per tick, ticks increasing.
  void measure(const Sensors& truth, std::uint64_t tick, SensorFrame& out);

  const SensorProfile& profile() const { return profile_; }
  const SensorModelState& state() const { return state_; }
  /// Restores a state taken from a model of the same profile and door (snapshots, goto).
  void restore(const SensorModelState& state) { state_ = state; }
  /// FNV-1a 64 over every field of the state (core/hash.hpp), for a plant's state hash.
  std::uint64_t stateHash() const;

 private:
  void measureProprioception(const Sensors& truth, std::uint64_t tick, ProprioceptiveSample& s);
  void capturePerception(const Sensors& truth, std::uint64_t tick);
  void deliverPerception(std::uint64_t tick);
  bool inView(const Sensors& truth, const Vec3& point_world_m) const;

  SensorProfile profile_;
  DoorConfig door_;
  // Per-tick values derived from the profile once.
  double gyro_sigma_ = 0.0, gyro_walk_sigma_ = 0.0, accel_sigma_ = 0.0, accel_walk_sigma_ = 0.0;
  double encoder_step_rad_ = 0.0;
  double cos_half_angle_ = -1.0;
  bool exact_contact_ = true;
  SensorModelState state_;
};

}  // namespace locoman::sim
