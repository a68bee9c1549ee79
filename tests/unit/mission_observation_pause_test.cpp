// The mission state machine's stale-observation rule (8b of
// mission_state_machine.hpp) as scripted timelines: a phase that needs an
// object's or the door's observation pauses while it is missing or older than
// the phase's max_observation_age_s (stands still, timers hold), resumes when
// a fresh one returns, and fails with observation_lost when the pause lasts
// the phase's timeout. A held object never pauses.

#include <gtest/gtest.h>

#include <vector>

#include "locoman/mission/mission_state_machine.hpp"

namespace locoman {
namespace {

constexpr double kTick = 0.001;

const char* kMissionText = R"(name: stale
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
)";

Mission staleMission(const std::vector<std::string>& sets = {}) {
  std::vector<std::string> all = {
      "world.boxes=[{name: payload, mass_kg: 3.0, size_m: [0.2, 0.2, 0.25], position_m: [1.5, 1.0, 0.125], "
      "rpy_rad: [0, 0, 0], friction: 0.7}]"};
  all.insert(all.end(), sets.begin(), sets.end());
  return loadMissionFromString(kMissionText, "stale.yaml", parseConfigOverrides(all), kTick);
}

/// A perfect plant for the phases above (as in mission_state_machine_test.cpp).
void satisfy(const PhaseRequest& r, MissionObservation& o) {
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
      if (r.sub_phase == SubPhase::kReach || r.sub_phase == SubPhase::kClose) o.gripper_position_m = r.grasp_point_m;
      o.handle_attached = r.gripper == MissionGripper::kClose;
      o.gripper_closed = r.gripper == MissionGripper::kClose;
      break;
    default:
      break;
  }
}

struct Timeline {
  const Mission& m;
  MissionState s;
  MissionObservation o;
  std::uint64_t tick = 0;
  PhaseRequest last;
  std::vector<MissionEvent> events;

  explicit Timeline(const Mission& mission) : m(mission), s(initialMissionState(mission)) {
    o.base_position_m = Vec3(0.0, 0.0, 0.38);
    for (std::size_t i = 0; i < m.world.boxes.size(); ++i) o.objects[i].position_m = m.world.boxes[i].position_m;
    o.gripper_position_m = Vec3(0.65, 0.0, 0.41);
  }
  const PhaseRequest& step() {
    last = update(m, tick, o, s);
    for (const auto& e : last.events) events.push_back(e);
    ++tick;
    return last;
  }
  void runToPhase(int index) {
    while (tick < 100000 && !(s.phase == index && s.status == MissionStatus::kRunning)) {
      if (tick > 0) satisfy(last, o);
      step();
      ASSERT_NE(s.status, MissionStatus::kFailed) << "failed in phase " << s.phase << " at tick " << tick;
    }
  }
  const MissionEvent* find(MissionEventKind kind, MissionReason reason) const {
    for (const auto& e : events)
      if (e.kind == kind && e.reason == reason) return &e;
    return nullptr;
  }
};

TEST(MissionObservationPause, TheDefaultsLimitTheAgeOfTheObservationsTheObjectAndDoorPhasesNeed) {
  const Mission m = staleMission();
  EXPECT_EQ(m.phases[1].max_observation_age_ticks, 500u);  // phase_defaults.yaml: 0.5 s
  EXPECT_EQ(m.phases[2].max_observation_age_ticks, 500u);
  EXPECT_EQ(m.phases[8].max_observation_age_ticks, 500u);
  EXPECT_EQ(m.phases[3].max_observation_age_ticks, 0u);  // lift: the held object's pose is the arm's
  EXPECT_EQ(m.phases[4].max_observation_age_ticks, 0u);
}

// Approach: the box's observation goes stale at entry + 100 and the walk stops
// (stand still, timers held); fresh again at entry + 1100 the approach resumes,
// re-aimed at where the box is now seen, and the mission succeeds.
TEST(MissionObservationPause, ApproachPausesWhileTheObjectIsStaleAndResumesReaimed) {
  const Mission m = staleMission();
  Timeline t(m);
  t.runToPhase(1);
  const std::uint64_t entry = t.s.phase_entry_tick;
  const PlanarPose goal_at_entry = t.s.walk_goal;
  t.o.pose_reached = false;
  while (t.tick < entry + 100) {
    EXPECT_FALSE(t.step().paused);
  }
  t.o.objects[0].age_ticks = 501;  // older than max_observation_age_s = 0.5 s
  t.o.objects[0].position_m.y() += 0.2;  // (what the next capture will show)
  while (t.tick < entry + 1100) {
    const PhaseRequest& r = t.step();
    ASSERT_TRUE(r.paused);
    EXPECT_TRUE(r.observation_paused);
    EXPECT_EQ(r.locomotion, MotionRequest::kStand);
    EXPECT_TRUE(r.velocity.isZero());
    EXPECT_EQ(r.status, MissionStatus::kRunning);
  }
  EXPECT_EQ(t.s.phase_active_ticks, 99u);  // held while paused
  const MissionEvent* paused = t.find(MissionEventKind::kPaused, MissionReason::kObservationStale);
  ASSERT_NE(paused, nullptr);
  EXPECT_EQ(paused->tick, entry + 100);
  EXPECT_EQ(paused->phase, 1);
  t.o.objects[0].age_ticks = 40;  // a fresh capture
  const PhaseRequest& r = t.step();
  EXPECT_FALSE(r.paused);
  EXPECT_EQ(r.locomotion, MotionRequest::kWalkToPose);
  const MissionEvent* resumed = t.find(MissionEventKind::kResumed, MissionReason::kObservationFresh);
  ASSERT_NE(resumed, nullptr);
  EXPECT_EQ(resumed->tick, entry + 1100);
  EXPECT_GT(t.s.walk_goal.y_m - goal_at_entry.y_m, 0.1);  // re-aimed at the box where it is seen now
  t.runToPhase(3);  // the approach, then the grasp at the box where it is now
  ASSERT_GE(t.s.outcomes.size(), 3u);
  EXPECT_EQ(t.s.outcomes[1].outcome, PhaseOutcome::kSucceeded);
  EXPECT_EQ(t.s.outcomes[2].outcome, PhaseOutcome::kSucceeded);
}

