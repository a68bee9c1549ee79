// CAN layer costs: one 1 kHz tick of virtual-bus traffic (command + reply),
// candump line formatting and parsing.

#include <benchmark/benchmark.h>

#include "locoman/can/candump.hpp"
#include "locoman/can/virtual_can_bus.hpp"

namespace locoman {
namespace {

CanFrame sample(std::uint32_t id) {
  CanFrame f;
  f.id = id;
  f.dlc = 8;
  for (int i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(0x11 * i);
  return f;
}

// The arm's traffic per tick: controller sends a command, the motor replies
// to the previous one; both read what arrived.
void BM_VirtualBusTick(benchmark::State& state) {
  VirtualCanBus bus({2, 64, 64});
  if (state.range(0)) {
    CanEndpointFaults f;
    f.rx.drop_every_n = 7;
    f.rx.corrupt_every_n = 5;
    f.rx.delay_ticks = 1;
    bus.setFaults(0, f);
  }
  const CanFrame cmd = sample(0x001), reply = sample(0x000);
  CanFrame got;
  for (auto _ : state) {
    bus.endpoint(0).send(cmd);
    while (bus.endpoint(1).receive(got)) bus.endpoint(1).send(reply);
    bus.advance();
    while (bus.endpoint(0).receive(got)) benchmark::DoNotOptimize(got);
  }
}
BENCHMARK(BM_VirtualBusTick)->Arg(0)->Arg(1)->ArgName("faults");

void BM_CandumpFormat(benchmark::State& state) {
  char buf[kCandumpMaxLine + 1];
  const CanFrame f = sample(0x141);
  const std::string iface = "vcan0";
  std::uint64_t tick = 0;
  for (auto _ : state) benchmark::DoNotOptimize(formatCandumpLine(buf, sizeof(buf), tickTimestampUs(tick++), iface, f));
}
BENCHMARK(BM_CandumpFormat);

void BM_CandumpParse(benchmark::State& state) {
  const std::string line = "(1700000000.123456) vcan0 141#0123456789ABCDEF";
  for (auto _ : state) benchmark::DoNotOptimize(parseCandumpLine(line, "bench"));
}
BENCHMARK(BM_CandumpParse);

}  // namespace
}  // namespace locoman
