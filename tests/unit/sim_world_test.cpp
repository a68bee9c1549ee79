// The ODE world: configuration, kinematic conventions, boxes, attachments,
// torque saturation, determinism and snapshot/restore.

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "locoman/core/error.hpp"
#include "locoman/core/rotation.hpp"
#include "sim/world.hpp"

namespace locoman::sim {
namespace {

const char* kRobotFile = "config/robot/aliengo.yaml";

// Contact/solver block shared by the in-test worlds (same values as default.yaml).
std::string baseWorld(const std::string& stepper = "world_step") {
  return "contact:\n"
         "  ground_friction: 0.8\n"
         "  robot_friction: 1.0\n"
         "  soft_erp: 0.2\n"
         "  soft_cfm: 1.0e-5\n"
         "  max_correcting_vel_mps: 0.5\n"
         "  surface_layer_m: 0.001\n"
         "  max_contacts_per_pair: 4\n"
         "solver:\n"
         "  stepper: " + stepper + "\n"
         "  quick_step_iterations: 50\n"
         "  quick_step_sor_w: 1.3\n"
         "  erp: 0.2\n"
         "  cfm: 1.0e-9\n"
         "  seed: 7\n";
}

std::string oneBox(double z = 0.5) {
  return "boxes:\n"
         "  - name: crate\n"
         "    mass_kg: 3.0\n"
         "    size_m: [0.2, 0.16, 0.12]\n"
         "    position_m: [1.5, 0.3, " + std::to_string(z) + "]\n"
         "    rpy_rad: [0.0, 0.0, 0.3]\n"
         "    friction: 0.7\n";
}

RobotConfig robot() { return loadRobotConfig(kRobotFile); }

// Crouched pose used by several tests; feet on the ground.
LegJointArray crouch() {
  LegJointArray q{};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    q[leg * 3 + 0] = 0.0;
    q[leg * 3 + 1] = 1.2;
    q[leg * 3 + 2] = -2.4;
  }
  return q;
}

LegJointArray stand() {
  LegJointArray q{};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    q[leg * 3 + 1] = 0.8;
    q[leg * 3 + 2] = -1.5;
  }
  return q;
}

// Joint PD toward `target` computed in the test (the lead owns the real stand controller).
void pdStep(World& w, const LegJointArray& target, double kp = 120.0, double kd = 3.0) {
  const Sensors& s = w.sensors();
  LegJointArray tau{};
  for (int i = 0; i < kNumLegJoints; ++i) tau[i] = kp * (target[i] - s.q_rad[i]) - kd * s.qd_radps[i];
  w.setLegTorques(tau);
  w.step();
}

void startCrouched(World& w) {
  BasePose p;
  p.position_m = Vec3(0.0, 0.0, w.groundTouchHeight(crouch()) + 0.002);
  w.setInitialPose(p, crouch(), 0.0);
}

TEST(SimWorldConfig, DefaultFileLoads) {
  const WorldConfig c = loadWorldConfig("config/world/default.yaml");
  EXPECT_EQ(c.solver.stepper, Stepper::kWorldStep);
  EXPECT_GT(c.contact.ground_friction, 0.0);
  EXPECT_TRUE(c.boxes.empty());
  EXPECT_FALSE(c.door.enabled);
}

TEST(SimWorldConfig, AllShippedWorldsLoadAndBuild) {
  const RobotConfig r = robot();
  for (const char* f : {"config/world/default.yaml", "config/world/box_3kg.yaml", "config/world/box_8kg.yaml",
                        "config/world/box_10kg.yaml", "config/world/door.yaml"}) {
    SCOPED_TRACE(f);
    const WorldConfig c = loadWorldConfig(f);
    World w(r, c);
    w.step();
    EXPECT_EQ(w.tick(), 1u);
  }
}

