// The view recorder: sampling (display rate plus exact event ticks), the
// positions it exports (model kinematics, door geometry = the ODE bodies),
// and the file format's header.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "locoman/core/error.hpp"
#include "sim/door_geometry.hpp"
#include "sim/view_recorder.hpp"
#include "sim/world.hpp"

namespace locoman::sim {
namespace {

RobotConfig robot() { return loadRobotConfig("config/robot/aliengo.yaml"); }

// The numbers of the JSON array `"name":[...]`.
std::vector<double> column(const std::string& json, const std::string& name) {
  const std::string key = "\"" + name + "\":[";
  const std::size_t at = json.find(key);
  if (at == std::string::npos) return {};
  std::vector<double> v;
  const char* p = json.c_str() + at + key.size();
  while (*p != ']') {
    if (std::strncmp(p, "null", 4) == 0) {
      v.push_back(NAN);
      p += 4;
    } else {
      char* end = nullptr;
      v.push_back(std::strtod(p, &end));
      p = end;
    }
    if (*p == ',') ++p;
  }
  return v;
}

LegJointArray crouch() {
  LegJointArray q{};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    q[leg * 3 + 0] = leg % 2 ? 0.1 : -0.1;
    q[leg * 3 + 1] = 0.9;
    q[leg * 3 + 2] = -1.7;
  }
  return q;
}

TEST(SimViewRecorder, SamplesAtTheDisplayRateAndAtEveryEventTick) {
  World world(robot(), loadWorldConfig("config/world/default.yaml"));
  ViewRecorder view(world, {"test", 20, kStepSeconds, {"a", "b"}});
  view.reserve(100);
  CycleInput in;
  CycleOutput out;
  for (std::uint64_t t = 0; t < 100; ++t) {
    in.tick = out.tick = t;
    out.phase = t >= 37 ? 1 : 0;                        // phase change at 37
    out.diag.arm.fault_flags = t >= 55 ? 1u : 0u;      // a fault latched at 55
    out.diag.events = t == 71 ? 4u : 0u;               // an event at 71 only
    view.onCycle(in, SimTruth{}, out);
  }
  const std::string json = view.json();
  // ... and the last cycle (99): the page ends at the run's final state.
  EXPECT_EQ(column(json, "tick"), (std::vector<double>{0, 20, 37, 40, 55, 60, 71, 80, 99}));
  EXPECT_EQ(column(json, "phase"), (std::vector<double>{0, 0, 1, 1, 1, 1, 1, 1, 1}));
  EXPECT_EQ(column(json, "arm_fault_flags"), (std::vector<double>{0, 0, 0, 0, 1, 1, 1, 1, 1}));
  EXPECT_EQ(column(json, "events"), (std::vector<double>{0, 0, 0, 0, 0, 0, 4, 0, 0}));
  EXPECT_EQ(view.samples(), 9u);
  EXPECT_NE(json.find("\"samples\":9,"), std::string::npos);
  EXPECT_EQ(json.rfind("{\"format\":\"locoman-view\",\"version\":1,", 0), 0u);
  EXPECT_NE(json.find("\"phase_names\":[\"a\",\"b\"]"), std::string::npos);
  EXPECT_NE(json.find("\"plan\":null"), std::string::npos);
  EXPECT_NE(json.find("\"door\":null"), std::string::npos);
  EXPECT_TRUE(column(json, "plan_com_m").empty());
}

TEST(SimViewRecorder, LongRunsGetAWiderSamplePeriod) {
  World world(robot(), loadWorldConfig("config/world/default.yaml"));
  ViewRecorderOptions o{"long", 20, kStepSeconds, {}};
  o.max_periodic_samples = 1000;
  ViewRecorder view(world, o);
  view.reserve(20000);  // exactly 1000 periods: unchanged
  EXPECT_EQ(view.sampleEveryTicks(), 20u);
  ViewRecorder longer(world, o);
  longer.reserve(60001);
  EXPECT_EQ(longer.sampleEveryTicks(), 61u);
  CycleInput in;
  CycleOutput out;
  for (std::uint64_t t = 0; t < 200; ++t) {
    in.tick = out.tick = t;
    longer.onCycle(in, SimTruth{}, out);
  }
  EXPECT_EQ(column(longer.json(), "tick"), (std::vector<double>{0, 61, 122, 183, 199}));
  EXPECT_NE(longer.json().find("\"sample_every_ticks\":61"), std::string::npos);
  EXPECT_THROW(longer.reserve(100), Error);
}

TEST(SimViewRecorder, ExportsTheModelsLegAndArmPositionsInTheWorld) {
  World world(robot(), loadWorldConfig("config/world/box_8kg.yaml"));
  BasePose pose;
  pose.position_m = Vec3(0.2, -0.1, world.groundTouchHeight(crouch()) + 0.05);
  pose.rpy_rad = Vec3(0.05, -0.1, 0.3);
  world.setInitialPose(pose, crouch(), 0.7);
  world.step();
  ViewRecorder view(world, {"test", 20, kStepSeconds, {}});
  CycleInput in;
  CycleOutput out;
  view.onCycle(in, SimTruth{}, out);
  const std::string json = view.json();
  const Sensors& s = world.sensors();
  const Mat3 R = s.base.orientation.toRotationMatrix();
  const std::vector<double> legs = column(json, "legs_m");
  ASSERT_EQ(legs.size(), 48u);
  const RobotModel& m = world.model();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 q(s.q_rad[leg * 3], s.q_rad[leg * 3 + 1], s.q_rad[leg * 3 + 2]);
    const auto chain = m.legChainInBody(leg, q);
    for (int j = 0; j < 4; ++j) {
      const Vec3 p = s.base.position_m + R * chain[j];
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(legs[(leg * 4 + j) * 3 + k], p[k], 6e-5) << leg << " " << j;
    }
    // The exported foot is where ODE has the foot sphere.
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(legs[(leg * 4 + 3) * 3 + k], s.foot_position_world_m[leg][k], 1e-3);
  }
  const std::vector<double> arm = column(json, "arm_m");
  ASSERT_EQ(arm.size(), 6u);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(arm[3 + k], s.gripper_position_world_m[k], 1e-3);
  const std::vector<double> box = column(json, "box_p_m");
  ASSERT_EQ(box.size(), 3u);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(box[k], s.boxes[0].state.position_m[k], 6e-5);
  EXPECT_NEAR(column(json, "object_z_m").at(0), s.boxes[0].state.position_m.z(), 6e-5);
  EXPECT_NE(json.find("\"name\":\"payload\""), std::string::npos);
}

