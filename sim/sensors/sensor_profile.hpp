#pragma once
/// @file
/// A sensor profile (config/sensors/*.yaml): every parameter of the
/// simulator's sensor and perception models (sensor_model.hpp), in SI units,
/// as the YAML gives them (noise densities as datasheets state them; the
/// model converts them to per-tick values: docs/sensors.md).
///
/// Loaded with the project's strict loader (config/config_node.hpp): every
/// key required, ranges checked, unknown keys rejected, errors as
/// "file:line: key 'a.b': ...". Overrides `--set sensors.KEY=VALUE` are passed
/// as overridesUnder(all, "sensors") to loadSensorProfile.

#include <cstdint>
#include <string>
#include <vector>

#include "locoman/config/config_node.hpp"
#include "locoman/core/types.hpp"

namespace locoman::sim {

/// Longest proprioceptive latency the delay line holds (ticks).
constexpr int kMaxSensorLatencyTicks = 8;
/// Captures in flight at once (latency / capture period + 1 must fit).
constexpr int kMaxPendingCaptures = 16;

/// One axis group (gyro or accelerometer) of the IMU.
struct InertialChannelProfile {
  double noise_density = 0.0;              ///< white noise, unit/sqrt(Hz) (gyro rad/s/sqrt(Hz), accel m/s^2/sqrt(Hz))
  double bias_random_walk = 0.0;           ///< bias random walk density, unit/s/sqrt(Hz) (per second: rate of the walk)
  double initial_bias_sigma = 0.0;         ///< 1-sigma of each axis' bias at start (unit)
  double range = 0.0;                      ///< saturation |value| per axis (unit); 0: none
};

struct ImuProfile {
  InertialChannelProfile gyro;             ///< rad/s
  InertialChannelProfile accel;            ///< m/s^2
  /// The IMU's own attitude estimate: white error per axis (rad, 1-sigma per
  /// sample) and a yaw drift (rad/s), as an on-device filter without a magnetometer shows.
  double orientation_noise_rad = 0.0;
  double yaw_drift_radps = 0.0;
};

struct JointSensorProfile {
  double counts_per_rev = 0.0;             ///< encoder counts per joint revolution; 0: no quantisation
  double velocity_noise_radps = 0.0;       ///< 1-sigma white noise of qd
  double torque_noise_nm = 0.0;            ///< 1-sigma white noise of the torque estimate
  double torque_scale = 1.0;               ///< estimate = scale * applied torque (current-to-torque constant error)
};

struct FootForceProfile {
  double noise_n = 0.0;                    ///< 1-sigma white noise per reading
  double bias_n = 0.0;                     ///< constant offset of every reading
  double bias_sigma_n = 0.0;               ///< 1-sigma of an extra per-foot offset drawn at start
  double scale = 1.0;                      ///< gain on the true force
  double contact_threshold_n = 0.0;        ///< nominal; 0: the flag is the simulator's contact (ideal switch)
  double contact_threshold_sigma_n = 0.0;  ///< 1-sigma of each foot's threshold about the nominal, drawn at start
};

struct PerceptionProfile {
  double capture_rate_hz = 1000.0;         ///< captures per second (1000: every tick)
  std::int64_t latency_ticks = 0;          ///< capture -> delivery
  double position_sigma_m = 0.0;           ///< per axis
  double angle_sigma_rad = 0.0;            ///< per axis of the rotation error
  double door_angle_sigma_rad = 0.0;       ///< door and handle angle
  double door_rate_sigma_radps = 0.0;
  double dropout_probability = 0.0;        ///< per capture and object: not delivered
  double burst_probability = 0.0;          ///< per capture: a burst of lost captures starts
  std::int64_t burst_ticks = 0;            ///< length of a burst
  double fov_half_angle_rad = 3.2;         ///< cone about the trunk's x axis (>= pi: all around)
  double range_m = 1000.0;                 ///< farthest object seen (from the trunk centre)
  bool occlude_held = false;               ///< a held box is not seen
};

/// A window of ticks [start_tick, start_tick + duration_ticks); duration 0: off.
struct FaultWindow {
  std::int64_t start_tick = 0;
  std::int64_t duration_ticks = 0;
  bool active(std::uint64_t tick) const {
    const auto t = static_cast<std::int64_t>(tick);
    return duration_ticks > 0 && t >= start_tick && t < start_tick + duration_ticks;
  }
};

/// Faults injected from the profile (docs/faults.md, for the tests of stale observations).
struct SensorFaults {
  FaultWindow imu_dropout;                 ///< imu_valid = false, values held
  FaultWindow perception_lost;             ///< no capture is delivered
  FaultWindow perception_bias;             ///< box positions offset by bias_m while active
  Vec3 perception_bias_m = Vec3::Zero();   ///< world frame
};

struct SensorProfile {
  std::string source;                      ///< file the profile came from (for messages)
  std::int64_t latency_ticks = 0;          ///< IMU, encoders and foot force: a reading of tick t arrives at t + latency
  ImuProfile imu;
  JointSensorProfile joints;
  FootForceProfile foot_force;
  PerceptionProfile perception;
  SensorFaults faults;
};

SensorProfile loadSensorProfile(const std::string& path);
/// With `--set sensors.*` overrides (prefix removed: overridesUnder(all, "sensors")).
SensorProfile loadSensorProfile(const std::string& path, const std::vector<ConfigOverride>& overrides);
SensorProfile loadSensorProfileFromString(const std::string& text, const std::string& source_name);
SensorProfile loadSensorProfileFromString(const std::string& text, const std::string& source_name,
                                          const std::vector<ConfigOverride>& overrides);
/// config/sensors/NAME.yaml under `config_dir` (default "config"), for `--sensors NAME`;
/// a name with a '/' or ".yaml" is taken as a path.
std::string sensorProfilePath(const std::string& name, const std::string& config_dir = "config");

}  // namespace locoman::sim
