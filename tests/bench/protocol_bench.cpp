// MIT protocol cost: command pack, command unpack (motor side), reply pack
// (motor side) and reply decode (driver side), and one driver step.

#include <benchmark/benchmark.h>

#include "locoman/arm/arm_driver.hpp"
#include "locoman/arm/mit_protocol.hpp"

namespace {

locoman::ActuatorConfig ak10() {
  locoman::ActuatorConfig a;
  a.model = "AK10-9";
  a.torque_limit_nm = 48.0;
  return a;
}

void BM_MitPackCommand(benchmark::State& state) {
  const auto a = ak10();
  locoman::mit::MotorCommand c{0.3, -1.0, 200.0, 3.0, 2.5};
  for (auto _ : state) {
    c.p_des_rad += 1e-9;
    benchmark::DoNotOptimize(locoman::mit::packCommand(a, c));
  }
}
BENCHMARK(BM_MitPackCommand);

void BM_MitUnpackCommand(benchmark::State& state) {
  const auto a = ak10();
  const auto f = locoman::mit::packCommand(a, locoman::mit::MotorCommand{0.3, -1.0, 200.0, 3.0, 2.5}).frame;
  locoman::mit::MotorCommand c;
  for (auto _ : state) {
    benchmark::DoNotOptimize(locoman::mit::unpackCommand(a, f, c));
    benchmark::DoNotOptimize(c);
  }
}
BENCHMARK(BM_MitUnpackCommand);

void BM_MitPackReply(benchmark::State& state) {
  const auto a = ak10();
  locoman::mit::MotorReply r;
  r.motor_id = 1;
  r.p_rad = 0.3;
  r.v_radps = -1.0;
  r.t_nm = 4.0;
  r.temperature_c = 31.0;
  for (auto _ : state) {
    r.p_rad += 1e-9;
    benchmark::DoNotOptimize(locoman::mit::packReply(a, r, locoman::mit::ReplyFormat::kFull8));
  }
}
BENCHMARK(BM_MitPackReply);

void BM_MitDecodeReply(benchmark::State& state) {
  const auto a = ak10();
  locoman::mit::MotorReply in;
  in.motor_id = 1;
  in.p_rad = 0.3;
  const auto f = locoman::mit::packReply(a, in, locoman::mit::ReplyFormat::kFull8);
  locoman::mit::MotorReply r;
  for (auto _ : state) {
    benchmark::DoNotOptimize(locoman::mit::decodeReply(a, f, locoman::mit::ReplyFormat::kFull8, r));
    benchmark::DoNotOptimize(r);
  }
}
BENCHMARK(BM_MitDecodeReply);

void BM_ArmDriverStepEnabled(benchmark::State& state) {
  const auto a = ak10();
  locoman::ArmDriver d(a, locoman::ArmDriverConfig{});
  locoman::ArmCommand cmd;
  cmd.enable = true;
  cmd.kp_nm_per_rad = 200.0;
  cmd.kd_nms_per_rad = 3.0;
  locoman::ArmFrameList rx, tx;
  locoman::ArmDiagnostics diag;
  locoman::mit::MotorReply r;
  r.motor_id = 1;
  rx.push_back(locoman::mit::packReply(a, r, locoman::mit::ReplyFormat::kFull8));
  std::uint64_t tick = 0;
  for (int i = 0; i < 5; ++i) {
    tx.clear();
    d.step(tick++, rx, cmd, tx, diag);
  }
  for (auto _ : state) {
    tx.clear();
    cmd.q_des_rad = 1e-6 * static_cast<double>(tick & 1023);
    benchmark::DoNotOptimize(d.step(tick++, rx, cmd, tx, diag));
  }
  if (d.state() != locoman::ArmState::kEnabled) state.SkipWithError("driver not enabled");
}
BENCHMARK(BM_ArmDriverStepEnabled);

}  // namespace
