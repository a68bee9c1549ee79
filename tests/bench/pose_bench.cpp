// BM_PoseSolve/<form>/<start>: PoseOptimizer::solve over a 10-knot lift
// horizon (3 kg box, gripper rising 1 cm per knot). "warm" cycles through 8
// consecutive planning cycles of the lift (the target moves 4 mm per cycle)
// with the warm start of the previous cycle, as in the controller; "cold"
// drops the warm start before each solve (the IpoptApplication is reused).
// iters = Ipopt iterations per cycle (summed over the knot solves).
//
// BM_PoseSlice/<form>: the same warm cycles run in a Coroutine that yields
// after every Ipopt iteration (and between knot solves), resumed once per
// simulated tick; "all_points" also yields at every Hessian evaluation and
// every line-search trial point (PoseHookPoint). slices = resumes per cycle; slice_cpu_* = thread
// CPU time of one resume (median, p99, max), slice_wall_* = its wall time
// (measured here in the benchmark, not in the core).
//
// .../mumps: the same with MUMPS as Ipopt's linear solver instead of locoman's
// block LDL^T (pose/kkt_block_ldlt.hpp); .../posts: two frame posts beside
// the arm (20 collision rows per knot, as many as the door mission has).
//
// BM_KktFactorSolve/door_sized: one factorisation and one solve of the
// block LDL^T on a door-sized augmented system (650 rows).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <vector>

#include "locoman/config/robot_config.hpp"
#include "locoman/core/coroutine.hpp"
#include "locoman/pose/kkt_block_ldlt.hpp"
#include "locoman/pose/pose_optimizer.hpp"

namespace locoman {
namespace {

const RobotModel& benchModel() {
  static const RobotModel model(loadRobotConfig("config/robot/aliengo.yaml"));
  return model;
}

PoseInput liftCycle(int cycle, bool posts = false) {
  PoseInput in;
  if (posts) {  // two frame posts beside the arm: 20 collision rows per knot (the door mission's size)
    in.num_obstacles = 2;
    in.obstacles[0] = {0.45, 0.16, 0.04};
    in.obstacles[1] = {0.45, -0.16, 0.04};
  }
  in.num_knots = 10;
  in.com_offset_legs_body_m = Vec3(0.002, 0.0, -0.04);
  for (int k = 0; k < 10; ++k) {
    PoseKnotInput& c = in.knots[k];
    c.gripper_target_m = Vec3(0.55, 0.0, 0.004 * cycle + 0.01 * k);
    c.force_n = Vec3(0.0, 0.0, 3.0 * 9.81);
    c.com_height_ref_m = 0.34;
  }
  return in;
}

constexpr int kCycles = 8;

void poseSolve(benchmark::State& state, PoseSolveMode mode, bool warm, PoseLinearSolver linear, bool posts) {
  PoseConfig cfg = loadPoseConfig("config/controller/pose.yaml");
  cfg.solver.linear_solver = linear;
  PoseOptimizer opt(benchModel(), cfg);
  opt.setMode(mode);
  std::vector<PoseInput> cycles;
  for (int c = 0; c < kCycles; ++c) cycles.push_back(liftCycle(c, posts));
  opt.solve(cycles[0]);
  int i = 1;
  long iterations = 0, solves = 0, bad = 0;
  for (auto _ : state) {
    if (!warm) opt.resetWarmStart();
    const PosePlan& p = opt.solve(cycles[i]);
    benchmark::DoNotOptimize(p.knots[0].com_position_m);
    iterations += p.iterations;
    bad += poseStatusGood(p.status) ? 0 : 1;
    ++solves;
    i = (i + 1) % kCycles;
    if (warm && i == 0) {
      // Wrap around without a jump back: restart the lift from a cold-but-solved state.
      state.PauseTiming();
      opt.resetWarmStart();
      opt.solve(cycles[0]);
      i = 1;
      state.ResumeTiming();
    }
  }
  state.counters["iters"] = static_cast<double>(iterations) / static_cast<double>(std::max(1L, solves));
  state.counters["failures"] = static_cast<double>(bad);
}

struct Body {
  PoseOptimizer* opt;
  const PoseInput* in;
  void operator()(Coroutine&) { opt->solve(*in); }
};
// CPU time of this thread: the compute of a slice, without the time other processes take the core.
double threadCpuUs() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e6 * static_cast<double>(t.tv_sec) + 1e-3 * static_cast<double>(t.tv_nsec);
}

void yieldAtIterations(void* ctx, const PoseIterationInfo& info) {
  if (info.point == PoseHookPoint::kIterationEnd || info.point == PoseHookPoint::kBetweenSolves)
    static_cast<Coroutine*>(ctx)->yield();
}
void yieldEverywhere(void* ctx, const PoseIterationInfo&) { static_cast<Coroutine*>(ctx)->yield(); }

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

void poseSlice(benchmark::State& state, PoseSolveMode mode, bool everywhere) {
  PoseOptimizer opt(benchModel(), loadPoseConfig("config/controller/pose.yaml"));
  opt.setMode(mode);
  Coroutine co;
  opt.setIterationHook(everywhere ? &yieldEverywhere : &yieldAtIterations, &co);
  std::vector<PoseInput> cycles;
  for (int c = 0; c < kCycles; ++c) cycles.push_back(liftCycle(c));
  auto runCold = [&]() {
    opt.resetWarmStart();
    Body b0{&opt, &cycles[0]};
    co.start(b0);
    while (co.resume()) {
    }
  };
  runCold();
  int i = 1;
  std::vector<double> wall, cpu;
  wall.reserve(1 << 16);
  cpu.reserve(1 << 16);
  long cycles_run = 0;
  for (auto _ : state) {
    Body body{&opt, &cycles[i]};
    co.start(body);
    bool more = true;
    while (more) {
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = threadCpuUs();
      more = co.resume();
      cpu.push_back(threadCpuUs() - c0);
      wall.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
    }
    ++cycles_run;
    i = (i + 1) % kCycles;
    if (i == 0) {
      state.PauseTiming();
      runCold();
      i = 1;
      state.ResumeTiming();
    }
  }
  state.counters["slices"] = static_cast<double>(cpu.size()) / static_cast<double>(std::max(1L, cycles_run));
  state.counters["slice_cpu_med_us"] = percentile(cpu, 0.5);
  state.counters["slice_cpu_p99_us"] = percentile(cpu, 0.99);
  state.counters["slice_cpu_max_us"] = percentile(cpu, 1.0);
  state.counters["slice_wall_med_us"] = percentile(wall, 0.5);
  state.counters["slice_wall_p99_us"] = percentile(wall, 0.99);
}

}  // namespace

