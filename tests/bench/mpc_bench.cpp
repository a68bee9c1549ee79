// BM_MpcSolve/<solver>/<stance feet>: ConvexMpc::solve (QP build + solve) on
// the same seeded problems for every solver (tests/unit/mpc_test_problems.hpp):
// 16 problems per case, cycled, half of them with an 80 N load at the gripper,
// disturbed states so that friction and force bounds are active. For the
// slow solvers run with --benchmark_min_time=2 so that every problem is hit.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <chrono>
#include <vector>

#include "../unit/mpc_test_problems.hpp"
#include "locoman/config/robot_config.hpp"
#include "locoman/mpc/condensed_qp.hpp"
#include "locoman/mpc/convex_mpc.hpp"

namespace locoman {
namespace {

const RobotModel& benchModel() {
  static const RobotModel model(loadRobotConfig("config/robot/aliengo.yaml"));
  return model;
}

std::vector<MpcInput> benchProblems(const MpcConfig& cfg, int stance_feet) {
  std::vector<MpcInput> v;
  for (int i = 0; i < 16; ++i) {
    test::MpcScenarioOptions opt;
    opt.stance_feet = stance_feet;
    opt.heavy_load = (i % 2 == 1);
    opt.severity = 0.5 + 0.1 * i;
    v.push_back(test::makeMpcScenario(benchModel(), cfg, 500 + i, opt));
  }
  return v;
}

void mpcSolve(benchmark::State& state, QpSolverKind kind, int stance_feet) {
  MpcConfig cfg = loadMpcConfig("config/controller/mpc.yaml");
  cfg.solver = kind;
  cfg.mu = 0.4;  // more friction rows active
  ConvexMpc mpc(benchModel(), cfg);
  const std::vector<MpcInput> problems = benchProblems(cfg, stance_feet);
  MpcOutput out;
  std::size_t i = 0;
  long iterations = 0, failures = 0, solves = 0;
  for (auto _ : state) {
    const bool ok = mpc.solve(problems[i], out);
    benchmark::DoNotOptimize(out.foot_force_world_n[0]);
    iterations += out.iterations;
    failures += ok ? 0 : 1;
    ++solves;
    i = (i + 1) % problems.size();
  }
  state.counters["qp_iters"] = static_cast<double>(iterations) / static_cast<double>(std::max(1L, solves));
  state.counters["failures"] = static_cast<double>(failures);
  state.counters["vars"] = out.stance_variables;
}

// The 60 problems of the Ipopt cross-check (tests/unit/qp_solver_test.cpp,
// same seeds and options, mu 0.35 on a third), cycled: up to about 50 binding
// rows, so this shows how the active set's cost grows with them. max_us is the
// slowest single build + solve (wall clock, measured here in the benchmark).
void mpcSolveSuite(benchmark::State& state, QpSolverKind kind) {
  MpcConfig base = loadMpcConfig("config/controller/mpc.yaml");
  base.solver = kind;
  MpcConfig low = base;
  low.mu = 0.35;
  MpcConfig high = base;
  high.mu = 0.6;
  ConvexMpc mpc_low(benchModel(), low), mpc_high(benchModel(), high);
  std::vector<MpcInput> problems;
  for (int i = 0; i < 60; ++i) {
    test::MpcScenarioOptions opt;
    opt.stance_feet = (i % 2 == 0) ? 4 : 2;
    opt.heavy_load = (i % 4 == 1 || i % 4 == 2);
    opt.severity = 0.5 + 1.5 * ((i * 37) % 11) / 10.0;
    problems.push_back(test::makeMpcScenario(benchModel(), i % 3 == 0 ? low : high, 1000 + i, opt));
  }
  MpcOutput out;
  std::size_t i = 0;
  long iterations = 0, failures = 0, solves = 0;
  double max_us = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const bool ok = (i % 3 == 0 ? mpc_low : mpc_high).solve(problems[i], out);
    const auto t1 = std::chrono::steady_clock::now();
    max_us = std::max(max_us, std::chrono::duration<double, std::micro>(t1 - t0).count());
    benchmark::DoNotOptimize(out.foot_force_world_n[0]);
    iterations += out.iterations;
    failures += ok ? 0 : 1;
    ++solves;
    i = (i + 1) % problems.size();
  }
  state.counters["qp_iters"] = static_cast<double>(iterations) / static_cast<double>(std::max(1L, solves));
  state.counters["failures"] = static_cast<double>(failures);
  state.counters["max_us"] = max_us;
}

// The QP build alone (model, discretisation, condensing, constraints).
void mpcBuild(benchmark::State& state, int stance_feet, bool dense) {
  MpcConfig cfg = loadMpcConfig("config/controller/mpc.yaml");
  CondensedQp qp(benchModel(), cfg);
  const std::vector<MpcInput> problems = benchProblems(cfg, stance_feet);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(qp.build(problems[i], dense));
    i = (i + 1) % problems.size();
  }
}

