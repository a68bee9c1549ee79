// The sensor models on the simulator's own truth (sim/world.hpp): a robot
// standing in the box and door worlds, measured with the realistic profile.
// measure() allocates nothing; the objects are seen, late by the latency;
// the foot force sensors report contact; the IMU agrees with the truth on average.

#include <gtest/gtest.h>

#include "sim/arm_plant.hpp"
#include "sim/sensors/sensor_model.hpp"
#include "sim/sim_backend.hpp"
#include "support/alloc_counter.hpp"
#include "support/standing_world.hpp"

namespace locoman::sim {
namespace {

TEST(SensorWorld, RealisticProfileOnAStandingRobot) {
  const RobotConfig robot = loadRobotConfig("config/robot/aliengo.yaml");
  const SensorProfile profile = loadSensorProfile("config/sensors/realistic.yaml");
  for (const char* file : {"config/world/box_8kg.yaml", "config/world/door.yaml"}) {
    SCOPED_TRACE(file);
    const WorldConfig wc = loadWorldConfig(file);
    test::StandingWorld rig(robot, wc);
    World& world = rig.world;
    SimBackend& backend = rig.backend;
    CycleInput& in = rig.in;
    const CycleOutput& out = rig.out;
    SensorModel model(profile, 2026, wc.door);
    // Oldest report: the latency, a burst of lost captures (0.2 s) and a few single dropouts.
    constexpr std::uint64_t kMaxAge = 50 + 200 + 3 * 34;
    SensorFrame f;
    long allocations = 0;
    int contact_agree = 0, samples = 0;
    Vec3 accel_error_sum = Vec3::Zero();
    for (std::uint64_t tick = 0; tick < 1500; ++tick) {
      backend.read(tick, in);
      const long before = test::allocationCount();
      model.measure(world.sensors(), tick, f);
      allocations += test::allocationCount() - before;
      backend.write(out);
      if (tick < 500) continue;  // settled
      const Sensors& s = world.sensors();
      for (int leg = 0; leg < kNumLegs; ++leg) contact_agree += f.foot_contact[leg] == s.foot_contact[leg];
      accel_error_sum += f.imu_accel_mps2 - s.imu.accel_mps2;
      ++samples;
      ASSERT_TRUE(f.imu_valid);
      if (wc.door.enabled) {
        ASSERT_TRUE(f.door.valid);
        EXPECT_GE(tick - f.door.capture_tick, 50u);
        EXPECT_LE(tick - f.door.capture_tick, kMaxAge);
        EXPECT_NEAR(f.door.angle_rad, s.door.angle_rad, 0.05);
      } else {
        ASSERT_TRUE(f.boxes[0].valid);
        EXPECT_GE(tick - f.boxes[0].capture_tick, 50u);
        EXPECT_LE(tick - f.boxes[0].capture_tick, kMaxAge);
        EXPECT_LT((f.boxes[0].position_m - s.boxes[0].state.position_m).norm(), 0.03);
        EXPECT_FALSE(f.boxes[1].valid);  // past the world's boxes
      }
    }
    EXPECT_EQ(allocations, 0);
    {  // the counter is live: a model built from a profile copies its strings
      const long at = test::allocationCount();
      const SensorModel copy(profile, 1, wc.door);
      EXPECT_GT(test::allocationCount(), at);
    }
    EXPECT_EQ(contact_agree, 4 * samples);  // standing: about 120 N a foot, far above 20 +- 5 N
    // The accelerometer's error averages to its bias (|b| ~ 0.02 m/s^2 per axis), not to the noise.
    EXPECT_LT((accel_error_sum / samples).norm(), 0.1);
  }
}

}  // namespace
}  // namespace locoman::sim
