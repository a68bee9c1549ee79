// Compute per tick and per planning cycle of the mission controller in a
// real mission (the ODE plant around it, not timed): BM_WorstTick and
// BM_PlanningCycle. The controller's step is timed from outside with the
// monotonic clock, tick by tick, over a whole mission run.
//
//  - tick_*: controller step of one tick, on the monotonic clock (tick_cpu_*:
//    in the thread's CPU time, without preemption by other processes) (1 kHz low level + the slice of the
//    planning pipeline that tick runs + an MPC solve on solve ticks);
//  - cycle_*: the controller's compute summed over each planning period
//    (33 ticks) while the mission manipulates: planner + pose optimisation +
//    MPC solves + the 33 low-level ticks of that period (an upper bound of the
//    planning cycle's own cost).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#define LOCOMAN_BENCH_CALLGRIND 1
#endif

#include "locoman/mission/mission.hpp"
#include "locoman/manipulation/mission_controller.hpp"
#include "locoman/runtime/monotonic_clock.hpp"
#include "sim/scenario.hpp"

namespace {

using namespace locoman;

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

void missionCompute(benchmark::State& state, const char* mission_path, double max_seconds) {
  const LocomotionConfig loco = loadLocomotionConfig("config/controller/locomotion.yaml");
  const Mission mission = loadMission(mission_path, {}, loco.tick_s);
  const PlannerConfig planner = loadPlannerConfig("config/controller/planner.yaml");
  const PoseConfig pose = loadPoseConfig("config/controller/pose.yaml");
  const MissionControllerConfig mcc = loadMissionControllerConfig("config/controller/mission_controller.yaml");
  std::vector<double> ticks_us, cycles_us, ticks_cpu_us;
  for (auto _ : state) {
    sim::ScenarioDescription d;
    d.files.robot = mission.configs.robot;
    d.files.arm_driver = mission.configs.arm_driver;
    d.files.motor_dir = mission.configs.motor_dir;
    d.world = mission.world;
    d.locomotion = loco;
    d.mpc = loadMpcConfig(mission.configs.mpc);
    d.controller = sim::ScenarioController::kCustom;
    d.start = sim::ScenarioStart::kNominalStance;
    d.start_x_m = mission.world.robot_start.position_m.x();
    d.start_y_m = mission.world.robot_start.position_m.y();
    d.start_yaw_rad = mission.world.robot_start.yaw_rad;
    d.seconds = max_seconds;
    d.make_controller = [&](const RobotModel& m, const LocomotionConfig& l, const MpcConfig& c,
                            const ArmDriverConfig* a) -> std::unique_ptr<CoreController> {
      return std::make_unique<MissionController>(m, mission, l, c, a, planner, pose, mcc, MissionVariant::kLocoManip);
    };
    sim::Scenario s(d);
    auto& mc = static_cast<MissionController&>(*s.coreController());
    IoBackend& backend = s.plant().backend();
    CycleInput in;
    CycleOutput out;
    // LOCOMAN_BENCH_TRACE=<us>: print every tick above that compute (what ran in it).
    const char* trace = std::getenv("LOCOMAN_BENCH_TRACE");
    const double trace_us = trace != nullptr ? std::atof(trace) : 0.0;
    // LOCOMAN_BENCH_TICKS=<file>: one line per tick (tick, CPU us, wall us, phase, sub-phase, pipeline
    // busy, slices of the latest cycle, MPC solves so far), so
    // that the per-tick minimum over several runs (same work in every run: the controller is deterministic)
    // names the worst tick without the machine's load (tests/bench/worst_tick.py).
    const char* ticks_path = std::getenv("LOCOMAN_BENCH_TICKS");
    std::FILE* ticks_file = ticks_path != nullptr ? std::fopen(ticks_path, "w") : nullptr;
    // LOCOMAN_BENCH_CALLGRIND_TICK=<tick>[-<last>]: under callgrind (--collect-atstart=no), collect the
    // controller step of those ticks only, one profile per tick (CALLGRIND_DUMP_STATS): instruction
    // counts per tick, whatever the load.
    const char* cg_tick = std::getenv("LOCOMAN_BENCH_CALLGRIND_TICK");
    const long long callgrind_first = cg_tick != nullptr ? std::atoll(cg_tick) : -1;
    const char* cg_dash = cg_tick != nullptr ? std::strchr(cg_tick, '-') : nullptr;
    const long long callgrind_last = cg_dash != nullptr ? std::atoll(cg_dash + 1) : callgrind_first;
    double period_sum = 0.0;
    int period_ticks = 0;
    for (std::uint64_t t = 0; t < s.ticks(); ++t) {
      if (!backend.read(t, in)) break;
#ifdef LOCOMAN_BENCH_CALLGRIND
      const bool profiled = static_cast<long long>(t) >= callgrind_first && static_cast<long long>(t) <= callgrind_last;
      if (profiled) CALLGRIND_TOGGLE_COLLECT;
#endif
      const std::int64_t t0 = monotonicClockNs(), c0 = threadCpuTimeNs();
      mc.step(in, out);
      const double us = static_cast<double>(monotonicClockNs() - t0) * 1e-3;
      ticks_cpu_us.push_back(static_cast<double>(threadCpuTimeNs() - c0) * 1e-3);
#ifdef LOCOMAN_BENCH_CALLGRIND
      if (profiled) {
        CALLGRIND_TOGGLE_COLLECT;
        CALLGRIND_DUMP_STATS;
      }
#endif
      if (ticks_file != nullptr)
        std::fprintf(ticks_file, "%llu %.2f %.2f %d %d %d %d %u\n", static_cast<unsigned long long>(t),
                     ticks_cpu_us.back(), us, out.diag.mission.phase, out.diag.mission.sub_phase,
                     mc.pipeline().busy() ? 1 : 0, out.diag.mission.planning_slices, out.diag.mpc.solves);
      backend.write(out);
      ticks_us.push_back(us);
      if (trace_us > 0.0 && us > trace_us)
        std::fprintf(stderr, "tick %llu: %.0f us, phase %d sub %d busy %d published %u slices %d solves %u\n",
                     static_cast<unsigned long long>(t), us, out.diag.mission.phase, out.diag.mission.sub_phase,
                     mc.pipeline().busy() ? 1 : 0, out.diag.mission.planning_published,
                     out.diag.mission.planning_slices, out.diag.mpc.solves);
      const bool manipulating = mc.pipeline().busy() || out.diag.mission.planning_published > 0;
      if (manipulating) {
        period_sum += us;
        if (++period_ticks == mcc.planning_period_ticks) {
          cycles_us.push_back(period_sum);
          period_sum = 0.0;
          period_ticks = 0;
        }
      }
      const MissionStatus st = mc.missionState().status;
      if (st == MissionStatus::kSucceeded || st == MissionStatus::kFailed) break;
    }
    if (ticks_file != nullptr) std::fclose(ticks_file);
  }
  state.counters["tick_p50_us"] = percentile(ticks_us, 0.5);
  state.counters["tick_p99_us"] = percentile(ticks_us, 0.99);
  state.counters["tick_max_us"] = ticks_us.empty() ? 0.0 : *std::max_element(ticks_us.begin(), ticks_us.end());
  state.counters["cycle_p50_us"] = percentile(cycles_us, 0.5);
  state.counters["cycle_p99_us"] = percentile(cycles_us, 0.99);
  state.counters["cycle_max_us"] = cycles_us.empty() ? 0.0 : *std::max_element(cycles_us.begin(), cycles_us.end());
  // The same ticks in the thread's CPU time: without the time the scheduler gave to other processes.
  state.counters["tick_cpu_p99_us"] = percentile(ticks_cpu_us, 0.99);
  state.counters["tick_cpu_max_us"] =
      ticks_cpu_us.empty() ? 0.0 : *std::max_element(ticks_cpu_us.begin(), ticks_cpu_us.end());
  state.counters["ticks"] = static_cast<double>(ticks_us.size());
}

void BM_WorstTick_Lift(benchmark::State& s) { missionCompute(s, "config/missions/experiments/e1_lift_3kg.yaml", 12.0); }
void BM_WorstTick_Door(benchmark::State& s) { missionCompute(s, "config/missions/open_door.yaml", 15.0); }
void BM_PlanningCycle_Default(benchmark::State& s) { missionCompute(s, "config/missions/default.yaml", 30.0); }

}  // namespace

BENCHMARK(BM_WorstTick_Lift)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_WorstTick_Door)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_PlanningCycle_Default)->Unit(benchmark::kMillisecond)->Iterations(1);
