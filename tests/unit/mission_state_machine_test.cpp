// The mission state machine as scripted timelines: a scripted plant turns
// each tick's PhaseRequest into the next observation (or spoils it), and the
// events, their ticks and reasons are asserted.

#include <gtest/gtest.h>

#include <vector>

#include "locoman/mission/mission_state_machine.hpp"
#include "locoman/planner/door_kinematics.hpp"
#include "support/alloc_counter.hpp"

namespace locoman {
namespace {

constexpr double kTick = 0.001;

// Every phase kind once. World: the door world plus one box on the ground.
const char* kMissionText = R"(name: timeline
configs: {robot: r, locomotion: l, mpc: m, stand: s, arm_driver: a, motor_dir: d}
phase_defaults: config/missions/phase_defaults.yaml
world: config/world/door.yaml
phases:
  - {type: stand, height_m: 0.38, timeout_s: 2.0}                      # 0
  - {type: approach, object: payload, timeout_s: 2.0}                   # 1
  - {type: grasp, object: payload, timeout_s: 2.0}                      # 2
  - {type: lift, height_m: 0.25, lift_time_s: 1.0, timeout_s: 2.0}      # 3
  - {type: carry, distance_m: 1.0, timeout_s: 2.0}                      # 4
  - {type: place, timeout_s: 2.0}                                       # 5
  - {type: release, timeout_s: 2.0}                                     # 6
  - {type: approach, pose: {position_xy_m: [0.31, -0.35], yaw_rad: 0.0}, timeout_s: 2.0}  # 7
  - {type: open_door, door: door, target_angle_rad: 1.0472, timeout_s: 2.0}              # 8
  - {type: walk, velocity: [0.2, 0.0, 0.1], duration_s: 1.0, timeout_s: 2.0}             # 9
  - {type: wait, duration_s: 0.5, timeout_s: 2.0}                                        # 10
)";

Mission timelineMission(const std::vector<std::string>& sets = {}) {
  std::vector<std::string> all = {
      "world.boxes=[{name: payload, mass_kg: 3.0, size_m: [0.2, 0.2, 0.25], position_m: [1.5, 1.0, 0.125], "
      "rpy_rad: [0, 0, 0], friction: 0.7}]"};
  all.insert(all.end(), sets.begin(), sets.end());
  return loadMissionFromString(kMissionText, "timeline.yaml", parseConfigOverrides(all), kTick);
}

MissionObservation standingObservation(const Mission& m) {
  MissionObservation o;
  o.base_position_m = Vec3(0.0, 0.0, 0.38);
  for (std::size_t i = 0; i < m.world.boxes.size(); ++i) o.objects[i].position_m = m.world.boxes[i].position_m;
  o.gripper_position_m = Vec3(0.65, 0.0, 0.41);
  return o;
}

/// Makes the observation meet the request (a perfect plant).
void satisfy(const Mission& m, const PhaseRequest& r, MissionObservation& o) {
  if (r.status != MissionStatus::kRunning || r.paused) return;
  switch (r.phase_kind) {
    case PhaseKind::kStand:
      o.base_position_m.z() = r.stand_height_m;
      o.base_velocity_mps.setZero();
      break;
    case PhaseKind::kApproach:
    case PhaseKind::kCarry: {
      const Vec3 shift(r.walk_goal.x_m - o.base_position_m.x(), r.walk_goal.y_m - o.base_position_m.y(), 0.0);
      o.base_position_m += shift;
      o.base_rpy_rad.z() = r.walk_goal.yaw_rad;
      o.pose_reached = true;
      for (auto& obj : o.objects)
        if (obj.attached) obj.position_m += shift;
      break;
    }
    case PhaseKind::kGrasp:
      o.pose_reached = false;
      o.gripper_position_m = r.grasp_point_m;
      if (r.gripper == MissionGripper::kClose) {
        o.objects[r.object].attached = true;
        o.gripper_closed = true;
      }
      break;
    case PhaseKind::kLift:
    case PhaseKind::kPlace:
      o.objects[r.object].position_m.z() = r.object_motion.target_z_m;
      break;
    case PhaseKind::kRelease:
      for (auto& obj : o.objects) obj.attached = false;
      o.gripper_closed = false;
      break;
    case PhaseKind::kOpenDoor:
      switch (r.sub_phase) {
        case SubPhase::kReach:
        case SubPhase::kClose:
        case SubPhase::kReachPush:
          o.gripper_position_m = r.grasp_point_m;
          break;
        case SubPhase::kTurnHandle: o.handle_angle_rad = r.handle_target_rad; break;
        case SubPhase::kCrackDoor:
        case SubPhase::kPush: o.door_angle_rad = r.door_target_rad; break;
        default: break;
      }
      o.handle_attached = r.gripper == MissionGripper::kClose;
      o.gripper_closed = r.gripper == MissionGripper::kClose;
      if (!o.handle_attached) o.handle_angle_rad = 0.0;  // let go: the lever springs back
      break;
    case PhaseKind::kWalk:
    case PhaseKind::kWait:
      o.pose_reached = false;
      break;
  }
  (void)m;
}

/// Makes the observation miss the active phase's success condition.
void spoil(const PhaseRequest& r, MissionObservation& o) {
  switch (r.phase_kind) {
    case PhaseKind::kStand: o.base_position_m.z() = 0.30; break;  // too low, but standing
    case PhaseKind::kApproach:
    case PhaseKind::kCarry: o.pose_reached = false; break;
    case PhaseKind::kGrasp: o.gripper_position_m = r.grasp_point_m + Vec3(0.0, 0.0, 0.2); break;
    case PhaseKind::kLift:
    case PhaseKind::kPlace:
    case PhaseKind::kRelease:
    case PhaseKind::kOpenDoor:
    case PhaseKind::kWalk:
    case PhaseKind::kWait: break;  // the plant does nothing: object, gripper, handle stay
  }
}

struct Timeline {
  const Mission& m;
  MissionState s;
  MissionObservation o;
  std::uint64_t tick = 0;
  PhaseRequest last;
  std::vector<MissionEvent> events;