// The loco-manipulation MPC's two forms of f_m (eq:fm_constr) on the same 16
// problems, every one with a planned force at the gripper (80 N plus a
// time-varying part): `decision` (3 more variables per step and equality
// rows, the paper's form) against `known_input` (eliminated).
void mpcFmForm(benchmark::State& state, ManipulationForceForm form, int stance_feet) {
  MpcConfig cfg = loadMpcConfig("config/controller/mpc.yaml");
  cfg.manipulation_force = form;
  cfg.mu = 0.4;
  ConvexMpc mpc(benchModel(), cfg);
  std::vector<MpcInput> problems;
  for (int i = 0; i < 16; ++i) {
    test::MpcScenarioOptions opt;
    opt.stance_feet = stance_feet;
    opt.heavy_load = true;
    opt.severity = 0.5 + 0.1 * i;
    MpcInput in = test::makeMpcScenario(benchModel(), cfg, 700 + i, opt);
    for (int k = 0; k < cfg.horizon; ++k) in.manipulation_force_world_n[k] += Vec3(2.0, -1.0, -10.0 * std::sin(0.5 * k));
    problems.push_back(in);
  }
  MpcOutput out;
  std::size_t i = 0;
  long iterations = 0, failures = 0, solves = 0;
  for (auto _ : state) {
    const bool ok = mpc.solve(problems[i], out);
    benchmark::DoNotOptimize(out.foot_force_world_n[0]);
    iterations += out.iterations;
    failures += ok ? 0 : 1;
    ++solves;
    i = (i + 1) % problems.size();
  }
  state.counters["qp_iters"] = static_cast<double>(iterations) / static_cast<double>(std::max(1L, solves));
  state.counters["failures"] = static_cast<double>(failures);
  state.counters["vars"] = out.stance_variables;
}

const bool kRegistered = [] {
  for (ManipulationForceForm form : {ManipulationForceForm::kDecision, ManipulationForceForm::kKnownInput})
    for (int feet : {4, 2})
      benchmark::RegisterBenchmark(
          (std::string("BM_MpcFmForm/") + manipulationForceFormName(form) + "/" + std::to_string(feet)).c_str(),
          [form, feet](benchmark::State& s) { mpcFmForm(s, form, feet); })
          ->Unit(benchmark::kMicrosecond);
  for (int feet : {4, 2}) {
    benchmark::RegisterBenchmark(("BM_MpcBuild/factored/" + std::to_string(feet)).c_str(),
                                 [feet](benchmark::State& s) { mpcBuild(s, feet, false); })
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("BM_MpcBuild/dense/" + std::to_string(feet)).c_str(),
                                 [feet](benchmark::State& s) { mpcBuild(s, feet, true); })
        ->Unit(benchmark::kMicrosecond);
  }
  for (QpSolverKind kind : {QpSolverKind::kOwn, QpSolverKind::kOwnActiveSet})
    benchmark::RegisterBenchmark((std::string("BM_MpcSolveSuite/") + qpSolverKindName(kind)).c_str(),
                                 [kind](benchmark::State& s) { mpcSolveSuite(s, kind); })
        ->Unit(benchmark::kMicrosecond);
  for (QpSolverKind kind : {QpSolverKind::kOwn, QpSolverKind::kOwnActiveSet, QpSolverKind::kAlglib, QpSolverKind::kIpopt})
    for (int feet : {4, 2}) {
      const std::string name = std::string("BM_MpcSolve/") + qpSolverKindName(kind) + "/" + std::to_string(feet);
      auto* b = benchmark::RegisterBenchmark(name.c_str(), [kind, feet](benchmark::State& s) { mpcSolve(s, kind, feet); });
      b->Unit(benchmark::kMicrosecond);
    }
  return true;
}();

}  // namespace
}  // namespace locoman
