// The simulation IO backend and the arm-plant seam.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "locoman/core/error.hpp"
#include "sim/arm_plant.hpp"
#include "sim/sim_backend.hpp"

namespace locoman::sim {
namespace {

RobotConfig robot() { return loadRobotConfig("config/robot/aliengo.yaml"); }
WorldConfig world() { return loadWorldConfig("config/world/default.yaml"); }

LegJointArray legPose(double thigh, double calf) {
  LegJointArray q{};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    q[leg * 3 + 1] = thigh;
    q[leg * 3 + 2] = calf;
  }
  return q;
}

TEST(SimBackend, JointTorqueFromCommand) {
  JointCommand c;
  c.tau_ff_nm = 1.0;
  c.q_des_rad = 0.5;
  c.qd_des_radps = 0.2;
  c.kp_nm_per_rad = 10.0;
  c.kd_nms_per_rad = 2.0;
  EXPECT_DOUBLE_EQ(jointTorqueFromCommand(c, 0.3, -0.1, 30.0), 1.0 + 10.0 * 0.2 + 2.0 * 0.3);
  c.kp_nm_per_rad = 1000.0;
  EXPECT_DOUBLE_EQ(jointTorqueFromCommand(c, -1.0, 0.0, 30.0), 30.0);
  EXPECT_DOUBLE_EQ(jointTorqueFromCommand(c, 2.0, 0.0, 30.0), -30.0);
  c.tau_ff_nm = std::nan("");
  EXPECT_DOUBLE_EQ(jointTorqueFromCommand(c, 0.0, 0.0, 30.0), 0.0);
}

TEST(SimBackend, HeldArmPlantIsASaturatedPd) {
  HeldArmConfig c;
  c.q_rad = 0.4;
  c.kp_nm_per_rad = 50.0;
  c.kd_nms_per_rad = 2.0;
  HeldArmPlant p(c, 48.0);
  EXPECT_DOUBLE_EQ(p.jointTorque(0, 0.3, 1.0), 50.0 * 0.1 - 2.0);
  EXPECT_DOUBLE_EQ(p.jointTorque(0, -3.0, 0.0), 48.0);
  CanFrameList rx;
  p.collectReplies(0, rx);
  EXPECT_TRUE(rx.empty());
  EXPECT_THROW(HeldArmPlant(c, 0.0), Error);
}

/// Records what the backend hands it and answers each frame with one reply.
class EchoPlant : public ArmPlant {
 public:
  void onControllerFrames(std::uint64_t tick, const CanFrameList& tx) override {
    for (const CanFrame& f : tx) {
      sent_ticks.push_back(tick);
      pending.push_back(f);
    }
  }
  double jointTorque(std::uint64_t tick, double q, double qd) override {
    torque_ticks.push_back(tick);
    last_torque = -5.0 * q - 0.5 * qd;  // springy arm
    return last_torque;
  }
  void collectReplies(std::uint64_t tick, CanFrameList& rx) override {
    for (CanFrame f : pending) {
      f.id = 0x000;
      rx.push_back(f);
    }
    pending.clear();
  }
  std::vector<std::uint64_t> sent_ticks, torque_ticks;
  std::vector<CanFrame> pending;
  double last_torque = 0.0;
};

// A PD stand through the CycleOutput's joint commands (the low-level PD runs in the backend),
// with CAN frames passing through the arm seam to the next input.
TEST(SimBackend, StandsThroughCycleRecordsAndForwardsCan) {
  World w(robot(), world());
  const LegJointArray from = legPose(1.2, -2.4), to = legPose(0.8, -1.5);
  BasePose p;
  p.position_m.z() = w.groundTouchHeight(from) + 0.002;
  w.setInitialPose(p, from, 0.0);
  EchoPlant plant;
  SimBackend backend(w, plant);
  OperatorCommand cmd;
  cmd.vx_mps = 0.25;
  backend.setOperatorCommand(cmd);
  CycleInput in;
  CycleOutput out;
  for (std::uint64_t tick = 0; tick < 2500; ++tick) {
    ASSERT_TRUE(backend.read(tick, in));
    ASSERT_EQ(in.tick, tick);
    ASSERT_TRUE(in.imu.valid);
    if (tick > 0) {  // the frame sent on tick-1 comes back in this input
      ASSERT_EQ(in.can_rx.size(), 1u);
      EXPECT_EQ(in.can_rx[0].data[0], static_cast<std::uint8_t>(tick - 1));
    }
    EXPECT_DOUBLE_EQ(in.command.vx_mps, 0.25);
    const double a = std::min(1.0, tick / 1000.0);
    out = CycleOutput{};
    out.tick = tick;
    for (int i = 0; i < kNumLegJoints; ++i) {
      out.joints[i].q_des_rad = from[i] + a * (to[i] - from[i]);
      out.joints[i].kp_nm_per_rad = 120.0;
      out.joints[i].kd_nms_per_rad = 3.0;
    }
    CanFrame f;
    f.id = 1;
    f.dlc = 8;
    f.data[0] = static_cast<std::uint8_t>(tick);
    out.can_tx.push_back(f);
    backend.write(out);
  }
  EXPECT_EQ(plant.sent_ticks.size(), 2500u);
  EXPECT_EQ(plant.sent_ticks.back(), 2499u);
  EXPECT_EQ(plant.torque_ticks.back(), 2499u);
  backend.read(2500, in);
  SimTruth truth;
  backend.readTruth(truth);
  EXPECT_NEAR(truth.base.position_m.z(), 0.38, 0.03);
  EXPECT_LT(std::abs(truth.base.rpy_rad.x()) + std::abs(truth.base.rpy_rad.y()), 0.05);
  for (int i = 0; i < kNumLegJoints; ++i) EXPECT_NEAR(in.q_rad[i], to[i], 0.12) << i;  // PD droop under load
  for (bool c : truth.foot_contact) EXPECT_TRUE(c);
  for (double f : in.foot_force_n) EXPECT_GT(f, 20.0);  // each foot carries part of the weight
  EXPECT_NEAR(in.imu.accel_mps2.z(), 9.81, 0.2);
  // The springy arm plant's torque reached the arm joint and was applied.
  EXPECT_DOUBLE_EQ(w.sensors().arm_tau_nm, plant.last_torque);
  EXPECT_NE(plant.last_torque, 0.0);
}

// The held arm keeps the arm near its configured angle while the robot stands.
TEST(SimBackend, HeldArmHoldsItsAngle) {
  World w(robot(), world());
  const LegJointArray q = legPose(0.8, -1.5);
  BasePose p;
  p.position_m.z() = w.groundTouchHeight(q);
  w.setInitialPose(p, q, 0.0);
  HeldArmConfig hc = w.worldConfig().held_arm;
  hc.q_rad = 0.6;
  HeldArmPlant plant(hc, w.robotConfig().arm.actuator.torque_limit_nm);
  SimBackend backend(w, plant);
  CycleInput in;
  CycleOutput out;
  for (std::uint64_t tick = 0; tick < 1500; ++tick) {
    backend.read(tick, in);
    for (int i = 0; i < kNumLegJoints; ++i) {
      out.joints[i].q_des_rad = q[i];
      out.joints[i].kp_nm_per_rad = 120.0;
      out.joints[i].kd_nms_per_rad = 3.0;
    }
    backend.write(out);
  }
  // Static PD droop: gravity torque of the link / kp.
  EXPECT_NEAR(w.sensors().arm_q_rad, 0.6, 0.15);
  EXPECT_LT(std::abs(w.sensors().arm_qd_radps), 0.01);
}

}  // namespace
}  // namespace locoman::sim