TEST(SimWorldConfig, UnknownKeyNamesFileLineAndKey) {
  const std::string text = baseWorld() + "boxes:\n  - name: a\n    mass_kg: 1\n    size_m: [0.1,0.1,0.1]\n"
                                         "    position_m: [0,0,1]\n    rpy_rad: [0,0,0]\n    friction: 0.5\n"
                                         "    colour: red\n";
  try {
    loadWorldConfigFromString(text, "w.yaml");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("w.yaml:23"), std::string::npos) << m;
    EXPECT_NE(m.find("boxes[0].colour"), std::string::npos) << m;
    EXPECT_NE(m.find("unknown key"), std::string::npos) << m;
  }
}

TEST(SimWorldConfig, BadValuesAreErrors) {
  // Out-of-range friction.
  std::string t = baseWorld();
  t.replace(t.find("0.8"), 3, "-1");
  EXPECT_THROW(loadWorldConfigFromString(t, "w.yaml"), Error);
  // Unknown stepper.
  EXPECT_THROW(loadWorldConfigFromString(baseWorld("rk4"), "w.yaml"), Error);
  // Missing solver block.
  EXPECT_THROW(loadWorldConfigFromString(baseWorld().substr(0, baseWorld().find("solver:")), "w.yaml"), Error);
  // Duplicate box names.
  const std::string box = oneBox();
  EXPECT_THROW(loadWorldConfigFromString(baseWorld() + box + box.substr(box.find("  - name")), "w.yaml"), Error);
  try {
    std::string b = oneBox();
    b.replace(b.find("3.0"), 3, "-3");
    loadWorldConfigFromString(baseWorld() + b, "w.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("boxes[0].mass_kg"), std::string::npos) << e.what();
  }
}

// The simulated joints follow RobotModel's conventions: the angles read back
// equal the angles set, and feet and gripper sit where the model puts them.
TEST(SimWorld, KinematicsMatchRobotModel) {
  World w(robot(), loadWorldConfigFromString(baseWorld(), "w.yaml"));
  LegJointArray q{};
  const double vals[4][3] = {{0.3, 0.9, -1.7}, {-0.4, 0.2, -0.8}, {0.1, -0.3, -2.2}, {-0.2, 1.4, -1.1}};
  for (int l = 0; l < 4; ++l)
    for (int j = 0; j < 3; ++j) q[l * 3 + j] = vals[l][j];
  BasePose base;
  base.position_m = Vec3(0.4, -0.2, 1.0);
  base.rpy_rad = Vec3(0.1, -0.15, 0.6);
  w.setInitialPose(base, q, 0.7);
  const Sensors& s = w.sensors();
  const Mat3 R = rotationFromEuler(base.rpy_rad);
  for (int i = 0; i < kNumLegJoints; ++i) EXPECT_NEAR(s.q_rad[i], q[i], 1e-9) << i;
  EXPECT_NEAR(s.arm_q_rad, 0.7, 1e-9);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 expect = base.position_m + R * w.model().footPositionInBody(leg, Vec3(q[leg * 3], q[leg * 3 + 1], q[leg * 3 + 2]));
    EXPECT_LT((s.foot_position_world_m[leg] - expect).norm(), 1e-9) << leg;
  }
  EXPECT_LT((s.gripper_position_world_m - w.model().gripperPositionWorld(base, 0.7)).norm(), 1e-9);
  EXPECT_LT((s.base_rpy_rad - base.rpy_rad).norm(), 1e-9);
}

TEST(SimWorld, InitialPoseOutsideLimitsIsAnError) {
  World w(robot(), loadWorldConfigFromString(baseWorld(), "w.yaml"));
  LegJointArray q = stand();
  q[2] = 0.5;  // calf must be negative
  EXPECT_THROW(w.setInitialPose(BasePose{}, q, 0.0), Error);
  EXPECT_THROW(w.setInitialPose(BasePose{}, stand(), 3.0), Error);
}

// A dropped box settles on the ground: at rest, centre at half its height.
TEST(SimWorld, DroppedBoxComesToRest) {
  World w(robot(), loadWorldConfigFromString(baseWorld() + oneBox(0.5), "w.yaml"));
  for (int i = 0; i < 2000; ++i) w.step();
  const BoxSensor& b = w.sensors().boxes[0];
  EXPECT_NEAR(b.state.position_m.z(), 0.06, 2e-3);
  EXPECT_LT(b.state.velocity_mps.norm(), 1e-3);
  EXPECT_LT(b.state.omega_radps.norm(), 1e-2);
  EXPECT_NEAR(b.state.position_m.x(), 1.5, 1e-3);
}

