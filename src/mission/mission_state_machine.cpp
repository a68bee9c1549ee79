#include "locoman/mission/mission_state_machine.hpp"

#include <cmath>

#include "locoman/core/rotation.hpp"
#include "locoman/planner/door_kinematics.hpp"

namespace locoman {
namespace {

bool validObject(const Mission& m, int i) { return i >= 0 && i < static_cast<int>(m.belief.boxes.size()); }

Vec3 graspPoint(const Mission& m, const MissionObservation& obs, int i) {
  return graspPointWorld(m.belief.boxes[i], obs.objects[i].position_m, rotationFromEuler(obs.objects[i].rpy_rad));
}

/// open_door: the lever point the gripper grasps, at the observed angles.
Vec3 handleGraspPoint(const Mission& m, const OpenDoorParams& d, const MissionObservation& obs) {
  return doorLeverPoint(m.belief.door.model, obs.handle_angle_rad, obs.door_angle_rad,
                        d.lever_grasp_along_m, d.lever_grasp_standoff_m);
}

/// open_door: where the gripper waits before pushing, push_standoff_m in front of the push point.
Vec3 pushReachPoint(const Mission& m, const OpenDoorParams& d, const MissionObservation& obs) {
  return doorPushPoint(m.belief.door.model, obs.door_angle_rad, d.push_distance_from_hinge_m,
                       d.push_height_m, -d.push_standoff_m);
}

/// The object a phase tracks (the held one, else the phase's own).
int trackedObject(const Phase& p, const MissionState& s) {
  if (s.held_object >= 0) return s.held_object;
  if (p.kind == PhaseKind::kGrasp) return p.grasp.object;
  if (p.kind == PhaseKind::kApproach && p.walk_to.goal == GoalKind::kObject) return p.walk_to.object;
  return -1;
}

void emit(PhaseRequest& r, std::uint64_t tick, MissionEventKind kind, const MissionState& s, MissionReason reason) {
  MissionEvent e;
  e.tick = tick;
  e.kind = kind;
  e.phase = s.phase;
  e.sub_phase = s.sub_phase;
  e.reason = reason;
  e.safe_stop = s.safe_stop;
  r.events.push_back(e);  // capacity covers the worst tick; a full list drops (never allocates)
}

void record(const Mission& m, std::uint64_t tick, PhaseOutcome outcome, MissionReason reason, MissionState& s) {
  PhaseRecord rec;
  rec.phase = s.phase;
  rec.kind = m.phases[s.phase].kind;
  rec.start_tick = s.phase_entry_tick;
  rec.end_tick = tick;
  rec.outcome = outcome;
  rec.reason = reason;
  s.outcomes.push_back(rec);
}

/// `reason`: kStart for a phase's first sub-phase, kSuccess when the previous one's guard held.
void enterSubPhase(SubPhase sub, std::uint64_t tick, MissionReason reason, MissionState& s, PhaseRequest& r) {
  s.sub_phase = sub;
  s.sub_phase_entry_tick = tick;
  s.sub_phase_active_ticks = 0;
  emit(r, tick, MissionEventKind::kSubPhaseStarted, s, reason);
}

/// approach to an object: face its grasp point from where the robot is, stop standoff_m short of it.
void aimAtObject(const Mission& m, const Phase& p, const MissionObservation& obs, MissionState& s) {
  const Vec3 g = graspPoint(m, obs, p.walk_to.object);
  const double dx = g.x() - obs.base_position_m.x(), dy = g.y() - obs.base_position_m.y();
  const double d = std::hypot(dx, dy);
  const double heading = d > 1e-9 ? std::atan2(dy, dx) : obs.base_rpy_rad.z();
  s.walk_goal.x_m = g.x() - p.walk_to.standoff_m * std::cos(heading);
  s.walk_goal.y_m = g.y() - p.walk_to.standoff_m * std::sin(heading);
  s.walk_goal.yaw_rad = heading;
}

/// Rule 8b: the observation the active phase needs is missing or older than its limit. A held
/// object never is (its pose is the arm's), and only these phases need one.
bool observationStale(const Mission& m, const Phase& p, const MissionObservation& obs, const MissionState& s) {
  const std::uint64_t max_age = p.max_observation_age_ticks;
  if (max_age == 0) return false;
  auto objectStale = [&](int i) {
    if (!validObject(m, i) || i == s.held_object) return false;
    const MissionObject& o = obs.objects[static_cast<std::size_t>(i)];
    return !o.attached && (!o.seen || o.age_ticks > max_age);
  };
  switch (p.kind) {
    case PhaseKind::kApproach:
      return s.held_object < 0 && p.walk_to.goal == GoalKind::kObject && objectStale(p.walk_to.object);
    case PhaseKind::kGrasp:
      return objectStale(p.grasp.object);
    case PhaseKind::kOpenDoor:
      // Closing on the lever and letting it go are timed on the gripper; the rest aims at or
      // judges the door's angles.
      if (s.sub_phase == SubPhase::kClose || s.sub_phase == SubPhase::kReleaseHandle) return false;
      return !obs.door_seen || obs.door_age_ticks > max_age;
    default:
      return false;
  }
}

/// Entry actions of a phase: capture goals and profiles from this tick's observation.
void enterPhase(const Mission& m, int index, std::uint64_t tick, const MissionObservation& obs, MissionState& s,
                PhaseRequest& r, MissionReason reason) {
  const Phase& p = m.phases[index];
  s.phase = index;
  s.phase_entry_tick = tick;
  s.phase_active_ticks = 0;
  s.settle_ticks = 0;
  s.sub_phase = SubPhase::kNone;
  s.sub_phase_active_ticks = 0;
  s.sub_phase_entry_tick = tick;
  emit(r, tick, MissionEventKind::kPhaseStarted, s, reason);
  const double yaw = obs.base_rpy_rad.z();
  switch (p.kind) {
    case PhaseKind::kStand:
      s.stand_height_m = p.stand.height_m;
      break;
    case PhaseKind::kApproach:
    case PhaseKind::kCarry:
      if (p.walk_to.goal == GoalKind::kObject && validObject(m, p.walk_to.object)) {
        aimAtObject(m, p, obs, s);
      } else if (p.walk_to.goal == GoalKind::kDistance) {
        s.walk_goal.x_m = obs.base_position_m.x() + p.walk_to.distance_m * std::cos(yaw);
        s.walk_goal.y_m = obs.base_position_m.y() + p.walk_to.distance_m * std::sin(yaw);
        s.walk_goal.yaw_rad = yaw;
      } else {
        s.walk_goal = p.walk_to.pose;
        if (!p.walk_to.pose_has_yaw) {
          const double dx = p.walk_to.pose.x_m - obs.base_position_m.x();
          const double dy = p.walk_to.pose.y_m - obs.base_position_m.y();
          s.walk_goal.yaw_rad = std::hypot(dx, dy) > 1e-9 ? std::atan2(dy, dx) : yaw;
        }
      }
      break;
    case PhaseKind::kGrasp:
      s.gripper = MissionGripper::kOpen;
      enterSubPhase(SubPhase::kReach, tick, MissionReason::kStart, s, r);
      break;
    case PhaseKind::kLift:
      if (validObject(m, s.held_object)) {
        const double z = obs.objects[s.held_object].position_m.z();
        s.object_motion = {z, z + p.lift.height_m, tick, p.lift.lift_ticks};
      }
      break;
    case PhaseKind::kPlace:
      if (validObject(m, s.held_object)) {
        const double z = obs.objects[s.held_object].position_m.z();
        const double rest = p.place.surface_height_m + 0.5 * m.belief.boxes[s.held_object].size_m.z();
        s.object_motion = {z, rest, tick, p.place.lower_ticks};
      }
      break;
    case PhaseKind::kRelease:
      s.gripper = MissionGripper::kOpen;
      break;
    case PhaseKind::kOpenDoor:
      s.gripper = MissionGripper::kOpen;
      enterSubPhase(SubPhase::kReach, tick, MissionReason::kStart, s, r);
      break;
    case PhaseKind::kWalk:
    case PhaseKind::kWait:
      break;
  }
}

/// The phase's success condition (guard). May advance a sub-phase.
bool phaseSucceeded(const Mission& m, std::uint64_t tick, const MissionObservation& obs, MissionState& s,
                    PhaseRequest& r) {
  const Phase& p = m.phases[s.phase];
  switch (p.kind) {
    case PhaseKind::kStand: {
      const bool in_band = std::abs(obs.base_position_m.z() - p.stand.height_m) <= p.stand.height_tolerance_m &&
                           obs.base_velocity_mps.norm() <= p.stand.settle_speed_mps;
      s.settle_ticks = in_band ? s.settle_ticks + 1 : 0;
      return in_band && s.settle_ticks > p.stand.settle_ticks;
    }
    case PhaseKind::kApproach:
    case PhaseKind::kCarry: {
      const double dist = std::hypot(obs.base_position_m.x() - s.walk_goal.x_m, obs.base_position_m.y() - s.walk_goal.y_m);
      const double dyaw = std::abs(wrapAngle(obs.base_rpy_rad.z() - s.walk_goal.yaw_rad));
      return obs.pose_reached && dist <= p.walk_to.position_tolerance_m && dyaw <= p.walk_to.yaw_tolerance_rad;
    }
    case PhaseKind::kGrasp: {
      if (!validObject(m, p.grasp.object)) return false;
      if (s.sub_phase == SubPhase::kReach) {
        if ((obs.gripper_position_m - graspPoint(m, obs, p.grasp.object)).norm() <= p.grasp.reach_tolerance_m) {
          s.gripper = MissionGripper::kClose;
          enterSubPhase(SubPhase::kClose, tick, MissionReason::kSuccess, s, r);
        }
        return false;
      }
      if (s.sub_phase_active_ticks >= p.grasp.close_ticks && obs.objects[p.grasp.object].attached &&
          obs.gripper_closed) {
        s.held_object = p.grasp.object;
        return true;
      }
      return false;
    }
    case PhaseKind::kLift:
      if (p.lift.by_arm_angle) return std::abs(obs.arm_q_rad - p.lift.arm_angle_rad) <= p.lift.arm_angle_tolerance_rad;
      return validObject(m, s.held_object) &&
             obs.objects[s.held_object].position_m.z() - s.object_motion.start_z_m >=
                 p.lift.height_m - p.lift.height_tolerance_m;
    case PhaseKind::kPlace:
      return validObject(m, s.held_object) &&
             obs.objects[s.held_object].position_m.z() <= s.object_motion.target_z_m + p.place.height_tolerance_m;
    case PhaseKind::kRelease: {
      const bool detached = !validObject(m, s.held_object) || !obs.objects[s.held_object].attached;
      if (s.phase_active_ticks >= p.release.open_ticks && detached && !obs.gripper_closed) {
        s.held_object = -1;
        return true;
      }
      return false;
    }
    case PhaseKind::kOpenDoor: {
      const OpenDoorParams& d = p.door;
      auto next = [&](SubPhase sub) { enterSubPhase(sub, tick, MissionReason::kSuccess, s, r); };
      switch (s.sub_phase) {
        case SubPhase::kReach:
          if ((obs.gripper_position_m - handleGraspPoint(m, d, obs)).norm() <= d.reach_tolerance_m) {
            s.gripper = MissionGripper::kClose;
            next(SubPhase::kClose);
          }
          return false;
        case SubPhase::kClose:
          if (s.sub_phase_active_ticks >= d.close_ticks && obs.handle_attached && obs.gripper_closed)
            next(SubPhase::kTurnHandle);
          return false;
        case SubPhase::kTurnHandle:
          if (obs.handle_angle_rad >= d.handle_angle_rad - d.handle_tolerance_rad) next(SubPhase::kCrackDoor);
          return false;
        case SubPhase::kCrackDoor:
          if (obs.door_angle_rad >= d.crack_angle_rad) {
            s.gripper = MissionGripper::kOpen;
            next(SubPhase::kReleaseHandle);
          }
          return false;
        case SubPhase::kReleaseHandle:
          if (s.sub_phase_active_ticks >= d.release_ticks && !obs.handle_attached && !obs.gripper_closed)
            next(SubPhase::kReachPush);
          return false;
        case SubPhase::kReachPush:
          if ((obs.gripper_position_m - pushReachPoint(m, d, obs)).norm() <= d.reach_tolerance_m) next(SubPhase::kPush);
          return false;
        case SubPhase::kPush:
          return obs.door_angle_rad >= d.target_angle_rad - d.angle_tolerance_rad;
        default:
          return false;
      }
    }
    case PhaseKind::kWalk:
    case PhaseKind::kWait:
      return s.phase_active_ticks >= p.timed.duration_ticks;
  }
  return false;
}

/// Fall rules of the active phase; kNone when the base is inside them.
MissionReason fallReason(const AbortLimits& a, const MissionObservation& obs) {
  return fallLimitBreached(a, obs.base_position_m, obs.base_rpy_rad);
}

/// The safety rules (rules 3-7 of the header), apart from the machinery:
/// which safe stop this observation demands, if any.
struct SafetyVerdict {
  MissionReason reason = MissionReason::kNone;
  SafeStopKind kind = SafeStopKind::kNone;
};

SafetyVerdict safetyRules(const Mission& m, const Phase& p, const MissionObservation& obs) {
  const MissionReason fall = obs.base_valid ? fallReason(p.abort, obs) : MissionReason::kBaseEstimateInvalid;
  if (obs.operator_abort)
    return {MissionReason::kOperatorAbort, fall == MissionReason::kNone ? SafeStopKind::kStandStill
                                                                        : SafeStopKind::kSitDown};
  if (fall != MissionReason::kNone) return {fall, SafeStopKind::kSitDown};  // invalid estimate or fall
  if (obs.arm_fault) return {MissionReason::kArmFault, SafeStopKind::kStandStill};
  if (obs.consecutive_solver_failures >= m.safety.max_consecutive_solver_failures)
    return {MissionReason::kSolverFailures, SafeStopKind::kStandStill};
  return {};
}

void enterSafeStop(const Mission& m, std::uint64_t tick, const MissionObservation& obs, SafeStopKind kind,
                   MissionReason reason, bool operator_abort, MissionState& s, PhaseRequest& r) {
  record(m, tick, operator_abort ? PhaseOutcome::kAborted : PhaseOutcome::kFailed, reason, s);
  emit(r, tick, operator_abort ? MissionEventKind::kPhaseAborted : MissionEventKind::kPhaseFailed, s, reason);
  s.status = operator_abort ? MissionStatus::kAborted : MissionStatus::kFailed;
  s.safe_stop = kind;
  s.stop_reason = reason;
  s.paused = false;
  s.observation_paused = false;
  s.safe_stop_height_m = obs.base_valid ? obs.base_position_m.z() : s.stand_height_m;
  emit(r, tick, MissionEventKind::kSafeStop, s, reason);
}

/// Fills the request from the state (after the transitions of this tick).
void fillRequest(const Mission& m, const MissionObservation& obs, const MissionState& s, PhaseRequest& r) {
  r.status = s.status;
  r.phase = s.phase;
  r.sub_phase = s.sub_phase;
  r.paused = s.paused || s.observation_paused;
  r.observation_paused = s.observation_paused;
  r.gripper = s.gripper;
  r.stand_height_m = s.stand_height_m;
  r.safe_stop = s.safe_stop;
  if (s.phase < 0) return;
  const Phase& p = m.phases[s.phase];
  r.phase_kind = p.kind;
  r.object = trackedObject(p, s);
  if (validObject(m, r.object)) r.grasp_point_m = graspPoint(m, obs, r.object);
  const bool holding = s.held_object >= 0;

  if (s.safe_stop != SafeStopKind::kNone) {
    r.locomotion = s.safe_stop == SafeStopKind::kSitDown ? MotionRequest::kSitDown : MotionRequest::kStand;
    r.stand_height_m = s.safe_stop_height_m;
    r.arm = ArmMode::kDampedHold;
    return;
  }
  r.locomotion = MotionRequest::kStand;
  r.arm = holding ? ArmMode::kCarry : ArmMode::kHold;
  r.object_planner_active = holding;
  r.pose_optimization_active = holding;
  if (s.status == MissionStatus::kSucceeded || r.paused) return;  // stand still

  switch (p.kind) {
    case PhaseKind::kStand:
    case PhaseKind::kWait:
      break;
    case PhaseKind::kApproach:
    case PhaseKind::kCarry:
      r.locomotion = MotionRequest::kWalkToPose;
      r.walk_goal = s.walk_goal;
      r.walk_speed_mps = p.walk_to.speed_mps;
      break;
    case PhaseKind::kGrasp:
      r.arm = ArmMode::kReach;
      r.pose_optimization_active = true;
      break;
    case PhaseKind::kLift:
      r.arm = ArmMode::kLift;
      r.object_planner_active = true;
      r.pose_optimization_active = true;
      r.object_motion = s.object_motion;
      r.lift_by_arm_angle = p.lift.by_arm_angle;
      r.lift_arm_angle_rad = p.lift.arm_angle_rad;
      r.lift_ticks = p.lift.lift_ticks;
      break;
    case PhaseKind::kPlace:
      r.arm = ArmMode::kPlace;
      r.object_planner_active = true;
      r.pose_optimization_active = true;
      r.object_motion = s.object_motion;
      break;
    case PhaseKind::kRelease:
      break;
    case PhaseKind::kOpenDoor:
      r.object_planner_active = true;
      r.pose_optimization_active = true;
      r.handle_target_rad = p.door.handle_angle_rad;
      r.door_target_rad = 0.0;
      switch (s.sub_phase) {
        case SubPhase::kReach:
        case SubPhase::kClose:
          r.arm = ArmMode::kReach;
          r.grasp_point_m = handleGraspPoint(m, p.door, obs);
          r.object_planner_active = false;
          break;
        case SubPhase::kTurnHandle:
          r.arm = ArmMode::kHandle;
          break;
        case SubPhase::kCrackDoor:
          r.arm = ArmMode::kHandle;
          r.door_target_rad = p.door.crack_angle_rad;
          break;
        case SubPhase::kReleaseHandle:
          r.arm = ArmMode::kHold;
          r.object_planner_active = false;
          r.pose_optimization_active = false;
          break;
        case SubPhase::kReachPush:
          r.arm = ArmMode::kReach;
          r.grasp_point_m = pushReachPoint(m, p.door, obs);
          r.object_planner_active = false;
          break;
        case SubPhase::kPush:
        default:
          r.arm = ArmMode::kPushDoor;
          r.locomotion = MotionRequest::kFollowPlan;
          r.door_target_rad = p.door.target_angle_rad;
          break;
      }
      break;
    case PhaseKind::kWalk:
      r.locomotion = MotionRequest::kVelocity;
      r.velocity = p.timed.velocity;
      break;
  }
}

}  // namespace

// The names of the mission enums, one table each (core/enum_names.hpp).
namespace {
const char* const kSubPhaseNames[] = {"none", "reach",      "close",          "turn_handle",
                                      "push", "crack_door", "release_handle", "reach_push"};
const char* const kMissionStatusNames[] = {"not_started", "running", "succeeded", "failed", "aborted"};
const char* const kSafeStopKindNames[] = {"none", "stand_still", "sit_down"};
const char* const kMissionReasonNames[] = {"none",
                                           "start",
                                           "success",
                                           "timeout",
                                           "fall_height",
                                           "fall_roll",
                                           "fall_pitch",
                                           "base_estimate_invalid",
                                           "arm_fault",
                                           "solver_failures",
                                           "object_dropped",
                                           "operator_pause",
                                           "operator_resume",
                                           "operator_abort",
                                           "observation_stale",
                                           "observation_fresh",
                                           "observation_lost"};
const char* const kMissionEventKindNames[] = {
    "mission_started", "phase_started", "sub_phase_started", "phase_succeeded",     "phase_failed",     "phase_aborted",
    "paused",          "resumed",       "safe_stop",         "safe_stop_escalated", "mission_succeeded"};
const char* const kMotionRequestNames[] = {"stand", "velocity", "walk_to_pose", "sit_down", "follow_plan"};
const char* const kArmModeNames[] = {"hold", "damped_hold", "reach", "lift", "carry", "place", "handle", "push_door"};
const char* const kPhaseOutcomeNames[] = {"succeeded", "failed", "aborted"};
const char* const kMissionGripperNames[] = {"open", "close"};
}  // namespace

EnumNames enumNames(SubPhase) { return enumNamesOf<SubPhase::kReachPush>(kSubPhaseNames); }
const char* subPhaseName(SubPhase s) { return enumNames(s).nameOr(static_cast<int>(s), "?"); }
EnumNames enumNames(MissionStatus) { return enumNamesOf<MissionStatus::kAborted>(kMissionStatusNames); }
const char* missionStatusName(MissionStatus s) { return enumNames(s).nameOr(static_cast<int>(s), "?"); }
EnumNames enumNames(SafeStopKind) { return enumNamesOf<SafeStopKind::kSitDown>(kSafeStopKindNames); }
const char* safeStopKindName(SafeStopKind k) { return enumNames(k).nameOr(static_cast<int>(k), "?"); }
EnumNames enumNames(MissionReason) { return enumNamesOf<MissionReason::kObservationLost>(kMissionReasonNames); }
const char* missionReasonName(MissionReason r) { return enumNames(r).nameOr(static_cast<int>(r), "?"); }
EnumNames enumNames(MissionEventKind) {
  return enumNamesOf<MissionEventKind::kMissionSucceeded>(kMissionEventKindNames);
}
const char* missionEventKindName(MissionEventKind k) { return enumNames(k).nameOr(static_cast<int>(k), "?"); }
EnumNames enumNames(MotionRequest) { return enumNamesOf<MotionRequest::kFollowPlan>(kMotionRequestNames); }
const char* motionRequestName(MotionRequest m) { return enumNames(m).nameOr(static_cast<int>(m), "?"); }
EnumNames enumNames(ArmMode) { return enumNamesOf<ArmMode::kPushDoor>(kArmModeNames); }
const char* armModeName(ArmMode m) { return enumNames(m).nameOr(static_cast<int>(m), "?"); }
EnumNames enumNames(MissionGripper) { return enumNamesOf<MissionGripper::kClose>(kMissionGripperNames); }
EnumNames enumNames(PhaseOutcome) { return enumNamesOf<PhaseOutcome::kAborted>(kPhaseOutcomeNames); }
const char* phaseOutcomeName(PhaseOutcome o) { return enumNames(o).nameOr(static_cast<int>(o), "?"); }

MissionReason fallLimitBreached(const AbortLimits& a, const Vec3& position_m, const Vec3& rpy_rad) {
  if (position_m.z() < a.min_base_height_m) return MissionReason::kFallHeight;
  if (std::abs(rpy_rad.x()) > a.max_abs_roll_rad) return MissionReason::kFallRoll;
  if (std::abs(rpy_rad.y()) > a.max_abs_pitch_rad) return MissionReason::kFallPitch;
  return MissionReason::kNone;
}

MissionState initialMissionState(const Mission& mission) {
  MissionState s;
  s.stand_height_m = mission.default_stand_height_m;
  return s;
}

namespace {

bool plansForTheArm(const PhaseRequest& r) {
  return r.pose_optimization_active && !r.paused && r.safe_stop == SafeStopKind::kNone;
}

/// The motion bookkeeping after the rules: a new motion's start, captured from the observation.
void trackMotion(std::uint64_t tick, const MissionObservation& obs, MissionState& s, PhaseRequest& r) {
  // The mission's end is a new motion when the arm's task changes with it (a
  // last phase that lifts: the post-mission hold carries the object where the
  // lift put it, as a wait after the lift would); a hold that continues the
  // last phase's task (wait, stand) or leaves manipulation (release) goes on undisturbed.
  const bool end_changes_task = s.request_status == MissionStatus::kRunning && r.status == MissionStatus::kSucceeded &&
                                r.arm != s.request_arm && plansForTheArm(r);
  r.motion_started = r.phase != s.motion_phase || r.sub_phase != s.motion_sub_phase || end_changes_task;
  if (r.motion_started) {
    s.motion_phase = r.phase;
    s.motion_sub_phase = r.sub_phase;
    MotionStart& ms = s.motion;
    ms.tick = tick;
    ms.gripper_m = r.arm == ArmMode::kReach ? r.grasp_point_m : obs.gripper_position_m;
    // After a lift to an arm angle (done within its tolerance, maybe still
    // moving) the object is held where that angle puts it, not where it was.
    if (s.request_arm_angle_lift && r.arm == ArmMode::kCarry) ms.gripper_m = obs.lift_angle_gripper_m;
    ms.arm_q_rad = obs.arm_q_rad;
    ms.base_rpy_rad = obs.base_rpy_rad;
    ms.door_angle_rad = obs.door_angle_rad;
    ms.handle_angle_rad = obs.handle_angle_rad;
  }
  r.motion = s.motion;
  s.request_status = r.status;
  s.request_arm = r.arm;
  s.request_arm_angle_lift = r.arm == ArmMode::kLift && r.lift_by_arm_angle;
}

/// The rules 1-11 of the file comment.
PhaseRequest applyRules(const Mission& m, std::uint64_t tick, const MissionObservation& obs, MissionState& s) {
  PhaseRequest r;
  const std::uint64_t dt = (s.status == MissionStatus::kNotStarted || tick < s.last_tick) ? 0 : tick - s.last_tick;
  s.last_tick = tick;

  // 1. Start.
  if (s.status == MissionStatus::kNotStarted) {
    if (m.phases.empty()) {
      s.status = MissionStatus::kSucceeded;
      emit(r, tick, MissionEventKind::kMissionSucceeded, s, MissionReason::kSuccess);
    } else {
      s.status = MissionStatus::kRunning;
      emit(r, tick, MissionEventKind::kMissionStarted, s, MissionReason::kStart);
      enterPhase(m, 0, tick, obs, s, r, MissionReason::kStart);
    }
    fillRequest(m, obs, s, r);
    return r;
  }

  // 2. Safe stop (terminal): escalate to sitting when standing is impossible.
  if (s.safe_stop != SafeStopKind::kNone) {
    if (s.safe_stop == SafeStopKind::kStandStill) {
      const MissionReason why =
          !obs.base_valid ? MissionReason::kBaseEstimateInvalid : fallReason(m.phases[s.phase].abort, obs);
      if (why != MissionReason::kNone) {
        s.safe_stop = SafeStopKind::kSitDown;
        emit(r, tick, MissionEventKind::kSafeStopEscalated, s, why);
      }
    }
    fillRequest(m, obs, s, r);
    return r;
  }
  if (s.status != MissionStatus::kRunning) {  // succeeded: stand still
    fillRequest(m, obs, s, r);
    return r;
  }

  const Phase& p = m.phases[s.phase];
  // 3.-7. Faults and operator abort, also while paused.
  const SafetyVerdict v = safetyRules(m, p, obs);
  if (v.reason != MissionReason::kNone) {
    enterSafeStop(m, tick, obs, v.kind, v.reason, v.reason == MissionReason::kOperatorAbort, s, r);
    fillRequest(m, obs, s, r);
    return r;
  }

  // 8. Operator pause: timers hold.
  if (obs.operator_pause != s.paused) {
    s.paused = obs.operator_pause;
    emit(r, tick, s.paused ? MissionEventKind::kPaused : MissionEventKind::kResumed, s,
         s.paused ? MissionReason::kOperatorPause : MissionReason::kOperatorResume);
  }
  if (s.paused) {
    fillRequest(m, obs, s, r);
    return r;
  }

  // 8b. Stale observation: the same pause, until fresh observations return or the pause lasts the timeout.
  const bool stale = observationStale(m, p, obs, s);
  if (stale != s.observation_paused) {
    s.observation_paused = stale;
    s.observation_pause_ticks = 0;
    emit(r, tick, stale ? MissionEventKind::kPaused : MissionEventKind::kResumed, s,
         stale ? MissionReason::kObservationStale : MissionReason::kObservationFresh);
    // The goal captured at entry came from the observation that went stale (or none): re-aim.
    if (!stale && p.kind == PhaseKind::kApproach && p.walk_to.goal == GoalKind::kObject) aimAtObject(m, p, obs, s);
  } else if (stale) {
    s.observation_pause_ticks += dt;
  }
  if (s.observation_paused) {
    if (s.observation_pause_ticks >= p.timeout_ticks)
      enterSafeStop(m, tick, obs, SafeStopKind::kStandStill, MissionReason::kObservationLost, false, s, r);
    fillRequest(m, obs, s, r);
    return r;
  }
  s.phase_active_ticks += dt;
  s.sub_phase_active_ticks += dt;

  // 9. The phase's own abort: the held object fell out of the gripper.
  const bool needs_hold = p.kind == PhaseKind::kLift || p.kind == PhaseKind::kCarry || p.kind == PhaseKind::kPlace;
  const bool holds_handle = p.kind == PhaseKind::kOpenDoor &&
                            (s.sub_phase == SubPhase::kTurnHandle || s.sub_phase == SubPhase::kCrackDoor);
  if ((needs_hold && validObject(m, s.held_object) && !obs.objects[s.held_object].attached) ||
      (holds_handle && !obs.handle_attached)) {
    enterSafeStop(m, tick, obs, SafeStopKind::kStandStill, MissionReason::kObjectDropped, false, s, r);
    fillRequest(m, obs, s, r);
    return r;
  }

  // 10. Guard: success -> exit action (record), next phase's entry action.
  if (phaseSucceeded(m, tick, obs, s, r)) {
    record(m, tick, PhaseOutcome::kSucceeded, MissionReason::kSuccess, s);
    emit(r, tick, MissionEventKind::kPhaseSucceeded, s, MissionReason::kSuccess);
    if (s.phase + 1 < static_cast<int>(m.phases.size())) {
      enterPhase(m, s.phase + 1, tick, obs, s, r, MissionReason::kSuccess);
    } else {
      s.status = MissionStatus::kSucceeded;
      s.sub_phase = SubPhase::kNone;
      emit(r, tick, MissionEventKind::kMissionSucceeded, s, MissionReason::kSuccess);
    }
  } else if (s.phase_active_ticks >= p.timeout_ticks) {
    // 11. Timeout.
    enterSafeStop(m, tick, obs, SafeStopKind::kStandStill, MissionReason::kTimeout, false, s, r);
  }
  fillRequest(m, obs, s, r);
  return r;
}

}  // namespace

PhaseRequest update(const Mission& m, std::uint64_t tick, const MissionObservation& obs, MissionState& s) {
  PhaseRequest r = applyRules(m, tick, obs, s);
  trackMotion(tick, obs, s, r);
  return r;
}

}  // namespace locoman
