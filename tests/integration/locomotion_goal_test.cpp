// The LocomotionGoal's fields act on the simulated robot (scenario builder,
// GoalController, arm over CAN): a body pitch and a height reference are
// tracked standing, walk-to-pose reaches a pose 1 m ahead and stops within
// tolerance, and the manipulation force of a held 3 kg box (gripper closed on
// the sim's box) keeps the height error smaller than the baseline MPC.

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "locoman/core/error.hpp"
#include "locoman/locomotion/locomotion_goal.hpp"
#include "locoman/runtime/core_controller.hpp"
#include "locoman/runtime/run_metrics.hpp"
#include "sim/scenario.hpp"

namespace locoman {
namespace {

/// Base-state extremes and final values from a tick on (test-side observer).
class Window : public CycleObserver {
 public:
  explicit Window(std::uint64_t from) : from_(from) {}
  void onCycle(const CycleInput& in, const SimTruth& truth, const CycleOutput& out) override {
    if (in.tick < from_) return;
    ++n;
    sum_pitch += truth.base.rpy_rad.y();
    sum_height += truth.base.position_m.z();
    max_abs_pitch = std::max(max_abs_pitch, std::abs(truth.base.rpy_rad.y()));
    last_in = in;
    last_truth = truth;
    last_out = out;
  }
  double meanPitch() const { return n ? sum_pitch / n : 0.0; }
  double meanHeight() const { return n ? sum_height / n : 0.0; }
  std::uint64_t n = 0;
  double sum_pitch = 0.0, sum_height = 0.0, max_abs_pitch = 0.0;
  CycleInput last_in;
  SimTruth last_truth;
  CycleOutput last_out;

 private:
  std::uint64_t from_;
};

struct GoalSim {
  std::unique_ptr<sim::Scenario> scenario;
  GoalController* ctrl = nullptr;

