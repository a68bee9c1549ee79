// The hinged door: latch, handle, hinge resistance, frame collision geometry.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "locoman/core/error.hpp"
#include "sim/world.hpp"

namespace locoman::sim {
namespace {

struct DoorParams {
  double damping = 40.0;
  double spring = 0.0;
  double coulomb = 2.0;
  bool relatch = true;
  std::string extra;  // appended (e.g. boxes)
};

std::string doorWorld(const DoorParams& p) {
  return std::string(
             "contact:\n  ground_friction: 0.8\n  robot_friction: 1.0\n  soft_erp: 0.2\n  soft_cfm: 1.0e-5\n"
             "  max_correcting_vel_mps: 0.5\n  surface_layer_m: 0.001\n  max_contacts_per_pair: 4\n"
             "solver:\n  stepper: world_step\n  quick_step_iterations: 50\n  quick_step_sor_w: 1.3\n"
             "  erp: 0.2\n  cfm: 1.0e-9\n  seed: 1\n") +
         p.extra +
         "door:\n"
         "  hinge_position_m: [1.0, 0.45, 0.0]\n"
         "  hinge_axis: [0.0, 0.0, 1.0]\n"
         "  closed_direction: [0.0, -1.0, 0.0]\n"
         "  width_m: 0.9\n  height_m: 2.0\n  thickness_m: 0.04\n  mass_kg: 15.0\n"
         "  bottom_clearance_m: 0.01\n  open_limit_rad: 1.6\n"
         "  damping_nms_per_rad: " + std::to_string(p.damping) + "\n"
         "  spring_nm_per_rad: " + std::to_string(p.spring) + "\n"
         "  coulomb_friction_nm: " + std::to_string(p.coulomb) + "\n"
         "  friction: 0.6\n  start_latched: true\n"
         "  frame:\n    post_width_m: 0.08\n    depth_m: 0.12\n    gap_m: 0.01\n    lintel_height_m: 0.08\n"
         "  handle:\n    position_on_door_m: [0.80, 0.54, 0.05]\n    length_m: 0.12\n    mass_kg: 0.3\n"
         "    spring_nm_per_rad: 1.5\n    spring_preload_nm: 0.3\n    damping_nms_per_rad: 0.02\n    limits_rad: [0.0, 0.9]\n"
         "    latch_angle_rad: 0.5\n    relatch: " + (p.relatch ? "true" : "false") + "\n"
         "    relatch_door_angle_rad: 0.02\n";
}

RobotConfig robot() { return loadRobotConfig("config/robot/aliengo.yaml"); }

void run(World& w, int steps) {
  for (int i = 0; i < steps; ++i) w.step();
}

TEST(SimDoor, StaysShutUnderPushWhileLatched) {
  World w(robot(), loadWorldConfigFromString(doorWorld({}), "door.yaml"));
  ASSERT_TRUE(w.sensors().door.present);
  EXPECT_TRUE(w.sensors().door.latched);
  w.applyDoorTorque(80.0, 1000);
  run(w, 1000);
  EXPECT_TRUE(w.sensors().door.latched);
  EXPECT_LT(std::abs(w.sensors().door.angle_rad), 2e-3);
  EXPECT_LT(std::abs(w.sensors().door.velocity_radps), 1e-2);
  // Turning the handle short of the latch angle keeps it shut. Equilibrium:
  // tau + m g (L/2) cos(q) = preload + k q (the lever's weight helps turn it).
  const double tau_h = 0.6, mgl = 0.3 * 9.81 * 0.06;
  double q_eq = 0.0;
  for (int i = 0; i < 50; ++i) q_eq = (tau_h + mgl * std::cos(q_eq) - 0.3) / 1.5;
  ASSERT_LT(q_eq, 0.5);
  w.applyHandleTorque(tau_h, 1500);
  w.applyDoorTorque(80.0, 1500);
  run(w, 1500);
  EXPECT_NEAR(w.sensors().door.handle_angle_rad, q_eq, 0.01);
  EXPECT_TRUE(w.sensors().door.latched);
  EXPECT_LT(std::abs(w.sensors().door.angle_rad), 2e-3);
}

// Past the latch angle the door swings; under a constant torque its steady
// rate is (torque - coulomb) / damping.
TEST(SimDoor, UnlatchedSwingsWithConfiguredResistance) {
  DoorParams p;
  World w(robot(), loadWorldConfigFromString(doorWorld(p), "door.yaml"));
  w.applyHandleTorque(1.2, 3000);  // equilibrium about 0.7 rad > latch 0.5
  run(w, 400);
  EXPECT_GT(w.sensors().door.handle_angle_rad, 0.5);
  EXPECT_FALSE(w.sensors().door.latched);
  const double tau = 22.0;
  w.applyDoorTorque(tau, 1000);
  run(w, 1000);
  const double expect = (tau - p.coulomb) / p.damping;  // 0.5 rad/s
  EXPECT_NEAR(w.sensors().door.velocity_radps, expect, 0.02 * expect);
  EXPECT_GT(w.sensors().door.angle_rad, 0.3);
  // Dry friction alone holds the door once the push ends (no spring here).
  run(w, 1500);
  const double held = w.sensors().door.angle_rad;
  run(w, 500);
  EXPECT_NEAR(w.sensors().door.angle_rad, held, 1e-4);
  EXPECT_LT(std::abs(w.sensors().door.velocity_radps), 1e-3);
}

TEST(SimDoor, SpringEquilibrium) {
  DoorParams p;
  p.spring = 10.0;
  p.coulomb = 0.0;
  p.damping = 20.0;
  World w(robot(), loadWorldConfigFromString(doorWorld(p), "door.yaml"));
  w.applyHandleTorque(1.2, 200000);
  run(w, 300);
  ASSERT_FALSE(w.sensors().door.latched);
  w.applyDoorTorque(5.0, 200000);
  run(w, 12000);
  EXPECT_NEAR(w.sensors().door.angle_rad, 0.5, 5e-3);  // tau / k
}

// With the handle released the closer brings the door back and the latch re-engages.
TEST(SimDoor, RelatchesWhenClosedWithHandleReleased) {
  DoorParams p;
  p.spring = 20.0;
  p.coulomb = 0.0;
  p.damping = 10.0;
  World w(robot(), loadWorldConfigFromString(doorWorld(p), "door.yaml"));
  w.applyHandleTorque(1.2, 1500);
  w.applyDoorTorque(15.0, 1500);
  run(w, 1500);
  EXPECT_GT(w.sensors().door.angle_rad, 0.3);
  EXPECT_FALSE(w.sensors().door.latched);
  run(w, 5000);  // handle springs back, door closes
  EXPECT_LT(w.sensors().door.handle_angle_rad, 1e-3);  // back on its rest stop
  EXPECT_TRUE(w.sensors().door.latched);
  EXPECT_LT(std::abs(w.sensors().door.angle_rad), 5e-3);
  // Without re-latching the door stays free.
  p.relatch = false;
  World w2(robot(), loadWorldConfigFromString(doorWorld(p), "door.yaml"));
  w2.applyHandleTorque(1.2, 1000);
  run(w2, 1000);
  run(w2, 3000);
  EXPECT_FALSE(w2.sensors().door.latched);
}

// The frame is solid: a box dropped on the lintel rests on top of it.
TEST(SimDoor, FrameHasCollisionGeometry) {
  DoorParams p;
  p.extra = "boxes:\n  - name: b\n    mass_kg: 1.0\n    size_m: [0.1, 0.1, 0.1]\n"
            "    position_m: [1.0, 0.0, 2.4]\n    rpy_rad: [0, 0, 0]\n    friction: 0.7\n";
  World w(robot(), loadWorldConfigFromString(doorWorld(p), "door.yaml"));
  run(w, 1500);
  const double lintel_top = 0.01 + 2.0 + 0.01 + 0.08;
  EXPECT_NEAR(w.sensors().boxes[0].state.position_m.z(), lintel_top + 0.05, 3e-3);
  EXPECT_LT(w.sensors().boxes[0].state.velocity_mps.norm(), 1e-3);
}

// Robot-vs-frame contact is reported (the door task must stay collision-free with the frame).
TEST(SimDoor, ReportsRobotFrameContact) {
  World w(robot(), loadWorldConfigFromString(doorWorld({}), "door.yaml"));
  run(w, 10);
  EXPECT_FALSE(w.sensors().door.robot_frame_contact);
  EXPECT_EQ(w.sensors().door.robot_frame_contact_ticks, 0u);
  LegJointArray q{};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    q[leg * 3 + 1] = 0.8;
    q[leg * 3 + 2] = -1.5;
  }
  BasePose p;
  p.position_m = Vec3(1.0, -0.6, 1.0);  // trunk overlapping the latch-side post (y in [-0.54, -0.46])
  w.setInitialPose(p, q, 0.0);
  w.step();
  EXPECT_TRUE(w.sensors().door.robot_frame_contact);
  EXPECT_EQ(w.sensors().door.robot_frame_contact_ticks, 1u);
}

TEST(SimDoor, HandleAttachNeedsTheGripperNearby) {
  World w(robot(), loadWorldConfigFromString(doorWorld({}), "door.yaml"));
  EXPECT_FALSE(w.attachHandle());  // robot at the origin, handle 1 m away
  EXPECT_EQ(w.attachTarget(), AttachTarget::kNone);
  World plain(robot(), loadWorldConfig("config/world/default.yaml"));
  EXPECT_THROW(plain.attachHandle(), Error);
  EXPECT_THROW(plain.applyDoorTorque(1.0, 1), Error);
}

// The gripper holding the lever tip turns the handle when the body rolls (as in the paper).
TEST(SimDoor, GripperTurnsTheHandle) {
  const RobotConfig r = robot();
  World w(r, loadWorldConfigFromString(doorWorld({}), "door.yaml"));
  // Lever tip: pivot (x 1.0 - 0.02 - 0.05, y 0.45 - 0.80, z 0.01 + 0.54), lever 0.12 toward the hinge (+y).
  const Vec3 tip(0.93, -0.35 + 0.12, 0.55);
  LegJointArray q{};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    q[leg * 3 + 1] = 0.8;
    q[leg * 3 + 2] = -1.5;
  }
  BasePose p;
  p.position_m = tip - r.arm.mount_m - Vec3(r.arm.link_length_m, 0.0, 0.0);  // gripper on the tip at q_arm = 0
  w.setInitialPose(p, q, 0.0);
  ASSERT_LT((w.sensors().gripper_position_world_m - tip).norm(), 1e-9);
  ASSERT_TRUE(w.attachHandle());
  EXPECT_TRUE(w.sensors().door.handle_attached);
  const double weight = w.model().totalMass() * r.gravity_mps2;
  bool unlatched = false;
  for (int i = 0; i < 1500 && !unlatched; ++i) {
    // Hold the robot in the air and roll it (handle > 0 is a rotation about -x here).
    w.applyExternalWrench(Vec3(0.0, 0.0, weight), Vec3(-6.0, 0.0, 0.0), 1);
    LegJointArray tau{};
    for (int j = 0; j < kNumLegJoints; ++j) tau[j] = 100.0 * (q[j] - w.sensors().q_rad[j]) - 2.0 * w.sensors().qd_radps[j];
    w.setLegTorques(tau);
    w.setArmTorque(40.0 * (0.0 - w.sensors().arm_q_rad) - 2.0 * w.sensors().arm_qd_radps);
    w.step();
    unlatched = !w.sensors().door.latched;
  }
  EXPECT_TRUE(unlatched);
  EXPECT_GE(w.sensors().door.handle_angle_rad, 0.5);
  EXPECT_LT(w.sensors().base_rpy_rad.x(), -0.3);  // the body rolled with the lever
  w.release();
  EXPECT_FALSE(w.sensors().door.handle_attached);
}