// Torques are saturated at the configured limits: any command beyond the limit
// gives exactly the same motion as the limit itself.
TEST(SimWorld, LegTorqueSaturates) {
  const RobotConfig r = robot();
  const WorldConfig c = loadWorldConfigFromString(baseWorld(), "w.yaml");
  auto run = [&](double calf_tau) {
    World w(r, c);
    BasePose p;
    p.position_m = Vec3(0.0, 0.0, 1.5);  // in the air: no contact
    w.setInitialPose(p, stand(), 0.0);
    LegJointArray tau{};
    tau[2] = calf_tau;
    w.setLegTorques(tau);
    for (int i = 0; i < 3; ++i) w.step();  // before the calf reaches its stop
    return std::make_pair(w.stateHash(), w.sensors());
  };
  const auto over = run(1000.0);
  const auto at = run(r.legs.calf.torque_limit_nm);
  const auto below = run(0.8 * r.legs.calf.torque_limit_nm);
  EXPECT_EQ(over.first, at.first);
  EXPECT_NE(at.first, below.first);
  EXPECT_DOUBLE_EQ(over.second.tau_nm[2], r.legs.calf.torque_limit_nm);
  EXPECT_GT(over.second.qd_radps[2], below.second.qd_radps[2]);
  World w(r, c);
  LegJointArray bad{};
  bad[4] = std::nan("");
  EXPECT_THROW(w.setLegTorques(bad), Error);
}

TEST(SimWorld, ExternalPushMovesTheTrunkForTheGivenSteps) {
  World w(robot(), loadWorldConfigFromString(baseWorld(), "w.yaml"));
  BasePose p;
  p.position_m = Vec3(0.0, 0.0, 2.0);
  w.setInitialPose(p, stand(), 0.0);
  w.applyExternalForce(Vec3(100.0, 0.0, 0.0), 10);
  for (int i = 0; i < 10; ++i) w.step();
  const double vx = w.sensors().base.velocity_mps.x();
  // Impulse 100 N * 10 ms on the whole robot (about 22 kg) -> about 0.045 m/s.
  EXPECT_NEAR(vx, 1.0 / w.model().totalMass(), 0.01);
  for (int i = 0; i < 10; ++i) w.step();
  EXPECT_NEAR(w.sensors().base.velocity_mps.x(), vx, 1e-3);  // force has ended (legs swing a little)
}

// A joint PD in the test stands the robot up from a crouch and holds it level.
TEST(SimWorld, StandsWithJointPd) {
  World w(robot(), loadWorldConfig("config/world/default.yaml"));
  startCrouched(w);
  const LegJointArray from = crouch(), to = stand();
  double max_tilt = 0.0;
  for (int t = 0; t < 3000; ++t) {
    const double a = std::min(1.0, t / 1000.0);
    LegJointArray target{};
    for (int i = 0; i < kNumLegJoints; ++i) target[i] = from[i] + a * (to[i] - from[i]);
    pdStep(w, target);
    max_tilt = std::max({max_tilt, std::abs(w.sensors().base_rpy_rad.x()), std::abs(w.sensors().base_rpy_rad.y())});
  }
  const Sensors& s = w.sensors();
  EXPECT_NEAR(s.base.position_m.z(), 0.38, 0.03);
  EXPECT_LT(max_tilt, 0.05);
  EXPECT_LT(s.base.velocity_mps.norm(), 0.01);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    EXPECT_TRUE(s.foot_contact[leg]) << leg;
    EXPECT_GT(s.foot_force_world_n[leg].z(), 20.0) << leg;
  }
  // Feet carry the robot's weight.
  double fz = 0.0;
  for (const Vec3& f : s.foot_force_world_n) fz += f.z();
  EXPECT_NEAR(fz, w.model().totalMass() * w.model().gravity(), 5.0);
  // The IMU sees gravity as specific force up.
  EXPECT_NEAR(s.imu.accel_mps2.z(), w.model().gravity(), 0.2);
  EXPECT_LT(s.imu.gyro_radps.norm(), 0.01);
}