namespace locoman::sim {
namespace {

/// The robot above the 3 kg box with the gripper `gap_m` above its grasp point
/// (legs folded, the trunk placed so; a few ticks of free fall do not matter).
struct GripperRig {
  World world{robot(), loadWorldConfig("config/world/box_3kg.yaml")};
  HeldArmConfig held;
  std::unique_ptr<HeldArmPlant> arm;
  std::unique_ptr<SimBackend> backend;
  CycleInput in;
  CycleOutput out;

  explicit GripperRig(double gap_m) {
    const double q_arm = 0.963;  // gripper x = 0.30 + 0.35 cos q = 0.5 m, over the box centre
    const RobotConfig& rc = world.robotConfig();
    const BoxConfig& box = world.worldConfig().boxes[0];
    const Vec3 grasp = box.position_m + graspPointInBox(box);
    BasePose p;
    p.position_m = Vec3(grasp.x() - rc.arm.mount_m.x() - rc.arm.link_length_m * std::cos(q_arm), 0.0,
                        grasp.z() + gap_m - rc.arm.mount_m.z() + rc.arm.link_length_m * std::sin(q_arm));
    world.setInitialPose(p, legPose(1.2, -2.4), q_arm);
    held.q_rad = q_arm;
    arm = std::make_unique<HeldArmPlant>(held, rc.arm.actuator.torque_limit_nm);
    backend = std::make_unique<SimBackend>(world, *arm);
  }
  void tick(GripperCommand g) {
    backend->read(world.tick(), in);
    out = CycleOutput{};
    out.gripper = g;
    for (JointCommand& c : out.joints) c.kd_nms_per_rad = 0.0;
    backend->write(out);
  }
};

TEST(SimBackendObjects, GraspPointIsTheTopFaceCentre) {
  // The loader's default grasp point is the top-face centre; the simulator uses the configured one.
  const WorldConfig wc = loadWorldConfig("config/world/box_3kg.yaml");
  ASSERT_FALSE(wc.boxes.empty());
  EXPECT_EQ(graspPointInBox(wc.boxes[0]), Vec3(0.0, 0.0, 0.5 * wc.boxes[0].size_m.z()));
  BoxConfig b;
  b.size_m = Vec3(0.2, 0.3, 0.14);
  b.grasp_point_m = Vec3(0.0, 0.0, 0.07);
  EXPECT_EQ(graspPointInBox(b), Vec3(0.0, 0.0, 0.07));
  BodyState s;
  s.position_m = Vec3(1.0, 2.0, 0.07);
  s.orientation = Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()));  // top face now towards -y
  EXPECT_LT((graspPointWorld(b, s) - Vec3(1.0, 2.0 - 0.07, 0.07)).norm(), 1e-12);
}

