// Full-plant snapshots (issue 2): SimPlant::snapshot()/restore() cover the ODE
// world, the virtual CAN bus, the simulated arm motor and the backend's
// operator command, so a stand run resumed from tick 3000 (same plant or a
// fresh one, the controller restored from a copy) ends in the same state as
// the uninterrupted run, also with bus faults active across the snapshot.
// The walking controller is not copyable (ConvexMpc owns its solver
// workspace); it is resumed from a copy of its State (CoreController::
// saveState / restoreState), or by re-running its recorded inputs, both
// checked here too.

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "locoman/arm/arm_driver.hpp"
#include "locoman/core/error.hpp"
#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/mpc/convex_mpc.hpp"
#include "locoman/runtime/cycle_loop.hpp"
#include "locoman/runtime/stand_controller.hpp"
#include "locoman/runtime/walk_controller.hpp"
#include "locoman/locomotion/locomotion_core.hpp"
#include "sim/scenario.hpp"

namespace locoman {
namespace {

// A controller snapshot is a copy for the stand controller (ArmDriver and all
// its members are values); the walk controller cannot be copied.
static_assert(std::is_copy_constructible_v<StandController>, "StandController must stay copyable (snapshots)");
static_assert(!std::is_copy_constructible_v<WalkController>,
              "WalkController became copyable: snapshot it by copy and update this test and docs/simulator.md");
static_assert(std::is_copy_constructible_v<CoreController::State>, "the core controller's state must be a value");

constexpr std::uint64_t kSnapTick = 3000;
constexpr std::uint64_t kEndTick = 6000;

/// The stand scenario's plant and controller, built by the scenario builder
/// (as runStandScenario does); driven here by loops of its own.
struct StandRig {
  sim::Scenario scenario{[] {
    sim::ScenarioDescription d;
    d.controller = sim::ScenarioController::kStand;
    return d;
  }()};
  sim::SimPlant& plant = scenario.plant();
  StandController& controller = *scenario.standController();
};

/// Runs ticks [first, last) with a new CycleLoop.
void run(sim::SimPlant& plant, Controller& controller, std::uint64_t first, std::uint64_t last) {
  LoopOptions o;
  o.first_tick = first;
  o.max_ticks = last - first;
  CycleLoop loop(plant.backend(), controller, o);
  EXPECT_EQ(loop.run().ticks, last - first);
}

/// Bus faults that are active across the snapshot tick: the replies to the
/// controller are dropped in sim ticks [2990, 3010), the controller's frames
/// reach the motor one bus tick late (so one sits in the delayed queue at the
/// snapshot) and the motor's replies are dropped at random (seeded generator,
/// its state mid-sequence at the snapshot).
void injectFaults(sim::CanArmPlant& arm) {
  CanEndpointFaults c;
  c.rx.drop_from_tick = sim::CanArmPlant::busTick(2990);
  c.rx.drop_until_tick = sim::CanArmPlant::busTick(3010);
  arm.bus().setFaults(sim::CanArmPlant::kControllerEndpoint, c);
  CanEndpointFaults m;
  m.rx.delay_ticks = 1;
  m.tx.drop_probability = 0.05;
  m.tx.seed = 1234;
  arm.bus().setFaults(sim::CanArmPlant::kMotorEndpoint, m);
}

constexpr std::uint64_t kFaultTick = 2000;

void checkResume(bool faults) {
  // Uninterrupted reference.
  StandRig ref;
  run(ref.plant, ref.controller, 0, kFaultTick);
  if (faults) injectFaults(ref.plant.arm());
  run(ref.plant, ref.controller, kFaultTick, kEndTick);
  const std::string hash_a = ref.plant.stateHash();
  const std::string world_a = ref.plant.world().stateHash();
  if (faults) {
    const auto& bus = ref.plant.arm().bus();
    EXPECT_GT(bus.faultCounters(sim::CanArmPlant::kControllerEndpoint).dropped, 0u);
    EXPECT_GT(bus.faultCounters(sim::CanArmPlant::kMotorEndpoint).delayed, 0u);
    EXPECT_GT(bus.faultCounters(sim::CanArmPlant::kMotorEndpoint).dropped, 0u);
  }

  // Second run: snapshot plant + copy controller at 3000, continue.
  StandRig b;
  run(b.plant, b.controller, 0, kFaultTick);
  if (faults) injectFaults(b.plant.arm());
  run(b.plant, b.controller, kFaultTick, kSnapTick);
  const sim::PlantSnapshot snap = b.plant.snapshot();
  const StandController saved(b.controller);
  const std::string hash_at_snap = b.plant.stateHash();
  EXPECT_EQ(snap.world.tick, kSnapTick);
  if (faults) {
    const auto& ctrl_ep = snap.arm.bus.endpoints[sim::CanArmPlant::kControllerEndpoint];
    const auto& motor_ep = snap.arm.bus.endpoints[sim::CanArmPlant::kMotorEndpoint];
    EXPECT_FALSE(motor_ep.delayed.empty());         // a late command is pending at the snapshot
    EXPECT_GT(ctrl_ep.fault_counters.dropped, 0u);  // inside the drop window
    EXPECT_GT(motor_ep.tx_matched, 0u);
  }
  run(b.plant, b.controller, kSnapTick, kEndTick);
  EXPECT_EQ(b.plant.stateHash(), hash_a);

  // Restore into the same plant, controller from the copy, new loop from 3000.
  b.plant.restore(snap);
  EXPECT_EQ(b.plant.stateHash(), hash_at_snap);
  {
    StandController resumed(saved);
    run(b.plant, resumed, kSnapTick, kEndTick);
  }
  EXPECT_EQ(b.plant.stateHash(), hash_a);

  // Restore into a fresh plant (never stepped, no faults configured).
  {
    sim::SimPlant fresh{sim::ScenarioFiles{}};
    fresh.restore(snap);
    EXPECT_EQ(fresh.stateHash(), hash_at_snap);
    StandController resumed(saved);
    run(fresh, resumed, kSnapTick, kEndTick);
    EXPECT_EQ(fresh.stateHash(), hash_a);
    EXPECT_EQ(fresh.world().stateHash(), world_a);
  }

  // What was broken before: the world snapshot alone does not resume the run
  // (the fresh motor is not in motor mode, the bus is at tick 0).
  {
    sim::SimPlant world_only{sim::ScenarioFiles{}};
    world_only.world().restore(snap.world);
    StandController resumed(saved);
    run(world_only, resumed, kSnapTick, kEndTick);
    EXPECT_NE(world_only.world().stateHash(), world_a);
  }
}

TEST(PlantSnapshot, StandResumesIdenticallyFromTick3000) { checkResume(false); }

TEST(PlantSnapshot, StandResumesIdenticallyWithBusFaultsAcrossTheSnapshot) { checkResume(true); }

TEST(PlantSnapshot, RestoreRejectsASnapshotOfAnotherShapeAndKeepsThePlant) {
  StandRig rig;
  run(rig.plant, rig.controller, 0, 200);
  const std::string before = rig.plant.stateHash();
  sim::PlantSnapshot bad = rig.plant.snapshot();
  bad.world.bodies.pop_back();
  EXPECT_THROW(rig.plant.restore(bad), Error);
  EXPECT_EQ(rig.plant.stateHash(), before);
  bad = rig.plant.snapshot();
  bad.arm.bus.endpoints.pop_back();
  EXPECT_THROW(rig.plant.restore(bad), Error);
  EXPECT_EQ(rig.plant.stateHash(), before);
}

TEST(PlantSnapshot, HashCoversTheArmPlantAndTheOperatorCommand) {
  StandRig rig;
  run(rig.plant, rig.controller, 0, 100);
  const std::string h = rig.plant.stateHash();
  const std::string world_h = rig.plant.world().stateHash();
  OperatorCommand c;
  c.vx_mps = 0.1;
  rig.plant.backend().setOperatorCommand(c);
  EXPECT_NE(rig.plant.stateHash(), h);
  EXPECT_EQ(rig.plant.snapshot().command.vx_mps, 0.1);
  rig.plant.backend().setOperatorCommand(OperatorCommand{});
  EXPECT_EQ(rig.plant.stateHash(), h);
  rig.plant.arm().bus().setState(sim::CanArmPlant::kMotorEndpoint, CanBusState::kErrorPassive);
  EXPECT_NE(rig.plant.stateHash(), h);
  EXPECT_EQ(rig.plant.world().stateHash(), world_h);  // World::stateHash is the world alone
}

/// Records every CycleInput (test-side; allocation here is fine).
class InputRecorder : public CycleObserver {
 public:
  void onCycle(const CycleInput& in, const SimTruth&, const CycleOutput&) override { inputs.push_back(in); }
  std::vector<CycleInput> inputs;
};

// The walk controller is resumed by re-running its inputs: a fresh controller
// fed the recorded inputs of ticks [0, K) is in the state the original had at
// K (it is a deterministic function of its inputs), and with the plant
// restored the run continues identically.
TEST(PlantSnapshot, WalkResumesByReplayingTheRecordedInputs) {
  constexpr std::uint64_t kSnap = 1500, kEnd = 2500;  // stand-up ends at 1000, then MPC balance
  sim::ScenarioDescription d;
  d.controller = sim::ScenarioController::kWalk;
  d.command.vx_mps = 0.2;
  const LocomotionConfig loco = loadLocomotionConfig(d.locomotion_file);
  const MpcConfig mpc = loadMpcConfig(d.mpc_file);
  const ArmDriverConfig arm = loadArmDriverConfig(d.files.arm_driver);

  sim::Scenario ref(d);
  run(ref.plant(), ref.controller(), 0, kEnd);
  const std::string hash_a = ref.plant().stateHash();

  sim::Scenario b(d);
  InputRecorder rec;
  {
    LoopOptions o;
    o.max_ticks = kSnap;
    CycleLoop loop(b.plant().backend(), b.controller(), o);
    loop.addObserver(&rec);
    loop.run();
  }
  const sim::PlantSnapshot snap = b.plant().snapshot();
  ASSERT_EQ(rec.inputs.size(), kSnap);
  run(b.plant(), b.controller(), kSnap, kEnd);
  EXPECT_EQ(b.plant().stateHash(), hash_a);

  // Fresh plant from the snapshot; fresh controller brought to tick kSnap by
  // its recorded inputs (the outputs are discarded: the plant already has them).
  sim::SimPlant c(d.files);
  c.restore(snap);
  WalkController replayed(c.model(), loco, mpc, &arm);
  CycleOutput scratch;
  for (const CycleInput& in : rec.inputs) replayed.step(in, scratch);
  run(c, replayed, kSnap, kEnd);
  EXPECT_EQ(c.stateHash(), hash_a);
  EXPECT_EQ(c.world().stateHash(), ref.world().stateHash());

  // Without the replay the controller starts over (stand-up from tick kSnap) and the run differs.
  sim::SimPlant e(d.files);
  e.restore(snap);
  WalkController cold(e.model(), loco, mpc, &arm);
  run(e, cold, kSnap, kEnd);
  EXPECT_NE(e.stateHash(), hash_a);
}

// The step debugger's goto: plant snapshot + a copy of the controller's State,
// restored into a fresh plant and a fresh controller, continue bit for bit
// (trotting, with MPC solves, swings and the arm driver inside the window).
TEST(PlantSnapshot, WalkResumesFromACopyOfTheControllerState) {
  constexpr std::uint64_t kSnap = 2300, kEnd = 3300;  // goal phase (trot) from 1500
  sim::ScenarioDescription d;
  d.controller = sim::ScenarioController::kWalk;
  d.command.vx_mps = 0.3;
  d.command.yaw_rate_radps = 0.2;

  sim::Scenario ref(d);
  run(ref.plant(), ref.controller(), 0, kEnd);
  const std::string hash_a = ref.plant().stateHash();
  const std::uint64_t core_a = LocomotionCore::stateHash(ref.walkController()->core().state());

  sim::Scenario b(d);
  run(b.plant(), b.controller(), 0, kSnap);
  const sim::PlantSnapshot snap = b.plant().snapshot();
  const CoreController::State saved = b.walkController()->saveState();
  EXPECT_EQ(LocomotionCore::stateHash(saved.core), LocomotionCore::stateHash(b.walkController()->core().state()));
  ASSERT_EQ(b.walkController()->gait().gait(), GaitType::kTrot);

  sim::Scenario c(d);  // fresh plant and controller
  c.plant().restore(snap);
  c.walkController()->restoreState(saved);
  run(c.plant(), c.controller(), kSnap, kEnd);
  EXPECT_EQ(c.plant().stateHash(), hash_a);
  EXPECT_EQ(LocomotionCore::stateHash(c.walkController()->core().state()), core_a);

  // The state matters: a restored plant with the fresh controller's own state diverges.
  sim::Scenario e(d);
  e.plant().restore(snap);
  run(e.plant(), e.controller(), kSnap, kEnd);
  EXPECT_NE(e.plant().stateHash(), hash_a);
}

}  // namespace
}  // namespace locoman