// In free fall the accelerometer reads (nearly) zero specific force; at rest it reads +g.
TEST(SimWorld, ImuSpecificForceAndGyro) {
  World w(robot(), loadWorldConfigFromString(baseWorld(), "w.yaml"));
  BasePose p;
  p.position_m = Vec3(0.0, 0.0, 3.0);
  p.rpy_rad = Vec3(0.0, 0.0, 0.5);
  w.setInitialPose(p, stand(), 0.0);
  EXPECT_NEAR(w.sensors().imu.accel_mps2.z(), 9.81, 1e-9);  // before the first step: at rest
  // Spin about world z; the body-frame gyro of a yawed, level trunk reads the same.
  w.applyExternalWrench(Vec3::Zero(), Vec3(0.0, 0.0, 2.0), 50);
  for (int i = 0; i < 50; ++i) w.step();
  const Sensors& s = w.sensors();
  EXPECT_LT(s.imu.accel_mps2.norm(), 0.5);
  EXPECT_GT(s.imu.gyro_radps.z(), 0.05);
  EXPECT_NEAR(s.imu.gyro_radps.z(), s.base.omega_radps.z(), 1e-6);
  EXPECT_LT(s.base.velocity_mps.z(), -0.4);  // falling
}

// The iterative stepper stands the robot as well.
TEST(SimWorld, QuickStepStands) {
  World w(robot(), loadWorldConfigFromString(baseWorld("quick_step"), "w.yaml"));
  startCrouched(w);
  for (int t = 0; t < 2500; ++t) {
    const double a = std::min(1.0, t / 1000.0);
    LegJointArray target{};
    for (int i = 0; i < kNumLegJoints; ++i) target[i] = crouch()[i] + a * (stand()[i] - crouch()[i]);
    pdStep(w, target);
  }
  EXPECT_NEAR(w.sensors().base.position_m.z(), 0.38, 0.03);
  EXPECT_LT(std::abs(w.sensors().base_rpy_rad.x()) + std::abs(w.sensors().base_rpy_rad.y()), 0.05);
}

// The gripper attaches to a box within reach (fixed joint), carries it, and releases it.
TEST(SimWorld, AttachCarryRelease) {
  const RobotConfig r = robot();
  // Hang the robot in the air near a box at the gripper, then lift the arm.
  World probe(r, loadWorldConfigFromString(baseWorld(), "w.yaml"));
  BasePose p;
  p.position_m = Vec3(0.0, 0.0, 0.8);
  probe.setInitialPose(p, stand(), 0.5);
  const Vec3 g = probe.sensors().gripper_position_world_m;
  const std::string box = "boxes:\n  - name: crate\n    mass_kg: 2.0\n    size_m: [0.1, 0.1, 0.1]\n"
                          "    position_m: [" + std::to_string(g.x() + 0.05) + ", " + std::to_string(g.y()) + ", 0.05]\n"
                          "    rpy_rad: [0, 0, 0]\n    friction: 0.7\n"
                          "  - name: far\n    mass_kg: 2.0\n    size_m: [0.1, 0.1, 0.1]\n"
                          "    position_m: [3.0, 0.0, 0.05]\n    rpy_rad: [0, 0, 0]\n    friction: 0.7\n";
  World w(r, loadWorldConfigFromString(baseWorld() + box, "w.yaml"));
  EXPECT_EQ(w.boxIndex("far"), 1);
  EXPECT_THROW(w.boxIndex("nope"), Error);
  for (int i = 0; i < 300; ++i) w.step();  // boxes settle
  // Place the robot so the gripper touches the crate's top face.
  p.position_m.z() = 0.8 - (g.z() - 0.1);
  w.setInitialPose(p, stand(), 0.5);
  EXPECT_FALSE(w.attach(1));             // too far
  EXPECT_THROW(w.attach(5), Error);      // no such box
  ASSERT_TRUE(w.attach(0));
  EXPECT_FALSE(w.attach(1));             // already holding
  EXPECT_EQ(w.attachTarget(), AttachTarget::kBox);
  EXPECT_TRUE(w.sensors().boxes[0].attached);
  const Vec3 rel0 = w.sensors().boxes[0].state.position_m - w.sensors().gripper_position_world_m;
  // Hold the trunk up with an external force and raise the arm: the box follows.
  const double weight = (w.model().totalMass() + 2.0) * r.gravity_mps2;
  for (int i = 0; i < 400; ++i) {
    w.applyExternalForce(Vec3(0.0, 0.0, weight), 1);
    const double q = w.sensors().arm_q_rad;
    w.setArmTorque(60.0 * (0.2 - q) - 3.0 * w.sensors().arm_qd_radps);
    LegJointArray tau{};
    for (int j = 0; j < kNumLegJoints; ++j) tau[j] = 100.0 * (stand()[j] - w.sensors().q_rad[j]) - 2.0 * w.sensors().qd_radps[j];
    w.setLegTorques(tau);
    w.step();
  }
  const Sensors& s = w.sensors();
  EXPECT_NEAR(s.arm_q_rad, 0.2, 0.1);
  EXPECT_GT(s.boxes[0].state.position_m.z(), 0.1);  // lifted off the ground
  const Vec3 rel = s.boxes[0].state.position_m - s.gripper_position_world_m;
  EXPECT_NEAR(rel.norm(), rel0.norm(), 1e-3);        // rigidly held
  const double lifted_z = s.boxes[0].state.position_m.z();
  w.release();
  EXPECT_EQ(w.attachTarget(), AttachTarget::kNone);
  for (int i = 0; i < 100; ++i) w.step();
  EXPECT_LT(w.sensors().boxes[0].state.position_m.z(), lifted_z - 0.01);  // falls once released
}

