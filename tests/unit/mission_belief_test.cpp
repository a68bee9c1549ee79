// What the controller believes vs what the world is (mission/belief.hpp): by default the belief is the
// world's numbers; the mission's `belief:` section and `--set belief.*` make them differ in either
// direction (the world or the belief moved, the other kept); bad belief paths are file:line:key
// problems; and the controller's pieces (planning job, held mass, grasp point, door model) follow the
// belief, not the world.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "locoman/manipulation/planning_job.hpp"
#include "locoman/mission/mission.hpp"
#include "locoman/runtime/door_motion.hpp"
#include "locoman/runtime/mission_belief.hpp"
#include "support/alloc_counter.hpp"
#include "support/manipulation_fixture.hpp"

namespace locoman {
namespace {

constexpr double kTick = 0.001;
const char* const kDefault = "config/missions/default.yaml";
const char* const kDoor = "config/missions/open_door.yaml";

Mission load(const char* path, const std::vector<std::string>& sets = {}) {
  return loadMission(path, parseConfigOverrides(sets), kTick);
}

std::vector<std::string> problemsOf(const char* path, const std::vector<std::string>& sets) {
  try {
    load(path, sets);
  } catch (const MissionError& e) {
    return e.problems();
  }
  return {};
}

void expectDoorModelEq(const DoorModelParams& a, const DoorModelParams& b) {
  EXPECT_EQ(a.enabled, b.enabled);
  EXPECT_EQ(a.hinge_position_m, b.hinge_position_m);
  EXPECT_EQ(a.hinge_axis, b.hinge_axis);
  EXPECT_EQ(a.closed_direction, b.closed_direction);
  EXPECT_EQ(a.width_m, b.width_m);
  EXPECT_EQ(a.thickness_m, b.thickness_m);
  EXPECT_EQ(a.mass_kg, b.mass_kg);
  EXPECT_EQ(a.bottom_clearance_m, b.bottom_clearance_m);
  EXPECT_EQ(a.open_limit_rad, b.open_limit_rad);
  EXPECT_EQ(a.damping_nms_per_rad, b.damping_nms_per_rad);
  EXPECT_EQ(a.spring_nm_per_rad, b.spring_nm_per_rad);
  EXPECT_EQ(a.coulomb_friction_nm, b.coulomb_friction_nm);
  EXPECT_EQ(a.handle_position_on_door_m, b.handle_position_on_door_m);
  EXPECT_EQ(a.handle_length_m, b.handle_length_m);
  EXPECT_EQ(a.handle_mass_kg, b.handle_mass_kg);
  EXPECT_EQ(a.handle_spring_nm_per_rad, b.handle_spring_nm_per_rad);
  EXPECT_EQ(a.handle_spring_preload_nm, b.handle_spring_preload_nm);
  EXPECT_EQ(a.handle_damping_nms_per_rad, b.handle_damping_nms_per_rad);
  EXPECT_EQ(a.handle_min_rad, b.handle_min_rad);
  EXPECT_EQ(a.handle_max_rad, b.handle_max_rad);
  EXPECT_EQ(a.latch_angle_rad, b.latch_angle_rad);
}

TEST(MissionBelief, ByDefaultTheBeliefIsTheWorld) {
  const Mission m = load(kDefault);
  ASSERT_EQ(m.belief.boxes.size(), m.world.boxes.size());
  for (std::size_t i = 0; i < m.world.boxes.size(); ++i) {
    EXPECT_EQ(m.belief.boxes[i].name, m.world.boxes[i].name);
    EXPECT_EQ(m.belief.boxes[i].mass_kg, m.world.boxes[i].mass_kg);
    EXPECT_EQ(m.belief.boxes[i].size_m, m.world.boxes[i].size_m);
    EXPECT_EQ(m.belief.boxes[i].grasp_point_m, m.world.boxes[i].grasp_point_m);
  }
  EXPECT_FALSE(m.belief.door.enabled);

  const Mission d = load(kDoor);
  ASSERT_TRUE(d.belief.door.enabled);
  EXPECT_EQ(d.belief.door.name, d.world.door.name);
  expectDoorModelEq(d.belief.door.model, doorModelFromWorld(d.world.door));
  EXPECT_EQ(d.belief.door.height_m, d.world.door.height_m);
  EXPECT_EQ(d.belief.door.frame_post_width_m, d.world.door.frame.post_width_m);
  EXPECT_EQ(d.belief.door.frame_depth_m, d.world.door.frame.depth_m);
  EXPECT_EQ(d.belief.door.frame_gap_m, d.world.door.frame.gap_m);
  // A world override moves the belief with it (every shipped sweep of world.* runs as before).
  const Mission heavy = load(kDefault, {"world.boxes.0.mass_kg=8"});
  EXPECT_EQ(heavy.belief.boxes[0].mass_kg, 8.0);
}

TEST(MissionBelief, TheWorldCanBeHeavierThanTheMissionSays) {
  // "The box is 30 % heavier than the mission says": the world's mass moves, the belief keeps 3 kg.
  const Mission m = load(kDefault, {"belief.boxes.box.mass_kg=3", "world.boxes.0.mass_kg=3.9"});
  EXPECT_EQ(m.world.boxes[0].mass_kg, 3.9);
  EXPECT_EQ(m.belief.boxes[0].mass_kg, 3.0);
  // The other numbers stay the world's.
  EXPECT_EQ(m.belief.boxes[0].size_m, m.world.boxes[0].size_m);
  EXPECT_EQ(m.belief.boxes[0].grasp_point_m, m.world.boxes[0].grasp_point_m);
}

TEST(MissionBelief, ARelativeMassErrorScalesTheWorldsMass) {
  const Mission m = load(kDefault, {"world.boxes.0.mass_kg=5", "belief.boxes.box.mass_scale=0.8"});
  EXPECT_EQ(m.world.boxes[0].mass_kg, 5.0);
  EXPECT_DOUBLE_EQ(m.belief.boxes[0].mass_kg, 4.0);
}

TEST(MissionBelief, SizeAndGraspPointCanDiffer) {
  const Mission m = load(kDefault, {"belief.boxes.box.size_m=[0.2, 0.2, 0.3]"});
  EXPECT_EQ(m.belief.boxes[0].size_m, Vec3(0.2, 0.2, 0.3));
  // The world's grasp point was the default (top-face centre): the believed one follows the believed size.
  EXPECT_EQ(m.belief.boxes[0].grasp_point_m, Vec3(0.0, 0.0, 0.15));
  EXPECT_EQ(m.world.boxes[0].size_m, Vec3(0.2, 0.2, 0.25));
  const Mission g = load(kDefault, {"belief.boxes.box.grasp_point_m=[0.05, 0, 0.125]"});
  EXPECT_EQ(g.belief.boxes[0].grasp_point_m, Vec3(0.05, 0.0, 0.125));
  EXPECT_EQ(g.world.boxes[0].grasp_point_m, Vec3(0.0, 0.0, 0.125));
}

TEST(MissionBelief, TheDoorsDynamicsCanDiffer) {
  const Mission m = load(kDoor, {"belief.door.damping_nms_per_rad=8", "belief.door.spring_nm_per_rad=20",
                                 "belief.door.coulomb_friction_nm=2", "belief.door.handle.spring_nm_per_rad=3",
                                 "belief.door.width_m=0.85"});
  EXPECT_EQ(m.belief.door.model.damping_nms_per_rad, 8.0);
  EXPECT_EQ(m.belief.door.model.spring_nm_per_rad, 20.0);
  EXPECT_EQ(m.belief.door.model.coulomb_friction_nm, 2.0);
  EXPECT_EQ(m.belief.door.model.handle_spring_nm_per_rad, 3.0);
  EXPECT_EQ(m.belief.door.model.width_m, 0.85);
  // The world's door is untouched.
  EXPECT_EQ(m.world.door.damping_nms_per_rad, 15.0);
  EXPECT_EQ(m.world.door.spring_nm_per_rad, 12.0);
  EXPECT_EQ(m.world.door.coulomb_friction_nm, 10.0);
  EXPECT_EQ(m.world.door.handle.spring_nm_per_rad, 1.5);
  EXPECT_EQ(m.world.door.width_m, load(kDoor).world.door.width_m);
  // The frame's obstacles are the believed door's.
  PoseInput pose;
  addDoorFrameObstacles(m.belief.door, pose);
  PoseInput world_pose;
  addDoorFrameObstacles(load(kDoor).belief.door, world_pose);
  ASSERT_EQ(pose.num_obstacles, 2);
  ASSERT_EQ(world_pose.num_obstacles, 2);
  EXPECT_EQ(pose.obstacles[0].x_m, world_pose.obstacles[0].x_m);  // the hinge-side post stays
  EXPECT_EQ(pose.obstacles[0].y_m, world_pose.obstacles[0].y_m);
  // the far post moved with the believed width
  EXPECT_NEAR(std::hypot(pose.obstacles[1].x_m - world_pose.obstacles[1].x_m,
                         pose.obstacles[1].y_m - world_pose.obstacles[1].y_m),
              load(kDoor).world.door.width_m - 0.85, 1e-9);
}

TEST(MissionBelief, BadBeliefPathsAreProblemsAtTheirKey) {
  const std::string src = std::string(kDefault);
  EXPECT_EQ(problemsOf(kDefault, {"belief.boxes.crate.mass_kg=1"}),
            std::vector<std::string>{src + " (--set belief.boxes.crate.mass_kg=1): key 'belief.boxes.crate': no object "
                                           "named 'crate' in the world (objects: box)"});
  EXPECT_EQ(problemsOf(kDefault, {"belief.boxes.box.mas_kg=1"}),
            std::vector<std::string>{src + " (--set belief.boxes.box.mas_kg=1): key 'belief.boxes.box.mas_kg': unknown key"});
  EXPECT_EQ(problemsOf(kDefault, {"belief.boxes.box.mass_kg=-1"}),
            std::vector<std::string>{src + " (--set belief.boxes.box.mass_kg=-1): key 'belief.boxes.box.mass_kg': value -1 "
                                           "out of range [0.001, 1000]"});
  const auto both = problemsOf(kDefault, {"belief.boxes.box.mass_kg=1", "belief.boxes.box.mass_scale=2"});
  ASSERT_EQ(both.size(), 1u);
  EXPECT_NE(both[0].find("key 'belief.boxes.box.mass_scale': give either 'mass_kg'"), std::string::npos) << both[0];
  const auto door = problemsOf(kDefault, {"belief.door.damping_nms_per_rad=1"});
  ASSERT_EQ(door.size(), 1u);
  EXPECT_NE(door[0].find("key 'belief.door': the world has no door"), std::string::npos) << door[0];
  const auto grasp = problemsOf(kDefault, {"belief.boxes.box.grasp_point_m=[0, 0, 0.5]"});
  ASSERT_EQ(grasp.size(), 1u);
  EXPECT_NE(grasp[0].find("key 'belief.boxes.box.grasp_point_m': the believed grasp point must lie within"),
            std::string::npos)
      << grasp[0];
  const auto top = problemsOf(kDefault, {"belief.box.mass_kg=1"});
  ASSERT_EQ(top.size(), 1u);
  EXPECT_NE(top[0].find("key 'belief.box': unknown key"), std::string::npos) << top[0];
}

TEST(MissionBelief, TheBeliefTravelsInTheMissionsStoredText) {
  // The run log's header stores the mission text with the overrides applied: a replay rebuilds the belief.
  const Mission m = load(kDefault, {"belief.boxes.box.mass_kg=2.5", "world.boxes.0.mass_kg=3.6"});
  ASSERT_FALSE(m.sources.empty());
  ASSERT_EQ(m.sources[0].role, "mission");
  const Mission again = loadMissionFromString(m.sources[0].text, kDefault, {}, kTick);
  EXPECT_EQ(again.belief.boxes[0].mass_kg, 2.5);
  EXPECT_EQ(again.world.boxes[0].mass_kg, 3.6);
}

TEST(MissionBelief, TheDefaultTurnTargetIsTheBelievedHandleStop) {
  // open_door.yaml gives handle_angle_rad; a mission without one aims at the believed stop.
  const Mission m = load(kDoor, {"belief.door.handle.limits_rad=[0.0, 0.5]"});
  EXPECT_EQ(m.belief.door.model.handle_max_rad, 0.5);
  EXPECT_EQ(m.world.door.handle.max_rad, 0.6);
}

TEST(MissionBelief, TheControllersPiecesFollowTheBeliefNotTheWorld) {
  test::ManipulationFixture f;
  f.mission = load(kDefault, {"belief.boxes.box.mass_kg=2", "world.boxes.0.mass_kg=6",
                              "belief.boxes.box.grasp_point_m=[0.05, 0, 0.125]"});
  const ManipulationSetup s = f.setup();
  const ManipulationContext ctx = f.standing(0.6);
  const MissionObservation obs = missionObservation(ctx, f.mission, true);
  PhaseRequest r;
  r.status = MissionStatus::kRunning;
  r.phase = 3;
  r.phase_kind = PhaseKind::kLift;
  r.arm = ArmMode::kLift;
  r.pose_optimization_active = true;
  r.object_planner_active = true;
  r.object = 0;
  r.stand_height_m = 0.38;
  r.lift_by_arm_angle = true;
  r.lift_arm_angle_rad = 0.1;
  r.lift_ticks = 2000;
  EXPECT_EQ(heldMass(f.mission, 0, r), 2.0);
  MotionStart motion;
  motion.tick = ctx.tick;
  motion.gripper_m = ctx.gripper_m;
  Vec3 correction = Vec3::Zero();
  PlanningJob job;
  makePlanningJob(s, ctx, obs, r, 0, motion, DoorMotionStart{}, correction, job);
  ASSERT_TRUE(job.has_task);
  ASSERT_EQ(job.task.kind, ObjectTaskKind::kLift);
  EXPECT_EQ(job.task.lift.mass_kg, 2.0);  // the planned force is for the believed 2 kg, not the world's 6
  EXPECT_EQ(job.pose.held_mass_kg, 2.0);
  // Reading the belief allocates nothing on the controller's path (it was built when the mission loaded).
  const long before = test::allocationCount();
  for (int i = 0; i < 100; ++i) makePlanningJob(s, ctx, obs, r, 0, motion, DoorMotionStart{}, correction, job);
  EXPECT_EQ(test::allocationCount(), before);
  // The tracker's grasp point is the believed one.
  const ObservationTrackerConfig oc = missionObservationConfig(f.mission, f.model);
  EXPECT_EQ(oc.objects[0].grasp_point_m, Vec3(0.05, 0.0, 0.125));
}

}  // namespace
}  // namespace locoman
