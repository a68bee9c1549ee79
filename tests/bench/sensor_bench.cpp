// Sensor model cost: one SensorModel::measure() (IMU, encoders, foot force,
// latency, perception) per 1 ms tick, on a hand-built truth with two boxes
// and a door, for the two shipped profiles.

#include <benchmark/benchmark.h>

#include <cmath>

#include "sim/sensors/sensor_model.hpp"

namespace {

using namespace locoman;

sim::Sensors truthAt(std::uint64_t tick) {
  sim::Sensors s;
  const double t = static_cast<double>(tick) * 1e-3;
  for (int i = 0; i < kNumLegJoints; ++i) {
    s.q_rad[i] = 0.3 * std::sin(t + i);
    s.qd_radps[i] = 0.3 * std::cos(t + i);
    s.tau_nm[i] = 5.0 * std::sin(t + i);
  }
  s.imu.gyro_radps = Vec3(0.1, -0.1, 0.05);
  s.imu.accel_mps2 = Vec3(0.1, 0.0, 9.81);
  s.base.position_m = Vec3(0.0, 0.0, 0.4);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    s.foot_contact[leg] = leg % 2 == 0;
    s.foot_force_world_n[leg] = Vec3(0.0, 0.0, leg % 2 == 0 ? 120.0 : 0.0);
  }
  s.num_boxes = 2;
  s.boxes[0].state.position_m = Vec3(1.0, 0.0, 0.1);
  s.boxes[1].state.position_m = Vec3(1.5, 0.5, 0.1);
  s.door.present = true;
  return s;
}

void measureTick(benchmark::State& state, const char* profile) {
  DoorConfig door;
  door.enabled = true;
  door.hinge_position_m = Vec3(2.0, -0.45, 0.0);
  sim::SensorModel model(sim::loadSensorProfile(profile), 1, door);
  const sim::Sensors truth = truthAt(0);
  sim::SensorFrame frame;
  std::uint64_t tick = 0;
  for (auto _ : state) {
    model.measure(truth, tick++, frame);
    benchmark::DoNotOptimize(frame);
  }
}

void BM_SensorMeasureRealistic(benchmark::State& state) { measureTick(state, "config/sensors/realistic.yaml"); }
void BM_SensorMeasureIdeal(benchmark::State& state) { measureTick(state, "config/sensors/ideal.yaml"); }
BENCHMARK(BM_SensorMeasureRealistic);
BENCHMARK(BM_SensorMeasureIdeal);

}  // namespace
