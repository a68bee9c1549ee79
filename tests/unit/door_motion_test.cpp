// The door's planning code (paper E5): the shared door kinematics against the
// simulator's door geometry, the object planner's lever grasp (turn and push
// through the held handle), the planning pipeline's roll / yaw from the door
// plan, and the mission controller's door module (runtime/door_motion).

#include <gtest/gtest.h>

#include <cmath>

#include "locoman/config/robot_config.hpp"
#include "locoman/config/world_config.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/planner/door_kinematics.hpp"
#include "locoman/planner/object_planner.hpp"
#include "locoman/pose/pose_config.hpp"
#include "locoman/pose/pose_optimizer.hpp"
#include "locoman/runtime/door_motion.hpp"
#include "locoman/runtime/planning_pipeline.hpp"
#include "sim/door_geometry.hpp"

namespace locoman {
namespace {

const WorldConfig& doorWorld() {
  static const WorldConfig w = loadWorldConfig("config/world/door.yaml");
  return w;
}

DoorModelParams doorModel() { return doorModelFromWorld(doorWorld().door); }

PlannerConfig plannerConfig() { return loadPlannerConfig("config/controller/planner.yaml"); }

// --- door_kinematics: the same points as the simulator's door (sim/door_geometry.hpp).

TEST(DoorKinematics, PivotLeverAndSurfaceMatchTheSimulatedDoor) {
  const DoorConfig& dc = doorWorld().door;
  const DoorModelParams d = doorModel();
  for (double theta : {0.0, 0.3, 1.05}) {
    EXPECT_LT((doorHandlePivotPoint(d, theta) - sim::doorHandlePivot(dc, theta)).norm(), 1e-12) << theta;
    for (double phi : {0.0, 0.28, 0.6}) {
      // The lever box's centre is the lever point half its length from the pivot.
      const sim::PlacedBox lever = sim::doorHandle(dc, theta, phi);
      const Vec3 mid = doorLeverPoint(d, phi, theta, 0.5 * d.handle_length_m, 0.0);
      EXPECT_LT((mid - lever.centre_m).norm(), 1e-12) << theta << " " << phi;
      // A standoff moves the point toward the robot, perpendicular to the door.
      const Vec3 off = doorLeverPoint(d, phi, theta, 0.5 * d.handle_length_m, 0.03);
      EXPECT_NEAR((mid - off).dot(doorNormalDirection(d, theta)), 0.03, 1e-12);
    }
    // The push point lies on the panel's robot-side face; depth moves it into the panel.
    const sim::PlacedBox panel = sim::doorPanel(dc, theta);
    const Vec3 n = doorNormalDirection(d, theta);
    const Vec3 p = doorPushPoint(d, theta, 0.72, 0.42, 0.0);
    EXPECT_NEAR((p - panel.centre_m).dot(n), -0.5 * d.thickness_m, 1e-12);
    EXPECT_NEAR((doorPushPoint(d, theta, 0.72, 0.42, 0.01) - p).dot(n), 0.01, 1e-12);
    // ... at the asked distance from the hinge axis and height.
    const Vec3 rel = p - d.hinge_position_m;
    EXPECT_NEAR(rel.dot(doorWidthDirection(d, theta)), 0.72, 1e-12);
    EXPECT_NEAR(rel.dot(d.hinge_axis), 0.42, 1e-12);
  }
  EXPECT_NEAR(doorLeverPointDistanceFromHinge(d, 0.0, 0.06), d.handle_position_on_door_m.x() - 0.06, 1e-15);
}

// --- the planner's lever grasp.

TEST(DoorPlanner, TurnWithTheLeverHeldPlansTheGraspPointOnTheLever) {
  const DoorModelParams d = doorModel();
  ObjectPlanner planner(plannerConfig(), 10, 0.05, 9.81, d);
  ObjectTask t;
  t.kind = ObjectTaskKind::kDoor;
  t.door.phase = DoorPhase::kTurnHandle;
  t.door.start_angle_rad = 0.0;
  t.door.target_angle_rad = 0.33;
  t.door.motion_time_s = 1.0;
  t.door.elapsed_s = 0.2;
  t.door.grasp_on_lever = true;
  t.door.lever_grasp_along_m = 0.06;
  t.door.lever_grasp_standoff_m = 0.045;
  ObjectPlan plan;
  ASSERT_TRUE(planner.solve(t, plan)) << plan.error;
  for (int k = 0; k < plan.horizon; ++k) {
    const Vec3 want = doorLeverPoint(d, plan.q[k][0], 0.0, 0.06, 0.045);
    EXPECT_LT((plan.object_position_world_m[k] - want).norm(), 1e-12) << k;
  }
  EXPECT_GT(plan.q[plan.horizon - 1][0], 0.1);  // it turns
  // Without the grasp the planned point is the lever tip (the planner's own model).
  t.door.grasp_on_lever = false;
  ASSERT_TRUE(planner.solve(t, plan)) << plan.error;
  EXPECT_LT((plan.object_position_world_m[0] - doorLeverPoint(d, plan.q[0][0], 0.0, d.handle_length_m, 0.0)).norm(),
            1e-12);
}

TEST(DoorPlanner, PushThroughTheHeldLeverIsPerpendicularAtTheGraspDistance) {
  const DoorModelParams d = doorModel();
  ObjectPlanner planner(plannerConfig(), 10, 0.05, 9.81, d);
  ObjectTask t;
  t.kind = ObjectTaskKind::kDoor;
  t.door.phase = DoorPhase::kPushDoor;
  t.door.handle_angle_rad = 0.33;
  t.door.start_angle_rad = 0.0;
  t.door.target_angle_rad = 0.11;
  t.door.motion_time_s = 1.5;
  t.door.elapsed_s = 0.3;
  t.door.grasp_on_lever = true;
  t.door.lever_grasp_along_m = 0.06;
  t.door.lever_grasp_standoff_m = 0.045;
  t.door.push_distance_from_hinge_m = 100.0;  // ignored through the lever
  ObjectPlan plan;
  ASSERT_TRUE(planner.solve(t, plan)) << plan.error;
  const double lever = doorLeverPointDistanceFromHinge(d, 0.33, 0.06);
  for (int k = 0; k < plan.horizon; ++k) {
    // The grasp point rides on the planned door angle with the handle where it is.
    EXPECT_LT((plan.object_position_world_m[k] - doorLeverPoint(d, 0.33, plan.q[k][1], 0.06, 0.045)).norm(), 1e-12);
    const double th = k == 0 ? t.door.door_angle_rad : plan.q_ref[k - 1][1];
    const Vec3& f = plan.force_on_object_world_n[k];
    EXPECT_NEAR(f.dot(doorWidthDirection(d, th)), 0.0, 1e-9 * (1.0 + f.norm())) << k;
    EXPECT_NEAR(f.dot(d.hinge_axis), 0.0, 1e-9 * (1.0 + f.norm())) << k;
    EXPECT_GE(f.dot(doorNormalDirection(d, th)), -1e-9) << k;  // it pushes
  }
  // At rest on the reference, the first step holds the door against its static
  // resistance through the lever arm of the grasp point.
  t.door.elapsed_s = 0.0;
  t.door.target_angle_rad = 0.0;
  ASSERT_TRUE(planner.solve(t, plan)) << plan.error;
  EXPECT_NEAR(plan.force_on_object_world_n[0].dot(doorNormalDirection(d, 0.0)), d.coulomb_friction_nm / lever, 1e-3);
}

TEST(DoorPlanner, BadLeverGraspAndPushDepthAreRejected) {
  const DoorModelParams d = doorModel();
  ObjectPlanner planner(plannerConfig(), 10, 0.05, 9.81, d);
  ObjectTask t;
  t.kind = ObjectTaskKind::kDoor;
  t.door.phase = DoorPhase::kTurnHandle;
  t.door.target_angle_rad = 0.3;
  t.door.grasp_on_lever = true;
  t.door.lever_grasp_along_m = d.handle_length_m + 0.01;  // off the lever
  ObjectPlan plan;
  EXPECT_FALSE(planner.solve(t, plan));
  EXPECT_NE(std::string(plan.error).find("lever_grasp_along_m"), std::string::npos) << plan.error;
  t.door.lever_grasp_along_m = 0.06;
  t.door.grasp_on_lever = false;
  t.door.phase = DoorPhase::kPushDoor;
  t.door.push_depth_m = -0.01;
  EXPECT_FALSE(planner.solve(t, plan));
  EXPECT_NE(std::string(plan.error).find("push_depth_m"), std::string::npos) << plan.error;
}

// --- the pipeline's orientation from the door plan, and the door module.

const RobotModel& model() {
  static const RobotModel m(loadRobotConfig("config/robot/aliengo.yaml"));
  return m;
}

/// A door job as the mission controller fills it for `sub` (handle / door / base as observed).
PlanningJob doorJob(SubPhase sub, ArmMode arm, const MissionObservation& obs, const DoorMotionStart& start,
                    std::uint64_t tick) {
  OpenDoorParams p;
  p.turn_time_s = 2.0;
  p.crack_time_s = 1.5;
  p.push_time_s = 10.0;
  p.crack_angle_rad = 0.08;
  p.angle_tolerance_rad = 0.03;
  p.lever_grasp_along_m = 0.06;
  p.lever_grasp_standoff_m = 0.045;
  p.push_distance_from_hinge_m = 0.72;
  p.push_height_m = 0.42;
  PhaseRequest r;
  r.sub_phase = sub;
  r.arm = arm;
  r.handle_target_rad = 0.33;
  r.door_target_rad = sub == SubPhase::kPush ? 1.1 : (sub == SubPhase::kCrackDoor ? 0.08 : 0.0);
  PlanningJob job;
  job.pose.num_knots = 10;
  for (int k = 0; k < 10; ++k) {
    job.pose.knots[k].com_height_ref_m = 0.40;
    job.pose.knots[k].rpy_ref_rad = Vec3(0.0, 0.0, 0.0);
  }
  fillDoorPlanningJob(doorModel(), p, r, start, tick, 0.001, obs, 0.0, job);
  addDoorFrameObstacles(beliefFromWorld(doorWorld()).door, job.pose);
  return job;
}

TEST(DoorMotion, JobsOfTheSubPhases) {
  MissionObservation obs;
  obs.base_rpy_rad = Vec3(0.01, 0.005, 0.02);
  obs.handle_angle_rad = 0.1;
  obs.arm_q_rad = -0.4;
  DoorMotionStart start = doorMotionStart(1000, obs);
  EXPECT_EQ(start.tick, 1000u);
  EXPECT_DOUBLE_EQ(start.handle_rad, 0.1);

  PlanningJob turn = doorJob(SubPhase::kTurnHandle, ArmMode::kHandle, obs, start, 1500);
  EXPECT_TRUE(turn.has_task);
  EXPECT_EQ(turn.task.kind, ObjectTaskKind::kDoor);
  EXPECT_EQ(turn.task.door.phase, DoorPhase::kTurnHandle);
  EXPECT_TRUE(turn.task.door.grasp_on_lever);
  EXPECT_DOUBLE_EQ(turn.task.door.start_angle_rad, 0.1);
  EXPECT_DOUBLE_EQ(turn.task.door.target_angle_rad, 0.33);
  EXPECT_DOUBLE_EQ(turn.task.door.elapsed_s, 0.5);
  EXPECT_TRUE(turn.pose.constrain_roll);
  EXPECT_TRUE(turn.pose.constrain_pitch_and_arm);
  EXPECT_DOUBLE_EQ(turn.pose.knots[3].arm_target_rad, -0.4 + 0.005);  // the link's pitch
  EXPECT_DOUBLE_EQ(turn.pose.knots[3].pitch_target_rad, 0.0);
  EXPECT_TRUE(turn.orientation_from_door_plan);
  EXPECT_DOUBLE_EQ(turn.door_roll_base_rad, 0.01 + 0.1);  // roll_s + phi_s
  EXPECT_DOUBLE_EQ(turn.door_yaw_base_rad, 0.02);
  ASSERT_EQ(turn.pose.num_obstacles, 2);  // the frame's posts, width + 2 gap + post width apart
  EXPECT_NEAR(std::hypot(turn.pose.obstacles[0].x_m - turn.pose.obstacles[1].x_m,
                         turn.pose.obstacles[0].y_m - turn.pose.obstacles[1].y_m),
              0.9 + 2 * 0.01 + 0.08, 1e-12);

  PlanningJob crack = doorJob(SubPhase::kCrackDoor, ArmMode::kHandle, obs, start, 1000);
  EXPECT_EQ(crack.task.door.phase, DoorPhase::kPushDoor);
  EXPECT_TRUE(crack.task.door.grasp_on_lever);
  EXPECT_DOUBLE_EQ(crack.task.door.target_angle_rad, 0.08 + 0.03);  // past the guard by the tolerance
  EXPECT_DOUBLE_EQ(crack.task.door.motion_time_s, 1.5);
  EXPECT_TRUE(crack.orientation_from_door_plan);

  PlanningJob push = doorJob(SubPhase::kPush, ArmMode::kPushDoor, obs, start, 1000);
  EXPECT_EQ(push.task.door.phase, DoorPhase::kPushDoor);
  EXPECT_FALSE(push.task.door.grasp_on_lever);
  EXPECT_DOUBLE_EQ(push.task.door.push_distance_from_hinge_m, 0.72);
  EXPECT_DOUBLE_EQ(push.task.door.push_height_m, 0.42);
  EXPECT_DOUBLE_EQ(push.task.door.target_angle_rad, 1.1);
  EXPECT_FALSE(push.pose.constrain_roll);
  EXPECT_FALSE(push.pose.constrain_pitch_and_arm);
  EXPECT_FALSE(push.orientation_from_door_plan);
  EXPECT_DOUBLE_EQ(push.pose.knots[0].rpy_ref_rad.z(), 0.02);
}

TEST(DoorMotion, PipelineRollsTheTrunkWithThePlannedHandle) {
  const DoorModelParams d = doorModel();
  ObjectPlanner planner(plannerConfig(), 10, 0.05, 9.81, d);
  PoseOptimizer pose(model(), loadPoseConfig("config/controller/pose.yaml"));
  PlanningPipeline pipeline(planner, pose, 100, 2);
  MissionObservation obs;
  obs.arm_q_rad = -0.43;  // the arm of a 0.38 m stand that reaches the lever (0.55 m)
  const DoorMotionStart start = doorMotionStart(0, obs);
  PlanningJob job = doorJob(SubPhase::kTurnHandle, ArmMode::kHandle, obs, start, 1000);
  job.pose.com_offset_legs_body_m = Vec3::Zero();
  for (int k = 0; k < 10; ++k) job.pose.knots[k].com_height_ref_m = 0.38;
  ASSERT_TRUE(pipeline.start(job, 0));
  for (std::uint64_t tick = 0; tick <= 100; ++tick) pipeline.step(tick);
  const ManipulationPlan& p = pipeline.published();
  ASSERT_TRUE(p.valid);
  ASSERT_TRUE(poseStatusGood(p.pose.status)) << poseStatusName(p.pose.status);
  for (int k = 0; k < p.num_knots; ++k) {
    const PoseReference& ref = p.pose.knots[k];
    // eq:Xe with orientation: roll = roll_s + phi_s - phi_k, and the gripper on the held lever point.
    EXPECT_NEAR(ref.rpy_rad.x(), -p.object.q[k][0], 1e-6) << k;
    EXPECT_NEAR(ref.rpy_rad.y(), 0.0, 1e-6) << k;     // the rest of the grasp's attitude held
    EXPECT_NEAR(ref.arm_q_rad, -0.43, 1e-6) << k;
    EXPECT_LT((ref.gripper_m - doorLeverPoint(d, p.object.q[k][0], 0.0, 0.06, 0.045)).norm(), 1e-6) << k;
  }
  EXPECT_LT(p.pose.knots[p.num_knots - 1].rpy_rad.x(), -0.05);  // the trunk rolls to turn the handle
}

TEST(DoorMotion, SamplePlanPoseInterpolatesBetweenKnots) {
  ManipulationPlan p;
  p.valid = true;
  p.num_knots = 3;
  p.dt_s = 0.05;
  for (int k = 0; k < 3; ++k) {
    p.pose.knots[k].trunk_position_m = Vec3(0.1 * k, 0.0, 0.38);
    p.pose.knots[k].rpy_rad = Vec3(0.0, 0.0, 0.2 * k);
    p.pose.knots[k].arm_torque_nm = k;
  }
  EXPECT_NEAR(samplePlanPose(p, 0.0).trunk_position_m.x(), 0.0, 1e-12);    // before knot 0: knot 0
  EXPECT_NEAR(samplePlanPose(p, 0.075).trunk_position_m.x(), 0.05, 1e-12);  // half way from knot 0 to 1
  EXPECT_NEAR(samplePlanPose(p, 0.075).rpy_rad.z(), 0.1, 1e-12);
  EXPECT_NEAR(samplePlanPose(p, 0.075).arm_torque_nm, 0.5, 1e-12);
  EXPECT_NEAR(samplePlanPose(p, 1.0).trunk_position_m.x(), 0.2, 1e-12);     // past the last: the last
}

TEST(DoorMotion, FollowPlanWalksAlongThePlannedTrunkPath) {
  ManipulationPlan p;
  p.valid = true;
  p.base_tick = 0;
  p.num_knots = 10;
  p.dt_s = 0.05;
  for (int k = 0; k < 10; ++k) {
    p.pose.knots[k].trunk_position_m = Vec3(0.5 + 0.01 * k, 0.2, 0.38);  // 0.2 m/s along x
    p.pose.knots[k].arm_torque_nm = 1.5;
  }
  PhaseRequest r;
  r.arm = ArmMode::kPushDoor;
  r.locomotion = MotionRequest::kFollowPlan;
  r.stand_height_m = 0.38;
  const Vec3 p_des(0.49, 0.2, 0.0);  // the plan leads the reference by 1 cm (at the first knot)
  LocomotionConfig loco;
  loco.goal.position_gain_per_s = 1.0;
  LocomotionGoal g;
  g.has_body_reference = true;
  applyDoorGoal(p, r, true, p_des, BaseStateEstimate{}, 0.0, loco, 10, 0.05, 0, 0.001, GaitType::kTrot, g);
  EXPECT_EQ(g.mode, LocomotionMode::kVelocity);
  EXPECT_EQ(g.gait, GaitType::kTrot);
  EXPECT_NEAR(g.vx_mps, 0.2 + 0.01, 1e-9);
  EXPECT_NEAR(g.vy_mps, 0.0, 1e-12);
  EXPECT_TRUE(g.has_manipulation_force);
  EXPECT_DOUBLE_EQ(g.arm.tau_ff_nm, 1.5);
  // The baseline: no force in the MPC, no feed-forward.
  LocomotionGoal b;
  applyDoorGoal(p, r, false, p_des, BaseStateEstimate{}, 0.0, loco, 10, 0.05, 0, 0.001, GaitType::kTrot, b);
  EXPECT_FALSE(b.has_manipulation_force);
  EXPECT_DOUBLE_EQ(b.arm.tau_ff_nm, 0.0);
  // Not a door mode: nothing changes.
  PhaseRequest lift;
  lift.arm = ArmMode::kLift;
  LocomotionGoal l;
  applyDoorGoal(p, lift, true, p_des, BaseStateEstimate{}, 0.0, loco, 10, 0.05, 0, 0.001, GaitType::kTrot, l);
  EXPECT_EQ(l.mode, LocomotionMode::kStand);
  EXPECT_FALSE(l.has_manipulation_force);
}

}  // namespace
}  // namespace locoman
