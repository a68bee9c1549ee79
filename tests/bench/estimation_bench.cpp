// BM_EstimatorUpdate/<filter>: one StateEstimator::update() (contact
// estimator, leg kinematics, the filter, health checks) of a robot trotting
// at 0.5 m/s (hand-built readings, support/estimation_synthetic.hpp), for
// the invariant EKF (0) and the linear KF (1). Target: <= 10 us per tick.

#include <benchmark/benchmark.h>

#include <vector>

#include "locoman/estimation/state_estimator.hpp"
#include "tests/support/estimation_synthetic.hpp"

namespace locoman {
namespace {

void BM_EstimatorUpdate(benchmark::State& state) {
  const auto filter = static_cast<EstimatorFilter>(state.range(0));
  test::SyntheticRobot robot;
  robot.trot = true;
  robot.velocity_mps = Vec3(0.5, 0.0, 0.0);
  robot.start();
  std::vector<EstimatorInput> inputs;
  for (int i = 0; i < 2000; ++i) inputs.push_back(robot.step());
  StateEstimator est(test::estimationConfig(filter), robot.model);
  est.reset(robot.readings());
  std::size_t k = 0;
  for (auto _ : state) {
    est.update(inputs[k]);
    benchmark::DoNotOptimize(est.estimate());
    k = (k + 1) % inputs.size();
  }
  state.SetLabel(enumNames(filter).nameOr(static_cast<int>(filter), "unknown"));
}
BENCHMARK(BM_EstimatorUpdate)->Arg(0)->Arg(1);

}  // namespace
}  // namespace locoman
