// BM_ObjectPlanner/<task>: ObjectPlanner::solve (model, condensing, QP build,
// own active-set solve) over the robot MPC's horizon (N = 10, dt = 0.05 s),
// cycling 8 task states along each motion; BM_FixedForcePlanner for the E3
// variant. Short runs: --benchmark_filter=BM_ObjectPlanner.

#include <benchmark/benchmark.h>

#include <vector>

#include "locoman/planner/object_planner.hpp"

namespace locoman {
namespace {

constexpr int kHorizon = 10;
constexpr double kDt = 0.05, kG = 9.81;

DoorModelParams benchDoor() {
  DoorModelParams d;
  d.enabled = true;
  d.hinge_position_m = Vec3(1.5, -0.45, 0.0);
  d.spring_nm_per_rad = 2.0;
  d.coulomb_friction_nm = 1.5;
  return d;
}

std::vector<ObjectTask> benchTasks(ObjectTaskKind kind) {
  std::vector<ObjectTask> v;
  for (int i = 0; i < 8; ++i) {
    ObjectTask t;
    t.kind = kind;
    const double s = i / 8.0;
    if (kind == ObjectTaskKind::kLift) {
      t.lift.mass_kg = 10.0;
      t.lift.start_position_world_m = Vec3(0.45, 0.0, 0.1);
      t.lift.target_height_m = 0.4;
      t.lift.lift_time_s = 0.5;
      t.lift.elapsed_s = 0.6 * s;
      t.lift.height_m = 0.1 + 0.3 * s;
      t.lift.velocity_mps = 0.3 * s;
    } else if (kind == ObjectTaskKind::kCarry) {
      t.carry.mass_kg = 8.0;
      t.carry.position_world_m = Vec3(0.4 + s, 0.0, 0.3);
      t.carry.velocity_world_mps = Vec3(0.3 * s, 0.0, 0.0);
      for (int k = 0; k < kHorizon; ++k) {
        const double tk = (k + 1) * kDt;
        t.carry.gripper_target_world_m[k] = t.carry.position_world_m + Vec3(0.3 * tk + 0.4 * tk * tk, 0.05 * tk, 0.0);
      }
    } else {
      t.door.phase = i % 2 ? DoorPhase::kPushDoor : DoorPhase::kTurnHandle;
      t.door.handle_angle_rad = 0.6 * s;
      t.door.door_angle_rad = i % 2 ? 0.1 + s : 0.0;
      t.door.door_rate_radps = 0.2;
      t.door.start_angle_rad = 0.0;
      t.door.target_angle_rad = i % 2 ? 1.2 : 0.65;
      t.door.motion_time_s = 2.0;
      t.door.elapsed_s = s;
    }
    v.push_back(t);
  }
  return v;
}

void plannerSolve(benchmark::State& state, ObjectTaskKind kind, bool fixed) {
  ObjectPlanner planner(loadPlannerConfig("config/controller/planner.yaml"), kHorizon, kDt, kG, benchDoor());
  FixedForcePlanner fixed_force(kHorizon, kDt, kG, benchDoor());
  ObjectPlanSource& source = fixed ? static_cast<ObjectPlanSource&>(fixed_force) : planner;
  const std::vector<ObjectTask> tasks = benchTasks(kind);
  ObjectPlan plan;
  std::size_t i = 0;
  long iterations = 0, failures = 0, solves = 0;
  for (auto _ : state) {
    const bool ok = source.solve(tasks[i], plan);
    benchmark::DoNotOptimize(plan.manipulation_force_world_n[0]);
    iterations += plan.iterations;
    failures += ok ? 0 : 1;
    ++solves;
    i = (i + 1) % tasks.size();
  }
  state.counters["qp_iters"] = static_cast<double>(iterations) / static_cast<double>(std::max(1L, solves));
  state.counters["failures"] = static_cast<double>(failures);
}

const bool kRegistered = [] {
  for (ObjectTaskKind kind : {ObjectTaskKind::kLift, ObjectTaskKind::kCarry, ObjectTaskKind::kDoor}) {
    benchmark::RegisterBenchmark((std::string("BM_ObjectPlanner/") + objectTaskKindName(kind)).c_str(),
                                 [kind](benchmark::State& s) { plannerSolve(s, kind, false); })
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark((std::string("BM_FixedForcePlanner/") + objectTaskKindName(kind)).c_str(),
                                 [kind](benchmark::State& s) { plannerSolve(s, kind, true); })
        ->Unit(benchmark::kMicrosecond);
  }
  return true;
}();

}  // namespace
}  // namespace locoman
