// The replay layer on its own: the codec (round trips, path names, malformed
// data), the run-log writer (allocation-free cycles, byte-identical logs,
// a full disk, an unclosed log) and the reader on damaged logs (truncation at
// random points from a fixed seed, a flipped byte), replay and goto with a
// small snapshotable controller.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "locoman/core/error.hpp"
#include "locoman/replay/codec.hpp"
#include "locoman/replay/debugger.hpp"
#include "locoman/replay/replay_session.hpp"
#include "locoman/replay/run_log_reader.hpp"
#include "locoman/replay/run_log_writer.hpp"
#include "support/alloc_counter.hpp"

namespace locoman::replay {
namespace {

namespace fs = std::filesystem;

/// Integrates its input into a state (so a wrong snapshot shows in every later output).
class CounterController final : public SnapshotableController {
 public:
  void step(const CycleInput& in, CycleOutput& out) override {
    sum_ += in.q_rad[0] * static_cast<double>(in.tick % 7 + 1);
    ++steps_;
    out.can_tx.clear();
    out.joints[0].tau_ff_nm = sum_;
    out.joints[1].q_des_rad = static_cast<double>(steps_);
    out.phase = static_cast<int>((in.tick / 250) % 3);
    for (const CanFrame& f : in.can_rx) out.can_tx.push_back(f);
    out.diag.arm.replies_missed = static_cast<std::uint32_t>(steps_ / 100);
  }
  void visitState(FieldVisitor& v) override {
    v.field({"sum"}, sum_);
    v.field({"steps"}, steps_);
  }

