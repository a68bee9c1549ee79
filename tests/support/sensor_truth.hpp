#pragma once
/// @file
/// Hand-built simulator truth for the sensor model tests (sim/world.hpp
/// Sensors) and a profile from a shipped file with overrides.

#include <string>
#include <vector>

#include "locoman/config/config_node.hpp"
#include "sim/sensors/sensor_profile.hpp"
#include "sim/world.hpp"

namespace locoman::testing {

/// A truth that varies with `tick` in every field the sensor models read:
/// trunk at the origin facing +x, `num_boxes` boxes 1 m ahead, a door (when `door`).
inline sim::Sensors varyingTruth(std::uint64_t tick, int num_boxes = 2, bool door = false) {
  sim::Sensors s;
  s.tick = tick;
  const double t = static_cast<double>(tick) * 1e-3;
  for (int i = 0; i < kNumLegJoints; ++i) {
    s.q_rad[i] = 0.3 * std::sin(t + 0.1 * i) - 0.05 * i;
    s.qd_radps[i] = 0.3 * std::cos(t + 0.1 * i);
    s.tau_nm[i] = 5.0 * std::sin(3.0 * t + i);
  }
  s.imu.orientation = Quat(Eigen::AngleAxisd(0.1 * std::sin(t), Vec3(0.3, 0.4, 0.866).normalized()));
  s.imu.gyro_radps = Vec3(0.1 * std::cos(t), -0.2 * std::sin(2 * t), 0.05);
  s.imu.accel_mps2 = Vec3(0.3 * std::sin(t), 0.1, 9.81 + 0.2 * std::cos(t));
  s.base.position_m = Vec3(0.0, 0.0, 0.4);
  s.base.orientation = Quat::Identity();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const bool stance = ((tick / 200) + leg) % 2 == 0;
    s.foot_contact[leg] = stance;
    s.foot_force_world_n[leg] = stance ? Vec3(2.0 * std::sin(t), 1.0, 120.0 + 10.0 * std::sin(t + leg)) : Vec3::Zero();
  }
  s.num_boxes = num_boxes;
  for (int b = 0; b < num_boxes; ++b) {
    s.boxes[b].state.position_m = Vec3(1.0, 0.3 * b, 0.1 + 0.01 * std::sin(t));
    s.boxes[b].state.orientation = Quat(Eigen::AngleAxisd(0.2 * b + 0.01 * t, Vec3::UnitZ()));
  }
  if (door) {
    s.door.present = true;
    s.door.angle_rad = 0.2 * t;
    s.door.velocity_radps = 0.2;
    s.door.handle_angle_rad = 0.1 * std::sin(t);
  }
  return s;
}

/// The shipped profile config/sensors/NAME.yaml with `--set sensors.*`-style overrides.
inline sim::SensorProfile sensorProfile(const std::string& name, const std::vector<std::string>& sets = {}) {
  return sim::loadSensorProfile(sim::sensorProfilePath(name), parseConfigOverrides(sets));
}

}  // namespace locoman::testing
