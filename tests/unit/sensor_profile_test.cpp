// Sensor profiles (config/sensors/*.yaml, sim/sensors/sensor_profile.hpp):
// the shipped ones load, every key is checked, errors name file:line:key.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>

#include "locoman/core/error.hpp"
#include "sim/sensors/sensor_profile.hpp"

namespace locoman {
namespace {

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(SensorProfile, ShippedProfilesLoad) {
  const sim::SensorProfile r = sim::loadSensorProfile("config/sensors/realistic.yaml");
  EXPECT_EQ(r.latency_ticks, 1);
  EXPECT_DOUBLE_EQ(r.imu.gyro.noise_density, 2.443e-4);
  EXPECT_EQ(r.perception.latency_ticks, 50);
  EXPECT_DOUBLE_EQ(r.perception.capture_rate_hz, 30.0);
  EXPECT_TRUE(r.perception.occlude_held);
  EXPECT_EQ(r.faults.imu_dropout.duration_ticks, 0);
  const sim::SensorProfile i = sim::loadSensorProfile("config/sensors/ideal.yaml");
  EXPECT_EQ(i.latency_ticks, 0);
  EXPECT_EQ(i.perception.latency_ticks, 0);
  EXPECT_DOUBLE_EQ(i.perception.capture_rate_hz, 1000.0);
  EXPECT_EQ(i.source, "config/sensors/ideal.yaml");
}

TEST(SensorProfile, NameOrPath) {
  EXPECT_EQ(sim::sensorProfilePath("realistic"), "config/sensors/realistic.yaml");
  EXPECT_EQ(sim::sensorProfilePath("ideal", "/x/config"), "/x/config/sensors/ideal.yaml");
  EXPECT_EQ(sim::sensorProfilePath("my/own.yaml"), "my/own.yaml");
  EXPECT_NE(errorOf([] { sim::sensorProfilePath(""); }), "");
}

TEST(SensorProfile, OverridesAreValidatedAndNamed) {
  const sim::SensorProfile p = sim::loadSensorProfile(
      "config/sensors/realistic.yaml",
      parseConfigOverrides({"perception.latency_s=0.1", "faults.perception_bias.position_m=[0.03, 0, 0]"}));
  EXPECT_EQ(p.perception.latency_ticks, 100);
  EXPECT_DOUBLE_EQ(p.faults.perception_bias_m.x(), 0.03);
  EXPECT_EQ(errorOf([] {
              sim::loadSensorProfile("config/sensors/realistic.yaml",
                                     parseConfigOverrides({"imu.gyro.noise_density=-1"}));
            }),
            "config/sensors/realistic.yaml (--set imu.gyro.noise_density=-1): key 'imu.gyro.noise_density': value -1 "
            "out of range [0, 0.1]");
  EXPECT_EQ(errorOf([] {
              sim::loadSensorProfile("config/sensors/realistic.yaml", parseConfigOverrides({"imu.colour=red"}));
            }),
            "config/sensors/realistic.yaml (--set imu.colour=red): key 'imu.colour': unknown key");
}

// The shipped ideal profile with one line replaced (for file:line errors).
std::string idealWith(const std::string& from, const std::string& to) {
  std::string text;
  {
    FILE* f = std::fopen("config/sensors/ideal.yaml", "rb");
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
    std::fclose(f);
  }
  const std::size_t at = text.find(from);
  if (at == std::string::npos) throw std::runtime_error("no '" + from + "' in ideal.yaml");
  return text.replace(at, from.size(), to);
}

int lineOf(const std::string& text, const std::string& what) {
  const std::size_t at = text.find(what);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
}

TEST(SensorProfile, ErrorsNameFileLineAndKey) {
  {
    const std::string t = idealWith("  velocity_noise_radps: 0.0", "  velocity_noise_radps: 0.0\n  velocty: 1");
    EXPECT_EQ(errorOf([&] { sim::loadSensorProfileFromString(t, "s.yaml"); }),
              "s.yaml:" + std::to_string(lineOf(t, "velocty")) + ": key 'joints.velocty': unknown key");
  }
  {
    const std::string t = idealWith("  noise_n: 0.0", "  noise_n: 900");
    EXPECT_EQ(errorOf([&] { sim::loadSensorProfileFromString(t, "s.yaml"); }),
              "s.yaml:" + std::to_string(lineOf(t, "noise_n: 900")) +
                  ": key 'foot_force.noise_n': value 900 out of range [0, 200]");
  }
  {
    const std::string t = idealWith("  latency_s: 0.0\n  position_sigma_m", "  latency_s: 0.0505\n  position_sigma_m");
    const std::string e = errorOf([&] { sim::loadSensorProfileFromString(t, "s.yaml"); });
    EXPECT_EQ(e.rfind("s.yaml:" + std::to_string(lineOf(t, "latency_s: 0.0505")) +
                          ": key 'perception.latency_s': must be a whole number of ticks",
                      0),
              0u)
        << e;
  }
  {
    const std::string t = idealWith("  torque_scale: 1.0\n", "");
    const std::string e = errorOf([&] { sim::loadSensorProfileFromString(t, "s.yaml"); });
    EXPECT_NE(e.find("key 'joints.torque_scale'"), std::string::npos) << e;
  }
  {
    // Too many captures in flight for the fixed queue.
    const std::string t = idealWith("  latency_s: 0.0\n  position_sigma_m", "  latency_s: 0.5\n  position_sigma_m");
    const std::string e = errorOf([&] { sim::loadSensorProfileFromString(t, "s.yaml"); });
    EXPECT_NE(e.find("key 'perception.latency_s': holds more than"), std::string::npos) << e;
  }
  {
    const std::string t = idealWith("  counts_per_rev: 0 ", "  counts_per_rev: 3 ");
    const std::string e = errorOf([&] { sim::loadSensorProfileFromString(t, "s.yaml"); });
    EXPECT_NE(e.find("key 'joints.counts_per_rev': must be 0"), std::string::npos) << e;
  }
}

}  // namespace
}  // namespace locoman
