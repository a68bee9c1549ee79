// The walking controller in the ODE simulator (SimBackend + CycleLoop): the
// physical outcomes (ground-truth trunk height, attitude, speeds) of standing,
// trotting in place, trotting forward, turning in place and a lateral push.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <memory>

#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/mpc/convex_mpc.hpp"
#include "locoman/runtime/cycle_loop.hpp"
#include "locoman/runtime/run_metrics.hpp"
#include "locoman/runtime/walk_controller.hpp"
#include "locoman/arm/arm_driver.hpp"
#include "sim/scenario.hpp"

namespace locoman {
namespace {

/// A walk run built by the scenario builder (plant, WalkController, arm over CAN).
struct WalkSim {
  std::unique_ptr<sim::Scenario> scenario;
  LocomotionConfig loco;
  WalkController* walk = nullptr;
  sim::World* world = nullptr;
  CycleLoop* loop = nullptr;

  /// `crouch`: start from the stand configuration's crouch instead of the nominal stance.
  WalkSim(GaitType gait, const OperatorCommand& command, bool crouch = false) {
    sim::ScenarioDescription d;
    d.controller = sim::ScenarioController::kWalk;
    d.walking_gait = gait;
    d.command = command;
    d.start = crouch ? sim::ScenarioStart::kCrouch : sim::ScenarioStart::kNominalStance;
    scenario = std::make_unique<sim::Scenario>(d);
    loco = scenario->locomotionConfig();
    walk = scenario->walkController();
    world = &scenario->world();
    loop = &scenario->loop();
  }
  /// Gait start + 1 s (the command ramp is over by then).
  std::uint64_t settledTick() const { return walk->walkStartTick() + 1000; }
  void run(std::uint64_t ticks) { ASSERT_TRUE(scenario->runTicks(ticks)); }
};

OperatorCommand cmd(double vx, double vy, double wz) {
  OperatorCommand c;
  c.vx_mps = vx;
  c.vy_mps = vy;
  c.yaw_rate_radps = wz;
  return c;
}

// Largest lateral (world y) base speed seen.
class LateralSpeedPeak : public CycleObserver {
 public:
  void onCycle(const CycleInput&, const SimTruth& truth, const CycleOutput&) override {
    peak = std::max(peak, std::abs(truth.base.velocity_mps.y()));
  }
  double peak = 0.0;
};

void expectUpright(const RunMetrics& m, double height_tol, double angle_tol) {
  EXPECT_FALSE(m.fell());
  EXPECT_LT(m.maxHeightError(), height_tol);
  EXPECT_LT(m.maxAbsRoll(), angle_tol);
  EXPECT_LT(m.maxAbsPitch(), angle_tol);
  EXPECT_EQ(m.mpcFailures(), 0u);
}

TEST(Walk, StandsTenSeconds) {
  WalkSim s(GaitType::kStand, cmd(0, 0, 0));
  RunMetrics m(s.walk->balanceStartTick() + 500, s.loco.start.default_height_m);
  s.loop->addObserver(&m);
  s.run(10000);
  expectUpright(m, 0.01, 0.02);
  const Vec3 p = s.world->sensors().base.position_m;
  EXPECT_LT(std::hypot(p.x(), p.y()), 0.02);
  EXPECT_GT(m.mpcSolves(), 250u);
  for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_TRUE(s.world->sensors().foot_contact[leg]) << leg;
}

TEST(Walk, TrotsInPlaceTenSeconds) {
  WalkSim s(GaitType::kTrot, cmd(0, 0, 0));
  RunMetrics m(s.settledTick(), s.loco.start.default_height_m);
  s.loop->addObserver(&m);
  s.run(s.walk->walkStartTick() + 10000);
  expectUpright(m, 0.03, 0.1);
  EXPECT_LT(std::abs(m.meanForwardSpeed()), 0.05);
  EXPECT_LT(std::abs(m.meanLateralSpeed()), 0.05);
  const Vec3 p = s.world->sensors().base.position_m;
  EXPECT_LT(std::hypot(p.x(), p.y()), 0.25);
  EXPECT_EQ(s.walk->gait().gait(), GaitType::kTrot);
}

TEST(Walk, TrotsForwardAtHalfMetrePerSecond) {
  WalkSim s(GaitType::kTrot, cmd(0.5, 0, 0));
  RunMetrics m(s.settledTick(), s.loco.start.default_height_m);
  s.loop->addObserver(&m);
  s.run(s.walk->walkStartTick() + 10000);
  expectUpright(m, 0.03, 0.1);
  EXPECT_NEAR(m.meanForwardSpeed(), 0.5, 0.075);
  EXPECT_LT(std::abs(m.meanLateralSpeed()), 0.05);
  // Travelled roughly 9 s x 0.5 m/s after the ramp; it went straight.
  const Vec3 p = s.world->sensors().base.position_m;
  EXPECT_GT(p.x(), 4.0);
  EXPECT_LT(std::abs(p.y()), 0.3);
  // The arm rode along over CAN: enabled, holding, no fault, no reply missed.
  const ArmDiagnostics& arm = s.loop->lastOutput().diag.arm;
  EXPECT_EQ(arm.state, static_cast<int>(ArmState::kEnabled));
  EXPECT_EQ(arm.fault_flags, 0u);
  EXPECT_EQ(arm.replies_missed, 0u);
  EXPECT_GT(arm.replies_ok, 10000u);
  EXPECT_NEAR(s.world->sensors().arm_q_rad, 0.0, 0.1);
}

TEST(Walk, TurnsInPlace) {
  WalkSim s(GaitType::kTrot, cmd(0, 0, 0.5));
  RunMetrics m(s.settledTick(), s.loco.start.default_height_m);
  s.loop->addObserver(&m);
  s.run(s.walk->walkStartTick() + 10000);
  expectUpright(m, 0.03, 0.1);
  EXPECT_NEAR(m.meanYawRate(), 0.5, 0.075);
  const Vec3 p = s.world->sensors().base.position_m;
  EXPECT_LT(std::hypot(p.x(), p.y()), 0.3);
}

TEST(Walk, RecoversFromLateralPush) {
  WalkSim s(GaitType::kTrot, cmd(0.3, 0, 0));
  const std::uint64_t push_tick = s.settledTick() + 1000;
  RunMetrics before(s.settledTick(), s.loco.start.default_height_m);
  s.loop->addObserver(&before);
  s.run(push_tick - s.loop->nextTick());
  // 60 N for 0.1 s at the trunk centre, to the left.
  s.world->applyExternalForce(Vec3(0.0, 60.0, 0.0), 100);
  const double y_push = s.world->sensors().base.position_m.y();
  RunMetrics after(push_tick, s.loco.start.default_height_m);
  RunMetrics recovered(push_tick + 2000, s.loco.start.default_height_m);
  LateralSpeedPeak peak;
  s.loop->addObserver(&after);
  s.loop->addObserver(&recovered);
  s.loop->addObserver(&peak);
  s.run(5000);
  // The push really moved the robot sideways (6 N s on 24.4 kg is 0.25 m/s),
  // it stayed up, and it walks on as before, back near its path.
  EXPECT_GT(peak.peak, 0.15);
  EXPECT_FALSE(after.fell());
  EXPECT_LT(after.maxAbsRoll(), 0.2);
  EXPECT_LT(after.maxHeightError(), 0.03);
  expectUpright(recovered, 0.03, 0.1);
  EXPECT_NEAR(recovered.meanForwardSpeed(), 0.3, 0.045);
  EXPECT_LT(std::abs(recovered.meanLateralSpeed()), 0.03);
  EXPECT_LT(std::abs(s.world->sensors().base.position_m.y() - y_push), 0.1);
}

TEST(Walk, StandsUpFromACrouchAndTrots) {
  WalkSim s(GaitType::kTrot, cmd(0.3, 0, 0), true);
  const double z0 = s.world->sensors().base.position_m.z();
  ASSERT_LT(z0, 0.2);
  RunMetrics m(s.settledTick(), s.loco.start.default_height_m);
  s.loop->addObserver(&m);
  s.run(s.settledTick() + 3000);
  expectUpright(m, 0.03, 0.1);
  EXPECT_NEAR(m.meanForwardSpeed(), 0.3, 0.045);
}

TEST(Walk, RunsAreBitIdentical) {
  std::string hash[2];
  for (int i = 0; i < 2; ++i) {
    WalkSim s(GaitType::kTrot, cmd(0.4, 0.1, 0.2));
    s.run(3000);
    hash[i] = s.world->stateHash();
  }
  EXPECT_EQ(hash[0], hash[1]);
}

}  // namespace
}  // namespace locoman
