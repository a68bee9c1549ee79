// The planner's door model is the simulator's door: the planned hinge
// torques, applied to the ODE door tick by tick, move the door and the
// handle as the plan predicts. Also shows the DoorConfig -> DoorModelParams
// mapping the lead uses (docs/planner.md).

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "locoman/planner/object_planner.hpp"
#include "locoman/config/robot_config.hpp"
#include "sim/world.hpp"

namespace locoman {
namespace {

std::string doorWorld(double damping, double spring, double coulomb) {
  return std::string(
             "contact:\n  ground_friction: 0.8\n  robot_friction: 1.0\n  soft_erp: 0.2\n  soft_cfm: 1.0e-5\n"
             "  max_correcting_vel_mps: 0.5\n  surface_layer_m: 0.001\n  max_contacts_per_pair: 4\n"
             "solver:\n  stepper: world_step\n  quick_step_iterations: 50\n  quick_step_sor_w: 1.3\n"
             "  erp: 0.2\n  cfm: 1.0e-9\n  seed: 1\n") +
         "door:\n"
         "  hinge_position_m: [1.0, 0.45, 0.0]\n"
         "  hinge_axis: [0.0, 0.0, 1.0]\n"
         "  closed_direction: [0.0, -1.0, 0.0]\n"
         "  width_m: 0.9\n  height_m: 2.0\n  thickness_m: 0.04\n  mass_kg: 15.0\n"
         "  bottom_clearance_m: 0.01\n  open_limit_rad: 1.6\n"
         "  damping_nms_per_rad: " + std::to_string(damping) + "\n"
         "  spring_nm_per_rad: " + std::to_string(spring) + "\n"
         "  coulomb_friction_nm: " + std::to_string(coulomb) + "\n"
         "  friction: 0.6\n  start_latched: true\n"
         "  frame:\n    post_width_m: 0.08\n    depth_m: 0.12\n    gap_m: 0.01\n    lintel_height_m: 0.08\n"
         "  handle:\n    position_on_door_m: [0.80, 0.54, 0.05]\n    length_m: 0.12\n    mass_kg: 0.3\n"
         "    spring_nm_per_rad: 1.5\n    spring_preload_nm: 0.3\n    damping_nms_per_rad: 0.02\n    limits_rad: [0.0, 0.9]\n"
         "    latch_angle_rad: 0.5\n    relatch: true\n    relatch_door_angle_rad: 0.02\n";
}


Vec3 normalDir(const DoorModelParams& d, double th) {
  return std::cos(th) * d.hinge_axis.cross(d.closed_direction) - std::sin(th) * d.closed_direction;
}

constexpr int kTicksPerStep = 50;  // dt 0.05 s at the simulator's 1 ms

TEST(PlannerSimDoor, PlannedPushMovesTheSimulatedDoorAsPredicted) {
  const WorldConfig wc = loadWorldConfigFromString(doorWorld(5.0, 2.0, 1.5), "door.yaml");
  sim::World w(loadRobotConfig("config/robot/aliengo.yaml"), wc);
  const DoorModelParams door = doorModelFromWorld(wc.door);
  w.applyHandleTorque(1.2, 1000000);  // hold the handle past the latch for the whole test
  for (int i = 0; i < 400; ++i) w.step();
  ASSERT_FALSE(w.sensors().door.latched);
  const int N = 10;
  ObjectPlanner planner(loadPlannerConfig("config/controller/planner.yaml"), N, 0.05, 9.81, door);
  ObjectTask t;
  t.kind = ObjectTaskKind::kDoor;
  t.door.phase = DoorPhase::kPushDoor;
  t.door.handle_angle_rad = w.sensors().door.handle_angle_rad;
  t.door.door_angle_rad = w.sensors().door.angle_rad;
  t.door.door_rate_radps = w.sensors().door.velocity_radps;
  t.door.start_angle_rad = t.door.door_angle_rad;
  t.door.target_angle_rad = 0.8;
  t.door.motion_time_s = 1.5;
  t.door.push_distance_from_hinge_m = 0.7;
  ObjectPlan plan;
  ASSERT_TRUE(planner.solve(t, plan)) << plan.error;
  double max_err = 0.0;
  for (int k = 0; k < N; ++k) {
    const double th = k == 0 ? t.door.door_angle_rad : plan.q_ref[k - 1][1];
    const double tau = 0.7 * plan.force_on_object_world_n[k].dot(normalDir(door, th));
    w.applyDoorTorque(tau, kTicksPerStep);
    for (int i = 0; i < kTicksPerStep; ++i) w.step();
    const double err = std::abs(w.sensors().door.angle_rad - plan.q[k][1]);
    max_err = std::max(max_err, err);
    EXPECT_LT(err, 3e-3) << "step " << k;
    EXPECT_NEAR(w.sensors().door.velocity_radps, plan.q_dot[k][1], 0.03) << "step " << k;
  }
  EXPECT_GT(plan.q[N - 1][1], 0.05);  // it did move
  std::printf("push: max door angle error %.2e rad over %d steps\n", max_err, N);
}

TEST(PlannerSimDoor, PlannedHandleTurnMovesTheSimulatedHandleAsPredicted) {
  const WorldConfig wc = loadWorldConfigFromString(doorWorld(5.0, 2.0, 1.5), "door.yaml");
  sim::World w(loadRobotConfig("config/robot/aliengo.yaml"), wc);
  const DoorModelParams door = doorModelFromWorld(wc.door);
  for (int i = 0; i < 100; ++i) w.step();
  const int N = 10;
  ObjectPlanner planner(loadPlannerConfig("config/controller/planner.yaml"), N, 0.05, 9.81, door);
  ObjectTask t;
  t.kind = ObjectTaskKind::kDoor;
  t.door.phase = DoorPhase::kTurnHandle;
  t.door.handle_angle_rad = w.sensors().door.handle_angle_rad;
  t.door.handle_rate_radps = w.sensors().door.handle_velocity_radps;
  t.door.start_angle_rad = t.door.handle_angle_rad;
  t.door.target_angle_rad = 0.65;
  t.door.motion_time_s = 0.6;
  ObjectPlan plan;
  ASSERT_TRUE(planner.solve(t, plan)) << plan.error;
  const Vec3 u = door.closed_direction, a = door.hinge_axis;
  double max_err = 0.0;
  for (int k = 0; k < N; ++k) {
    const double phi = k == 0 ? t.door.handle_angle_rad : plan.q_ref[k - 1][0];
    const Vec3 tangent = std::sin(phi) * u - std::cos(phi) * a;
    const double tau = door.handle_length_m * plan.force_on_object_world_n[k].dot(tangent);
    w.applyHandleTorque(tau, kTicksPerStep);
    for (int i = 0; i < kTicksPerStep; ++i) w.step();
    const double err = std::abs(w.sensors().door.handle_angle_rad - plan.q[k][0]);
    max_err = std::max(max_err, err);
    EXPECT_LT(err, 5e-3) << "step " << k;
  }
  EXPECT_GT(plan.q[N - 1][0], door.latch_angle_rad);  // the plan turns it past the latch in 0.5 s
  EXPECT_FALSE(w.sensors().door.latched);
  std::printf("handle: max angle error %.2e rad over %d steps\n", max_err, N);
}

}  // namespace
}  // namespace locoman