// Two identical runs give identical state hashes; a different input does not.
TEST(SimWorld, RunsAreDeterministic) {
  const RobotConfig r = robot();
  for (const char* stepper : {"world_step", "quick_step"}) {
    SCOPED_TRACE(stepper);
    const WorldConfig c = loadWorldConfigFromString(baseWorld(stepper) + oneBox(), "w.yaml");
    auto run = [&](double push) {
      World w(r, c);
      startCrouched(w);
      w.applyExternalForce(Vec3(push, 0.0, 0.0), 200);
      for (int t = 0; t < 1500; ++t) pdStep(w, stand());
      return w.stateHash();
    };
    const std::string a = run(20.0), b = run(20.0), c2 = run(21.0);
    EXPECT_EQ(a, b);
    EXPECT_NE(a, c2);
    EXPECT_EQ(a.size(), 16u);
  }
}

// Snapshot at tick 3000, restore (into the same and into a fresh world),
// continue: the final hash equals the uninterrupted run's.
TEST(SimWorld, SnapshotRestoreIsBitIdentical) {
  const RobotConfig r = robot();
  for (const char* stepper : {"world_step", "quick_step"}) {
    SCOPED_TRACE(stepper);
    const WorldConfig c = loadWorldConfigFromString(baseWorld(stepper) + oneBox(0.3), "w.yaml");
    auto drive = [&](World& w, int from, int to) {
      for (int t = from; t < to; ++t) {
        if (t == 2900) w.applyExternalForce(Vec3(0.0, 30.0, 0.0), 300);  // straddles the snapshot
        pdStep(w, t < 1000 ? crouch() : stand());
      }
    };
    World ref(r, c);
    startCrouched(ref);
    drive(ref, 0, 4000);
    const std::string expect = ref.stateHash();

    World a(r, c);
    startCrouched(a);
    drive(a, 0, 3000);
    const Snapshot snap = a.snapshot();
    const std::string at_snap = a.stateHash();
    drive(a, 3000, 3500);  // wander off, then go back
    a.restore(snap);
    EXPECT_EQ(a.stateHash(), at_snap);
    EXPECT_EQ(a.tick(), 3000u);
    drive(a, 3000, 4000);
    EXPECT_EQ(a.stateHash(), expect);

    World fresh(r, c);
    fresh.restore(snap);
    EXPECT_EQ(fresh.stateHash(), at_snap);
    drive(fresh, 3000, 4000);
    EXPECT_EQ(fresh.stateHash(), expect);
  }
}