 private:
  double sum_ = 0.0;
  std::uint64_t steps_ = 0;
};

ControllerRegistry testRegistry() {
  ControllerRegistry r;
  ControllerKind k;
  k.name = "counter";
  k.phase_names = {"a", "b", "c"};
  k.build = [](const LogHeader&) {
    BuiltController b;
    auto c = std::make_unique<CounterController>();
    b.snapshotable = c.get();
    b.controller = std::move(c);
    return b;
  };
  r.add(k);
  return r;
}

CycleInput inputAt(std::uint64_t t) {
  CycleInput in;
  in.tick = t;
  for (int i = 0; i < kNumLegJoints; ++i) in.q_rad[i] = 0.001 * static_cast<double>(t) + 0.1 * i;
  in.imu.gyro_radps = Vec3(0.01, 0.02 * std::sin(0.01 * static_cast<double>(t)), -0.3);
  in.imu.valid = true;
  in.imu.orientation = Quat(0.9, 0.1, 0.2, 0.3).normalized();
  in.foot_force_n = {80.0, 0.0, t % 2 == 0 ? 75.0 : 0.0, 90.0};
  if (t % 3 == 0) {
    CanFrame f;
    f.id = 0x141;
    f.dlc = 8;
    for (int i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(t + i);
    in.can_rx.push_back(f);
  }
  in.command.vx_mps = 0.25;
  return in;
}

LogHeader testHeader() {
  LogHeader h;
  h.build_id = "test";
  h.command_line = "replay_test";
  h.controller = "counter";
  h.files.push_back(LogConfigFile{"cfg", "inline.yaml", "a: 1\n", {}});
  h.setParam("gait", "trot");
  return h;
}

std::string tempPath(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "locoman_replay_unit";
  fs::create_directories(dir);
  return (dir / name).string();
}

/// Runs the counter controller for `cycles` and logs it.
void writeLog(const std::string& path, std::uint64_t cycles, RunLogOptions opt = {}) {
  CounterController c;
  opt.expected_cycles = cycles;
  RunLogWriter w(path, testHeader(), opt, &c);
  CycleOutput out;
  for (std::uint64_t t = 0; t < cycles; ++t) {
    const CycleInput in = inputAt(t);
    c.step(in, out);
    out.tick = t;
    w.onCycle(in, SimTruth{}, out);
  }
  ASSERT_TRUE(w.close(EndReason::kCompleted)) << w.error();
}

std::vector<std::uint8_t> readBytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

void writeBytes(const std::string& path, const std::vector<std::uint8_t>& b) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

bool sameFields(const std::vector<FlatField>& a, const std::vector<FlatField>& b) {
  return differences(a, b).empty();
}

TEST(ReplayCodec, InputAndOutputRoundTripBitExact) {
  const CycleInput in = inputAt(3);
  std::vector<std::uint8_t> buf(maxEncodedInputBytes());
  const std::size_t n = encodeInput(in, buf.data(), buf.size());
  ASSERT_GT(n, 0u);
  CycleInput back;
  ASSERT_TRUE(decodeInput(buf.data(), n, back));
  EXPECT_TRUE(sameFields(flattenInput(in), flattenInput(back)));
  EXPECT_EQ(back.can_rx.size(), 1u);
  EXPECT_EQ(back.can_rx[0].data[7], 10);

  CycleOutput out;
  out.joints[4].kd_nms_per_rad = -0.0;
  out.diag.mpc.last_cost = 1.0 / 3.0;
  out.phase = 2;
  CanFrame f;
  f.id = 0x1FFFFFFF;
  f.extended = true;
  out.can_tx.push_back(f);
  std::vector<std::uint8_t> ob(maxEncodedOutputBytes());
  const std::size_t m = encodeOutput(out, ob.data(), ob.size());
  CycleOutput oback;
  ASSERT_TRUE(decodeOutput(ob.data(), m, oback));
  EXPECT_TRUE(sameFields(flattenOutput(out), flattenOutput(oback)));
  EXPECT_TRUE(std::signbit(oback.joints[4].kd_nms_per_rad));  // bits, not just values
}

TEST(ReplayCodec, PathsNameEveryFieldOnce) {
  const std::vector<FlatField> f = flattenInput(inputAt(3));
  auto has = [&](const std::string& p) {
    int n = 0;
    for (const auto& x : f) n += x.path == p;
    return n;
  };
  EXPECT_EQ(has("in.imu.gyro_radps[1]"), 1);
  EXPECT_EQ(has("in.imu.orientation.w"), 1);
  EXPECT_EQ(has("in.can_rx.size"), 1);
  EXPECT_EQ(has("in.can_rx[0].data[3]"), 1);
  EXPECT_EQ(has("in.command.stop"), 1);
  const std::vector<FlatField> o = flattenOutput(CycleOutput{});
  bool status = false, missed = false;
  for (const auto& x : o) {
    status = status || x.path == "out.diag.mpc.last_status";
    missed = missed || x.path == "out.diag.arm.replies_missed";
  }
  EXPECT_TRUE(status && missed);
}

TEST(ReplayCodec, DecoderRejectsShortDataAndOverlongLists) {
  const CycleInput in = inputAt(3);
  std::vector<std::uint8_t> buf(maxEncodedInputBytes());
  const std::size_t n = encodeInput(in, buf.data(), buf.size());
  CycleInput back;
  EXPECT_FALSE(decodeInput(buf.data(), n - 1, back));
  EXPECT_FALSE(decodeInput(buf.data(), n + 1, back));  // trailing byte
  // The list size sits right after tick, joints, imu, base and contacts.
  CycleInput empty;
  std::vector<std::uint8_t> e(maxEncodedInputBytes());
  encodeInput(empty, e.data(), e.size());
  const std::size_t list_at = 8 + 2 * 12 * 8 + 10 * 8 + 12 * 8 + 1 + 4;
  ASSERT_EQ(e[list_at], 0);
  e[list_at] = 17;  // capacity is 16
  EXPECT_FALSE(decodeInput(e.data(), e.size(), back));
}

TEST(ReplayLog, WritesAndReadsEveryCycle) {
  const std::string path = tempPath("rw.lmlog");
  writeLog(path, 2500);
  const RunLogReader r(path);
  EXPECT_FALSE(r.damaged()) << r.damage();
  EXPECT_TRUE(r.closed());
  EXPECT_TRUE(r.indexed());
  EXPECT_EQ(r.cycleCount(), 2500u);
  EXPECT_EQ(r.header().param("gait"), "trot");
  EXPECT_EQ(r.header().file("cfg").text, "a: 1\n");
  EXPECT_EQ(r.snapshotCycles(), (std::vector<std::uint64_t>{999, 1999}));
  for (std::uint64_t t : {0ull, 1ull, 1234ull, 2499ull}) {
    CycleInput in;
    r.input(t, in);
    EXPECT_TRUE(sameFields(flattenInput(in), flattenInput(inputAt(t)))) << t;
  }
  CycleOutput out;
  EXPECT_TRUE(r.fullOutput(0, out));     // first cycle
  EXPECT_TRUE(r.fullOutput(250, out));   // phase change
  EXPECT_FALSE(r.fullOutput(251, out));  // hash only
  const VerifyReport v = verifyLog(r, testRegistry());
  EXPECT_TRUE(v.identical);
  EXPECT_EQ(v.cycles, 2500u);
}

TEST(ReplayLog, TwoIdenticalRunsGiveIdenticalBytes) {
  writeLog(tempPath("a.lmlog"), 1500);
  writeLog(tempPath("b.lmlog"), 1500);
  EXPECT_EQ(readBytes(tempPath("a.lmlog")), readBytes(tempPath("b.lmlog")));
}

TEST(ReplayLog, RecordingAllocatesNothingAndBuffersWrites) {
  CounterController c;
  RunLogOptions opt;
  opt.expected_cycles = 20000;
  RunLogWriter w(tempPath("alloc.lmlog"), testHeader(), opt, &c);
  std::vector<CycleInput> ins;
  for (std::uint64_t t = 0; t < 20000; ++t) ins.push_back(inputAt(t));
  CycleOutput out;
  const std::uint64_t bytes_before = w.bytesWritten();
  const long before = test::allocationCount();
  for (std::uint64_t t = 0; t < 20000; ++t) {
    c.step(ins[t], out);
    w.onCycle(ins[t], SimTruth{}, out);
    if (t == 100) {
      EXPECT_EQ(w.bytesWritten(), bytes_before);  // nothing reached the file yet
    }
  }
  EXPECT_EQ(test::allocationCount() - before, 0);
  EXPECT_GT(w.bytesWritten(), bytes_before);  // flushed in 1 MiB writes
  EXPECT_TRUE(w.close(EndReason::kCompleted));
}

TEST(ReplayLog, DiskFullIsReportedNotIgnored) {
  CounterController c;
  RunLogWriter w("/dev/full", testHeader(), {}, &c);
  CycleOutput out;
  for (std::uint64_t t = 0; t < 100; ++t) {
    c.step(inputAt(t), out);
    w.onCycle(inputAt(t), SimTruth{}, out);
  }
  EXPECT_FALSE(w.close(EndReason::kCompleted));
  EXPECT_NE(w.error().find("No space left"), std::string::npos) << w.error();
}

TEST(ReplayLog, UnclosedWriterClosesOnDestructionAsError) {
  const std::string path = tempPath("unclosed.lmlog");
  {
    CounterController c;
    RunLogWriter w(path, testHeader(), {}, &c);
    CycleOutput out;
    for (std::uint64_t t = 0; t < 333; ++t) {
      c.step(inputAt(t), out);
      w.onCycle(inputAt(t), SimTruth{}, out);
    }
  }
  const RunLogReader r(path);
  EXPECT_TRUE(r.closed());
  EXPECT_EQ(r.endReason(), EndReason::kError);
  EXPECT_EQ(r.cycleCount(), 333u);
}

TEST(ReplayLog, TruncationAtRandomPointsKeepsEveryGoodBlock) {
  const std::string path = tempPath("trunc_src.lmlog");
  writeLog(path, 3000);
  const std::vector<std::uint8_t> full = readBytes(path);
  const RunLogReader whole(path);
  std::mt19937_64 rng(20261216);
  std::uniform_int_distribution<std::size_t> cut(200, full.size() - 1);
  for (int i = 0; i < 25; ++i) {
    const std::size_t n = cut(rng);
    const std::string p = tempPath("trunc.lmlog");
    writeBytes(p, std::vector<std::uint8_t>(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n)));
    const RunLogReader r(p);
    ASSERT_TRUE(r.damaged()) << n;
    if (r.empty()) {  // cut inside the first cycles block
      EXPECT_NE(r.damage().find("no cycle is readable"), std::string::npos) << r.damage();
      continue;
    }
    // Blocks hold 100 cycles (or end at a snapshot): at most one block is lost.
    EXPECT_GE(r.cycleCount() + 100, static_cast<std::uint64_t>(3000.0 * n / full.size()) ) << n;
    EXPECT_NE(r.damage().find("read up to cycle " + std::to_string(r.lastCycle()) + ", the last good one"),
              std::string::npos)
        << r.damage();
    for (std::uint64_t t = 0; t <= r.lastCycle(); t += 97) {
      CycleInput a, b;
      r.input(t, a);
      whole.input(t, b);
      ASSERT_TRUE(sameFields(flattenInput(a), flattenInput(b)));
    }
    const VerifyReport v = verifyLog(r, testRegistry());
    EXPECT_TRUE(v.identical);
    EXPECT_EQ(v.cycles, r.cycleCount());
  }
}

TEST(ReplayLog, FlippedByteInTheMiddleNamesTheLastGoodCycle) {
  const std::string path = tempPath("flip_src.lmlog");
  writeLog(path, 3000);
  std::vector<std::uint8_t> b = readBytes(path);
  b[b.size() / 2] ^= 0x10;
  const std::string p = tempPath("flip.lmlog");
  writeBytes(p, b);
  const RunLogReader r(p);
  ASSERT_TRUE(r.damaged());
  EXPECT_NE(r.damage().find("checksum mismatch"), std::string::npos) << r.damage();
  EXPECT_NE(r.damage().find("cycle " + std::to_string(r.lastCycle())), std::string::npos);
  EXPECT_GT(r.cycleCount(), 1200u);
  EXPECT_LT(r.cycleCount(), 1700u);
  EXPECT_TRUE(verifyLog(r, testRegistry()).identical);
}

TEST(ReplayLog, OpenByIndexReadsOnlyTheBlocksItIsAskedFor) {
  const std::string path = tempPath("by_index.lmlog");
  writeLog(path, 3000);
  const RunLogReader scan(path);
  const RunLogReader r(path, LogOpen::kByIndex);
  ASSERT_TRUE(r.openedByIndex());
  EXPECT_FALSE(scan.openedByIndex());
  EXPECT_FALSE(r.damaged()) << r.damage();
  EXPECT_TRUE(r.closed());
  EXPECT_TRUE(r.indexed());
  EXPECT_EQ(r.endReason(), EndReason::kCompleted);
  EXPECT_EQ(r.cycleCount(), scan.cycleCount());
  EXPECT_EQ(r.firstCycle(), scan.firstCycle());
  EXPECT_EQ(r.snapshotCycles(), scan.snapshotCycles());
  EXPECT_EQ(r.header().file("cfg").text, "a: 1\n");
  EXPECT_EQ(r.blockReads(), 0u) << "opening reads the header, the index, the end block and the footer only";
  // A cycle near the end: one block read, not the 29 before it.
  CycleInput in;
  r.input(2950, in);
  EXPECT_EQ(r.blockReads(), 1u);
  EXPECT_TRUE(sameFields(flattenInput(in), flattenInput(inputAt(2950))));
  r.input(2951, in);
  EXPECT_EQ(r.blockReads(), 1u) << "the same block comes from the cache";
  // Every cycle as the scanning reader has it.
  for (std::uint64_t t = 0; t < 3000; ++t) {
    CycleInput a, b;
    r.input(t, a);
    scan.input(t, b);
    ASSERT_TRUE(sameFields(flattenInput(a), flattenInput(b))) << t;
    ASSERT_EQ(r.outputHash(t), scan.outputHash(t)) << t;
  }
  EXPECT_TRUE(verifyLog(r, testRegistry()).identical);
}

TEST(ReplayLog, OpenByIndexFindsADamagedBlockWhenItIsRead) {
  const std::string path = tempPath("by_index_flip_src.lmlog");
  writeLog(path, 3000);
  std::vector<std::uint8_t> b = readBytes(path);
  b[b.size() / 2] ^= 0x10;
  const std::string p = tempPath("by_index_flip.lmlog");
  writeBytes(p, b);
  const RunLogReader scan(p);
  ASSERT_TRUE(scan.damaged());
  const RunLogReader r(p, LogOpen::kByIndex);
  ASSERT_TRUE(r.openedByIndex()) << "the footer, index and end block are intact";
  CycleInput in;
  r.input(0, in);  // before the damage: readable
  r.input(2999, in);  // after it too
  const std::uint64_t bad = scan.lastCycle() + 1;  // the first cycle of the damaged block
  try {
    r.input(bad, in);
    FAIL() << "cycle " << bad << " lies in the damaged block";
  } catch (const locoman::Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("damaged at byte"), std::string::npos) << m;
    EXPECT_NE(m.find("checksum mismatch"), std::string::npos) << m;
    EXPECT_NE(m.find("cycles " + std::to_string(bad) + ".."), std::string::npos) << m;
  }
}

TEST(ReplayLog, OpenByIndexScansALogWithoutItsFooter) {
  const std::string path = tempPath("by_index_cut_src.lmlog");
  writeLog(path, 3000);
  std::vector<std::uint8_t> b = readBytes(path);
  b.resize(b.size() * 2 / 3);
  const std::string p = tempPath("by_index_cut.lmlog");
  writeBytes(p, b);
  const RunLogReader r(p, LogOpen::kByIndex);
  EXPECT_FALSE(r.openedByIndex());
  ASSERT_TRUE(r.damaged());
  EXPECT_NE(r.damage().find("read up to cycle " + std::to_string(r.lastCycle())), std::string::npos) << r.damage();
  EXPECT_EQ(r.cycleCount(), RunLogReader(p).cycleCount());
}

TEST(ReplayLog, GotoThroughASnapshotEqualsReplayFromTheStart) {
  const std::string path = tempPath("goto.lmlog");
  writeLog(path, 3000);
  const RunLogReader r(path);
  ReplaySession from_start(r, testRegistry());
  for (std::uint64_t t = 0; t <= 2345; ++t) ASSERT_TRUE(from_start.step());
  ReplaySession jumped(r, testRegistry());
  EXPECT_EQ(jumped.gotoCycle(2345), "from the snapshot after cycle 1999");
  EXPECT_TRUE(sameFields(flattenState(*from_start.state()), flattenState(*jumped.state())));
  for (int i = 0; i < 50; ++i) {
    ASSERT_TRUE(from_start.step());
    ASSERT_TRUE(jumped.step());
    EXPECT_TRUE(jumped.outputMatches());
  }
  EXPECT_TRUE(sameFields(from_start.flatten(), jumped.flatten()));
}

TEST(ReplayLog, ADifferentControllerIsTheFirstDivergentCycle) {
  const std::string path = tempPath("diverge.lmlog");
  writeLog(path, 1000);
  const RunLogReader r(path);
  ControllerRegistry reg;
  ControllerKind k;
  k.name = "counter";
  k.build = [](const LogHeader&) {
    // Same as CounterController until cycle 600, then one output differs.
    struct Late final : Controller {
      CounterController inner;
      void step(const CycleInput& in, CycleOutput& out) override {
        inner.step(in, out);
        if (in.tick >= 600) out.joints[11].kp_nm_per_rad = 1.0;
      }
    };
    BuiltController b;
    b.controller = std::make_unique<Late>();
    return b;
  };
  reg.add(k);
  const VerifyReport v = verifyLog(r, reg);
  EXPECT_FALSE(v.identical);
  EXPECT_EQ(v.divergent_cycle, 600u);
  ASSERT_EQ(v.fields.size(), 1u);
  EXPECT_EQ(v.fields[0].path, "out.joints[11].kp_nm_per_rad");
  EXPECT_EQ(v.fields_cycle, 600u);  // 100 cycles after the phase change at 500: a full record
}

TEST(ReplayLog, DiffNamesTheFirstDifferentInputField) {
  writeLog(tempPath("diff_a.lmlog"), 1000);
  {
    CounterController c;
    RunLogWriter w(tempPath("diff_b.lmlog"), testHeader(), {}, &c);
    CycleOutput out;
    for (std::uint64_t t = 0; t < 1000; ++t) {
      CycleInput in = inputAt(t);
      if (t == 777) in.q_rad[3] += 1e-12;
      c.step(in, out);
      out.tick = t;
      w.onCycle(in, SimTruth{}, out);
    }
  }
  const RunLogReader a(tempPath("diff_a.lmlog")), b(tempPath("diff_b.lmlog"));
  EXPECT_TRUE(diffLogs(a, a, nullptr).identical);
  const LogDiff d = diffLogs(a, b, nullptr);
  EXPECT_FALSE(d.identical);
  EXPECT_EQ(d.cycle, 777u);
  EXPECT_EQ(d.what, "input");
  ASSERT_EQ(d.fields.size(), 1u);
  EXPECT_EQ(d.fields[0].path, "in.q_rad[3]");
}

TEST(ReplayDebugger, ScriptedSession) {
  const std::string path = tempPath("dbg.lmlog");
  writeLog(path, 1200);
  const RunLogReader r(path);
  const ControllerRegistry reg = testRegistry();
  ReplaySession s(r, reg);
  std::ostringstream out;
  Debugger d(s, out);
  for (const char* c : {"break phase b", "continue", "print imu.gyro_radps[1]", "print arm.replies_missed", "step 5",
                        "watch arm.replies_missed", "break when arm.replies_missed >= 4", "continue", "goto 1100",
                        "print state.steps", "frobnicate"})
    d.execute(c);
  EXPECT_FALSE(d.execute("quit"));
  const std::string o = out.str();
  std::ostringstream pitch;
  CycleInput in250;
  r.input(250, in250);
  FieldValue pv;
  pv.d = in250.imu.gyro_radps[1];
  EXPECT_NE(o.find("breakpoint 1: phase b (index 1)\ncycle 250 phase b\n"), std::string::npos) << o;
  EXPECT_NE(o.find("in.imu.gyro_radps[1] = " + pv.text() + "\n"), std::string::npos) << o;
  EXPECT_NE(o.find("out.diag.arm.replies_missed = 2\n"), std::string::npos) << o;
  EXPECT_NE(o.find("cycle 255 phase b\n"), std::string::npos) << o;
  // continue stops at the first watched change (steps 300 -> 3), then at the breakpoint.
  EXPECT_NE(o.find("watch out.diag.arm.replies_missed: 2 -> 3 at cycle 299\n"), std::string::npos) << o;
  EXPECT_NE(o.find("reached cycle 1100 from the snapshot after cycle 999\n"), std::string::npos) << o;
  EXPECT_NE(o.find("state.steps = 1101\n"), std::string::npos) << o;
  EXPECT_NE(o.find("error: unknown command 'frobnicate'"), std::string::npos) << o;
}

}  // namespace
}  // namespace locoman::replay
