// The door mission's two guards against the trunk leaving its plan (issue 20,
// item 3; docs/planner.md, "Collision-free in the motion"): crack_door plans
// the held lever at the turn's target (a lever that sagged under the latch
// angle relatched the door against the rigid grasp), and the push feeds the
// estimated trunk's error from the planned trunk back into the walking goal.

#include <gtest/gtest.h>

#include "locoman/config/world_config.hpp"
#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/runtime/door_motion.hpp"

namespace locoman {
namespace {

PlanningJob crackJob(double observed_handle_rad) {
  const WorldConfig w = loadWorldConfig("config/world/door.yaml");
  OpenDoorParams p;
  p.crack_time_s = 1.5;
  p.crack_angle_rad = 0.08;
  p.angle_tolerance_rad = 0.03;
  p.lever_grasp_along_m = 0.06;
  p.lever_grasp_standoff_m = 0.045;
  PhaseRequest r;
  r.sub_phase = SubPhase::kCrackDoor;
  r.arm = ArmMode::kHandle;
  r.handle_target_rad = 0.33;
  r.door_target_rad = 0.08;
  MissionObservation obs;
  obs.handle_angle_rad = observed_handle_rad;
  const DoorMotionStart start = doorMotionStart(1000, obs);
  PlanningJob job;
  job.pose.num_knots = 10;
  fillDoorPlanningJob(doorModelFromWorld(w.door), p, r, start, 1200, 0.001, obs, 0.0, job);
  return job;
}

TEST(DoorTracking, CrackPlansTheLeverAtTheTurnTargetNotWhereItSagged) {
  // Sagged to the latch angle (0.28): planned at the target, so the roll reference turns it back.
  EXPECT_DOUBLE_EQ(crackJob(0.281).task.door.handle_angle_rad, 0.33);
  // Turned past the target: planned where it is.
  EXPECT_DOUBLE_EQ(crackJob(0.36).task.door.handle_angle_rad, 0.36);
}

TEST(DoorTracking, FollowPlanFeedsTheTrunksErrorFromThePlanBack) {
  ManipulationPlan p;
  p.valid = true;
  p.base_tick = 0;
  p.num_knots = 10;
  p.dt_s = 0.05;
  for (int k = 0; k < 10; ++k) p.pose.knots[k].trunk_position_m = Vec3(0.5 + 0.01 * k, 0.2, 0.38);  // 0.2 m/s in x
  PhaseRequest r;
  r.arm = ArmMode::kPushDoor;
  r.locomotion = MotionRequest::kFollowPlan;
  r.stand_height_m = 0.38;
  const Vec3 p_des(0.5, 0.2, 0.0);  // the core's reference on the plan
  BaseStateEstimate trunk;
  trunk.position_m = Vec3(0.5, 0.25, 0.38);  // pushed 5 cm to +y off the plan
  LocomotionConfig loco;
  loco.goal.position_gain_per_s = 1.0;
  loco.goal.plan_tracking_gain_per_s = 4.0;
  LocomotionGoal g;
  applyDoorGoal(p, r, true, p_des, trunk, 0.0, loco, 10, 0.05, 0, 0.001, GaitType::kTrot, g);
  EXPECT_NEAR(g.vx_mps, 0.2, 1e-9);
  EXPECT_NEAR(g.vy_mps, -4.0 * 0.05, 1e-9);  // back towards the plan
  // Without the gain the trunk's error is not the goal's concern (the reference alone).
  loco.goal.plan_tracking_gain_per_s = 0.0;
  LocomotionGoal b;
  applyDoorGoal(p, r, true, p_des, trunk, 0.0, loco, 10, 0.05, 0, 0.001, GaitType::kTrot, b);
  EXPECT_NEAR(b.vy_mps, 0.0, 1e-12);
}

TEST(DoorTracking, ShippedLocomotionConfigFeedsTheErrorBack) {
  EXPECT_GT(loadLocomotionConfig("config/controller/locomotion.yaml").goal.plan_tracking_gain_per_s, 0.0);
}

}  // namespace
}  // namespace locoman
