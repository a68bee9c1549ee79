// Run-log costs: writing one cycle (input record, output hash or record,
// block sealing and buffered file writes amortised, snapshots every 1000
// cycles), the log's size per simulated minute, and replay speed
// (replay --verify) in cycles per second. Records are those of a real stand
// run and a simulated arm bench run, made once before timing.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>

#include "hil/arm_bench_replay.hpp"
#include "hil/sim_arm_bench.hpp"
#include "locoman/replay/replay_session.hpp"
#include "sim/stand_scenario.hpp"

namespace locoman {
namespace {

namespace fs = std::filesystem;

replay::ControllerRegistry registry() {
  replay::ControllerRegistry r;
  replay::addRuntimeControllers(r);
  hil::addArmBenchController(r);
  return r;
}

const std::string& standLog() {
  static const std::string path = [] {
    const fs::path d = fs::temp_directory_path() / "locoman_replay_bench";
    fs::create_directories(d);
    sim::StandScenarioOptions o;
    o.seconds = 3.0;
    o.run_log_path = (d / "stand.lmlog").string();
    sim::runStandScenario(o);
    return o.run_log_path;
  }();
  return path;
}

const std::string& armLog() {
  static const std::string path = [] {
    const fs::path d = fs::temp_directory_path() / "locoman_replay_bench";
    fs::create_directories(d);
    hil::SimArmBenchOptions o;
    o.run_log_path = (d / "arm.lmlog").string();
    hil::runSimArmBench(o);
    return o.run_log_path;
  }();
  return path;
}

/// The records of the stand log, replayed once: (input, output) per cycle.
struct Records {
  std::vector<CycleInput> in;
  std::vector<CycleOutput> out;
  replay::LogHeader header;
};
const Records& standRecords() {
  static const Records r = [] {
    Records x;
    const replay::RunLogReader log(standLog());
    const replay::ControllerRegistry reg = registry();
    replay::ReplaySession s(log, reg);
    while (s.step()) {
      x.in.push_back(s.input());
      x.out.push_back(s.output());
    }
    x.header = log.header();
    return x;
  }();
  return r;
}

// One cycle of RunLogWriter::onCycle on the stand run's records, to a real file.
void BM_RunLogWriteCycle(benchmark::State& state) {
  const Records& rec = standRecords();
  const replay::ControllerRegistry reg = registry();
  replay::BuiltController built = reg.get("stand").build(rec.header);
  const fs::path path = fs::temp_directory_path() / "locoman_replay_bench" / "write.lmlog";
  replay::RunLogOptions opt;
  opt.expected_cycles = 2'000'000;
  auto writer = std::make_unique<replay::RunLogWriter>(path.string(), rec.header, opt, built.snapshotable);
  const std::uint64_t header_bytes = writer->bytesWritten();
  std::size_t i = 0;
  std::uint64_t cycles = 0;
  for (auto _ : state) {
    CycleInput in = rec.in[i];
    in.tick = cycles;  // consecutive ticks, as a long run writes them
    writer->onCycle(in, SimTruth{}, rec.out[i]);
    i = (i + 1) % rec.in.size();
    ++cycles;
  }
  writer->close(replay::EndReason::kCompleted);
  const double per_cycle = static_cast<double>(writer->bytesWritten() - header_bytes) / static_cast<double>(cycles);
  state.counters["bytes_per_cycle"] = per_cycle;
  state.counters["MB_per_sim_minute"] = per_cycle * 60'000.0 / 1e6;
  writer.reset();
  fs::remove(path);
}
BENCHMARK(BM_RunLogWriteCycle);

// Where the write cost goes: encoding one input and one output record ...
void BM_EncodeCycleRecords(benchmark::State& state) {
  const Records& rec = standRecords();
  std::vector<std::uint8_t> buf(replay::maxEncodedInputBytes() + replay::maxEncodedOutputBytes());
  std::size_t i = 0;
  for (auto _ : state) {
    std::size_t n = replay::encodeInput(rec.in[i], buf.data(), buf.size());
    n += replay::encodeOutput(rec.out[i], buf.data() + n, buf.size() - n);
    benchmark::DoNotOptimize(n);
    i = (i + 1) % rec.in.size();
  }
}
BENCHMARK(BM_EncodeCycleRecords);

// ... and FNV-1a 64 over the bytes one cycle hashes (output record + its share of the block checksum).
void BM_HashCycleBytes(benchmark::State& state) {
  const Records& rec = standRecords();
  std::vector<std::uint8_t> buf(replay::maxEncodedInputBytes() + replay::maxEncodedOutputBytes());
  std::size_t n = replay::encodeInput(rec.in[1], buf.data(), buf.size());
  n += replay::encodeOutput(rec.out[1], buf.data() + n, buf.size() - n);
  for (auto _ : state) benchmark::DoNotOptimize(replay::hashBytes(buf.data(), n));
  state.counters["bytes"] = static_cast<double>(n);
}
BENCHMARK(BM_HashCycleBytes);

// replay --verify of a whole log: rebuild the controller, feed every input, compare every output.
void verifyBench(benchmark::State& state, const std::string& path) {
  const replay::RunLogReader log(path);
  const replay::ControllerRegistry reg = registry();
  std::uint64_t cycles = 0;
  for (auto _ : state) {
    const replay::VerifyReport r = replay::verifyLog(log, reg);
    if (!r.identical) state.SkipWithError("log does not verify");
    cycles += r.cycles;
  }
  state.counters["cycles_per_s"] = benchmark::Counter(static_cast<double>(cycles), benchmark::Counter::kIsRate);
  state.counters["cycles"] = static_cast<double>(log.cycleCount());
}
void BM_ReplayVerifyStand(benchmark::State& state) { verifyBench(state, standLog()); }
void BM_ReplayVerifyArmBench(benchmark::State& state) { verifyBench(state, armLog()); }
BENCHMARK(BM_ReplayVerifyStand)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReplayVerifyArmBench)->Unit(benchmark::kMillisecond);

// Opening a log: read every block of the file, check its checksum, index the blocks.
void BM_RunLogOpen(benchmark::State& state) {
  const std::string& path = standLog();
  for (auto _ : state) {
    const replay::RunLogReader log(path);
    benchmark::DoNotOptimize(log.cycleCount());
  }
}
BENCHMARK(BM_RunLogOpen)->Unit(benchmark::kMillisecond);

// Opening the same log by its index (the debugger's way), then reading one
// cycle near its end: header, footer, index and end block, then one block.
void BM_RunLogOpenByIndexAndSeek(benchmark::State& state) {
  const std::string& path = standLog();
  CycleInput in;
  for (auto _ : state) {
    const replay::RunLogReader log(path, replay::LogOpen::kByIndex);
    log.input(log.lastCycle() - 1, in);
    benchmark::DoNotOptimize(in.tick);
  }
}
BENCHMARK(BM_RunLogOpenByIndexAndSeek)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace locoman
