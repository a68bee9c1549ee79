// LocomotionCore on synthetic inputs (no simulator): the State copy resumes
// bit for bit, the goal's fields reach the MPC input, stand mode ignores
// velocities, walk to pose commands towards the target, the arm setpoint.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "locoman/config/robot_config.hpp"
#include "locoman/core/rotation.hpp"
#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/locomotion/locomotion_core.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/mpc/convex_mpc.hpp"

namespace locoman {
namespace {

struct Fixture {
  RobotModel model{loadRobotConfig("config/robot/aliengo.yaml")};
  LocomotionConfig loco = loadLocomotionConfig("config/controller/locomotion.yaml");
  MpcConfig mpc = loadMpcConfig("config/controller/mpc.yaml");
  Fixture() {
    loco.start.stand_up_ticks = 100;
    loco.start.balance_ticks = 100;
  }
  LocomotionInput standing(const LocomotionCore& c, std::uint64_t tick) const {
    LocomotionInput in;
    in.tick = tick;
    for (int leg = 0; leg < kNumLegs; ++leg)
      for (int j = 0; j < kJointsPerLeg; ++j) in.q_rad[leg * 3 + j] = c.standJoints(leg)[j];
    in.base.position_m = Vec3(0.0, 0.0, loco.start.default_height_m);
    in.base.valid = true;
    in.arm_valid = true;
    in.arm_q_rad = 0.4;
    // A little deterministic motion so the plans differ tick to tick.
    in.base.velocity_mps.x() = 0.001 * static_cast<double>(tick % 17);
    in.base.rpy_rad.y() = 0.0005 * static_cast<double>(tick % 11);
    return in;
  }
};

LocomotionGoal busyGoal() {
  LocomotionGoal g;
  g.mode = LocomotionMode::kVelocity;
  g.vx_mps = 0.4;
  g.yaw_rate_radps = 0.2;
  BodyReference b;
  b.height_m = 0.36;
  b.pitch_rad = 0.05;
  b.offset_x_m = 0.02;
  g.setBodyReference(b);
  g.setManipulationForce(Vec3(0.0, 0.0, -29.43));
  g.arm.hold = false;
  g.arm.q_rad = 0.4;
  return g;
}

bool sameOutput(const LocomotionOutput& a, const LocomotionOutput& b) {
  for (int i = 0; i < kNumLegJoints; ++i)
    if (std::memcmp(&a.joints[i], &b.joints[i], sizeof(JointCommand)) != 0) return false;
  return a.phase == b.phase && a.mpc.solves == b.mpc.solves && a.mpc.failures == b.mpc.failures &&
         std::memcmp(&a.mpc.last_cost, &b.mpc.last_cost, sizeof(double)) == 0 &&
         a.diag.stance_mask == b.diag.stance_mask && a.diag.clamped_ticks == b.diag.clamped_ticks;
}

TEST(LocomotionCore, RestoredStateContinuesBitForBit) {
  Fixture f;
  const LocomotionGoal goal = busyGoal();
  LocomotionCore a(f.model, f.loco, f.mpc);
  LocomotionOutput out;
  constexpr std::uint64_t kSnap = 700, kEnd = 1300;  // trotting, mid-swing at the snapshot
  for (std::uint64_t t = 0; t < kSnap; ++t) a.step(f.standing(a, t), goal, out);
  ASSERT_EQ(out.phase, LocomotionCore::kGoal);
  ASSERT_EQ(a.gait().gait(), GaitType::kTrot);
  const LocomotionCore::State snap = a.saveState();
  const std::uint64_t snap_hash = LocomotionCore::stateHash(snap);
  EXPECT_EQ(snap_hash, LocomotionCore::stateHash(a.state()));

  std::vector<LocomotionOutput> ref;
  for (std::uint64_t t = kSnap; t < kEnd; ++t) {
    a.step(f.standing(a, t), goal, out);
    ref.push_back(out);
  }
  EXPECT_NE(LocomotionCore::stateHash(a.state()), snap_hash);
  EXPECT_GT(ref.back().mpc.solves, ref.front().mpc.solves);

  // A fresh core (never stepped) restored from the copy gives the same outputs.
  LocomotionCore b(f.model, f.loco, f.mpc);
  b.restoreState(snap);
  EXPECT_EQ(LocomotionCore::stateHash(b.state()), snap_hash);
  for (std::uint64_t t = kSnap; t < kEnd; ++t) {
    b.step(f.standing(b, t), goal, out);
    ASSERT_TRUE(sameOutput(out, ref[t - kSnap])) << "tick " << t;
  }
  EXPECT_EQ(LocomotionCore::stateHash(b.state()), LocomotionCore::stateHash(a.state()));

  // Restoring the MPC's fallback plan matters: without the state the fresh core differs.
  LocomotionCore c(f.model, f.loco, f.mpc);
  c.step(f.standing(c, kSnap), goal, out);
  EXPECT_FALSE(sameOutput(out, ref[0]));
}

TEST(LocomotionCore, GoalFieldsReachTheMpcInput) {
  Fixture f;
  LocomotionCore core(f.model, f.loco, f.mpc);
  const LocomotionGoal goal = busyGoal();
  LocomotionOutput out;
  LocomotionInput in;
  for (std::uint64_t t = 0; t < 400; ++t) {
    in = f.standing(core, t);
    core.step(in, goal, out);
  }
  const MpcInput& m = core.lastMpcInput();
  ASSERT_TRUE(m.has_manipulation_force);
  EXPECT_EQ(out.diag.manipulation_force, 1u);
  for (int k = 0; k < f.mpc.horizon; ++k) {
    EXPECT_DOUBLE_EQ(m.reference[k].rpy_rad.y(), 0.05);
    EXPECT_DOUBLE_EQ(m.reference[k].rpy_rad.x(), 0.0);
    EXPECT_EQ(m.manipulation_force_world_n[k], Vec3(0.0, 0.0, -29.43));
  }
  // The application point: the gripper (arm FK at the measured angle) on the
  // reference trunk pose, close to the gripper of the measured pose at step 0.
  BasePose pose;
  pose.position_m = in.base.position_m;
  pose.rpy_rad = in.base.rpy_rad;
  EXPECT_LT((m.gripper_position_world_m[0] - f.model.gripperPositionWorld(pose, 0.4)).norm(), 0.08);
  // Height reference: the estimated ground + 0.36 m once the ramp is over (trunk centre, not the CoM).
  const double z_ground = core.groundZ();
  const double z_ref_trunk = m.reference[0].position_m.z() - (rotationFromEuler(m.reference[0].rpy_rad) *
                                                              core.legController().centerOfMassInBody(in.q_rad, 0.4)).z();
  EXPECT_NEAR(z_ref_trunk - z_ground, 0.36, 0.041);  // within the height integral's bound

  // The baseline goal: no manipulation force, level references.
  LocomotionGoal plain;
  plain.mode = LocomotionMode::kVelocity;
  for (std::uint64_t t = 400; t < 500; ++t) core.step(f.standing(core, t), plain, out);
  EXPECT_FALSE(core.lastMpcInput().has_manipulation_force);
  EXPECT_EQ(core.lastMpcInput().reference[0].rpy_rad.y(), 0.0);
}

// A foothold shift moves every planned foothold of a later or current swing by
// the shift (body x forward here); feet on the ground stay where they are.
TEST(LocomotionCore, FootholdShiftMovesThePlannedFootholds) {
  Fixture f;
  LocomotionCore plain(f.model, f.loco, f.mpc), shifted(f.model, f.loco, f.mpc);
  LocomotionGoal goal = busyGoal();
  goal.yaw_rate_radps = 0.0;
  LocomotionGoal goal_shift = goal;
  goal_shift.foothold_shift_body_m = Vec3(0.15, 0.0, 0.3);  // z is ignored
  LocomotionOutput out;
  for (std::uint64_t t = 0; t < 400; ++t) {
    plain.step(f.standing(plain, t), goal, out);
    shifted.step(f.standing(shifted, t), goal_shift, out);
  }
  const MpcInput& a = plain.lastMpcInput();
  const MpcInput& b = shifted.lastMpcInput();
  int moved = 0;
  for (int k = 0; k < f.mpc.horizon; ++k)
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const Vec3 d = b.foot_position_world_m[k][leg] - a.foot_position_world_m[k][leg];
      EXPECT_NEAR(d.z(), 0.0, 1e-9);
      const double dxy = std::hypot(d.x(), d.y());
      EXPECT_TRUE(dxy < 1e-3 || std::abs(dxy - 0.15) < 2e-3) << "k " << k << " leg " << leg << " moved " << dxy;
      if (std::abs(dxy - 0.15) < 2e-3) {
        ++moved;
        EXPECT_GT(d.x(), 0.149);
      }
    }
  EXPECT_GT(moved, 0);
}

TEST(LocomotionCore, StandModeIgnoresVelocityAndKeepsAllFeetDown) {
  Fixture f;
  LocomotionCore core(f.model, f.loco, f.mpc);
  LocomotionGoal goal;  // default: stand
  goal.vx_mps = 1.0;
  goal.gait = GaitType::kTrot;
  LocomotionOutput out;
  for (std::uint64_t t = 0; t < 800; ++t) core.step(f.standing(core, t), goal, out);
  EXPECT_EQ(out.phase, LocomotionCore::kGoal);
  EXPECT_EQ(core.gait().gait(), GaitType::kStand);
  EXPECT_EQ(out.diag.stance_mask, 0xFu);
  EXPECT_EQ(core.filteredCommand(), Vec3::Zero());
  EXPECT_EQ(out.diag.mode, static_cast<int>(LocomotionMode::kStand));
}

TEST(LocomotionCore, WalkToPoseCommandsTowardsTheTargetWithinItsSpeedLimit) {
  Fixture f;
  LocomotionCore core(f.model, f.loco, f.mpc);
  LocomotionGoal goal;
  goal.mode = LocomotionMode::kWalkToPose;
  goal.pose.x_m = 0.0;
  goal.pose.y_m = 2.0;  // to the left: +y in the yaw-aligned frame
  goal.pose.max_speed_mps = 0.25;
  LocomotionOutput out;
  for (std::uint64_t t = 0; t < 2000; ++t) core.step(f.standing(core, t), goal, out);
  EXPECT_NEAR(core.filteredCommand().y(), 0.25, 1e-9);
  EXPECT_NEAR(core.filteredCommand().x(), 0.0, 1e-9);
  EXPECT_EQ(core.gait().gait(), GaitType::kTrot);
  EXPECT_EQ(out.diag.goal_reached, 0u);
  EXPECT_NEAR(out.diag.goal_distance_m, 2.0, 1e-9);

  // At the target (the synthetic base sits at the origin): reached, stand gait, latched.
  goal.pose.y_m = 0.01;
  bool stood = false;
  for (std::uint64_t t = 2000; t < 3000; ++t) {
    core.step(f.standing(core, t), goal, out);
    stood = stood || core.gait().gait() == GaitType::kStand;
  }
  EXPECT_EQ(out.diag.goal_reached, 1u);
  EXPECT_TRUE(stood);
  EXPECT_EQ(core.filteredCommand(), Vec3::Zero());
  // A new target clears the latch.
  goal.pose.y_m = 1.0;
  core.step(f.standing(core, 3000), goal, out);
  EXPECT_EQ(out.diag.goal_reached, 0u);
}

TEST(LocomotionCore, ArmSetpointResolvesTheGoal) {
  Fixture f;
  LocomotionCore core(f.model, f.loco, f.mpc);
  LocomotionInput in = f.standing(core, 0);
  in.base.rpy_rad.y() = 0.0;
  LocomotionGoal goal;
  ArmSetpoint a = core.armSetpoint(goal, in);
  EXPECT_TRUE(a.enable);
  EXPECT_TRUE(a.hold);
  EXPECT_EQ(a.tau_ff_nm, 0.0);
  goal.arm.hold = false;
  goal.arm.q_rad = 0.0;  // link horizontal: the largest gravity torque
  goal.arm.tau_ff_nm = -1.0;
  a = core.armSetpoint(goal, in);
  const ArmConfig& arm = f.model.config().arm;
  EXPECT_EQ(a.kp_nm_per_rad, f.loco.arm.kp_nm_per_rad);
  EXPECT_EQ(a.kd_nms_per_rad, f.loco.arm.kd_nms_per_rad);
  EXPECT_NEAR(a.tau_ff_nm, -1.0 - arm.link_mass_kg * f.model.gravity() * 0.5 * arm.link_length_m, 1e-12);
  goal.arm.has_gains = true;
  goal.arm.kp_nm_per_rad = 99.0;
  goal.arm.kd_nms_per_rad = 1.5;
  a = core.armSetpoint(goal, in);
  EXPECT_EQ(a.kp_nm_per_rad, 99.0);
  EXPECT_EQ(a.kd_nms_per_rad, 1.5);
  LocomotionOutput out;
  core.step(in, goal, out);
  EXPECT_EQ(out.arm.kp_nm_per_rad, 99.0);
}

TEST(LocomotionCore, NonFiniteGoalValuesAreSafe) {
  Fixture f;
  LocomotionCore core(f.model, f.loco, f.mpc);
  LocomotionGoal goal = busyGoal();
  goal.vx_mps = std::nan("");
  for (BodyReference& b : goal.body) {
    b.height_m = std::nan("");
    b.pitch_rad = INFINITY;
    b.offset_y_m = std::nan("");
  }
  LocomotionOutput out;
  for (std::uint64_t t = 0; t < 600; ++t) core.step(f.standing(core, t), goal, out);
  for (const JointCommand& c : out.joints) EXPECT_TRUE(std::isfinite(c.tau_ff_nm));
  EXPECT_EQ(out.mpc.failures, 0u);
  EXPECT_EQ(core.lastMpcInput().reference[0].rpy_rad.y(), 0.0);
  // A non-finite manipulation force fails the MPC build: counted, the previous plan reused.
  goal.manipulation_force_world_n[0] = Vec3(std::nan(""), 0.0, 0.0);
  for (std::uint64_t t = 600; t < 700; ++t) core.step(f.standing(core, t), goal, out);
  EXPECT_GT(out.mpc.failures, 0u);
  for (const JointCommand& c : out.joints) EXPECT_TRUE(std::isfinite(c.tau_ff_nm));
}

}  // namespace
}  // namespace locoman