TEST(SimWorld, SnapshotRestoreKeepsAttachment) {
  const RobotConfig r = robot();
  BasePose p;
  p.position_m = Vec3(0.0, 0.0, 0.6);
  World probe(r, loadWorldConfigFromString(baseWorld(), "w.yaml"));
  probe.setInitialPose(p, stand(), 0.3);
  const Vec3 g = probe.sensors().gripper_position_world_m;
  // A box just in front of the gripper, in the air: it hangs from the arm once attached.
  const std::string box = "boxes:\n  - name: crate\n    mass_kg: 1.0\n    size_m: [0.1, 0.1, 0.1]\n"
                          "    position_m: [" + std::to_string(g.x() + 0.05) + ", " + std::to_string(g.y()) + ", " +
                          std::to_string(g.z()) + "]\n    rpy_rad: [0, 0, 0]\n    friction: 0.7\n";
  const WorldConfig c = loadWorldConfigFromString(baseWorld() + box, "w.yaml");
  auto drive = [&](World& w, int n) {
    for (int i = 0; i < n; ++i) {
      w.setArmTorque(20.0 * (0.6 - w.sensors().arm_q_rad));
      w.step();
    }
  };
  World w1(r, c), w2(r, c);
  w1.setInitialPose(p, stand(), 0.3);
  ASSERT_TRUE(w1.attach(0));
  drive(w1, 200);
  const Snapshot s = w1.snapshot();
  drive(w1, 300);
  const std::string expect = w1.stateHash();
  w2.restore(s);
  EXPECT_EQ(w2.attachTarget(), AttachTarget::kBox);
  EXPECT_TRUE(w2.sensors().boxes[0].attached);
  drive(w2, 300);
  EXPECT_EQ(w2.stateHash(), expect);
}

// Snapshots survive a trip through bytes (e.g. a file) and resume identically.
TEST(SimWorld, SnapshotBytesRoundTrip) {
  const RobotConfig r = robot();
  const WorldConfig c = loadWorldConfigFromString(baseWorld("quick_step") + oneBox(0.3), "w.yaml");
  World a(r, c);
  startCrouched(a);
  for (int t = 0; t < 500; ++t) pdStep(a, stand());
  a.applyExternalWrench(Vec3(10.0, 0.0, 0.0), Vec3(0.0, 0.0, 1.0), 100);
  for (int t = 0; t < 20; ++t) pdStep(a, stand());
  const std::vector<std::uint8_t> bytes = encodeSnapshot(a.snapshot());
  World b(r, c);
  b.restore(decodeSnapshot(bytes));
  EXPECT_EQ(b.stateHash(), a.stateHash());
  EXPECT_EQ(encodeSnapshot(b.snapshot()), bytes);
  for (int t = 0; t < 300; ++t) {
    pdStep(a, stand());
    pdStep(b, stand());
  }
  EXPECT_EQ(b.stateHash(), a.stateHash());
  // Damaged data is refused with a clear error.
  std::vector<std::uint8_t> cut(bytes.begin(), bytes.end() - 3);
  EXPECT_THROW(decodeSnapshot(cut), Error);
  std::vector<std::uint8_t> longer = bytes;
  longer.push_back(0);
  EXPECT_THROW(decodeSnapshot(longer), Error);
  std::vector<std::uint8_t> foreign = bytes;
  foreign[0] = 'X';
  EXPECT_THROW(decodeSnapshot(foreign), Error);
  EXPECT_THROW(decodeSnapshot({}), Error);
}

TEST(SimWorld, RestoreFromADifferentWorldIsAnError) {
  const RobotConfig r = robot();
  World a(r, loadWorldConfigFromString(baseWorld() + oneBox(), "w.yaml"));
  World b(r, loadWorldConfigFromString(baseWorld(), "w.yaml"));
  EXPECT_THROW(b.restore(a.snapshot()), Error);
}

}  // namespace
}  // namespace locoman::sim