TEST(SimBackendObjects, MeasurementsAndTruthAreTheWorlds) {
  GripperRig r(0.01);
  r.tick(GripperCommand::kKeep);
  r.backend->read(r.world.tick(), r.in);
  const ObjectMeasurement& o = r.in.objects[0];
  EXPECT_TRUE(o.valid);
  EXPECT_EQ(o.source, ObservationSource::kGroundTruth);
  EXPECT_EQ(o.index, 0);
  EXPECT_EQ(o.capture_tick, r.world.tick());
  EXPECT_EQ(o.position_m, r.world.sensors().boxes[0].state.position_m);
  EXPECT_FALSE(r.in.gripper.holding);
  for (int i = 1; i < kMaxObservedObjects; ++i) EXPECT_FALSE(r.in.objects[i].valid) << i;
  EXPECT_FALSE(r.in.door.valid);  // this world has no door
  SimTruth truth;
  r.backend->readTruth(truth);
  ASSERT_TRUE(truth.valid);
  EXPECT_EQ(truth.objects[0].position_m, r.world.sensors().boxes[0].state.position_m);
  EXPECT_FALSE(truth.objects[0].attached);
  EXPECT_FALSE(truth.door.valid);

  // A door world: the door is observed, latched and closed.
  World w(robot(), loadWorldConfig("config/world/door.yaml"));
  HeldArmPlant arm(HeldArmConfig{}, 48.0);
  SimBackend b(w, arm);
  CycleInput in;
  b.read(0, in);
  EXPECT_TRUE(in.door.valid);
  EXPECT_EQ(in.door.source, ObservationSource::kGroundTruth);
  EXPECT_NEAR(in.door.angle_rad, 0.0, 1e-9);
  EXPECT_FALSE(in.objects[0].valid);
  SimTruth door_truth;
  b.readTruth(door_truth);
  EXPECT_TRUE(door_truth.door.valid);
  EXPECT_TRUE(door_truth.door.latched);
}

/// Replaces the ground truth (as a real estimator would), shifted by 1 cm.
class ShiftEstimator : public ObservationEstimator {
 public:
  void estimate(CycleInput& in) override {
    for (ObjectMeasurement& o : in.objects) {
      if (!o.valid) continue;
      o.position_m.x() += 0.01;
      o.source = ObservationSource::kEstimate;
    }
  }
};

TEST(SimBackendObjects, AnEstimatorReplacesTheGroundTruth) {
  GripperRig r(0.01);
  ShiftEstimator est;
  r.backend->setObservationEstimator(&est);
  r.backend->read(r.world.tick(), r.in);
  EXPECT_EQ(r.in.objects[0].source, ObservationSource::kEstimate);
  EXPECT_NEAR(r.in.objects[0].position_m.x() - r.world.sensors().boxes[0].state.position_m.x(), 0.01, 1e-12);
  r.backend->setObservationEstimator(nullptr);
  r.backend->read(r.world.tick(), r.in);
  EXPECT_EQ(r.in.objects[0].source, ObservationSource::kGroundTruth);
}

TEST(SimBackendObjects, CloseAttachesWithinTheGraspDistanceOpenReleases) {
  const double reach = robot().gripper.grasp_distance_m;
  {
    GripperRig far(reach + 0.03);  // out of reach: close grasps nothing
    far.tick(GripperCommand::kClose);
    EXPECT_EQ(far.world.attachTarget(), AttachTarget::kNone);
  }
  GripperRig r(0.5 * reach);
  r.tick(GripperCommand::kKeep);
  EXPECT_EQ(r.world.attachTarget(), AttachTarget::kNone);  // keep does not grasp
  r.tick(GripperCommand::kClose);
  EXPECT_EQ(r.world.attachTarget(), AttachTarget::kBox);
  r.tick(GripperCommand::kKeep);
  r.backend->read(r.world.tick(), r.in);
  EXPECT_TRUE(r.in.gripper.holding);
  SimTruth truth;
  r.backend->readTruth(truth);
  EXPECT_TRUE(truth.objects[0].attached);
  r.tick(GripperCommand::kOpen);
  EXPECT_EQ(r.world.attachTarget(), AttachTarget::kNone);
  r.backend->read(r.world.tick(), r.in);
  EXPECT_FALSE(r.in.gripper.holding);
  r.backend->readTruth(truth);
  EXPECT_FALSE(truth.objects[0].attached);
}

}  // namespace
}  // namespace locoman::sim