TEST(SimViewRecorder, DoorGeometryIsWhereTheSimulatedDoorIs) {
  World world(robot(), loadWorldConfig("config/world/door.yaml"));
  world.applyHandleTorque(1.2, 3000);  // past the latch angle
  for (int i = 0; i < 400; ++i) world.step();
  ASSERT_FALSE(world.sensors().door.latched);
  world.applyDoorTorque(25.0, 800);
  for (int i = 0; i < 800; ++i) world.step();
  const DoorSensor& d = world.sensors().door;
  ASSERT_GT(d.angle_rad, 0.2);
  ASSERT_GT(d.handle_angle_rad, 0.3);
  // Bodies in creation order: trunk, 4 x 3 leg links, arm, boxes, door, handle.
  const Snapshot snap = world.snapshot();
  const int door_body = 1 + 3 * kNumLegs + 1 + world.numBoxes();
  ASSERT_EQ(static_cast<int>(snap.bodies.size()), door_body + 2);
  const DoorConfig& cfg = world.worldConfig().door;
  const PlacedBox panel = doorPanel(cfg, d.angle_rad);
  const PlacedBox lever = doorHandle(cfg, d.angle_rad, d.handle_angle_rad);
  for (const auto& [box, body] : {std::pair{panel, door_body}, std::pair{lever, door_body + 1}}) {
    const BodyRecord& r = snap.bodies[body];
    const Quat q(r.quaternion[0], r.quaternion[1], r.quaternion[2], r.quaternion[3]);
    EXPECT_LT((box.centre_m - Vec3(r.position[0], r.position[1], r.position[2])).norm(), 2e-4) << body;
    EXPECT_LT((box.rotation - q.toRotationMatrix()).norm(), 2e-3) << body;
  }
  ViewRecorder view(world, {"door", 20, kStepSeconds, {}});
  CycleInput in;
  CycleOutput out;
  view.onCycle(in, SimTruth{}, out);
  const std::string json = view.json();
  EXPECT_NEAR(column(json, "door_angle_rad").at(0), d.angle_rad, 1e-4);
  const std::vector<double> p = column(json, "door_p_m");
  ASSERT_EQ(p.size(), 3u);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(p[k], panel.centre_m[k], 1e-4);
  EXPECT_NE(json.find("\"frame\":[{\"centre_m\""), std::string::npos);
}

TEST(SimViewRecorder, RecordsThePlanWhenGivenOne) {
  World world(robot(), loadWorldConfig("config/world/default.yaml"));
  ViewRecorder view(world, {"walk", 20, kStepSeconds, {}});
  MpcInput plan_in;
  MpcOutput plan;
  view.setPlan(&plan_in, &plan, 3, 0.05);
  CycleInput in;
  CycleOutput out;
  view.onCycle(in, SimTruth{}, out);  // no plan yet (horizon 0)
  plan.horizon = 3;
  for (int k = 0; k < 3; ++k) plan.predicted[k].position_m = Vec3(0.1 * k, 0.0, 0.35);
  plan.foot_force_world_n[2] = Vec3(1.0, 2.0, 60.0);
  plan_in.reference[0].position_m.z() = 0.36;
  plan_in.has_manipulation_force = true;
  plan_in.manipulation_force_world_n[0] = Vec3(0.0, 0.0, -78.5);
  in.tick = out.tick = 20;
  view.onCycle(in, SimTruth{}, out);
  const std::string json = view.json();
  EXPECT_NE(json.find("\"plan\":{\"horizon\":3,\"dt_s\":0.05}"), std::string::npos);
  EXPECT_EQ(column(json, "has_plan"), (std::vector<double>{0, 1}));
  const std::vector<double> com = column(json, "plan_com_m");
  ASSERT_EQ(com.size(), 18u);
  EXPECT_TRUE(std::isnan(com[0]));
  EXPECT_DOUBLE_EQ(com[9 + 3], 0.1);
  EXPECT_DOUBLE_EQ(com[9 + 8], 0.35);
  EXPECT_DOUBLE_EQ(column(json, "plan_force_n").at(12 + 6 + 2), 60.0);
  EXPECT_DOUBLE_EQ(column(json, "fm_n").at(5), -78.5);
  EXPECT_DOUBLE_EQ(column(json, "com_z_ref_m").at(1), 0.36);
  EXPECT_THROW(view.setPlan(&plan_in, &plan, kMpcMaxHorizon + 1, 0.05), Error);
}

}  // namespace
}  // namespace locoman::sim
