// The mission state machine's motion bookkeeping (PhaseRequest::motion, motion_started) as a scripted
// timeline: stand, grasp (reach, close), lift to an arm angle, wait; every phase and sub-phase starts a
// motion from the observation of its first tick, a reach from the grasp point, the hold after a lift to
// an arm angle from where that angle puts the gripper.

#include <gtest/gtest.h>

#include <vector>

#include "locoman/mission/mission_state_machine.hpp"

namespace locoman {
namespace {

constexpr double kTick = 0.001;

const char* kMissionText = R"(name: motions
configs: {robot: r, locomotion: l, mpc: m, stand: s, arm_driver: a, motor_dir: d}
phase_defaults: config/missions/phase_defaults.yaml
world: config/world/default.yaml
phases:
  - {type: stand, height_m: 0.38, timeout_s: 2.0}                          # 0
  - {type: grasp, object: payload, timeout_s: 2.0}                         # 1
  - {type: lift, arm_angle_rad: -0.3, lift_time_s: 0.5, timeout_s: 2.0}    # 2
  - {type: wait, duration_s: 0.2, timeout_s: 2.0}                          # 3
)";

Mission motionMission() {
  const std::vector<std::string> sets = {
      "world.boxes=[{name: payload, mass_kg: 3.0, size_m: [0.2, 0.2, 0.25], position_m: [0.7, 0.0, 0.125], "
      "rpy_rad: [0, 0, 0], friction: 0.7}]"};
  return loadMissionFromString(kMissionText, "motions.yaml", parseConfigOverrides(sets), kTick);
}

struct MotionRun {
  Mission m = motionMission();
  MissionState s = initialMissionState(m);
  MissionObservation o;
  std::vector<PhaseRequest> requests;

  MotionRun() {
    o.base_position_m = Vec3(0.0, 0.0, 0.38);
    o.objects[0].position_m = m.world.boxes[0].position_m;
    o.gripper_position_m = Vec3(0.6, 0.0, 0.40);
    o.arm_q_rad = 0.2;
    o.lift_angle_gripper_m = Vec3(0.55, 0.0, 0.52);
  }

  /// Runs until the mission ends (or `max_ticks`); a perfect plant meets each request on the next tick.
  void run(int max_ticks = 6000) {
    for (int tick = 0; tick < max_ticks; ++tick) {
      const PhaseRequest r = update(m, static_cast<std::uint64_t>(tick), o, s);
      requests.push_back(r);
      if (r.status == MissionStatus::kSucceeded && requests.size() > 1 &&
          requests[requests.size() - 2].status == MissionStatus::kSucceeded)
        break;
      if (r.phase_kind == PhaseKind::kGrasp) {
        o.gripper_position_m = r.grasp_point_m;
        if (r.gripper == MissionGripper::kClose) {
          o.objects[0].attached = true;
          o.gripper_closed = true;
        }
      }
      if (r.phase_kind == PhaseKind::kLift) o.arm_q_rad = r.lift_arm_angle_rad;
      o.gripper_position_m.x() += 1e-4;  // the gripper drifts: each start takes the tick's value
    }
  }

  std::vector<std::size_t> starts() const {
    std::vector<std::size_t> t;
    for (std::size_t i = 0; i < requests.size(); ++i)
      if (requests[i].motion_started) t.push_back(i);
    return t;
  }
};

TEST(MissionMotionStart, EveryPhaseAndSubPhaseStartsAMotionOnItsFirstTick) {
  MotionRun run;
  run.run();
  ASSERT_EQ(run.requests.back().status, MissionStatus::kSucceeded);
  const std::vector<std::size_t> starts = run.starts();
  // stand, grasp reach, grasp close, lift, wait: five motions (the end holds the wait's task: none).
  ASSERT_EQ(starts.size(), 5u);
  EXPECT_EQ(starts[0], 0u);
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const PhaseRequest& r = run.requests[starts[k]];
    EXPECT_EQ(r.motion.tick, starts[k]) << k;
    if (k > 0) {
      const PhaseRequest& before = run.requests[starts[k] - 1];
      EXPECT_TRUE(r.phase != before.phase || r.sub_phase != before.sub_phase) << k;
    }
  }
  // Between starts the motion stays as it began.
  for (std::size_t i = 1; i < run.requests.size(); ++i)
    if (!run.requests[i].motion_started) {
      EXPECT_EQ(run.requests[i].motion.tick, run.requests[i - 1].motion.tick) << i;
      EXPECT_EQ(run.requests[i].motion.gripper_m, run.requests[i - 1].motion.gripper_m) << i;
    }
}

TEST(MissionMotionStart, WhereEachMotionStartsFrom) {
  MotionRun run;
  run.run();
  const std::vector<std::size_t> starts = run.starts();
  ASSERT_EQ(starts.size(), 5u);
  const PhaseRequest& reach = run.requests[starts[1]];
  ASSERT_EQ(reach.arm, ArmMode::kReach);
  EXPECT_EQ(reach.motion.gripper_m, reach.grasp_point_m);  // a reach starts at its target
  const PhaseRequest& lift = run.requests[starts[3]];
  ASSERT_EQ(lift.arm, ArmMode::kLift);
  ASSERT_TRUE(lift.lift_by_arm_angle);
  EXPECT_DOUBLE_EQ(lift.motion.arm_q_rad, 0.2);  // the arm angle the lift's profile starts from
  EXPECT_NE(lift.motion.gripper_m, run.o.lift_angle_gripper_m);
  const PhaseRequest& hold = run.requests[starts[4]];
  ASSERT_EQ(hold.arm, ArmMode::kCarry);
  // After a lift to an arm angle the object is held where that angle puts it.
  EXPECT_EQ(hold.motion.gripper_m, run.o.lift_angle_gripper_m);
}

TEST(MissionMotionStart, TheEndStartsAMotionOnlyWhenTheArmsTaskChanges) {
  // Without the wait the lift is the last phase: the post-mission hold carries the object (a new task).
  MotionRun run;
  run.m.phases.pop_back();
  run.s = initialMissionState(run.m);
  run.run();
  ASSERT_EQ(run.requests.back().status, MissionStatus::kSucceeded);
  const std::vector<std::size_t> starts = run.starts();
  ASSERT_EQ(starts.size(), 5u);
  const PhaseRequest& end = run.requests[starts[4]];
  EXPECT_EQ(end.status, MissionStatus::kSucceeded);
  EXPECT_EQ(end.arm, ArmMode::kCarry);
  EXPECT_EQ(end.motion.gripper_m, run.o.lift_angle_gripper_m);
}

}  // namespace
}  // namespace locoman
