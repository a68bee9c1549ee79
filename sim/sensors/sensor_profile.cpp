#include "sim/sensors/sensor_profile.hpp"

#include <cmath>

#include "locoman/core/error.hpp"
#include "locoman/core/tick.hpp"

namespace locoman::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A duration in seconds that must be a whole number of ticks (of kTickSeconds).
std::int64_t wholeTicks(const ConfigNode& n, const std::string& key, double min_s, double max_s) {
  const double seconds = n.getDouble(key, min_s, max_s);
  const double ticks = seconds / kTickSeconds;
  const double rounded = std::round(ticks);
  if (std::abs(ticks - rounded) > 1e-6)
    n.fail(key, "must be a whole number of ticks of " + std::to_string(kTickSeconds) + " s");
  return static_cast<std::int64_t>(rounded);
}

InertialChannelProfile parseChannel(const ConfigNode& n, double max_noise, double max_walk, double max_bias,
                                    double max_range) {
  InertialChannelProfile c;
  c.noise_density = n.getDouble("noise_density", 0.0, max_noise);
  c.bias_random_walk = n.getDouble("bias_random_walk", 0.0, max_walk);
  c.initial_bias_sigma = n.getDouble("initial_bias_sigma", 0.0, max_bias);
  c.range = n.getDouble("range", 0.0, max_range);
  return c;
}

FaultWindow parseWindow(const ConfigNode& n) {
  FaultWindow w;
  w.start_tick = wholeTicks(n, "start_s", 0.0, 1e5);
  w.duration_ticks = wholeTicks(n, "duration_s", 0.0, 1e5);
  return w;
}

SensorProfile parse(const ConfigNode& root) {
  SensorProfile p;
  p.source = root.file();
  p.latency_ticks = wholeTicks(root, "latency_s", 0.0, kMaxSensorLatencyTicks * kTickSeconds);

  // Units of each channel: gyro rad/s, rad/s/sqrt(Hz), rad/s^2/sqrt(Hz); accel m/s^2 likewise.
  const ConfigNode imu = root.child("imu");
  p.imu.gyro = parseChannel(imu.child("gyro"), 0.1, 0.1, 1.0, 100.0);
  p.imu.accel = parseChannel(imu.child("accel"), 1.0, 1.0, 2.0, 1000.0);
  p.imu.orientation_noise_rad = imu.getDouble("orientation_noise_rad", 0.0, 0.2);
  p.imu.yaw_drift_radps = imu.getDouble("yaw_drift_radps", -0.1, 0.1);

  const ConfigNode j = root.child("joints");
  p.joints.counts_per_rev = j.getDouble("counts_per_rev", 0.0, 1e9);
  if (p.joints.counts_per_rev != 0.0 && p.joints.counts_per_rev < 16.0)
    j.fail("counts_per_rev", "must be 0 (no quantisation) or at least 16");
  p.joints.velocity_noise_radps = j.getDouble("velocity_noise_radps", 0.0, 10.0);
  p.joints.torque_noise_nm = j.getDouble("torque_noise_nm", 0.0, 50.0);
  p.joints.torque_scale = j.getDouble("torque_scale", 0.5, 1.5);

  const ConfigNode f = root.child("foot_force");
  p.foot_force.noise_n = f.getDouble("noise_n", 0.0, 200.0);
  p.foot_force.bias_n = f.getDouble("bias_n", -200.0, 200.0);
  p.foot_force.bias_sigma_n = f.getDouble("bias_sigma_n", 0.0, 200.0);
  p.foot_force.scale = f.getDouble("scale", 0.5, 1.5);
  p.foot_force.contact_threshold_n = f.getDouble("contact_threshold_n", 0.0, 500.0);
  p.foot_force.contact_threshold_sigma_n = f.getDouble("contact_threshold_sigma_n", 0.0, 200.0);

  const ConfigNode v = root.child("perception");
  PerceptionProfile& pp = p.perception;
  pp.capture_rate_hz = v.getDouble("capture_rate_hz", 1.0, 1.0 / kTickSeconds);
  pp.latency_ticks = wholeTicks(v, "latency_s", 0.0, 1.0);
  const double period_ticks = 1.0 / (pp.capture_rate_hz * kTickSeconds);
  if (static_cast<double>(pp.latency_ticks) / period_ticks + 2.0 > kMaxPendingCaptures)
    v.fail("latency_s", "holds more than " + std::to_string(kMaxPendingCaptures - 2) +
                            " captures in flight at capture_rate_hz " + std::to_string(pp.capture_rate_hz) +
                            " (sim/sensors/sensor_profile.hpp kMaxPendingCaptures)");
  pp.position_sigma_m = v.getDouble("position_sigma_m", 0.0, 1.0);
  pp.angle_sigma_rad = v.getDouble("angle_sigma_rad", 0.0, 1.0);
  pp.door_angle_sigma_rad = v.getDouble("door_angle_sigma_rad", 0.0, 1.0);
  pp.door_rate_sigma_radps = v.getDouble("door_rate_sigma_radps", 0.0, 10.0);
  pp.dropout_probability = v.getDouble("dropout_probability", 0.0, 1.0);
  pp.burst_probability = v.getDouble("burst_probability", 0.0, 1.0);
  pp.burst_ticks = wholeTicks(v, "burst_s", 0.0, 60.0);
  pp.fov_half_angle_rad = v.getDouble("fov_half_angle_rad", 0.0, kPi);
  pp.range_m = v.getDouble("range_m", 0.0, 1000.0);
  pp.occlude_held = v.getBool("occlude_held");

  const ConfigNode faults = root.child("faults");
  p.faults.imu_dropout = parseWindow(faults.child("imu_dropout"));
  p.faults.perception_lost = parseWindow(faults.child("perception_lost"));
  const ConfigNode bias = faults.child("perception_bias");
  p.faults.perception_bias = parseWindow(bias);
  p.faults.perception_bias_m = bias.getVec3("position_m", -1.0, 1.0);

  root.finish();
  return p;
}

}  // namespace

SensorProfile loadSensorProfile(const std::string& path) { return parse(ConfigNode::loadFile(path)); }

SensorProfile loadSensorProfile(const std::string& path, const std::vector<ConfigOverride>& overrides) {
  return parse(ConfigNode::loadFile(path, overrides));
}

SensorProfile loadSensorProfileFromString(const std::string& text, const std::string& source_name) {
  return parse(ConfigNode::loadString(text, source_name));
}

SensorProfile loadSensorProfileFromString(const std::string& text, const std::string& source_name,
                                          const std::vector<ConfigOverride>& overrides) {
  return parse(ConfigNode::loadString(text, source_name, overrides));
}

std::string sensorProfilePath(const std::string& name, const std::string& config_dir) {
  if (name.empty()) throw Error("sensor profile: empty name (expected e.g. realistic or ideal)");
  const bool is_path = name.find('/') != std::string::npos ||
                       (name.size() > 5 && name.compare(name.size() - 5, 5, ".yaml") == 0);
  if (is_path) return name;
  return config_dir + "/sensors/" + name + ".yaml";
}

}  // namespace locoman::sim