  explicit GoalSim(sim::ScenarioDescription d = {}) {
    d.controller = sim::ScenarioController::kGoal;
    scenario = std::make_unique<sim::Scenario>(d);
    ctrl = scenario->goalController();
  }
  /// Ticks at which the goal phase starts (stand-up + balance).
  std::uint64_t goalStart() const { return ctrl->walkStartTick(); }
  void run(std::uint64_t ticks) { ASSERT_TRUE(scenario->runTicks(ticks)); }
};

TEST(LocomotionGoal, BodyPitchReferenceIsTrackedStanding) {
  GoalSim s;
  LocomotionGoal goal;  // stand
  BodyReference ref;
  ref.height_m = s.scenario->locomotionConfig().start.default_height_m;
  ref.pitch_rad = 0.1;
  goal.setBodyReference(ref);
  s.ctrl->setGoal(goal);
  Window w(s.goalStart() + 2000);
  s.scenario->loop().addObserver(&w);
  s.run(s.goalStart() + 4000);
  EXPECT_NEAR(w.meanPitch(), 0.1, 0.02);
  EXPECT_NEAR(w.last_truth.base.rpy_rad.y(), 0.1, 0.02);
  EXPECT_LT(std::abs(w.last_truth.base.rpy_rad.x()), 0.01);
  EXPECT_EQ(w.last_out.diag.mpc.failures, 0u);
  EXPECT_EQ(w.last_out.diag.loco.stance_mask, 0xFu);
  // The default goal stays level.
  GoalSim level;
  Window wl(level.goalStart() + 2000);
  level.scenario->loop().addObserver(&wl);
  level.run(level.goalStart() + 4000);
  EXPECT_LT(std::abs(wl.meanPitch()), 0.01);
}

TEST(LocomotionGoal, HeightReferenceIsTracked) {
  for (double h : {0.33, 0.42}) {
    GoalSim s;
    LocomotionGoal goal;
    BodyReference ref;
    ref.height_m = h;
    goal.setBodyReference(ref);
    s.ctrl->setGoal(goal);
    Window w(s.goalStart() + 2000);
    s.scenario->loop().addObserver(&w);
    s.run(s.goalStart() + 4000);
    EXPECT_NEAR(w.meanHeight(), h, 0.01) << h;
    EXPECT_NEAR(w.last_truth.base.position_m.z(), h, 0.01) << h;
    EXPECT_LT(w.max_abs_pitch, 0.03) << h;
  }
}

TEST(LocomotionGoal, WalkToPoseReachesAPoseOneMetreAheadAndStops) {
  GoalSim s;
  LocomotionGoal goal;
  goal.mode = LocomotionMode::kWalkToPose;
  goal.pose.x_m = 1.0;
  goal.pose.y_m = 0.0;
  goal.pose.yaw_rad = 0.0;
  s.ctrl->setGoal(goal);
  std::uint64_t reached_tick = 0;
  const std::uint64_t end = s.goalStart() + 12000;
  while (s.scenario->loop().nextTick() < end) {
    s.run(1);
    if (!reached_tick && s.scenario->loop().lastOutput().diag.loco.goal_reached) reached_tick = s.scenario->loop().nextTick();
  }
  std::printf("reached at %.3f s after the goal phase began\n", (reached_tick - s.goalStart()) * 1e-3);
  ASSERT_GT(reached_tick, 0u) << "never reached; distance "
                              << s.scenario->loop().lastOutput().diag.loco.goal_distance_m;
  // It walked (trot) and stopped: stand gait, at rest, within tolerance.
  const SimTruth& in = s.scenario->loop().lastTruth();
  const CycleOutput& out = s.scenario->loop().lastOutput();
  EXPECT_EQ(s.ctrl->gait().gait(), GaitType::kStand);
  EXPECT_EQ(out.diag.loco.stance_mask, 0xFu);
  EXPECT_NEAR(in.base.position_m.x(), 1.0, goal.pose.position_tolerance_m);
  EXPECT_NEAR(in.base.position_m.y(), 0.0, goal.pose.position_tolerance_m);
  EXPECT_NEAR(in.base.rpy_rad.z(), 0.0, goal.pose.yaw_tolerance_rad);
  EXPECT_LT(in.base.velocity_mps.norm(), 0.02);
  EXPECT_EQ(out.diag.loco.goal_reached, 1u);
  EXPECT_EQ(out.diag.mpc.failures, 0u);
}

/// Stand beside the 3 kg box with the gripper on its grasp point, close the
/// gripper in the goal phase and lift the box with the arm; with or without
/// the box's weight as manipulation force.
struct LiftResult {
  double max_height_error_m = 0.0;
  double max_abs_pitch_rad = 0.0;
  bool attached = false;
  double box_lift_m = 0.0;
};

LiftResult liftBox(bool with_force) {
  sim::ScenarioDescription d;
  d.files.world = "config/world/box_3kg.yaml";
  d.arm_q_rad = 0.963;  // gripper at the box's grasp point (top-face centre at x = 0.5 m, z = 0.12 m)
  GoalSim s(d);
  const RobotModel& model = s.scenario->model();
  const double box_kg = s.scenario->world().worldConfig().boxes[0].mass_kg;
  const double link_m = model.config().arm.link_length_m;
  LocomotionGoal goal;
  goal.arm.hold = false;
  goal.arm.q_rad = 0.963;
  goal.arm.has_gains = true;
  goal.arm.kp_nm_per_rad = 150.0;
  goal.arm.kd_nms_per_rad = 3.0;
  s.ctrl->setGoal(goal);
  const std::uint64_t grasp = s.goalStart() + 500;
  s.run(grasp);
  const double box_z0 = s.scenario->world().sensors().boxes[0].state.position_m.z();
  // Close and lift to q = 0.5 (the box's weight on the arm: feed-forward at the gripper).
  s.ctrl->setGripper(GripperCommand::kClose);
  goal.arm.q_rad = 0.5;
  goal.arm.tau_ff_nm = -box_kg * model.gravity() * link_m * std::cos(goal.arm.q_rad);
  if (with_force) goal.setManipulationForce(Vec3(0.0, 0.0, -box_kg * model.gravity()));
  s.ctrl->setGoal(goal);
  RunMetrics m(grasp, s.scenario->locomotionConfig().start.default_height_m);
  s.scenario->loop().addObserver(&m);
  s.run(3000);
  LiftResult r;
  r.max_height_error_m = m.maxHeightError();
  r.max_abs_pitch_rad = m.maxAbsPitch();
  r.attached = s.scenario->world().sensors().boxes[0].attached;
  r.box_lift_m = s.scenario->world().sensors().boxes[0].state.position_m.z() - box_z0;
  EXPECT_FALSE(m.fell());
  EXPECT_EQ(m.mpcFailures(), 0u);
  EXPECT_EQ(s.scenario->loop().lastOutput().diag.loco.manipulation_force, with_force ? 1u : 0u);
  return r;
}

TEST(LocomotionGoal, ManipulationForceOfAHeldBoxKeepsTheHeightErrorSmaller) {
  const LiftResult base = liftBox(false);
  const LiftResult loco = liftBox(true);
  ASSERT_TRUE(base.attached);
  ASSERT_TRUE(loco.attached);
  EXPECT_GT(base.box_lift_m, 0.05);  // the box really left the ground
  EXPECT_GT(loco.box_lift_m, 0.05);
  std::printf("height error: baseline %.4f m, with f_m %.4f m; |pitch| %.4f / %.4f rad\n", base.max_height_error_m,
              loco.max_height_error_m, base.max_abs_pitch_rad, loco.max_abs_pitch_rad);
  EXPECT_LT(loco.max_height_error_m, base.max_height_error_m);
}

// A controller of the caller's own (kCustom), built by the scenario builder
// from the same configs: here a CoreController that stands at 0.34 m.
class LowStand final : public CoreController {
 public:
  using CoreController::CoreController;

 protected:
  void makeGoal(const EstimatedInput&, LocomotionGoal& goal, GripperCommand&) override { goal.height_m = 0.34; }
};

TEST(LocomotionGoal, ScenarioBuildsACustomCoreController) {
  sim::ScenarioDescription d;
  d.controller = sim::ScenarioController::kCustom;
  d.make_controller = [](const RobotModel& m, const LocomotionConfig& l, const MpcConfig& c,
                         const ArmDriverConfig* a) { return std::make_unique<LowStand>(m, l, c, a); };
  sim::Scenario s(d);
  ASSERT_NE(s.coreController(), nullptr);
  EXPECT_EQ(s.goalController(), nullptr);
  ASSERT_NE(s.coreController()->armDriver(), nullptr);
  ASSERT_TRUE(s.runTicks(s.coreController()->walkStartTick() + 2000));
  EXPECT_NEAR(s.world().sensors().base.position_m.z(), 0.34, 0.01);
  d.make_controller = nullptr;
  EXPECT_THROW(sim::Scenario{d}, Error);
}

}  // namespace
}  // namespace locoman
