#pragma once
// Field-by-field visits (core/field_visitor.hpp) of the value types that make
// up a core or mission controller's state: MPC records, the locomotion goal,
// planner and pose results and warm starts, the mission state machine. They
// serve the controllers' visitState() (run log snapshots, the replay
// debugger's print / watch); src/runtime/controller_state.cpp. Enumerations
// are visited as i32 with their names (visitEnum). Arrays with a count (a plan's knots, a horizon) are
// visited up to it: the elements past it are never read, and Eigen leaves
// them uninitialised, which a log must not contain. Other arrays are whole.

#include <algorithm>

#include "locoman/core/field_visitor.hpp"
#include "locoman/locomotion/locomotion_goal.hpp"
#include "locoman/mission/mission_state_machine.hpp"
#include "locoman/mpc/convex_mpc.hpp"
#include "locoman/planner/object_planner.hpp"
#include "locoman/pose/pose_optimizer.hpp"
#include "locoman/runtime/cycle_records.hpp"
#include "locoman/runtime/planning_pipeline.hpp"

namespace locoman {

inline void visitInt(FieldVisitor& v, FieldName n, int& x) { field(v, n, x); }

/// A fixed array of Vec3 (the first `count` elements; -1: all): "name[i]"
/// groups with x, y, z as xyz[0..2].
template <std::size_t N>
void visitVec3Array(FieldVisitor& v, const char* name, std::array<Vec3, N>& a, int count = -1) {
  const std::size_t n = count < 0 ? N : std::min<std::size_t>(N, static_cast<std::size_t>(count));
  for (std::size_t i = 0; i < n; ++i) {
    v.beginGroup({name, static_cast<int>(i)});
    for (int j = 0; j < 3; ++j) v.field({"xyz", j}, a[i][j]);
    v.endGroup();
  }
}

inline void visit(FieldVisitor& v, MpcState& s) {
  visitVec3(v, "rpy_rad", s.rpy_rad);
  visitVec3(v, "position_m", s.position_m);
  visitVec3(v, "omega_world_radps", s.omega_world_radps);
  visitVec3(v, "velocity_world_mps", s.velocity_world_mps);
}

inline void visit(FieldVisitor& v, MpcInput& in) {
  visitStruct(v, "state", in.state);
  for (int k = 0; k < kMpcMaxHorizon; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    v.beginGroup({"step", k});
    visitVec3Array(v, "foot_position_world_m", in.foot_position_world_m[ks]);
    visitArray(v, "contact", in.contact[ks]);
    visitStruct(v, "reference", in.reference[ks]);
    v.endGroup();
  }
  v.field({"has_manipulation_force"}, in.has_manipulation_force);
  visitVec3Array(v, "manipulation_force_world_n", in.manipulation_force_world_n);
  visitVec3Array(v, "gripper_position_world_m", in.gripper_position_world_m);
}

inline void visit(FieldVisitor& v, MpcOutput& o) {
  visitVec3Array(v, "foot_force_world_n", o.foot_force_world_n);
  for (int k = 0; k < kMpcMaxHorizon; ++k) {
    v.beginGroup({"step", k});
    visitVec3Array(v, "force_world_n", o.force_world_n[static_cast<std::size_t>(k)]);
    visitStruct(v, "predicted", o.predicted[static_cast<std::size_t>(k)]);
    v.endGroup();
  }
  visitVec3Array(v, "manipulation_force_world_n", o.manipulation_force_world_n);
  visitInt(v, {"horizon"}, o.horizon);
  visitEnum(v, "status", o.status);
  visitInt(v, {"iterations"}, o.iterations);
  v.field({"cost"}, o.cost);
  v.field({"reused_previous"}, o.reused_previous);
  visitInt(v, {"stance_variables"}, o.stance_variables);
}

inline void visit(FieldVisitor& v, ConvexMpc::State& s) {
  visitStruct(v, "previous", s.previous);
  v.field({"has_previous"}, s.has_previous);
  visitStruct(v, "diagnostics", s.diagnostics);
}

inline void visit(FieldVisitor& v, PoseTarget& p) {
  v.field({"x_m"}, p.x_m);
  v.field({"y_m"}, p.y_m);
  v.field({"yaw_rad"}, p.yaw_rad);
  v.field({"max_speed_mps"}, p.max_speed_mps);
  v.field({"max_yaw_rate_radps"}, p.max_yaw_rate_radps);
  v.field({"position_tolerance_m"}, p.position_tolerance_m);
  v.field({"yaw_tolerance_rad"}, p.yaw_tolerance_rad);
}

inline void visit(FieldVisitor& v, BodyReference& b) {
  v.field({"height_m"}, b.height_m);
  v.field({"roll_rad"}, b.roll_rad);
  v.field({"pitch_rad"}, b.pitch_rad);
  v.field({"yaw_offset_rad"}, b.yaw_offset_rad);
  v.field({"offset_x_m"}, b.offset_x_m);
  v.field({"offset_y_m"}, b.offset_y_m);
}

inline void visit(FieldVisitor& v, ArmGoal& a) {
  v.field({"enable"}, a.enable);
  v.field({"hold"}, a.hold);
  v.field({"q_rad"}, a.q_rad);
  v.field({"qd_radps"}, a.qd_radps);
  v.field({"tau_ff_nm"}, a.tau_ff_nm);
  v.field({"has_gains"}, a.has_gains);
  v.field({"kp_nm_per_rad"}, a.kp_nm_per_rad);
  v.field({"kd_nms_per_rad"}, a.kd_nms_per_rad);
}

inline void visit(FieldVisitor& v, LocomotionGoal& g) {
  visitEnum(v, "mode", g.mode);
  visitEnum(v, "gait", g.gait);
  v.field({"vx_mps"}, g.vx_mps);
  v.field({"vy_mps"}, g.vy_mps);
  v.field({"yaw_rate_radps"}, g.yaw_rate_radps);
  visitStruct(v, "pose", g.pose);
  v.field({"height_m"}, g.height_m);
  v.field({"has_body_reference"}, g.has_body_reference);
  visitStructArray(v, "body", g.body);
  visitStruct(v, "arm", g.arm);
  v.field({"has_manipulation_force"}, g.has_manipulation_force);
  visitVec3Array(v, "manipulation_force_world_n", g.manipulation_force_world_n);
  visitEnum(v, "manipulation_point", g.manipulation_point);
  visitVec3Array(v, "manipulation_point_world_m", g.manipulation_point_world_m);
  visitVec3(v, "foothold_shift_body_m", g.foothold_shift_body_m);
}

inline void visit(FieldVisitor& v, PoseReference& r) {
  visitVec3(v, "com_position_m", r.com_position_m);
  visitVec3(v, "trunk_position_m", r.trunk_position_m);
  visitVec3(v, "rpy_rad", r.rpy_rad);
  v.field({"arm_q_rad"}, r.arm_q_rad);
  visitVec3(v, "force_n", r.force_n);
  v.field({"arm_torque_nm"}, r.arm_torque_nm);
  visitVec3(v, "gripper_m", r.gripper_m);
  visitEnum(v, "status", r.status);
  visitInt(v, {"iterations"}, r.iterations);
  v.field({"fresh"}, r.fresh);
  v.field({"valid"}, r.valid);
}

inline void visit(FieldVisitor& v, PosePlan& p) {
  visitInt(v, {"num_knots"}, p.num_knots);
  // The knots in use only (the MPC horizon, e.g. 10 of kPoseMaxKnots = 16).
  const int knots = std::clamp(p.num_knots, 0, kPoseMaxKnots);
  for (int k = 0; k < knots; ++k) visitStruct(v, "knot", p.knots[static_cast<std::size_t>(k)], k);
  visitEnum(v, "status", p.status);
  visitInt(v, {"iterations"}, p.iterations);
  visitInt(v, {"solves"}, p.solves);
  v.field({"max_violation"}, p.max_violation);
}

inline void visit(FieldVisitor& v, PoseOptimizer::KnotWarmStart& w) {
  v.field({"valid"}, w.valid);
  visitArray(v, "x", w.x);
  visitArray(v, "z_l", w.z_l);
  visitArray(v, "z_u", w.z_u);
  visitArray(v, "lambda", w.lambda);
}

/// Ipopt's warm start (primal and dual per knot) and the last good poses.
inline void visit(FieldVisitor& v, PoseOptimizer::State& s) {
  visitStructArray(v, "warm", s.warm);
  visitInt(v, {"warm_rows"}, s.warm_rows);
  visitStructArray(v, "last_good", s.last_good);
  visitStruct(v, "plan", s.plan);
  v.field({"cycles"}, s.cycles);
}

/// `error` (a static text) is visited as a flag; a loaded failed plan says
/// "restored from a snapshot" instead of its text (no output depends on it).
inline void visit(FieldVisitor& v, ObjectPlan& p) {
  visitEnum(v, "task", p.task);
  visitInt(v, {"horizon"}, p.horizon);
  v.field({"dt_s"}, p.dt_s);
  visitInt(v, {"num_dofs"}, p.num_dofs);
  const int horizon = std::clamp(p.horizon, 0, kPlannerMaxHorizon);
  for (int k = 0; k < horizon; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    v.beginGroup({"knot", k});
    visitArray(v, "q", p.q[ks]);
    visitArray(v, "q_dot", p.q_dot[ks]);
    visitArray(v, "q_ref", p.q_ref[ks]);
    visitArray(v, "q_dot_ref", p.q_dot_ref[ks]);
    visitVec3(v, "force_on_object_n", p.force_on_object_world_n[ks]);
    visitVec3(v, "manipulation_force_n", p.manipulation_force_world_n[ks]);
    visitVec3(v, "object_position_m", p.object_position_world_m[ks]);
    v.endGroup();
  }
  visitEnum(v, "status", p.status);
  visitInt(v, {"iterations"}, p.iterations);
  v.field({"cost"}, p.cost);
  v.field({"reused_previous"}, p.reused_previous);
  bool has_error = p.error && p.error[0] != '\0';
  const bool had_error = has_error;
  v.field({"has_error"}, has_error);
  if (has_error != had_error) p.error = has_error ? "restored from a snapshot" : "";
}

inline void visit(FieldVisitor& v, ObjectPlanner::State& s) {
  visitStruct(v, "last_plan", s.last_plan);
  v.field({"has_plan"}, s.has_plan);
  v.field({"solves"}, s.solves);
  v.field({"failures"}, s.failures);
  visitInt(v, {"consecutive_failures"}, s.consecutive_failures);
}

inline void visit(FieldVisitor& v, ManipulationPlan& p) {
  v.field({"valid"}, p.valid);
  v.field({"base_tick"}, p.base_tick);
  visitInt(v, {"num_knots"}, p.num_knots);
  v.field({"dt_s"}, p.dt_s);
  const int knots = std::clamp(p.num_knots, 0, kPoseMaxKnots);
  visitVec3Array(v, "force_on_robot_n", p.force_on_robot_world_n, knots);
  visitVec3Array(v, "gripper_target_m", p.gripper_target_m, knots);
  v.beginGroup({"planner"});
  visit(v, p.object);
  v.endGroup();
  v.beginGroup({"pose"});
  visit(v, p.pose);
  v.endGroup();
}

inline void visit(FieldVisitor& v, PlanningPipelineDiagnostics& d) {
  v.field({"cycles_started"}, d.cycles_started);
  v.field({"cycles_published"}, d.cycles_published);
  v.field({"cycles_late"}, d.cycles_late);
  v.field({"planner_failures"}, d.planner_failures);
  v.field({"pose_failures"}, d.pose_failures);
  visitInt(v, {"consecutive_failures"}, d.consecutive_failures);
  visitInt(v, {"last_slices"}, d.last_slices);
  visitInt(v, {"max_slices"}, d.max_slices);
  visitInt(v, {"last_pose_iterations"}, d.last_pose_iterations);
}

inline void visit(FieldVisitor& v, PlanarPose& p) {
  v.field({"x_m"}, p.x_m);
  v.field({"y_m"}, p.y_m);
  v.field({"yaw_rad"}, p.yaw_rad);
}

inline void visit(FieldVisitor& v, ObjectMotion& m) {
  v.field({"start_z_m"}, m.start_z_m);
  v.field({"target_z_m"}, m.target_z_m);
  v.field({"start_tick"}, m.start_tick);
  v.field({"duration_ticks"}, m.duration_ticks);
}

inline void visit(FieldVisitor& v, PhaseRecord& r) {
  visitInt(v, {"phase"}, r.phase);
  visitEnum(v, "kind", r.kind);
  v.field({"start_tick"}, r.start_tick);
  v.field({"end_tick"}, r.end_tick);
  visitEnum(v, "outcome", r.outcome);
  visitEnum(v, "reason", r.reason);
}

inline void visit(FieldVisitor& v, MissionEvent& e) {
  v.field({"tick"}, e.tick);
  visitEnum(v, "kind", e.kind);
  visitInt(v, {"phase"}, e.phase);
  visitEnum(v, "sub_phase", e.sub_phase);
  visitEnum(v, "reason", e.reason);
  visitEnum(v, "safe_stop", e.safe_stop);
}

inline void visit(FieldVisitor& v, MotionStart& s) {
  v.field({"tick"}, s.tick);
  visitVec3(v, "gripper_m", s.gripper_m);
  v.field({"arm_q_rad"}, s.arm_q_rad);
  visitVec3(v, "base_rpy_rad", s.base_rpy_rad);
  v.field({"door_angle_rad"}, s.door_angle_rad);
  v.field({"handle_angle_rad"}, s.handle_angle_rad);
}

inline void visit(FieldVisitor& v, MissionState& m) {
  visitEnum(v, "status", m.status);
  visitInt(v, {"phase"}, m.phase);
  visitEnum(v, "sub_phase", m.sub_phase);
  v.field({"phase_entry_tick"}, m.phase_entry_tick);
  v.field({"sub_phase_entry_tick"}, m.sub_phase_entry_tick);
  v.field({"last_tick"}, m.last_tick);
  v.field({"phase_active_ticks"}, m.phase_active_ticks);
  v.field({"sub_phase_active_ticks"}, m.sub_phase_active_ticks);
  v.field({"settle_ticks"}, m.settle_ticks);
  v.field({"paused"}, m.paused);
  visitInt(v, {"held_object"}, m.held_object);
  visitEnum(v, "gripper", m.gripper);
  v.field({"stand_height_m"}, m.stand_height_m);
  visitStruct(v, "walk_goal", m.walk_goal);
  visitStruct(v, "object_motion", m.object_motion);
  visitEnum(v, "safe_stop", m.safe_stop);
  visitEnum(v, "stop_reason", m.stop_reason);
  v.field({"safe_stop_height_m"}, m.safe_stop_height_m);
  visitList(v, "outcomes", m.outcomes);
  visitStruct(v, "motion", m.motion);
  visitInt(v, {"motion_phase"}, m.motion_phase);
  visitEnum(v, "motion_sub_phase", m.motion_sub_phase);
  visitEnum(v, "request_status", m.request_status);
  visitEnum(v, "request_arm", m.request_arm);
  v.field({"request_arm_angle_lift"}, m.request_arm_angle_lift);
  v.field({"observation_paused"}, m.observation_paused);
  v.field({"observation_pause_ticks"}, m.observation_pause_ticks);
}

inline void visit(FieldVisitor& v, PhaseRequest& r) {
  visitEnum(v, "status", r.status);
  visitInt(v, {"phase"}, r.phase);
  visitEnum(v, "phase_kind", r.phase_kind);
  visitEnum(v, "sub_phase", r.sub_phase);
  v.field({"paused"}, r.paused);
  visitEnum(v, "locomotion", r.locomotion);
  v.field({"stand_height_m"}, r.stand_height_m);
  visitVec3(v, "velocity", r.velocity);
  visitStruct(v, "walk_goal", r.walk_goal);
  v.field({"walk_speed_mps"}, r.walk_speed_mps);
  visitEnum(v, "arm", r.arm);
  visitInt(v, {"object"}, r.object);
  visitVec3(v, "grasp_point_m", r.grasp_point_m);
  visitEnum(v, "gripper", r.gripper);
  visitStruct(v, "object_motion", r.object_motion);
  v.field({"lift_by_arm_angle"}, r.lift_by_arm_angle);
  v.field({"lift_arm_angle_rad"}, r.lift_arm_angle_rad);
  v.field({"lift_ticks"}, r.lift_ticks);
  v.field({"door_target_rad"}, r.door_target_rad);
  v.field({"handle_target_rad"}, r.handle_target_rad);
  v.field({"object_planner_active"}, r.object_planner_active);
  v.field({"pose_optimization_active"}, r.pose_optimization_active);
  visitEnum(v, "safe_stop", r.safe_stop);
  visitList(v, "events", r.events);
  visitStruct(v, "motion", r.motion);
  v.field({"motion_started"}, r.motion_started);
  v.field({"observation_paused"}, r.observation_paused);
}

}  // namespace locoman
