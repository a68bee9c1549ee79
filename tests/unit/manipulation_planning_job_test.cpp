// The planning job from context and request (manipulation/planning_job.hpp) on hand-built contexts:
// the support region of the planted feet, the arm's lift capacity, the reach target and its integral
// action, the lift and carry tasks from the motion's start, and what the variant's policy changes.

#include <gtest/gtest.h>

#include <cmath>

#include "locoman/manipulation/planning_job.hpp"
#include "support/manipulation_fixture.hpp"

namespace locoman {
namespace {

using test::ManipulationFixture;

PhaseRequest manipulatingRequest(ArmMode arm) {
  PhaseRequest r;
  r.status = MissionStatus::kRunning;
  r.phase = 2;
  r.phase_kind = PhaseKind::kGrasp;
  r.arm = arm;
  r.pose_optimization_active = true;
  r.object_planner_active = arm != ArmMode::kReach;
  r.object = 0;
  r.stand_height_m = 0.38;
  return r;
}

TEST(ManipulationPlanningJob, SupportRegionIsTheFeetRectangleShrunkByTheMargin) {
  const ManipulationFixture f;
  ManipulationSetup s = f.setup();
  const ManipulationContext ctx = f.standing();
  PoseInput wide, narrow;
  wide.num_knots = narrow.num_knots = s.horizon;
  s.config.support_margin_m = 0.0;
  setSupportRegion(s, ctx, -1, wide);
  s.config.support_margin_m = 0.05;
  setSupportRegion(s, ctx, -1, narrow);
  ASSERT_TRUE(wide.has_support);
  EXPECT_NEAR(narrow.knots[0].support_min_x_m - wide.knots[0].support_min_x_m, 0.05, 1e-9);
  EXPECT_NEAR(wide.knots[0].support_max_y_m - narrow.knots[0].support_max_y_m, 0.05, 1e-9);
  // Standing still, every knot has the same region; no object held: no held mass.
  EXPECT_DOUBLE_EQ(narrow.knots[s.horizon - 1].support_min_x_m, narrow.knots[0].support_min_x_m);
  EXPECT_DOUBLE_EQ(narrow.held_mass_kg, 0.0);
  // Off with a negative margin.
  s.config.support_margin_m = -1.0;
  PoseInput off;
  setSupportRegion(s, ctx, -1, off);
  EXPECT_FALSE(off.has_support);
}

TEST(ManipulationPlanningJob, HeldMassEntersTheBalanceRegionOnlyWhenThePoseKnowsTheObject) {
  const ManipulationFixture f;
  const ManipulationContext ctx = f.standing();
  PoseInput with, without;
  with.num_knots = without.num_knots = 4;
  setSupportRegion(f.setup(MissionVariant::kLocoManip), ctx, 0, with);
  setSupportRegion(f.setup(MissionVariant::kBaseline), ctx, 0, without);
  EXPECT_DOUBLE_EQ(with.held_mass_kg, f.mission.world.boxes[0].mass_kg);
  EXPECT_LT((with.held_com_offset_m - (ctx.objects[0].position_m - ctx.gripper_m)).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(without.held_mass_kg, 0.0);
}

TEST(ManipulationPlanningJob, ArmLiftCapacityFallsWithTheLeverAndIsZeroWithoutALoad) {
  const ManipulationFixture f;
  const ManipulationSetup s = f.setup();
  ManipulationContext near = f.standing(), far = f.standing();
  EXPECT_DOUBLE_EQ(armLiftCapacity(s, near, -1), 0.0);
  near.objects[0].position_m = Vec3(0.5, 0.0, 0.2);
  far.objects[0].position_m = Vec3(0.8, 0.0, 0.2);
  const double c_near = armLiftCapacity(s, near, 0), c_far = armLiftCapacity(s, far, 0);
  EXPECT_GT(c_near, c_far);
  EXPECT_GT(c_far, 0.0);
  ManipulationSetup off = s;
  off.config.arm_capacity_fraction = 0.0;
  EXPECT_DOUBLE_EQ(armLiftCapacity(off, near, 0), 0.0);
}

TEST(ManipulationPlanningJob, ReachAimsAboveTheGraspPointWithBoundedIntegralAction) {
  const ManipulationFixture f;
  const ManipulationSetup s = f.setup();
  const ManipulationContext ctx = f.standing(0.0);
  const MissionObservation obs = missionObservation(ctx, f.mission, false);
  PhaseRequest r = manipulatingRequest(ArmMode::kReach);
  r.grasp_point_m = ctx.gripper_m + Vec3(0.0, 0.0, -0.01);  // 1 cm below the gripper
  Vec3 correction = Vec3::Zero();
  PlanningJob job;
  makePlanningJob(s, ctx, obs, r, -1, MotionStart{}, DoorMotionStart{}, correction, job);
  EXPECT_FALSE(job.has_task);
  EXPECT_TRUE(job.force_to_pose);
  // The link is level (angle 0): the tip's aim is one link radius plus the clearance above the grasp point.
  const double lift = f.model.config().arm.link_radius_m + s.config.reach_clearance_m;
  const Vec3 target = r.grasp_point_m + Vec3(0.0, 0.0, lift);
  const double period_s = s.config.planning_period_ticks * s.tick_s;
  const Vec3 expected_correction = s.config.reach_integral_gain_per_s * period_s * (target - ctx.gripper_m);
  EXPECT_LT((correction - expected_correction).norm(), 1e-12);
  EXPECT_LT((job.static_target_m - (target + correction)).norm(), 1e-12);
  // Repeated, the correction stops at its bound.
  for (int i = 0; i < 1000; ++i) makePlanningJob(s, ctx, obs, r, -1, MotionStart{}, DoorMotionStart{}, correction, job);
  EXPECT_NEAR(correction.norm(), s.config.reach_correction_max_m, 1e-12);
  // The baseline's pose optimisation sees no force.
  Vec3 c2 = Vec3::Zero();
  makePlanningJob(f.setup(MissionVariant::kBaseline), ctx, obs, r, -1, MotionStart{}, DoorMotionStart{}, c2, job);
  EXPECT_FALSE(job.force_to_pose);
}

TEST(ManipulationPlanningJob, LiftToAnArmAngleRunsFromTheMotionsStart) {
  const ManipulationFixture f;
  const ManipulationSetup s = f.setup();
  ManipulationContext ctx = f.standing(0.6);
  const MissionObservation obs = missionObservation(ctx, f.mission, true);
  PhaseRequest r = manipulatingRequest(ArmMode::kLift);
  r.lift_by_arm_angle = true;
  r.lift_arm_angle_rad = 0.1;
  r.lift_ticks = 2000;
  MotionStart m;
  m.tick = ctx.tick - 500;
  m.gripper_m = ctx.gripper_m;
  Vec3 correction = Vec3::Zero();
  PlanningJob job;
  makePlanningJob(s, ctx, obs, r, 0, m, DoorMotionStart{}, correction, job);
  ASSERT_TRUE(job.has_task);
  ASSERT_EQ(job.task.kind, ObjectTaskKind::kLift);
  const LiftTask& t = job.task.lift;
  EXPECT_NEAR(t.target_height_m, gripperAt(f.model, ctx.base, 0.1).z(), 1e-12);
  EXPECT_NEAR(t.lift_time_s, 2.0, 1e-12);
  EXPECT_NEAR(t.elapsed_s, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(t.mass_kg, f.mission.world.boxes[0].mass_kg);
  EXPECT_NEAR(t.height_m, ctx.gripper_m.z(), 1e-12);  // held: x_0 at the gripper
  EXPECT_GT(t.vertical_force_limit_n, 0.0);
}

TEST(ManipulationPlanningJob, CarryKeepsTheHeightTheMotionStartedAt) {
  const ManipulationFixture f;
  const ManipulationSetup s = f.setup();
  ManipulationContext ctx = f.standing(0.3);
  ctx.base.velocity_mps = Vec3(0.2, 0.0, 0.0);
  const MissionObservation obs = missionObservation(ctx, f.mission, true);
  PhaseRequest r = manipulatingRequest(ArmMode::kCarry);
  MotionStart m;
  m.gripper_m = Vec3(0.6, 0.0, 0.345);
  Vec3 correction = Vec3::Zero();
  PlanningJob job;
  makePlanningJob(s, ctx, obs, r, 0, m, DoorMotionStart{}, correction, job);
  ASSERT_EQ(job.task.kind, ObjectTaskKind::kCarry);
  for (int k = 0; k < s.horizon; ++k)
    EXPECT_DOUBLE_EQ(job.task.carry.gripper_target_world_m[static_cast<std::size_t>(k)].z(), 0.345) << k;
  // The targets ride with the trunk's velocity.
  EXPECT_GT(job.task.carry.gripper_target_world_m[static_cast<std::size_t>(s.horizon - 1)].x(),
            job.task.carry.gripper_target_world_m[0].x());
}

TEST(ManipulationPlanningJob, NoObjectTaskWhileTheMissionDoesNotRunTheObjectPlanner) {
  const ManipulationFixture f;
  const ManipulationContext ctx = f.standing(0.3);
  const MissionObservation obs = missionObservation(ctx, f.mission, true);
  PhaseRequest r = manipulatingRequest(ArmMode::kCarry);
  r.object_planner_active = false;
  Vec3 correction = Vec3::Zero();
  PlanningJob job;
  makePlanningJob(f.setup(), ctx, obs, r, 0, MotionStart{}, DoorMotionStart{}, correction, job);
  EXPECT_FALSE(job.has_task);
  EXPECT_LT((job.static_target_m - ctx.gripper_m).norm(), 1e-12);
  EXPECT_TRUE(manipulating(r));
  r.pose_optimization_active = false;
  EXPECT_FALSE(manipulating(r));
  r.pose_optimization_active = true;
  r.paused = true;
  EXPECT_FALSE(manipulating(r));
}

}  // namespace
}  // namespace locoman
