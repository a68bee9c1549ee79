#include "locoman/manipulation/manipulation_context.hpp"

#include <algorithm>

#include "locoman/core/rotation.hpp"

namespace locoman {

MissionObservation missionObservation(const ManipulationContext& ctx, const Mission& mission, bool gripper_closed) {
  MissionObservation o;
  o.base_valid = ctx.base.valid;
  o.base_position_m = ctx.base.position_m;
  o.base_rpy_rad = ctx.base.rpy_rad;
  o.base_velocity_mps = ctx.base.velocity_mps;
  const int n = std::min<int>(static_cast<int>(mission.belief.boxes.size()), kMaxObservedObjects);
  for (int i = 0; i < n; ++i) {
    const ObjectObservation& ob = ctx.objects[static_cast<std::size_t>(i)];
    o.objects[static_cast<std::size_t>(i)].position_m = ob.position_m;
    o.objects[static_cast<std::size_t>(i)].rpy_rad = eulerFromQuaternion(ob.orientation);
    o.objects[static_cast<std::size_t>(i)].attached = ob.valid && ob.attached;
    o.objects[static_cast<std::size_t>(i)].seen = ob.valid;
    o.objects[static_cast<std::size_t>(i)].age_ticks = ob.age_ticks;
  }
  if (ctx.door.valid) {
    o.door_angle_rad = ctx.door.angle_rad;
    o.handle_angle_rad = ctx.door.handle_angle_rad;
    o.handle_attached = ctx.door.handle_attached;
  }
  o.door_seen = ctx.door.valid;
  o.door_age_ticks = ctx.door.age_ticks;
  o.arm_q_rad = ctx.arm_q_rad;
  o.gripper_position_m = ctx.gripper_m;
  o.gripper_closed = gripper_closed;
  o.arm_fault = ctx.arm_fault;
  o.consecutive_solver_failures =
      std::max(ctx.locomotion.consecutive_solver_failures, ctx.planning_consecutive_failures);
  o.pose_reached = ctx.locomotion.pose_reached;
  o.operator_pause = ctx.operator_pause;
  o.operator_abort = ctx.operator_abort;
  return o;
}

Vec3 gripperAt(const RobotModel& model, const BaseStateEstimate& base, double arm_q_rad) {
  BasePose pose;
  pose.position_m = base.position_m;
  pose.rpy_rad = base.rpy_rad;
  return model.gripperPositionWorld(pose, arm_q_rad);
}

double heldMass(const Mission& mission, int held_object, const PhaseRequest& request) {
  const int i = held_object >= 0 ? held_object : request.object;
  if (!isBox(mission, i)) return 0.0;
  // The believed mass (Mission::belief): perception refines where a box is, never what it weighs.
  return mission.belief.boxes[static_cast<std::size_t>(i)].mass_kg;
}

double heldWeightFraction(const Mission& mission, const PhaseRequest& request, std::uint64_t tick) {
  if (request.phase_kind != PhaseKind::kRelease || request.phase < 0 ||
      request.phase >= static_cast<int>(mission.phases.size()))
    return 1.0;
  // The release is one motion (MotionStart::tick: its first tick); its gripper opens at once.
  const std::uint64_t n = mission.phases[static_cast<std::size_t>(request.phase)].release.open_ticks;
  if (n == 0) return 0.0;
  const double s = std::clamp(
      static_cast<double>(tick >= request.motion.tick ? tick - request.motion.tick : 0) / static_cast<double>(n), 0.0,
      1.0);
  return 1.0 - s * s * (3.0 - 2.0 * s);
}

bool manipulating(const PhaseRequest& r) {
  // The mission says which planners run; paused or stopped, none does.
  return r.pose_optimization_active && !r.paused && r.safe_stop == SafeStopKind::kNone;
}

}  // namespace locoman
