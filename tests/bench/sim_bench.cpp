// Simulator cost: one 1 ms tick of the standing robot (torques in, ODE step,
// sensors out), through SimBackend as the controller loop uses it.

#include <benchmark/benchmark.h>

#include "sim/arm_plant.hpp"
#include "sim/sim_backend.hpp"

namespace {

using namespace locoman;

void runTicks(benchmark::State& state, Stepper stepper) {
  const RobotConfig robot = loadRobotConfig("config/robot/aliengo.yaml");
  WorldConfig wc = loadWorldConfig("config/world/default.yaml");
  wc.solver.stepper = stepper;
  sim::World world(robot, wc);
  LegJointArray q{};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    q[leg * 3 + 1] = 0.8;
    q[leg * 3 + 2] = -1.5;
  }
  BasePose pose;
  pose.position_m.z() = world.groundTouchHeight(q);
  world.setInitialPose(pose, q, 0.0);
  sim::HeldArmPlant arm(wc.held_arm, robot.arm.actuator.torque_limit_nm);
  sim::SimBackend backend(world, arm);
  CycleInput in;
  CycleOutput out;
  for (int i = 0; i < kNumLegJoints; ++i) {
    out.joints[i].q_des_rad = q[i];
    out.joints[i].kp_nm_per_rad = 120.0;
    out.joints[i].kd_nms_per_rad = 3.0;
  }
  std::uint64_t tick = 0;
  for (int i = 0; i < 500; ++i) {  // settle onto the feet first
    backend.read(tick++, in);
    backend.write(out);
  }
  for (auto _ : state) {
    backend.read(tick++, in);
    backend.write(out);
    benchmark::DoNotOptimize(in.imu.accel_mps2.z());
  }
  state.counters["base_z_m"] = world.sensors().base.position_m.z();
}

void BM_SimTick(benchmark::State& state) { runTicks(state, Stepper::kWorldStep); }
void BM_SimTickQuickStep(benchmark::State& state) { runTicks(state, Stepper::kQuickStep); }

}  // namespace

BENCHMARK(BM_SimTick)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SimTickQuickStep)->Unit(benchmark::kMicrosecond);