  explicit Timeline(const Mission& mission) : m(mission), s(initialMissionState(mission)), o(standingObservation(mission)) {}

  const PhaseRequest& step() {
    last = update(m, tick, o, s);
    for (const auto& e : last.events) events.push_back(e);
    ++tick;
    return last;
  }
  /// Steps with a perfect plant until phase `index` has been entered.
  void runToPhase(int index) {
    while (tick < 100000 && !(s.phase == index && s.status == MissionStatus::kRunning)) {
      if (tick > 0) satisfy(m, last, o);
      step();
      ASSERT_NE(s.status, MissionStatus::kFailed) << "failed in phase " << s.phase << " at tick " << tick;
    }
  }
  const MissionEvent* find(MissionEventKind kind, int phase = -2) const {
    for (const auto& e : events)
      if (e.kind == kind && (phase == -2 || e.phase == phase)) return &e;
    return nullptr;
  }
};

TEST(MissionStateMachine, EveryPhaseSucceedsInOrder) {
  const Mission m = timelineMission();
  Timeline t(m);
  t.runToPhase(0);
  while (t.tick < 100000 && t.s.status == MissionStatus::kRunning) {
    satisfy(m, t.last, t.o);
    t.step();
  }
  ASSERT_EQ(t.s.status, MissionStatus::kSucceeded);
  ASSERT_EQ(t.s.outcomes.size(), m.phases.size());
  // Expected durations (ticks from entry to success) with a perfect plant:
  // stand settles settle_ticks (300) after the first in-band tick; grasp
  // reaches in 1 tick then closes close_ticks (300); release opens
  // open_ticks (300); open_door closes close_time_s (300) and lets go
  // release_time_s (500), its five other sub-phases take a tick each; walk /
  // wait last their duration; others take 1 tick.
  const std::uint64_t want[] = {301, 1, 301, 1, 1, 1, 300, 1, 805, 1000, 500};
  for (std::size_t i = 0; i < m.phases.size(); ++i) {
    const PhaseRecord& rec = t.s.outcomes[i];
    EXPECT_EQ(rec.phase, static_cast<int>(i));
    EXPECT_EQ(rec.outcome, PhaseOutcome::kSucceeded) << i;
    EXPECT_EQ(rec.reason, MissionReason::kSuccess) << i;
    EXPECT_EQ(rec.end_tick - rec.start_tick, want[i]) << "phase " << i << " " << phaseKindName(rec.kind);
    if (i > 0) {
      EXPECT_EQ(rec.start_tick, t.s.outcomes[i - 1].end_tick) << i;  // next phase enters the same tick
    }
  }
  // Event sequence: started, then per phase started / (sub-phases) / succeeded, mission succeeded.
  ASSERT_GE(t.events.size(), 3u);
  EXPECT_EQ(t.events.front().kind, MissionEventKind::kMissionStarted);
  EXPECT_EQ(t.events.front().tick, 0u);
  EXPECT_EQ(t.events.front().reason, MissionReason::kStart);
  EXPECT_EQ(t.events.back().kind, MissionEventKind::kMissionSucceeded);
  EXPECT_EQ(t.events.back().tick, t.s.outcomes[m.phases.size() - 1].end_tick);
  const MissionEvent* close = t.find(MissionEventKind::kSubPhaseStarted, 2);
  ASSERT_NE(close, nullptr);
  EXPECT_EQ(close->sub_phase, SubPhase::kReach);
  EXPECT_EQ(close->reason, MissionReason::kStart);
  EXPECT_EQ(close->tick, t.s.outcomes[2].start_tick);
  int subs_door = 0;
  for (const auto& e : t.events)
    if (e.kind == MissionEventKind::kSubPhaseStarted && e.phase == 8) ++subs_door;
  EXPECT_EQ(subs_door, 7);  // reach, close, turn_handle, crack_door, release_handle, reach_push, push
  // After success: stand still, nothing active.
  EXPECT_EQ(t.last.locomotion, MotionRequest::kStand);
  EXPECT_EQ(t.last.safe_stop, SafeStopKind::kNone);
}

TEST(MissionStateMachine, RequestsCarryEachPhasesTargets) {
  const Mission m = timelineMission();
  Timeline t(m);
  t.runToPhase(1);
  // Approach: stand-off pose in front of the grasp point (1.5, 1.0, 0.25), facing it.
  const double heading = std::atan2(1.0, 1.5);
  EXPECT_EQ(t.last.locomotion, MotionRequest::kWalkToPose);
  EXPECT_NEAR(t.last.walk_goal.x_m, 1.5 - 0.61 * std::cos(heading), 1e-12);
  EXPECT_NEAR(t.last.walk_goal.y_m, 1.0 - 0.61 * std::sin(heading), 1e-12);
  EXPECT_NEAR(t.last.walk_goal.yaw_rad, heading, 1e-12);
  EXPECT_DOUBLE_EQ(t.last.walk_speed_mps, 0.3);
  EXPECT_EQ(t.last.object, 0);
  EXPECT_NEAR(t.last.grasp_point_m.z(), 0.25, 1e-12);
  EXPECT_FALSE(t.last.object_planner_active);
  t.runToPhase(2);
  EXPECT_EQ(t.last.arm, ArmMode::kReach);
  EXPECT_TRUE(t.last.pose_optimization_active);
  EXPECT_EQ(t.last.gripper, MissionGripper::kOpen);
  t.runToPhase(3);
  EXPECT_EQ(t.last.arm, ArmMode::kLift);
  EXPECT_EQ(t.last.gripper, MissionGripper::kClose);
  EXPECT_TRUE(t.last.object_planner_active);
  EXPECT_DOUBLE_EQ(t.last.object_motion.start_z_m, 0.125);
  EXPECT_DOUBLE_EQ(t.last.object_motion.target_z_m, 0.375);
  EXPECT_EQ(t.last.object_motion.duration_ticks, 1000u);
  EXPECT_EQ(t.last.object_motion.start_tick, t.s.phase_entry_tick);
  t.runToPhase(4);
  EXPECT_EQ(t.last.locomotion, MotionRequest::kWalkToPose);
  EXPECT_EQ(t.last.arm, ArmMode::kCarry);
  EXPECT_NEAR(t.last.walk_goal.x_m, t.o.base_position_m.x() + std::cos(t.o.base_rpy_rad.z()), 1e-12);
  t.runToPhase(5);
  EXPECT_EQ(t.last.arm, ArmMode::kPlace);
  EXPECT_DOUBLE_EQ(t.last.object_motion.target_z_m, 0.125);  // resting on the ground
  t.runToPhase(6);
  EXPECT_EQ(t.last.gripper, MissionGripper::kOpen);
  t.runToPhase(8);
  EXPECT_EQ(t.last.sub_phase, SubPhase::kReach);
  EXPECT_EQ(t.last.arm, ArmMode::kReach);
  EXPECT_EQ(t.last.gripper, MissionGripper::kOpen);
  EXPECT_DOUBLE_EQ(t.last.handle_target_rad, m.world.door.handle.max_rad);
  t.runToPhase(9);
  EXPECT_EQ(t.last.locomotion, MotionRequest::kVelocity);
  EXPECT_DOUBLE_EQ(t.last.velocity.x(), 0.2);
  EXPECT_DOUBLE_EQ(t.last.velocity.z(), 0.1);
  EXPECT_EQ(t.last.object, -1);
  t.runToPhase(10);
  EXPECT_EQ(t.last.locomotion, MotionRequest::kStand);
}

// open_door, sub-phase by sub-phase with a perfect plant: what each asks of
// the layers below, and where the gripper is sent (door_kinematics.hpp).
TEST(MissionStateMachine, OpenDoorSubPhasesRequestTheirMotions) {
  const Mission m = timelineMission();
  const OpenDoorParams& d = m.phases[8].door;
  const DoorModelParams door = doorModelFromWorld(m.world.door);
  Timeline t(m);
  t.runToPhase(8);
  std::vector<SubPhase> seen;
  std::vector<PhaseRequest> first;  // the first request of each sub-phase
  while (t.tick < 100000 && t.s.phase == 8 && t.s.status == MissionStatus::kRunning) {
    if (seen.empty() || seen.back() != t.last.sub_phase) {
      seen.push_back(t.last.sub_phase);
      first.push_back(t.last);
    }
    satisfy(m, t.last, t.o);
    t.step();
  }
  ASSERT_EQ(t.s.phase, 9);
  const std::vector<SubPhase> want = {SubPhase::kReach,         SubPhase::kClose,     SubPhase::kTurnHandle,
                                      SubPhase::kCrackDoor,     SubPhase::kReleaseHandle, SubPhase::kReachPush,
                                      SubPhase::kPush};
  ASSERT_EQ(seen, want);
  // reach: the lever point at the grasp offsets, gripper open, standing.
  const Vec3 grasp = doorLeverPoint(door, 0.0, 0.0, d.lever_grasp_along_m, d.lever_grasp_standoff_m);
  EXPECT_LT((first[0].grasp_point_m - grasp).norm(), 1e-12);
  EXPECT_EQ(first[0].gripper, MissionGripper::kOpen);
  EXPECT_EQ(first[0].locomotion, MotionRequest::kStand);
  // close: the gripper closes, still reaching.
  EXPECT_EQ(first[1].gripper, MissionGripper::kClose);
  EXPECT_EQ(first[1].arm, ArmMode::kReach);
  // turn_handle and crack_door: the door task on the held handle.
  EXPECT_EQ(first[2].arm, ArmMode::kHandle);
  EXPECT_TRUE(first[2].object_planner_active);
  EXPECT_DOUBLE_EQ(first[2].door_target_rad, 0.0);
  EXPECT_EQ(first[3].arm, ArmMode::kHandle);
  EXPECT_DOUBLE_EQ(first[3].door_target_rad, d.crack_angle_rad);
  EXPECT_EQ(first[3].gripper, MissionGripper::kClose);
  // release_handle: the gripper opens, the arm holds, no planning.
  EXPECT_EQ(first[4].gripper, MissionGripper::kOpen);
  EXPECT_EQ(first[4].arm, ArmMode::kHold);
  EXPECT_FALSE(first[4].object_planner_active);
  // reach_push: push_standoff_m in front of the push point at the cracked door's angle.
  const Vec3 reach =
      doorPushPoint(door, d.crack_angle_rad, d.push_distance_from_hinge_m, d.push_height_m, -d.push_standoff_m);
  EXPECT_LT((first[5].grasp_point_m - reach).norm(), 1e-12);
  EXPECT_EQ(first[5].arm, ArmMode::kReach);
  // push: the door task to the target, walking along the plan.
  EXPECT_EQ(first[6].arm, ArmMode::kPushDoor);
  EXPECT_EQ(first[6].locomotion, MotionRequest::kFollowPlan);
  EXPECT_DOUBLE_EQ(first[6].door_target_rad, m.phases[8].door.target_angle_rad);
}

TEST(MissionStateMachine, OpenDoorHandleLetGoWhileTurningStops) {
  const Mission m = timelineMission();
  Timeline t(m);
  t.runToPhase(8);
  while (t.tick < 100000 && t.s.sub_phase != SubPhase::kTurnHandle) {
    satisfy(m, t.last, t.o);
    t.step();
  }
  ASSERT_EQ(t.s.sub_phase, SubPhase::kTurnHandle);
  t.o.handle_attached = false;  // the lever slipped out of the gripper
  t.step();
  EXPECT_EQ(t.s.status, MissionStatus::kFailed);
  const MissionEvent* failed = t.find(MissionEventKind::kPhaseFailed);
  ASSERT_NE(failed, nullptr);
  EXPECT_EQ(failed->reason, MissionReason::kObjectDropped);
  EXPECT_EQ(failed->sub_phase, SubPhase::kTurnHandle);
  EXPECT_EQ(t.last.safe_stop, SafeStopKind::kStandStill);
}

// Timeout and abort paths, one per phase index of the timeline mission.
class PhasePaths : public ::testing::TestWithParam<int> {};

TEST_P(PhasePaths, TimeoutStopsAtEntryPlusTimeoutTicks) {
  const int k = GetParam();
  const Mission m = timelineMission();
  if (m.phases[k].kind == PhaseKind::kWalk || m.phases[k].kind == PhaseKind::kWait)
    GTEST_SKIP() << "walk / wait succeed at duration_s, which validation keeps below timeout_s";
  Timeline t(m);
  t.runToPhase(k);
  const std::uint64_t entry = t.s.phase_entry_tick;
  while (t.tick < 100000 && t.s.status == MissionStatus::kRunning) {
    spoil(t.last, t.o);
    t.step();
  }
  ASSERT_EQ(t.s.status, MissionStatus::kFailed);
  const MissionEvent* failed = t.find(MissionEventKind::kPhaseFailed);
  ASSERT_NE(failed, nullptr);
  EXPECT_EQ(failed->phase, k);
  EXPECT_EQ(failed->reason, MissionReason::kTimeout);
  EXPECT_EQ(failed->tick, entry + m.phases[k].timeout_ticks);
  const MissionEvent* stop = t.find(MissionEventKind::kSafeStop);
  ASSERT_NE(stop, nullptr);
  EXPECT_EQ(stop->tick, failed->tick);
  EXPECT_EQ(stop->safe_stop, SafeStopKind::kStandStill);
  EXPECT_EQ(t.s.outcomes[t.s.outcomes.size() - 1].outcome, PhaseOutcome::kFailed);
  EXPECT_EQ(t.s.outcomes[t.s.outcomes.size() - 1].end_tick, failed->tick);
  // Safe stop: damped arm, legs stand still where the stop began, gripper kept.
  EXPECT_EQ(t.last.arm, ArmMode::kDampedHold);
  EXPECT_EQ(t.last.locomotion, MotionRequest::kStand);
  EXPECT_DOUBLE_EQ(t.last.stand_height_m, t.o.base_position_m.z());
  EXPECT_FALSE(t.last.object_planner_active);
  // Terminal: later ticks change nothing and report nothing.
  satisfy(m, t.last, t.o);
  const PhaseRequest& after = t.step();
  EXPECT_EQ(after.status, MissionStatus::kFailed);
  EXPECT_TRUE(after.events.empty());
}

TEST_P(PhasePaths, FallAbortSitsDown) {
  const int k = GetParam();
  const Mission m = timelineMission();
  Timeline t(m);
  t.runToPhase(k);
  const std::uint64_t at = t.s.phase_entry_tick + 10;
  while (t.tick < at) {
    spoil(t.last, t.o);
    t.step();
  }
  t.o.base_rpy_rad.y() = 0.7;  // pitch past max_abs_pitch_rad 0.60
  t.step();
  ASSERT_EQ(t.s.status, MissionStatus::kFailed);
  const MissionEvent* failed = t.find(MissionEventKind::kPhaseFailed);
  ASSERT_NE(failed, nullptr);
  EXPECT_EQ(failed->phase, k);
  EXPECT_EQ(failed->tick, at);
  EXPECT_EQ(failed->reason, MissionReason::kFallPitch);
  EXPECT_EQ(t.last.locomotion, MotionRequest::kSitDown);
  EXPECT_EQ(t.last.safe_stop, SafeStopKind::kSitDown);
  EXPECT_EQ(t.last.arm, ArmMode::kDampedHold);
}

INSTANTIATE_TEST_SUITE_P(Phases, PhasePaths, ::testing::Range(0, 11));

TEST(MissionStateMachine, FallLimitsHeightAndRoll) {
  const Mission m = timelineMission({"phases.0.abort={max_abs_roll_rad: 0.2}"});
  {
    Timeline t(m);
    t.step();
    t.o.base_rpy_rad.x() = -0.25;  // the phase's own, tighter roll limit
    t.step();
    ASSERT_NE(t.find(MissionEventKind::kPhaseFailed), nullptr);
    EXPECT_EQ(t.find(MissionEventKind::kPhaseFailed)->reason, MissionReason::kFallRoll);
  }
  {
    Timeline t(m);
    t.step();
    t.o.base_position_m.z() = 0.19;
    t.step();
    ASSERT_NE(t.find(MissionEventKind::kPhaseFailed), nullptr);
    EXPECT_EQ(t.find(MissionEventKind::kPhaseFailed)->reason, MissionReason::kFallHeight);
    EXPECT_EQ(t.last.safe_stop, SafeStopKind::kSitDown);
  }
}

TEST(MissionStateMachine, DroppedObjectStopsLiftCarryPlace) {
  for (int k : {3, 4, 5}) {
    const Mission m = timelineMission();
    Timeline t(m);
    t.runToPhase(k);
    t.o.objects[0].attached = false;
    t.step();
    const MissionEvent* failed = t.find(MissionEventKind::kPhaseFailed);
    ASSERT_NE(failed, nullptr) << k;
    EXPECT_EQ(failed->phase, k);
    EXPECT_EQ(failed->reason, MissionReason::kObjectDropped);
    EXPECT_EQ(t.last.safe_stop, SafeStopKind::kStandStill);
  }
}

TEST(MissionStateMachine, PauseHoldsTimersAndResumeContinues) {
  const Mission m = timelineMission();
  Timeline t(m);
  t.runToPhase(10);  // wait 0.5 s
  const std::uint64_t entry = t.s.phase_entry_tick;
  while (t.tick < entry + 100) t.step();
  t.o.operator_pause = true;
  while (t.tick < entry + 5000) {  // paused far beyond the timeout: nothing fails
    const PhaseRequest& r = t.step();
    EXPECT_TRUE(r.paused);
    EXPECT_EQ(r.locomotion, MotionRequest::kStand);
  }
  EXPECT_EQ(t.s.status, MissionStatus::kRunning);
  EXPECT_EQ(t.s.phase_active_ticks, 99u);
  t.o.operator_pause = false;
  while (t.tick < 100000 && t.s.status == MissionStatus::kRunning) t.step();
  ASSERT_EQ(t.s.status, MissionStatus::kSucceeded);
  const MissionEvent* paused = t.find(MissionEventKind::kPaused);
  const MissionEvent* resumed = t.find(MissionEventKind::kResumed);
  ASSERT_NE(paused, nullptr);
  ASSERT_NE(resumed, nullptr);
  EXPECT_EQ(paused->tick, entry + 100);
  EXPECT_EQ(paused->reason, MissionReason::kOperatorPause);
  EXPECT_EQ(resumed->tick, entry + 5000);
  EXPECT_EQ(resumed->reason, MissionReason::kOperatorResume);
  // The paused ticks [entry + 100, entry + 5000) do not count toward the 500.
  EXPECT_EQ(t.s.outcomes[10].end_tick, entry + 500 + (5000 - 100));
}

TEST(MissionStateMachine, PauseKeepsTheGripperClosedOnAHeldObject) {
  const Mission m = timelineMission();
  Timeline t(m);
  t.runToPhase(4);  // carry
  t.o.operator_pause = true;
  const PhaseRequest& r = t.step();
  EXPECT_TRUE(r.paused);
  EXPECT_EQ(r.locomotion, MotionRequest::kStand);
  EXPECT_EQ(r.gripper, MissionGripper::kClose);
  EXPECT_EQ(r.arm, ArmMode::kCarry);
  EXPECT_TRUE(r.object_planner_active);  // the held object's force still needs the planner
}

TEST(MissionStateMachine, OperatorAbortEndsAborted) {
  const Mission m = timelineMission();
  Timeline t(m);
  t.runToPhase(3);
  t.o.operator_abort = true;
  const std::uint64_t at = t.tick;
  t.step();
  EXPECT_EQ(t.s.status, MissionStatus::kAborted);
  const MissionEvent* aborted = t.find(MissionEventKind::kPhaseAborted);
  ASSERT_NE(aborted, nullptr);
  EXPECT_EQ(aborted->tick, at);
  EXPECT_EQ(aborted->phase, 3);
  EXPECT_EQ(aborted->reason, MissionReason::kOperatorAbort);
  EXPECT_EQ(t.s.outcomes[3].outcome, PhaseOutcome::kAborted);
  EXPECT_EQ(t.last.safe_stop, SafeStopKind::kStandStill);
  EXPECT_EQ(t.last.arm, ArmMode::kDampedHold);
  EXPECT_EQ(t.last.gripper, MissionGripper::kClose);  // the object is not dropped
}

TEST(MissionStateMachine, OperatorAbortWhilePaused) {
  const Mission m = timelineMission();
  Timeline t(m);
  t.runToPhase(1);
  t.o.operator_pause = true;
  t.step();
  t.o.operator_abort = true;
  t.step();
  EXPECT_EQ(t.s.status, MissionStatus::kAborted);
  EXPECT_FALSE(t.last.paused);
}

TEST(MissionStateMachine, ArmFaultStopsStandingStill) {
  const Mission m = timelineMission();
  Timeline t(m);
  t.runToPhase(2);
  t.o.arm_fault = true;
  const std::uint64_t at = t.tick;
  t.step();
  const MissionEvent* failed = t.find(MissionEventKind::kPhaseFailed);
  ASSERT_NE(failed, nullptr);
  EXPECT_EQ(failed->tick, at);
  EXPECT_EQ(failed->reason, MissionReason::kArmFault);
  EXPECT_EQ(t.last.safe_stop, SafeStopKind::kStandStill);
  EXPECT_EQ(t.last.arm, ArmMode::kDampedHold);
}

TEST(MissionStateMachine, SolverFailureStreakStops) {
  const Mission m = timelineMission();
  Timeline t(m);
  t.runToPhase(1);
  t.o.consecutive_solver_failures = m.safety.max_consecutive_solver_failures - 1;
  for (int i = 0; i < 50; ++i) t.step();
  EXPECT_EQ(t.s.status, MissionStatus::kRunning);
  t.o.consecutive_solver_failures = m.safety.max_consecutive_solver_failures;
  const std::uint64_t at = t.tick;
  t.step();
  const MissionEvent* failed = t.find(MissionEventKind::kPhaseFailed);
  ASSERT_NE(failed, nullptr);
  EXPECT_EQ(failed->tick, at);
  EXPECT_EQ(failed->reason, MissionReason::kSolverFailures);
  EXPECT_EQ(t.last.safe_stop, SafeStopKind::kStandStill);
}

TEST(MissionStateMachine, SafeStopEscalatesToSittingWhenStandingFails) {
  const Mission m = timelineMission();
  Timeline t(m);
  t.runToPhase(1);
  t.o.arm_fault = true;
  t.step();
  ASSERT_EQ(t.last.safe_stop, SafeStopKind::kStandStill);
  for (int i = 0; i < 20; ++i) t.step();
  EXPECT_EQ(t.find(MissionEventKind::kSafeStopEscalated), nullptr);
  t.o.base_position_m.z() = 0.15;
  const std::uint64_t at = t.tick;
  t.step();
  const MissionEvent* esc = t.find(MissionEventKind::kSafeStopEscalated);
  ASSERT_NE(esc, nullptr);
  EXPECT_EQ(esc->tick, at);
  EXPECT_EQ(esc->reason, MissionReason::kFallHeight);
  EXPECT_EQ(esc->safe_stop, SafeStopKind::kSitDown);
  EXPECT_EQ(t.last.locomotion, MotionRequest::kSitDown);
  EXPECT_EQ(t.s.status, MissionStatus::kFailed);
}

TEST(MissionStateMachine, InvalidBaseEstimateSitsDown) {
  const Mission m = timelineMission();
  Timeline t(m);
  t.runToPhase(1);
  t.o.base_valid = false;
  t.step();
  const MissionEvent* failed = t.find(MissionEventKind::kPhaseFailed);
  ASSERT_NE(failed, nullptr);
  EXPECT_EQ(failed->reason, MissionReason::kBaseEstimateInvalid);
  EXPECT_EQ(t.last.safe_stop, SafeStopKind::kSitDown);
}

TEST(MissionStateMachine, ApproachNeedsLocomotionPoseReached) {
  const Mission m = timelineMission();
  Timeline t(m);
  t.runToPhase(1);
  satisfy(m, t.last, t.o);
  t.o.pose_reached = false;  // at the goal, but locomotion has not settled
  for (int i = 0; i < 100; ++i) t.step();
  EXPECT_EQ(t.s.phase, 1);
  t.o.pose_reached = true;
  t.step();
  EXPECT_EQ(t.s.phase, 2);
}

TEST(MissionStateMachine, LiftByArmAngle) {
  const Mission m = timelineMission({"phases.3={type: lift, arm_angle_rad: -0.3, lift_time_s: 1.0}"});
  Timeline t(m);
  t.runToPhase(3);
  EXPECT_TRUE(t.last.lift_by_arm_angle);
  EXPECT_DOUBLE_EQ(t.last.lift_arm_angle_rad, -0.3);
  EXPECT_EQ(t.last.lift_ticks, 1000u);
  t.o.arm_q_rad = 0.0;
  t.step();
  EXPECT_EQ(t.s.phase, 3);
  t.o.arm_q_rad = -0.27;  // within arm_angle_tolerance_rad 0.05
  t.step();
  EXPECT_EQ(t.s.phase, 4);
}

TEST(MissionStateMachine, SnapshotIsACopyAndRunsAreDeterministic) {
  const Mission m = timelineMission();
  Timeline a(m);
  a.runToPhase(3);
  Timeline b(m);
  b.s = a.s;  // snapshot = copy
  b.o = a.o;
  b.tick = a.tick;
  b.last = a.last;
  for (int i = 0; i < 2000; ++i) {
    satisfy(m, a.last, a.o);
    satisfy(m, b.last, b.o);
    const PhaseRequest& ra = a.step();
    const PhaseRequest& rb = b.step();
    ASSERT_EQ(ra.phase, rb.phase);
    ASSERT_EQ(ra.events.size(), rb.events.size());
    ASSERT_EQ(ra.walk_goal.x_m, rb.walk_goal.x_m);
  }
  EXPECT_EQ(a.s.outcomes.size(), b.s.outcomes.size());
}

TEST(MissionStateMachine, UpdateAllocatesNothing) {
  const Mission m = timelineMission();
  Timeline t(m);
  t.runToPhase(1);
  MissionState s = t.s;
  MissionObservation o = t.o;
  PhaseRequest r = t.last;
  std::uint64_t tick = t.tick;
  const long before = test::allocationCount();
  for (int i = 0; i < 5000 && s.status == MissionStatus::kRunning; ++i) {
    satisfy(m, r, o);
    r = update(m, tick++, o, s);
  }
  EXPECT_EQ(test::allocationCount(), before);
  EXPECT_GT(s.phase, 1);
}

}  // namespace
}  // namespace locoman