/// Ipopt's augmented system of a 10-knot pose NLP with the door's rows per
/// knot (10 variables, 7 equality rows, 24 inequality rows with their
/// slacks: 65 rows per knot), random values of the right signs.
void kktFactor(benchmark::State& state) {
  const int nx = 10, nc = 7, nd = 24, knots = 10, per = nx + nd + nc + nd;
  std::vector<int> r, c;
  std::vector<double> v;
  std::uint64_t seed = 1;
  auto rnd = [&seed] {  // deterministic, no <random> state in the timed loop
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(seed >> 11) / 9007199254740992.0 - 0.5;
  };
  auto add = [&](int i, int j, double x) {
    r.push_back(std::max(i, j));
    c.push_back(std::min(i, j));
    v.push_back(x);
  };
  for (int k = 0; k < knots; ++k) {
    const int x0 = k * per, s0 = x0 + nx, c0 = s0 + nd, d0 = c0 + nc;
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j <= i; ++j) add(x0 + i, x0 + j, i == j ? 2.0 + rnd() : 0.3 * rnd());
    for (int q = 0; q < nc; ++q)
      for (int j = 0; j < nx; ++j)
        if ((q + j) % 3 != 0) add(c0 + q, x0 + j, rnd());
    for (int q = 0; q < nd; ++q) {
      add(s0 + q, s0 + q, 1.0 + rnd());
      add(d0 + q, s0 + q, -1.0);
      for (int j = 0; j < nx; ++j)
        if ((q * 7 + j) % 4 == 0) add(d0 + q, x0 + j, rnd());
    }
  }
  kkt::KktSolver solver(knots * per, r, c);
  std::vector<double> rhs(static_cast<std::size_t>(knots * per), 1.0);
  kkt::FactorInfo f;
  for (auto _ : state) {
    f = solver.factor(v);
    solver.solve(rhs);
    benchmark::DoNotOptimize(rhs.data());
  }
  state.counters["n"] = knots * per;
  state.counters["dense_max"] = f.max_block;
  state.counters["leaf_pivots"] = f.leaf_pivots;
  state.counters["set_pivots"] = f.set_pivots;
}
BENCHMARK(kktFactor)->Name("BM_KktFactorSolve/door_sized")->Unit(benchmark::kMicrosecond);

constexpr PoseLinearSolver kOurs = PoseLinearSolver::kBlockLdlt;
constexpr PoseLinearSolver kMumps = PoseLinearSolver::kMumps;
BENCHMARK_CAPTURE(poseSolve, stacked_warm, PoseSolveMode::kStacked, true, kOurs, false)
    ->Name("BM_PoseSolve/stacked/warm")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(poseSolve, stacked_cold, PoseSolveMode::kStacked, false, kOurs, false)
    ->Name("BM_PoseSolve/stacked/cold")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(poseSolve, per_knot_warm, PoseSolveMode::kPerKnot, true, kOurs, false)
    ->Name("BM_PoseSolve/per_knot/warm")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(poseSolve, per_knot_cold, PoseSolveMode::kPerKnot, false, kOurs, false)
    ->Name("BM_PoseSolve/per_knot/cold")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(poseSolve, stacked_warm_mumps, PoseSolveMode::kStacked, true, kMumps, false)
    ->Name("BM_PoseSolve/stacked/warm/mumps")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(poseSolve, posts_warm, PoseSolveMode::kStacked, true, kOurs, true)
    ->Name("BM_PoseSolve/stacked/warm/posts")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(poseSolve, posts_warm_mumps, PoseSolveMode::kStacked, true, kMumps, true)
    ->Name("BM_PoseSolve/stacked/warm/posts/mumps")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(poseSlice, stacked, PoseSolveMode::kStacked, false)
    ->Name("BM_PoseSlice/stacked/iterations")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(poseSlice, stacked_all, PoseSolveMode::kStacked, true)
    ->Name("BM_PoseSlice/stacked/all_points")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(poseSlice, per_knot, PoseSolveMode::kPerKnot, false)
    ->Name("BM_PoseSlice/per_knot/iterations")->Unit(benchmark::kMicrosecond);

}  // namespace locoman
