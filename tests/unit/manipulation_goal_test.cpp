// The goal composition of a mission tick (manipulation/manipulation_goal.hpp), the variant's policy and
// the mission's observation from the context, on hand-built inputs.

#include <gtest/gtest.h>

#include "locoman/manipulation/manipulation_goal.hpp"
#include "support/manipulation_fixture.hpp"

namespace locoman {
namespace {

using test::ManipulationFixture;

TEST(ManipulationGoal, VariantPolicyIsTheOnlyPlaceThatLooksAtTheVariant) {
  const VariantPolicy lm = variantPolicy(MissionVariant::kLocoManip);
  const VariantPolicy bl = variantPolicy(MissionVariant::kBaseline);
  const VariantPolicy ff = variantPolicy(MissionVariant::kFixedForce);
  EXPECT_TRUE(lm.force_to_mpc && lm.force_to_pose && lm.arm_ff_from_plan && !lm.fixed_force_planner);
  EXPECT_TRUE(!bl.force_to_mpc && !bl.force_to_pose && !bl.arm_ff_from_plan && !bl.fixed_force_planner);
  EXPECT_TRUE(ff.force_to_mpc && ff.force_to_pose && ff.arm_ff_from_plan && ff.fixed_force_planner);
}

TEST(ManipulationGoal, ObservationFromTheContext) {
  const ManipulationFixture f;
  ManipulationContext c = f.standing(0.4);
  c.locomotion.consecutive_solver_failures = 2;
  c.planning_consecutive_failures = 5;
  c.locomotion.pose_reached = true;
  c.door.valid = false;
  c.door.angle_rad = 1.0;  // not observed: not seen
  c.objects[1].valid = true;  // past the mission's one box: not seen
  c.objects[1].position_m = Vec3(9.0, 9.0, 9.0);
  const MissionObservation o = missionObservation(c, f.mission, true);
  EXPECT_EQ(o.consecutive_solver_failures, 5);
  EXPECT_TRUE(o.pose_reached);
  EXPECT_TRUE(o.gripper_closed);
  EXPECT_DOUBLE_EQ(o.door_angle_rad, 0.0);
  EXPECT_DOUBLE_EQ(o.arm_q_rad, 0.4);
  EXPECT_LT((o.objects[0].position_m - f.mission.world.boxes[0].position_m).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(o.objects[1].position_m.norm(), 0.0);
}

TEST(ManipulationGoal, RequestGoalPerLocomotionRequest) {
  const ManipulationFixture f;
  const ManipulationSetup s = f.setup();
  PhaseRequest r;
  r.stand_height_m = 0.36;
  r.locomotion = MotionRequest::kSitDown;
  LocomotionGoal g;
  requestGoal(s, r, g);
  EXPECT_EQ(g.mode, LocomotionMode::kStand);
  EXPECT_DOUBLE_EQ(g.height_m, s.config.sit_height_m);
  r.locomotion = MotionRequest::kWalkToPose;
  r.phase = 1;  // approach: its tolerances
  r.walk_goal.x_m = 1.0;
  r.walk_speed_mps = 0.25;
  g = LocomotionGoal{};
  requestGoal(s, r, g);
  EXPECT_EQ(g.mode, LocomotionMode::kWalkToPose);
  EXPECT_DOUBLE_EQ(g.pose.x_m, 1.0);
  EXPECT_DOUBLE_EQ(g.pose.max_speed_mps, 0.25);
  EXPECT_DOUBLE_EQ(g.pose.position_tolerance_m, f.mission.phases[1].walk_to.position_tolerance_m);
  EXPECT_DOUBLE_EQ(g.height_m, 0.36);
  r.locomotion = MotionRequest::kVelocity;
  r.velocity = Vec3(0.2, -0.1, 0.3);
  g = LocomotionGoal{};
  requestGoal(s, r, g);
  EXPECT_EQ(g.mode, LocomotionMode::kVelocity);
  EXPECT_DOUBLE_EQ(g.vy_mps, -0.1);
  EXPECT_DOUBLE_EQ(g.yaw_rate_radps, 0.3);
  EXPECT_TRUE(g.arm.enable && g.arm.hold);
}

TEST(ManipulationGoal, StowRunsFromTheStartAngleToTheStowAngle) {
  const ManipulationFixture f;
  MissionControllerConfig c = f.config;
  c.arm_stow_q_rad = 0.0;
  c.arm_stow_speed_radps = 1.0;
  LocomotionGoal g;
  stowArmGoal(c, 100, 0.5, 100, 0.001, g);
  EXPECT_FALSE(g.arm.hold);
  EXPECT_NEAR(g.arm.q_rad, 0.5, 1e-12);
  stowArmGoal(c, 100, 0.5, 100 + 250, 0.001, g);  // half of the 0.5 s motion
  EXPECT_NEAR(g.arm.q_rad, 0.25, 1e-9);
  EXPECT_LT(g.arm.qd_radps, 0.0);
  stowArmGoal(c, 100, 0.5, 100 + 5000, 0.001, g);
  EXPECT_NEAR(g.arm.q_rad, 0.0, 1e-12);
  EXPECT_NEAR(g.arm.qd_radps, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(g.arm.kp_nm_per_rad, c.arm_kp_nm_per_rad);
}

PlanSample levelSample(const ManipulationContext& c, int horizon) {
  PlanSample s;
  for (int k = 0; k < horizon; ++k) {
    s.body[static_cast<std::size_t>(k)].height_m = 0.38;
    s.force_on_robot_n[static_cast<std::size_t>(k)] = Vec3(0.0, 0.0, -30.0);
    s.gripper_m[static_cast<std::size_t>(k)] = c.gripper_m;
  }
  s.gripper_now_m = c.gripper_m;
  s.force_on_robot_now_n = Vec3(0.0, 0.0, -30.0);
  return s;
}

TEST(ManipulationGoal, PlanGoalUsesTheForceAsThePolicySays) {
  const ManipulationFixture f;
  ManipulationContext c = f.standing(0.3);
  c.objects[0].position_m = c.gripper_m + Vec3(0.0, 0.0, -0.1);
  PhaseRequest r;
  r.arm = ArmMode::kCarry;
  r.object = 0;
  for (MissionVariant v : {MissionVariant::kLocoManip, MissionVariant::kBaseline}) {
    const ManipulationSetup s = f.setup(v);
    const PlanSample ps = levelSample(c, s.horizon);
    LocomotionGoal g;
    planGoal(s, c, r, 0, ps, MotionStart{}, g);
    EXPECT_TRUE(g.has_body_reference);
    EXPECT_EQ(g.manipulation_point, ManipulationPoint::kGiven);
    EXPECT_LT((g.manipulation_point_world_m[0] - c.objects[0].position_m).norm(), 1e-12);
    EXPECT_FALSE(g.arm.hold);
    BasePose base;
    base.position_m = c.base.position_m;
    base.rpy_rad = c.base.rpy_rad;
    if (v == MissionVariant::kLocoManip) {
      EXPECT_TRUE(g.has_manipulation_force);
      EXPECT_GT(g.foothold_shift_body_m.norm(), 0.0);
      EXPECT_LE(g.foothold_shift_body_m.norm(), s.config.foothold_shift_max_m + 1e-12);
      EXPECT_NEAR(g.arm.tau_ff_nm, f.model.armTorqueForForceAt(base, c.objects[0].position_m, Vec3(0.0, 0.0, 30.0)),
                  1e-9);
    } else {
      // The baseline: no force in the MPC, the footholds stay, the arm carries the static weight.
      EXPECT_FALSE(g.has_manipulation_force);
      EXPECT_DOUBLE_EQ(g.foothold_shift_body_m.norm(), 0.0);
      const double w = f.mission.world.boxes[0].mass_kg * f.model.gravity();
      EXPECT_NEAR(g.arm.tau_ff_nm, f.model.armTorqueForForceAt(base, c.objects[0].position_m, Vec3(0.0, 0.0, w)),
                  1e-9);
    }
  }
  // Nothing held: the force acts at the gripper and no feed-forward.
  LocomotionGoal g;
  const ManipulationSetup s = f.setup();
  planGoal(s, c, r, -1, levelSample(c, s.horizon), MotionStart{}, g);
  EXPECT_FALSE(g.has_manipulation_force);
  EXPECT_EQ(g.manipulation_point, ManipulationPoint::kGripper);
  EXPECT_DOUBLE_EQ(g.arm.tau_ff_nm, 0.0);
}

TEST(ManipulationGoal, LiftToAnArmAngleStartsAtTheMotionsArmAngle) {
  const ManipulationFixture f;
  const ManipulationSetup s = f.setup();
  ManipulationContext c = f.standing(0.6);
  PhaseRequest r;
  r.arm = ArmMode::kLift;
  r.lift_by_arm_angle = true;
  r.lift_arm_angle_rad = 0.1;
  r.lift_ticks = 1000;
  MotionStart m;
  m.tick = c.tick;
  m.arm_q_rad = 0.6;
  LocomotionGoal g;
  planGoal(s, c, r, 0, levelSample(c, s.horizon), m, g);
  EXPECT_NEAR(g.arm.q_rad, 0.6, 1e-12);
  c.tick += 1000;
  planGoal(s, c, r, 0, levelSample(c, s.horizon), m, g);
  EXPECT_NEAR(g.arm.q_rad, 0.1, 1e-12);
}

TEST(ManipulationGoal, SafeStopIsADampedHoldWithoutReferences) {
  const ManipulationFixture f;
  LocomotionGoal g;
  g.has_body_reference = true;
  g.has_manipulation_force = true;
  safeStopGoal(f.config, 0.7, g);
  EXPECT_TRUE(g.arm.enable);
  EXPECT_FALSE(g.arm.hold);
  EXPECT_DOUBLE_EQ(g.arm.q_rad, 0.7);
  EXPECT_DOUBLE_EQ(g.arm.kp_nm_per_rad, 0.0);
  EXPECT_DOUBLE_EQ(g.arm.kd_nms_per_rad, f.config.damped_hold_kd_nms_per_rad);
  EXPECT_FALSE(g.has_body_reference);
  EXPECT_FALSE(g.has_manipulation_force);
}

TEST(ManipulationGoal, ArmDisabledAfterTheFinalHold) {
  MissionControllerConfig c;
  c.post_mission_hold_s = 3.0;
  c.abort_arm_disable_ticks = 500;
  EXPECT_FALSE(armDisableDue(c, MissionStatus::kSucceeded, -1, 100000));
  EXPECT_FALSE(armDisableDue(c, MissionStatus::kSucceeded, 1000, 1000 + 2999));
  EXPECT_TRUE(armDisableDue(c, MissionStatus::kSucceeded, 1000, 1000 + 3000));
  EXPECT_FALSE(armDisableDue(c, MissionStatus::kFailed, 1000, 1499));
  EXPECT_TRUE(armDisableDue(c, MissionStatus::kAborted, 1000, 1500));
}

}  // namespace
}  // namespace locoman
