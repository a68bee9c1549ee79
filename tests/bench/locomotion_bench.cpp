// BM_LegControlTick: the walking controller's 1 kHz path without an MPC
// solve (gait update, command filter, footholds, swing trajectories, stance
// force mapping, swing PD, torque clamps) on a trotting robot.
// BM_WalkControllerTick: the full step() with its MPC solves amortised
// (about one solve per 33 ticks plus the contact-change solves).

#include <benchmark/benchmark.h>

#include <memory>

#include "support/standing_sensors.hpp"
#include "locoman/config/robot_config.hpp"
#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/mpc/convex_mpc.hpp"
#include "locoman/runtime/walk_controller.hpp"

namespace locoman {
namespace {

struct Setup {
  RobotModel model{loadRobotConfig("config/robot/aliengo.yaml")};
  LocomotionConfig loco;
  MpcConfig mpc = loadMpcConfig("config/controller/mpc.yaml");
  std::unique_ptr<WalkController> walk;
  CycleInput in;
  CycleOutput out;
  std::uint64_t tick = 0;

  Setup() {
    loco = loadLocomotionConfig("config/controller/locomotion.yaml");
    loco.start.stand_up_ticks = 0;
    loco.start.balance_ticks = 10;
    walk = std::make_unique<WalkController>(model, loco, mpc);
    for (int leg = 0; leg < kNumLegs; ++leg)
      for (int j = 0; j < kJointsPerLeg; ++j) in.q_rad[leg * 3 + j] = walk->standJoints(leg)[j];
    test::setStandingSensors(in, model);
    in.command.vx_mps = 0.5;
    // Into the trot with a plan in hand.
    for (int i = 0; i < 300; ++i) stepOnce();
  }
  void stepOnce() {
    in.tick = tick++;
    walk->step(in, out);
  }
};

void BM_LegControlTick(benchmark::State& state) {
  Setup s;
  s.walk->setSolvesSuppressed(true);
  for (auto _ : state) {
    s.stepOnce();
    benchmark::DoNotOptimize(s.out.joints[0].tau_ff_nm);
  }
}
BENCHMARK(BM_LegControlTick);

void BM_WalkControllerTick(benchmark::State& state) {
  Setup s;
  for (auto _ : state) {
    s.stepOnce();
    benchmark::DoNotOptimize(s.out.joints[0].tau_ff_nm);
  }
}
BENCHMARK(BM_WalkControllerTick);

}  // namespace
}  // namespace locoman