// Snapshot mid-swing (latch open, torque schedules running) restores bit for bit.
TEST(SimDoor, SnapshotRestoreMidSwing) {
  DoorParams p;
  p.spring = 5.0;
  const WorldConfig c = loadWorldConfigFromString(doorWorld(p), "door.yaml");
  World a(robot(), c), b(robot(), c);
  a.applyHandleTorque(1.2, 800);
  a.applyDoorTorque(25.0, 1500);
  run(a, 600);
  ASSERT_FALSE(a.sensors().door.latched);
  const Snapshot s = a.snapshot();
  run(a, 3000);
  b.restore(s);
  EXPECT_FALSE(b.sensors().door.latched);
  run(b, 3000);
  EXPECT_EQ(a.stateHash(), b.stateHash());
  EXPECT_EQ(a.sensors().door.latched, b.sensors().door.latched);
}

TEST(SimDoor, BadDoorConfigIsAnError) {
  std::string t = doorWorld({});
  t.replace(t.find("closed_direction: [0.0, -1.0, 0.0]"), 34, "closed_direction: [0.0, -1.0, 0.5]");
  EXPECT_THROW(loadWorldConfigFromString(t, "door.yaml"), Error);
  t = doorWorld({});
  t.replace(t.find("latch_angle_rad: 0.5"), 20, "latch_angle_rad: 1.5");
  try {
    loadWorldConfigFromString(t, "door.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("door.handle.latch_angle_rad"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace locoman::sim