TEST(MissionObservationPause, AnObservationAsOldAsTheLimitIsStillUsed) {
  const Mission m = staleMission();
  Timeline t(m);
  t.runToPhase(1);
  t.o.pose_reached = false;
  t.o.objects[0].age_ticks = 500;
  EXPECT_FALSE(t.step().paused);
  t.o.objects[0].age_ticks = 501;
  EXPECT_TRUE(t.step().paused);
}

// A pause as long as the phase's timeout (2 s) fails the phase: observation_lost, stand still.
TEST(MissionObservationPause, APauseAsLongAsTheTimeoutFailsWithObservationLost) {
  const Mission m = staleMission();
  Timeline t(m);
  t.runToPhase(2);  // grasp
  const std::uint64_t entry = t.s.phase_entry_tick;
  t.o.objects[0].seen = false;  // lost from the phase's first tick on
  while (t.tick < 100000 && t.s.status == MissionStatus::kRunning) t.step();
  ASSERT_EQ(t.s.status, MissionStatus::kFailed);
  const MissionEvent* paused = t.find(MissionEventKind::kPaused, MissionReason::kObservationStale);
  const MissionEvent* failed = t.find(MissionEventKind::kPhaseFailed, MissionReason::kObservationLost);
  ASSERT_NE(paused, nullptr);
  ASSERT_NE(failed, nullptr);
  EXPECT_EQ(paused->tick, entry + 1);
  EXPECT_EQ(failed->tick, paused->tick + m.phases[2].timeout_ticks);
  EXPECT_EQ(failed->phase, 2);
  EXPECT_EQ(t.last.safe_stop, SafeStopKind::kStandStill);
  EXPECT_FALSE(t.last.observation_paused);
  ASSERT_EQ(t.s.outcomes.size(), 3u);
  EXPECT_EQ(t.s.outcomes[2].reason, MissionReason::kObservationLost);
  EXPECT_NE(t.find(MissionEventKind::kSafeStop, MissionReason::kObservationLost), nullptr);
}

// Lift, carry, place: the held object is not seen (occluded, or the camera lost):
// its pose is the arm's and nothing pauses.
TEST(MissionObservationPause, AHeldObjectNeverPauses) {
  const Mission m = staleMission();
  Timeline t(m);
  t.runToPhase(3);
  t.o.objects[0].seen = false;
  t.o.objects[0].age_ticks = 100000;
  while (t.tick < 100000 && t.s.status == MissionStatus::kRunning && t.s.phase < 7) {
    satisfy(t.last, t.o);
    EXPECT_FALSE(t.step().paused) << "phase " << t.s.phase;
  }
  EXPECT_EQ(t.s.phase, 7);  // lift, carry, place and release done without the camera
  EXPECT_EQ(t.find(MissionEventKind::kPaused, MissionReason::kObservationStale), nullptr);
}

// open_door: a stale door pauses the reach; closing on the lever (timed on the gripper) does not pause.
TEST(MissionObservationPause, OpenDoorPausesOnAStaleDoorExceptWhileClosingOnTheLever) {
  const Mission m = staleMission();
  Timeline t(m);
  t.runToPhase(8);
  ASSERT_EQ(t.s.sub_phase, SubPhase::kReach);
  t.o.door_age_ticks = 800;
  EXPECT_TRUE(t.step().paused);
  t.o.door_age_ticks = 30;
  EXPECT_FALSE(t.step().paused);
  satisfy(t.last, t.o);  // at the lever: close
  t.step();
  ASSERT_EQ(t.s.sub_phase, SubPhase::kClose);
  t.o.door_seen = false;
  const PhaseRequest& r = t.step();
  EXPECT_FALSE(r.paused);
  EXPECT_EQ(r.gripper, MissionGripper::kClose);
}

TEST(MissionObservationPause, ALimitOfZeroNeverPauses) {
  const Mission m = staleMission({"phases.1.max_observation_age_s=0"});
  Timeline t(m);
  t.runToPhase(1);
  t.o.pose_reached = false;
  t.o.objects[0].seen = false;
  for (int i = 0; i < 3000 && t.s.status == MissionStatus::kRunning; ++i) EXPECT_FALSE(t.step().paused);
  EXPECT_EQ(t.s.stop_reason, MissionReason::kTimeout);  // the phase's own timeout, as before
}

// An operator pause on top of a stale-observation pause: both hold; the
// observation's pause does not count while the operator pauses.
TEST(MissionObservationPause, TheOperatorPauseComesFirst) {
  const Mission m = staleMission();
  Timeline t(m);
  t.runToPhase(1);
  t.o.pose_reached = false;
  t.o.objects[0].age_ticks = 1000;
  t.step();
  ASSERT_TRUE(t.s.observation_paused);
  t.o.operator_pause = true;
  for (int i = 0; i < 5000; ++i) EXPECT_TRUE(t.step().paused);
  EXPECT_EQ(t.s.status, MissionStatus::kRunning);  // 5 s > the 2 s timeout: the operator's pause held it
  t.o.operator_pause = false;
  t.o.objects[0].age_ticks = 0;
  EXPECT_FALSE(t.step().paused);
  EXPECT_NE(t.find(MissionEventKind::kResumed, MissionReason::kObservationFresh), nullptr);
}

}  // namespace
}  // namespace locoman
