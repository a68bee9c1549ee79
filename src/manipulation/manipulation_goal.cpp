#include "locoman/manipulation/manipulation_goal.hpp"

#include <algorithm>
#include <cmath>

#include "locoman/core/rotation.hpp"
#include "locoman/planner/object_task.hpp"

namespace locoman {

void requestGoal(const ManipulationSetup& s, const PhaseRequest& r, LocomotionGoal& g) {
  switch (r.locomotion) {
    case MotionRequest::kStand:
      g.mode = LocomotionMode::kStand;
      g.height_m = r.stand_height_m;
      break;
    case MotionRequest::kVelocity:
      g.mode = LocomotionMode::kVelocity;
      g.gait = s.loco.walking_gait;
      g.vx_mps = r.velocity.x();
      g.vy_mps = r.velocity.y();
      g.yaw_rate_radps = r.velocity.z();
      g.height_m = r.stand_height_m;
      break;
    case MotionRequest::kWalkToPose:
      g.mode = LocomotionMode::kWalkToPose;
      g.gait = s.loco.walking_gait;
      g.pose.x_m = r.walk_goal.x_m;
      g.pose.y_m = r.walk_goal.y_m;
      g.pose.yaw_rad = r.walk_goal.yaw_rad;
      g.pose.max_speed_mps = r.walk_speed_mps;
      g.height_m = r.stand_height_m;
      break;
    case MotionRequest::kSitDown:
      g.mode = LocomotionMode::kStand;
      g.height_m = s.config.sit_height_m;
      break;
    case MotionRequest::kFollowPlan:
      // Stands until a plan is published; applyDoorGoal then walks along it.
      g.mode = LocomotionMode::kStand;
      g.height_m = r.stand_height_m;
      break;
  }
  if (r.locomotion == MotionRequest::kWalkToPose && r.phase >= 0) {
    const ::locoman::Phase& ph = s.mission.phases[static_cast<std::size_t>(r.phase)];
    g.pose.position_tolerance_m = ph.walk_to.position_tolerance_m;
    g.pose.yaw_tolerance_rad = ph.walk_to.yaw_tolerance_rad;
  }
  g.arm.enable = true;
  g.arm.hold = true;
}

void stowArmGoal(const MissionControllerConfig& c, std::uint64_t start_tick, double start_q_rad, std::uint64_t tick,
                 double tick_s, LocomotionGoal& g) {
  const double T = std::max(std::abs(c.arm_stow_q_rad - start_q_rad) / c.arm_stow_speed_radps, tick_s);
  const double t = static_cast<double>(tick - start_tick) * tick_s;
  double q = 0.0, qd = 0.0;
  minimumJerkProfile(start_q_rad, c.arm_stow_q_rad, T, t, q, qd);
  g.arm.hold = false;
  g.arm.q_rad = q;
  g.arm.qd_radps = qd;
  g.arm.tau_ff_nm = 0.0;
  g.arm.has_gains = true;
  g.arm.kp_nm_per_rad = c.arm_kp_nm_per_rad;
  g.arm.kd_nms_per_rad = c.arm_kd_nms_per_rad;
}

void planGoal(const ManipulationSetup& s, const ManipulationContext& ctx, const PhaseRequest& r, int held_index,
              const PlanSample& ps, const MotionStart& motion, LocomotionGoal& goal) {
  const RobotModel& model = s.model;
  BasePose base;
  base.position_m = ctx.base.position_m;
  base.rpy_rad = ctx.base.rpy_rad;

  goal.has_body_reference = true;
  for (int k = 0; k < s.horizon; ++k) {
    goal.body[static_cast<std::size_t>(k)] = ps.body[static_cast<std::size_t>(k)];
    goal.manipulation_force_world_n[static_cast<std::size_t>(k)] = ps.force_on_robot_n[static_cast<std::size_t>(k)];
  }
  // eq:fm_constr: the known manipulation force, unless the variant's MPC knows nothing of the object.
  const bool held = isBox(s.mission, held_index) && static_cast<std::size_t>(held_index) < ctx.objects.size();
  goal.has_manipulation_force = held && s.policy.force_to_mpc;
  // The held object is fixed to the gripper at its grasp point; its weight and
  // inertia act at its centre of mass, which sits off the gripper point (a box
  // held at its top face: below it, and ahead of it once the arm has turned it).
  Vec3 object_com = ctx.gripper_m;
  if (held) object_com = ctx.objects[static_cast<std::size_t>(held_index)].position_m;
  const Vec3 com_from_gripper = object_com - ctx.gripper_m;
  goal.manipulation_point = held ? ManipulationPoint::kGiven : ManipulationPoint::kGripper;
  // In a release, the share of the weight not yet handed over to the surface (heldWeightFraction).
  const double mass = heldMass(s.mission, held_index, r) * heldWeightFraction(s.mission, r, ctx.tick);
  if (held && s.policy.force_to_mpc) {
    // Walking with the load: the feet step around the CoM of robot and load
    // (8 kg at the gripper puts it about 0.17 m ahead of the trunk's).
    const Mat3 R = rotationFromEuler(ctx.base.rpy_rad);
    const double m = mass, M = model.totalMass();
    const Vec3 robot_com = s.legs.centerOfMassInBody(ctx.leg_q_rad, ctx.arm_q_rad);
    const Vec3 d = (m / (M + m)) * (R.transpose() * (object_com - ctx.base.position_m) - robot_com);
    Vec3 shift(d.x(), d.y(), 0.0);
    const double n = shift.norm();
    if (n > s.config.foothold_shift_max_m && n > 0.0) shift *= s.config.foothold_shift_max_m / n;
    goal.foothold_shift_body_m = shift;
  }
  if (held) {
    for (int k = 0; k < s.horizon; ++k)
      goal.manipulation_point_world_m[static_cast<std::size_t>(k)] = ps.gripper_m[static_cast<std::size_t>(k)] + com_from_gripper;
  }

  // Arm: the joint angle that puts the gripper on the plan's gripper point from
  // the trunk pose as it is (a trunk lagging its reference does not carry the
  // object off its path), feed-forward = the torque that applies the planned
  // force at the held object's centre of mass (J_arm^T f_m for a force at the gripper).
  goal.arm.enable = true;
  goal.arm.hold = false;
  goal.arm.q_rad = ps.arm_q_rad;
  goal.arm.qd_radps = ps.arm_qd_radps;
  const bool cartesian =
      r.arm == ArmMode::kReach || r.arm == ArmMode::kLift || r.arm == ArmMode::kCarry || r.arm == ArmMode::kPlace;
  if (cartesian) {
    goal.arm.q_rad = model.armAngleToward(base, ps.gripper_now_m);
    const Vec3 J = model.armJacobianWorld(base, goal.arm.q_rad);
    const double jj = J.squaredNorm();
    goal.arm.qd_radps = jj > 0.0 ? J.dot(ps.gripper_velocity_mps) / jj : 0.0;
  }
  goal.arm.has_gains = true;
  goal.arm.kp_nm_per_rad = s.config.arm_kp_nm_per_rad;
  goal.arm.kd_nms_per_rad = s.config.arm_kd_nms_per_rad;
  double tau_ff = 0.0;
  if (held) {
    // An arm with its own payload compensation carries the static weight;
    // the others apply the planned force on the object (-f on the robot).
    const Vec3 f_obj = s.policy.arm_ff_from_plan ? Vec3(-ps.force_on_robot_now_n)
                                                 : Vec3(0.0, 0.0, mass * model.gravity());
    tau_ff = model.armTorqueForForceAt(base, object_com, f_obj);
  }
  goal.arm.tau_ff_nm = tau_ff;
  if (r.arm == ArmMode::kLift && r.lift_by_arm_angle) {
    // A lift to an arm angle: the joint follows the minimum-jerk profile of
    // the object planner's lift (object_task.hpp) itself; the pose
    // optimisation places the trunk for the gripper path that results.
    const double T = std::max(static_cast<double>(r.lift_ticks) * s.tick_s, s.tick_s);
    const double t = static_cast<double>(ctx.tick - motion.tick) * s.tick_s;
    double q = 0.0, qd = 0.0;
    minimumJerkProfile(motion.arm_q_rad, r.lift_arm_angle_rad, T, t, q, qd);
    goal.arm.q_rad = q;
    goal.arm.qd_radps = qd;
  }
}

void safeStopGoal(const MissionControllerConfig& c, double arm_q_rad, LocomotionGoal& g) {
  g.arm.enable = true;
  g.arm.hold = false;
  g.arm.q_rad = arm_q_rad;
  g.arm.qd_radps = 0.0;
  g.arm.tau_ff_nm = 0.0;
  g.arm.has_gains = true;
  g.arm.kp_nm_per_rad = 0.0;
  g.arm.kd_nms_per_rad = c.damped_hold_kd_nms_per_rad;
  g.has_body_reference = false;
  g.has_manipulation_force = false;
}

bool armDisableDue(const MissionControllerConfig& c, MissionStatus status, std::int64_t ended_at_tick,
                   std::uint64_t tick) {
  if (ended_at_tick < 0) return false;
  // After success the arm keeps the payload through the post-mission hold; after a failure or an
  // abort the damped hold lasts abort_arm_disable_s.
  const std::int64_t hold_ticks = status == MissionStatus::kSucceeded
                                      ? c.postMissionHoldTicks()
                                      : static_cast<std::int64_t>(c.abort_arm_disable_ticks);
  return static_cast<std::int64_t>(tick) >= ended_at_tick + hold_ticks;
}

}  // namespace locoman
