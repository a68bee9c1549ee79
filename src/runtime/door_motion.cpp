#include "locoman/runtime/door_motion.hpp"

#include <algorithm>
#include <cmath>

#include "locoman/core/lerp.hpp"
#include "locoman/core/rotation.hpp"
#include "locoman/pose/pose_nlp.hpp"

namespace locoman {
DoorMotionStart doorMotionStart(std::uint64_t tick, const MissionObservation& obs) {
  DoorMotionStart s;
  s.tick = tick;
  s.handle_rad = obs.handle_angle_rad;
  s.door_rad = obs.door_angle_rad;
  s.rpy_rad = obs.base_rpy_rad;
  s.arm_q_rad = obs.arm_q_rad;
  return s;
}

DoorMotionStart doorMotionStart(const MotionStart& m) {
  DoorMotionStart s;
  s.tick = m.tick;
  s.handle_rad = m.handle_angle_rad;
  s.door_rad = m.door_angle_rad;
  s.rpy_rad = m.base_rpy_rad;
  s.arm_q_rad = m.arm_q_rad;
  return s;
}

bool doorTaskMode(ArmMode mode) { return mode == ArmMode::kHandle || mode == ArmMode::kPushDoor; }

void addDoorFrameObstacles(const DoorBelief& door, PoseInput& pose) {
  if (!door.enabled || pose.num_obstacles + 2 > kPoseMaxObstacles) return;
  const DoorModelParams& m = door.model;
  pose.num_obstacles +=
      doorFramePostObstacles(m.hinge_position_m, m.closed_direction, m.width_m, door.frame_gap_m,
                             door.frame_post_width_m, door.frame_depth_m, &pose.obstacles[pose.num_obstacles]);
}

void fillDoorPlanningJob(const DoorModelParams& door, const OpenDoorParams& params, const PhaseRequest& r,
                         const DoorMotionStart& start, std::uint64_t tick, double tick_s,
                         const MissionObservation& obs, double door_rate_radps, PlanningJob& job) {
  job.has_task = true;
  job.task.kind = ObjectTaskKind::kDoor;
  DoorTask& t = job.task.door;
  t = DoorTask{};
  t.handle_angle_rad = obs.handle_angle_rad;
  t.handle_rate_radps = 0.0;  // not observed; the lever is light and turned slowly
  t.door_angle_rad = obs.door_angle_rad;
  t.door_rate_radps = door_rate_radps;
  t.elapsed_s = tick >= start.tick ? static_cast<double>(tick - start.tick) * tick_s : 0.0;
  t.lever_grasp_along_m = params.lever_grasp_along_m;
  t.lever_grasp_standoff_m = params.lever_grasp_standoff_m;
  PoseInput& pi = job.pose;
  const bool holds_lever = r.arm == ArmMode::kHandle;
  if (holds_lever && r.sub_phase == SubPhase::kTurnHandle) {
    t.phase = DoorPhase::kTurnHandle;
    t.start_angle_rad = start.handle_rad;
    t.target_angle_rad = r.handle_target_rad;
    t.motion_time_s = params.turn_time_s;
  } else if (holds_lever) {  // crack_door: push through the held lever
    t.phase = DoorPhase::kPushDoor;
    // The lever is held at the turn's target, not where it sagged to: the trunk's roll reference
    // follows the planned lever angle, so planning at the observed angle let the lever's spring
    // turn it back under the latch angle, where the door relatches and slams shut against the
    // rigid grasp (trunk impulses of 1-4 m/s, a saturated accelerometer, centimetres of estimator drift).
    t.handle_angle_rad = std::max(obs.handle_angle_rad, r.handle_target_rad);
    t.start_angle_rad = start.door_rad;
    // The profile ends past the guard's angle so the guard fires before the profile stops.
    t.target_angle_rad = r.door_target_rad + params.angle_tolerance_rad;
    t.motion_time_s = params.crack_time_s;
  } else {
    t.phase = DoorPhase::kPushDoor;
    t.start_angle_rad = start.door_rad;
    t.target_angle_rad = r.door_target_rad;
    t.motion_time_s = params.push_time_s;
    t.push_distance_from_hinge_m = params.push_distance_from_hinge_m;
    t.push_height_m = params.push_height_m;
    t.push_depth_m = params.push_depth_m;
  }
  t.grasp_on_lever = holds_lever;
  t.target_angle_rad = std::min(t.target_angle_rad, door.open_limit_rad);
  for (int k = 0; k < pi.num_knots; ++k) {
    PoseKnotInput& kn = pi.knots[static_cast<std::size_t>(k)];
    kn.rpy_ref_rad = Vec3(0.0, 0.0, start.rpy_rad.z());
    // The held link keeps its pitch (trunk pitch + q_arm at the start); with the
    // trunk rolled that attitude is exact for a level trunk pitch, the arm takes it all.
    kn.pitch_target_rad = 0.0;
    kn.arm_target_rad = start.arm_q_rad + start.rpy_rad.y();
  }
  // eq:Xe with orientation while the lever is held: the rigid grasp turns the trunk with the lever and the door.
  pi.constrain_roll = holds_lever;
  pi.constrain_pitch_and_arm = holds_lever;
  job.orientation_from_door_plan = holds_lever;
  job.door_roll_base_rad = start.rpy_rad.x() + start.handle_rad;
  job.door_yaw_base_rad = start.rpy_rad.z() - start.door_rad;
}

PoseReference samplePlanPose(const ManipulationPlan& p, double t_s) {
  const PlanKnots at = p.knotsAt(t_s);
  const int j = at.j, j1 = at.j1;
  const double w = at.w;
  const PoseReference& a = p.pose.knots[static_cast<std::size_t>(j)];
  const PoseReference& b = p.pose.knots[static_cast<std::size_t>(j1)];
  PoseReference r = a;
  r.trunk_position_m = lerp(a.trunk_position_m, b.trunk_position_m, w);
  r.com_position_m = lerp(a.com_position_m, b.com_position_m, w);
  r.rpy_rad = lerp(a.rpy_rad, b.rpy_rad, w);
  r.arm_q_rad = lerp(a.arm_q_rad, b.arm_q_rad, w);
  r.arm_torque_nm = lerp(a.arm_torque_nm, b.arm_torque_nm, w);
  r.force_n = lerp(a.force_n, b.force_n, w);
  r.gripper_m = lerp(a.gripper_m, b.gripper_m, w);
  return r;
}

void applyDoorGoal(const ManipulationPlan& p, const PhaseRequest& r, bool with_force, const Vec3& p_des,
                   const BaseStateEstimate& trunk, double yaw_des, const LocomotionConfig& loco, int horizon, double mpc_dt_s, std::uint64_t tick,
                   double tick_s, GaitType walking_gait, LocomotionGoal& goal) {
  if (!p.valid || p.num_knots <= 0 || !doorTaskMode(r.arm)) return;
  const double tau_s = static_cast<double>(tick - p.base_tick) * tick_s;
  for (int k = 0; k < horizon; ++k) {
    const PoseReference ref = samplePlanPose(p, tau_s + (k + 1) * mpc_dt_s);
    goal.body[static_cast<std::size_t>(k)].yaw_offset_rad = wrapAngle(ref.rpy_rad.z() - yaw_des);
  }
  // eq:fm_constr: the door's reaction on the gripper is a known force of the MPC.
  goal.has_manipulation_force = with_force;
  goal.manipulation_point = ManipulationPoint::kGripper;
  const PoseReference now = samplePlanPose(p, tau_s);
  goal.arm.tau_ff_nm = with_force ? now.arm_torque_nm : 0.0;

  if (r.locomotion == MotionRequest::kFollowPlan) {
    // Walk along the planned trunk path: its velocity plus the lead of the plan over the integrated reference.
    // Before the first knot the plan is held at it: the path's velocity is taken from knot 0 on.
    const double t_v = std::max(tau_s, p.dt_s);
    const Vec3 v_path = (samplePlanPose(p, t_v + mpc_dt_s).trunk_position_m - samplePlanPose(p, t_v).trunk_position_m) /
                        mpc_dt_s;
    // The core tracks its integrated reference p_des, and the door's reaction holds the trunk off it
    // (centimetres sideways towards the free-edge post, late in the push): the estimated trunk's own
    // error from the plan is fed back too, so the reference leads the trunk back onto the plan.
    Vec3 v = v_path + loco.goal.position_gain_per_s * (now.trunk_position_m - p_des) +
             loco.goal.plan_tracking_gain_per_s * (now.trunk_position_m - trunk.position_m);
    v.z() = 0.0;
    const double yaw = yaw_des;
    goal.mode = LocomotionMode::kVelocity;
    goal.gait = walking_gait;
    goal.vx_mps = std::cos(yaw) * v.x() + std::sin(yaw) * v.y();
    goal.vy_mps = -std::sin(yaw) * v.x() + std::cos(yaw) * v.y();
    goal.yaw_rate_radps = 0.0;
    goal.height_m = r.stand_height_m;
  }
}

}  // namespace locoman
