// What the replay debugger shows of a core controller and of the mission
// controller (`print state...`, `watch`, `break when`): visitState() of
// CoreController and MissionController. Kept apart from the controllers'
// step code. Every field is visited from a copy, so no visitor can change
// the running controller; restorable() is false for both (controller.hpp):
// this is a view, not the whole state.

#include <algorithm>

#include "locoman/runtime/core_controller.hpp"
#include "locoman/runtime/mission_controller.hpp"

namespace locoman {
namespace {

void show(FieldVisitor& v, const char* name, bool x) { v.field({name}, x); }
void show(FieldVisitor& v, const char* name, std::int32_t x) { v.field({name}, x); }
void show(FieldVisitor& v, const char* name, std::uint64_t x) { v.field({name}, x); }
void show(FieldVisitor& v, const char* name, double x) { v.field({name}, x); }
void showVec3(FieldVisitor& v, const char* name, Vec3 x) { visitVec3(v, name, x); }
void showVec3(FieldVisitor& v, const char* name, int index, Vec3 x) {
  v.beginGroup({name, index});
  for (int i = 0; i < 3; ++i) v.field({"xyz", i}, x[i]);
  v.endGroup();
}
template <typename E>
std::int32_t num(E e) {
  return static_cast<std::int32_t>(e);
}

void showPose(FieldVisitor& v, const char* name, const PlanarPose& p) {
  v.beginGroup({name});
  show(v, "x_m", p.x_m);
  show(v, "y_m", p.y_m);
  show(v, "yaw_rad", p.yaw_rad);
  v.endGroup();
}

void showObjectPlan(FieldVisitor& v, const ObjectPlan& p) {
  show(v, "task", num(p.task));
  show(v, "status", num(p.status));
  show(v, "iterations", static_cast<std::int32_t>(p.iterations));
  show(v, "cost", p.cost);
  show(v, "reused_previous", p.reused_previous);
  show(v, "horizon", static_cast<std::int32_t>(p.horizon));
  const int n = std::clamp(p.horizon, 0, kPlannerMaxHorizon);
  const int dofs = std::clamp(p.num_dofs, 0, kObjectMaxDofs);
  for (int k = 0; k < n; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    v.beginGroup({"knot", k});
    for (int d = 0; d < dofs; ++d) {
      double q = p.q[ks][static_cast<std::size_t>(d)], qd = p.q_dot[ks][static_cast<std::size_t>(d)];
      v.field({"q", d}, q);
      v.field({"q_dot", d}, qd);
    }
    showVec3(v, "force_on_object_n", p.force_on_object_world_n[ks]);
    showVec3(v, "manipulation_force_n", p.manipulation_force_world_n[ks]);
    showVec3(v, "object_position_m", p.object_position_world_m[ks]);
    v.endGroup();
  }
}

void showPosePlan(FieldVisitor& v, const PosePlan& p) {
  show(v, "status", num(p.status));
  show(v, "iterations", static_cast<std::int32_t>(p.iterations));
  show(v, "solves", static_cast<std::int32_t>(p.solves));
  show(v, "max_violation", p.max_violation);
  show(v, "num_knots", static_cast<std::int32_t>(p.num_knots));
  const int n = std::clamp(p.num_knots, 0, kPoseMaxKnots);
  for (int k = 0; k < n; ++k) {
    const PoseReference& r = p.knots[static_cast<std::size_t>(k)];
    v.beginGroup({"knot", k});
    showVec3(v, "com_position_m", r.com_position_m);
    showVec3(v, "trunk_position_m", r.trunk_position_m);
    showVec3(v, "rpy_rad", r.rpy_rad);
    show(v, "arm_q_rad", r.arm_q_rad);
    showVec3(v, "force_n", r.force_n);
    show(v, "arm_torque_nm", r.arm_torque_nm);
    showVec3(v, "gripper_m", r.gripper_m);
    show(v, "status", num(r.status));
    show(v, "iterations", static_cast<std::int32_t>(r.iterations));
    show(v, "fresh", r.fresh);
    show(v, "valid", r.valid);
    v.endGroup();
  }
}

}  // namespace

void CoreController::visitState(FieldVisitor& v) {
  const LocomotionCore::State& s = core_.state();
  v.beginGroup({"loco"});
  show(v, "started", s.started);
  show(v, "goal_phase", s.goal_phase);
  show(v, "gait", num(s.gait.gait()));
  for (int leg = 0; leg < kNumLegs; ++leg) {
    bool stance = s.gait.inStance(leg);
    v.field({"stance", leg}, stance);
  }
  for (int leg = 0; leg < kNumLegs; ++leg) {
    double phase = s.gait.swingPhase(leg);
    v.field({"swing_phase", leg}, phase);
  }
  showVec3(v, "cmd", s.cmd);
  showVec3(v, "p_des", s.p_des);
  show(v, "yaw_des", s.yaw_des);
  show(v, "height_offset_m", s.height_offset_m);
  show(v, "ground_z_m", s.ground_z_m);
  show(v, "pose_reached", s.pose_reached);
  v.endGroup();

  v.beginGroup({"mpc"});
  show(v, "have_plan", s.have_plan);
  show(v, "plan_tick", s.plan_tick);
  show(v, "status", num(s.plan.status));
  show(v, "iterations", static_cast<std::int32_t>(s.plan.iterations));
  show(v, "cost", s.plan.cost);
  show(v, "reused_previous", s.plan.reused_previous);
  for (int leg = 0; leg < kNumLegs; ++leg) showVec3(v, "foot_force_n", leg, s.plan.foot_force_world_n[static_cast<std::size_t>(leg)]);
  showVec3(v, "manipulation_force_n", s.plan.manipulation_force_world_n[0]);
  v.endGroup();

  v.beginGroup({"goal"});
  show(v, "mode", num(goal_.mode));
  show(v, "gait", num(goal_.gait));
  show(v, "vx_mps", goal_.vx_mps);
  show(v, "vy_mps", goal_.vy_mps);
  show(v, "yaw_rate_radps", goal_.yaw_rate_radps);
  show(v, "height_m", goal_.height_m);
  show(v, "has_body_reference", goal_.has_body_reference);
  show(v, "has_manipulation_force", goal_.has_manipulation_force);
  showVec3(v, "manipulation_force_n", goal_.manipulation_force_world_n[0]);
  v.endGroup();
  show(v, "gripper", num(gripper_));

  if (arm_) {
    ArmDriver copy = *arm_;  // the driver's own visitState; a copy keeps this a view
    v.beginGroup({"arm"});
    copy.visitState(v);
    v.endGroup();
  }
}

void MissionController::visitState(FieldVisitor& v) {
  const MissionState& m = mission_state_;
  v.beginGroup({"mission"});
  show(v, "status", num(m.status));
  show(v, "phase", static_cast<std::int32_t>(m.phase));
  show(v, "sub_phase", num(m.sub_phase));
  show(v, "phase_entry_tick", m.phase_entry_tick);
  show(v, "sub_phase_entry_tick", m.sub_phase_entry_tick);
  show(v, "phase_active_ticks", m.phase_active_ticks);
  show(v, "sub_phase_active_ticks", m.sub_phase_active_ticks);
  show(v, "settle_ticks", m.settle_ticks);
  show(v, "paused", m.paused);
  show(v, "held_object", static_cast<std::int32_t>(m.held_object));
  show(v, "gripper", num(m.gripper));
  show(v, "stand_height_m", m.stand_height_m);
  showPose(v, "walk_goal", m.walk_goal);
  v.beginGroup({"object_motion"});
  show(v, "start_z_m", m.object_motion.start_z_m);
  show(v, "target_z_m", m.object_motion.target_z_m);
  show(v, "start_tick", m.object_motion.start_tick);
  show(v, "duration_ticks", m.object_motion.duration_ticks);
  v.endGroup();
  show(v, "safe_stop", num(m.safe_stop));
  show(v, "stop_reason", num(m.stop_reason));
  show(v, "safe_stop_height_m", m.safe_stop_height_m);
  show(v, "phases_done", static_cast<std::int32_t>(m.outcomes.size()));
  v.endGroup();

  const PhaseRequest& r = request_;
  v.beginGroup({"request"});
  show(v, "phase_kind", num(r.phase_kind));
  show(v, "locomotion", num(r.locomotion));
  show(v, "stand_height_m", r.stand_height_m);
  showVec3(v, "velocity", r.velocity);
  showPose(v, "walk_goal", r.walk_goal);
  show(v, "arm", num(r.arm));
  show(v, "object", static_cast<std::int32_t>(r.object));
  showVec3(v, "grasp_point_m", r.grasp_point_m);
  show(v, "object_planner_active", r.object_planner_active);
  show(v, "pose_optimization_active", r.pose_optimization_active);
  v.endGroup();

  v.beginGroup({"motion"});
  show(v, "start_tick", motion_start_tick_);
  showVec3(v, "start_gripper_m", motion_start_gripper_m_);
  show(v, "start_arm_q_rad", motion_start_arm_q_rad_);
  v.endGroup();

  const PlanningPipelineDiagnostics& d = pipeline_->diagnostics();
  v.beginGroup({"pipeline"});
  show(v, "busy", pipeline_->busy());
  show(v, "cycles_started", d.cycles_started);
  show(v, "cycles_published", d.cycles_published);
  show(v, "cycles_late", d.cycles_late);
  show(v, "planner_failures", d.planner_failures);
  show(v, "pose_failures", d.pose_failures);
  show(v, "consecutive_failures", static_cast<std::int32_t>(d.consecutive_failures));
  show(v, "last_slices", static_cast<std::int32_t>(d.last_slices));
  show(v, "last_pose_iterations", static_cast<std::int32_t>(d.last_pose_iterations));
  v.endGroup();

  // The published plan: what the controller follows now.
  const ManipulationPlan& p = pipeline_->published();
  v.beginGroup({"plan"});
  show(v, "valid", p.valid);
  show(v, "base_tick", p.base_tick);
  show(v, "num_knots", static_cast<std::int32_t>(p.num_knots));
  const int n = std::clamp(p.num_knots, 0, kPoseMaxKnots);
  for (int k = 0; k < n; ++k) {
    v.beginGroup({"knot", k});
    showVec3(v, "force_on_robot_n", p.force_on_robot_world_n[static_cast<std::size_t>(k)]);
    showVec3(v, "gripper_target_m", p.gripper_target_m[static_cast<std::size_t>(k)]);
    v.endGroup();
  }
  v.endGroup();
  v.beginGroup({"planner"});
  showObjectPlan(v, p.object);
  v.endGroup();
  v.beginGroup({"pose"});
  showPosePlan(v, p.pose);
  v.endGroup();

  v.beginGroup({"core"});
  CoreController::visitState(v);
  v.endGroup();
}

}  // namespace locoman
