// SocketCanBus on a real kernel vcan. Run by hil/run-vcan-tests.sh (inside
// UML on kernels without CAN), not by ctest. Every test skips with a message
// when the kernel has no PF_CAN or the interface is missing.
//
// Environment (set by the harness):
//   LOCOMAN_VCAN         up vcan interface for traffic tests (default vcan0)
//   LOCOMAN_VCAN_DOWN    a vcan interface that exists but is down (optional)
//   LOCOMAN_VCAN_TOGGLE  a vcan the test may take down and up (optional; needs root and `ip`)
//   LOCOMAN_VCAN_REQUIRED=1  fail instead of skipping when there is no usable vcan

#include <gtest/gtest.h>
#include <poll.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "hil/arm_bench_controller.hpp"
#include "hil/socketcan_arm_backend.hpp"
#include "locoman/arm/arm_trajectory.hpp"
#include "locoman/arm/motor_model.hpp"
#include "locoman/can/candump.hpp"
#include "locoman/can/socketcan_bus.hpp"
#include "locoman/core/error.hpp"
#include "locoman/runtime/cycle_loop.hpp"

namespace locoman {
namespace {

std::string env(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return (v && *v) ? v : fallback;
}

std::string iface() { return env("LOCOMAN_VCAN", "vcan0"); }

/// Inside the harness (LOCOMAN_VCAN_REQUIRED=1) a missing vcan is a failure;
/// run by hand on a kernel without CAN, the tests skip.
bool vcanRequired() { return env("LOCOMAN_VCAN_REQUIRED", "0") == "1"; }

#define REQUIRE_VCAN()                                                                    \
  do {                                                                                    \
    std::string why_;                                                                     \
    if (!SocketCanBus::kernelHasCan(&why_) || !SocketCanBus::interfaceUp(iface(), &why_)) { \
      if (vcanRequired()) GTEST_FAIL() << why_;                                           \
      GTEST_SKIP() << why_;                                                               \
    }                                                                                     \
  } while (0)

std::unique_ptr<SocketCanBus> openBus(std::vector<CanIdFilter> filters = {}, bool errors = true, int rcvbuf = 0) {
  SocketCanOptions o;
  o.interface = iface();
  o.filters = std::move(filters);
  o.error_frames = errors;
  o.receive_buffer_bytes = rcvbuf;
  return std::make_unique<SocketCanBus>(o);
}

CanFrame data(std::uint32_t id, std::initializer_list<std::uint8_t> bytes, bool extended = false) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  for (auto b : bytes) f.data[f.dlc++] = b;
  return f;
}

/// Waits (bounded) until a frame arrives or the bus has nothing within timeout_ms.
bool receiveWithin(SocketCanBus& bus, CanFrame& f, int timeout_ms = 500) {
  if (bus.receive(f)) return true;
  for (int waited = 0; waited < timeout_ms; waited += 20) {
    struct pollfd p{bus.fd(), POLLIN, 0};
    poll(&p, 1, 20);
    if (bus.receive(f)) return true;
  }
  return false;
}

std::vector<CanFrame> receiveAll(SocketCanBus& bus, std::size_t expected, int timeout_ms = 2000) {
  std::vector<CanFrame> out;
  CanFrame f;
  while (out.size() < expected && receiveWithin(bus, f, timeout_ms)) out.push_back(f);
  // Anything beyond the expected count is a failure the caller sees.
  while (receiveWithin(bus, f, 50)) out.push_back(f);
  return out;
}

TEST(SocketCan, SendAndReceiveBetweenTwoSockets) {
  REQUIRE_VCAN();
  auto a = openBus();
  auto b = openBus();
  CanFrame rtr;
  rtr.id = 0x124;
  rtr.rtr = true;
  rtr.dlc = 3;
  const std::vector<CanFrame> sent = {data(0x141, {1, 2, 3, 4, 5, 6, 7, 8}), data(0x7FF, {}),
                                      data(0x1ABCDEF0, {0x11, 0x22}, true), rtr, data(0x000, {0xFF})};
  for (const auto& f : sent) ASSERT_EQ(a->send(f), CanSendResult::kOk);
  const auto got = receiveAll(*b, sent.size());
  ASSERT_EQ(got.size(), sent.size());
  for (std::size_t i = 0; i < sent.size(); ++i) {
    CanFrame expect = sent[i];
    EXPECT_EQ(got[i], expect) << i;
    EXPECT_EQ(got[i].rtr, expect.rtr) << i;
  }
  // The sender does not receive its own frames.
  CanFrame f;
  EXPECT_FALSE(receiveWithin(*a, f, 50));
  EXPECT_EQ(a->counters().tx, sent.size());
  EXPECT_EQ(b->counters().rx, sent.size());
  EXPECT_EQ(b->state(), CanBusState::kErrorActive);
  // Invalid frames never reach the kernel.
  CanFrame bad = data(0x800, {1});
  EXPECT_EQ(a->send(bad), CanSendResult::kError);
  EXPECT_EQ(a->counters().tx_errors, 1u);
}

TEST(SocketCan, ReceiveFiltersPassOnlyTheGivenIds) {
  REQUIRE_VCAN();
  auto a = openBus();
  auto exact = openBus({CanIdFilter::exact(0x141), CanIdFilter::exact(0x12345, true)});
  auto masked = openBus({CanIdFilter::withMask(0x100, 0x7F0)});  // 0x100..0x10F
  const std::vector<CanFrame> sent = {data(0x140, {1}),       data(0x141, {2}), data(0x141, {3}, true),
                                      data(0x12345, {4}, true), data(0x10F, {5}), data(0x345, {6})};
  for (const auto& f : sent) ASSERT_EQ(a->send(f), CanSendResult::kOk);
  CanFrame rtr;
  rtr.id = 0x141;
  rtr.rtr = true;
  ASSERT_EQ(a->send(rtr), CanSendResult::kOk);  // remote frames do not pass data filters
  const auto e = receiveAll(*exact, 2, 500);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0], data(0x141, {2}));
  EXPECT_EQ(e[1], data(0x12345, {4}, true));
  const auto m = receiveAll(*masked, 1, 500);
  ASSERT_EQ(m.size(), 1u);  // 0x140 and 0x141 have bit 6 set: outside 0x100..0x10F
  EXPECT_EQ(m[0], data(0x10F, {5}));
}

TEST(SocketCan, ErrorFramesChangeTheBusState) {
  REQUIRE_VCAN();
  auto injector = openBus();
  auto watcher = openBus();
  auto deaf = openBus({}, /*errors=*/false);
  CanFrame err;
  err.error = true;
  err.dlc = can_error::kErrorFrameDlc;
  err.id = can_error::kController;
  err.data[1] = can_error::kCtrlTxWarning;
  if (injector->send(err) != CanSendResult::kOk)
    GTEST_SKIP() << "this kernel does not let user space send error frames (errno " << injector->lastErrno() << ")";
  CanFrame f;
  EXPECT_FALSE(receiveWithin(*watcher, f, 200));  // consumed, not returned
  if (watcher->counters().error_frames == 0)
    GTEST_SKIP() << "this kernel does not deliver injected error frames on " << iface();
  EXPECT_EQ(watcher->state(), CanBusState::kErrorWarning);
  err.data[1] = can_error::kCtrlRxPassive;
  ASSERT_EQ(injector->send(err), CanSendResult::kOk);
  EXPECT_FALSE(receiveWithin(*watcher, f, 200));
  EXPECT_EQ(watcher->state(), CanBusState::kErrorPassive);
  EXPECT_EQ(watcher->counters().error_passive_events, 1u);
  err.id = can_error::kBusOff;
  err.data[1] = 0;
  ASSERT_EQ(injector->send(err), CanSendResult::kOk);
  EXPECT_FALSE(receiveWithin(*watcher, f, 200));
  EXPECT_EQ(watcher->state(), CanBusState::kBusOff);
  EXPECT_EQ(watcher->counters().bus_off_events, 1u);
  EXPECT_TRUE(watcher->lastErrorFrame().error);
  EXPECT_EQ(watcher->lastErrorFrame().id, can_error::kBusOff);
  err.id = can_error::kRestarted;
  ASSERT_EQ(injector->send(err), CanSendResult::kOk);
  // A data frame after the error frames is still returned, in order.
  ASSERT_EQ(injector->send(data(0x55, {9})), CanSendResult::kOk);
  ASSERT_TRUE(receiveWithin(*watcher, f, 500));
  EXPECT_EQ(f, data(0x55, {9}));
  EXPECT_EQ(watcher->state(), CanBusState::kErrorActive);
  EXPECT_EQ(watcher->counters().error_frames, 4u);
  // A socket without the error filter sees none of them.
  ASSERT_TRUE(receiveWithin(*deaf, f, 500));
  EXPECT_EQ(f, data(0x55, {9}));
  EXPECT_EQ(deaf->counters().error_frames, 0u);
  EXPECT_EQ(deaf->state(), CanBusState::kErrorActive);
}

TEST(SocketCan, ReceiveQueueOverflowIsCounted) {
  REQUIRE_VCAN();
  auto a = openBus();
  auto slow = openBus({}, true, /*rcvbuf=*/4096);  // the kernel doubles it; a few dozen frames fit
  const int n = 2000;
  int ok = 0;
  for (int i = 0; i < n; ++i)
    if (a->send(data(0x200, {static_cast<std::uint8_t>(i)})) == CanSendResult::kOk) ++ok;
  EXPECT_EQ(ok + a->counters().tx_dropped_queue_full, static_cast<std::uint64_t>(n));
  CanFrame f;
  std::uint64_t got = 0;
  while (receiveWithin(*slow, f, 100)) ++got;
  EXPECT_GT(got, 0u);
  EXPECT_LT(got, static_cast<std::uint64_t>(ok));
  // The kernel stamps its drop count on frames queued after the loss, so the
  // counter catches up with the next frame received.
  ASSERT_EQ(a->send(data(0x201, {1})), CanSendResult::kOk);
  ASSERT_TRUE(receiveWithin(*slow, f));
  EXPECT_EQ(f, data(0x201, {1}));
  EXPECT_EQ(slow->counters().rx_dropped_queue_full, static_cast<std::uint64_t>(ok) - got);
}

TEST(SocketCan, ManyFramesArriveInOrder) {
  REQUIRE_VCAN();
  auto a = openBus();
  auto b = openBus({}, true, 1 << 20);
  for (int round = 0; round < 20; ++round) {
    for (int i = 0; i < 50; ++i) {
      const int k = round * 50 + i;
      ASSERT_EQ(a->send(data(0x300 + (k % 256), {static_cast<std::uint8_t>(k), static_cast<std::uint8_t>(k >> 8)})),
                CanSendResult::kOk);
    }
    const auto got = receiveAll(*b, 50, 1000);
    ASSERT_EQ(got.size(), 50u);
    for (int i = 0; i < 50; ++i) {
      const int k = round * 50 + i;
      ASSERT_EQ(got[i].data[0] | (got[i].data[1] << 8), k);
    }
  }
  EXPECT_EQ(b->counters().rx_dropped_queue_full, 0u);
}

TEST(SocketCan, MissingDownAndNonCanInterfacesAreClearErrors) {
  std::string why;
  if (!SocketCanBus::kernelHasCan(&why)) {
    if (vcanRequired()) GTEST_FAIL() << why;
    GTEST_SKIP() << why;
  }
  auto openError = [](const std::string& name) -> std::string {
    try {
      SocketCanOptions o;
      o.interface = name;
      SocketCanBus bus(o);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  std::string msg = openError("vcan_missing9");
  EXPECT_NE(msg.find("'vcan_missing9' does not exist"), std::string::npos) << msg;
  msg = openError("lo");
  EXPECT_NE(msg.find("not a CAN interface"), std::string::npos) << msg;
  const std::string down = env("LOCOMAN_VCAN_DOWN", "");
  if (down.empty()) GTEST_SKIP() << "LOCOMAN_VCAN_DOWN not set: down-interface check skipped";
  msg = openError(down);
  EXPECT_NE(msg.find("is down"), std::string::npos) << msg;
  EXPECT_FALSE(SocketCanBus::interfaceUp(down, &why));
}

TEST(SocketCan, InterfaceGoingDownIsReportedAndRecovers) {
  std::string why;
  if (!SocketCanBus::kernelHasCan(&why)) {
    if (vcanRequired()) GTEST_FAIL() << why;
    GTEST_SKIP() << why;
  }
  const std::string name = env("LOCOMAN_VCAN_TOGGLE", "");
  if (name.empty()) GTEST_SKIP() << "LOCOMAN_VCAN_TOGGLE not set";
  if (!SocketCanBus::interfaceUp(name, &why)) {
    if (vcanRequired()) GTEST_FAIL() << why;
    GTEST_SKIP() << why;
  }
  SocketCanOptions o;
  o.interface = name;
  SocketCanBus a(o), b(o);
  ASSERT_EQ(a.send(data(0x10, {1})), CanSendResult::kOk);
  CanFrame f;
  ASSERT_TRUE(receiveWithin(b, f));
  ASSERT_EQ(std::system(("ip link set dev " + name + " down").c_str()), 0);
  EXPECT_EQ(a.send(data(0x10, {2})), CanSendResult::kDown);
  EXPECT_EQ(a.counters().tx_dropped_down, 1u);
  EXPECT_FALSE(b.receive(f));  // the kernel reports ENETDOWN once
  EXPECT_GE(b.counters().rx_errors, 1u);
  ASSERT_EQ(std::system(("ip link set dev " + name + " up").c_str()), 0);
  EXPECT_EQ(a.send(data(0x10, {3})), CanSendResult::kOk);
  ASSERT_TRUE(receiveWithin(b, f));
  EXPECT_EQ(f, data(0x10, {3}));
}

// Informative: round-trip time through the kernel between two sockets
// (a responder thread echoes every frame), paced at 1 kHz
// like the arm bench. Asserts only that every reply arrives; the figures are
// printed (they depend on the machine and, under UML, on the host load).
TEST(SocketCan, RoundTripAtOneKilohertz) {
  REQUIRE_VCAN();
  auto master = openBus({CanIdFilter::exact(0x000)});
  auto responder = openBus({CanIdFilter::exact(0x001)});
  std::atomic<bool> stop{false};
  std::thread echo([&] {
    CanFrame f;
    while (!stop.load()) {
      struct pollfd p{responder->fd(), POLLIN, 0};
      poll(&p, 1, 10);
      while (responder->receive(f)) {
        f.id = 0x000;
        responder->send(f);
      }
    }
  });
  const int n = 2000;
  std::vector<double> rtt_us;
  rtt_us.reserve(n);
  int missing = 0;
  auto next = std::chrono::steady_clock::now();
  for (int k = 0; k < n; ++k) {
    next += std::chrono::microseconds(1000);
    std::this_thread::sleep_until(next);
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_EQ(master->send(data(0x001, {static_cast<std::uint8_t>(k), static_cast<std::uint8_t>(k >> 8)})),
              CanSendResult::kOk);
    CanFrame f;
    bool got = false;
    while (!got && receiveWithin(*master, f, 250)) got = (f.data[0] | (f.data[1] << 8)) == (k & 0xFFFF);
    if (!got) {
      ++missing;
      continue;
    }
    rtt_us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  stop = true;
  echo.join();
  EXPECT_EQ(missing, 0);
  ASSERT_FALSE(rtt_us.empty());
  std::sort(rtt_us.begin(), rtt_us.end());
  const auto pct = [&](double q) { return rtt_us[static_cast<std::size_t>(q * (rtt_us.size() - 1))]; };
  const auto late = std::count_if(rtt_us.begin(), rtt_us.end(), [](double v) { return v > 1000.0; });
  std::printf("[ RTT      ] %d round trips at 1 kHz on %s: p50 %.0f us, p99 %.0f us, max %.0f us, > 1 ms: %ld\n", n,
              iface().c_str(), pct(0.5), pct(0.99), rtt_us.back(), static_cast<long>(late));
}

/// Receivers the kernel lists for `name` in /proc/net/can/rcvlist_all, or -1
/// when that file is unavailable.
int receiversOn(const std::string& name) {
  std::ifstream in("/proc/net/can/rcvlist_all");
  if (!in) return -1;
  int n = 0;
  std::string line;
  while (std::getline(in, line)) {
    std::size_t i = line.find_first_not_of(' ');
    if (i != std::string::npos && line.compare(i, name.size() + 1, name + " ") == 0) ++n;
  }
  return n;
}

std::vector<CanFrame> mixedFrames(int n) {
  std::vector<CanFrame> out;
  for (int k = 0; k < n; ++k) {
    CanFrame f;
    f.extended = (k % 4 == 1);
    f.id = f.extended ? (0x1000000u + 4099u * k) : (0x100u + k) & 0x7FFu;
    f.dlc = static_cast<std::uint8_t>(k % 9);
    for (int i = 0; i < f.dlc; ++i) f.data[i] = static_cast<std::uint8_t>(k + 17 * i);
    if (k % 10 == 7) {
      f.rtr = true;
      f.data = {};
    }
    out.push_back(f);
  }
  return out;
}

TEST(SocketCan, CanplayerReplaysOurCandumpLog) {
  REQUIRE_VCAN();
  if (std::system("command -v canplayer >/dev/null 2>&1") != 0) GTEST_SKIP() << "canplayer not installed";
  const auto frames = mixedFrames(200);
  const std::string path = ::testing::TempDir() + "locoman_canplayer_in.log";
  {
    CandumpWriter w(path, "sim");
    for (std::size_t k = 0; k < frames.size(); ++k) w.write(tickTimestampUs(k, 1000, 1700000000000000ULL), frames[k]);
  }
  auto rx = openBus({}, true, 1 << 20);
  int rc = -1;
  std::thread player([&] { rc = std::system(("timeout 20 canplayer -I " + path + " " + iface() + "=sim").c_str()); });
  std::vector<CanFrame> got;
  CanFrame f;
  while (got.size() < frames.size() && receiveWithin(*rx, f, 3000)) got.push_back(f);
  player.join();
  EXPECT_EQ(rc, 0);
  ASSERT_EQ(got.size(), frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k) EXPECT_EQ(got[k], frames[k]) << k;
  std::remove(path.c_str());
}

TEST(SocketCan, CandumpLogOfOurTrafficReadsBack) {
  REQUIRE_VCAN();
  if (std::system("command -v candump >/dev/null 2>&1") != 0) GTEST_SKIP() << "candump not installed";
  const auto frames = mixedFrames(100);
  const std::string path = ::testing::TempDir() + "locoman_candump_out.log";
  std::remove(path.c_str());
  int rc = -1;
  const std::string cmd = "timeout 20 candump -L -T 3000 -n " + std::to_string(frames.size()) + " " + iface() +
                          " > " + path;
  auto tx = openBus();
  const int before = receiversOn(iface());
  std::thread dumper([&] { rc = std::system(cmd.c_str()); });
  // Frames sent before candump has bound its socket are not logged: wait
  // (bounded) until the kernel lists one more receiver on the interface.
  bool ready = false;
  for (int i = 0; i < 500 && !ready; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ready = before < 0 ? i >= 25 : receiversOn(iface()) > before;
  }
  ASSERT_TRUE(ready) << "candump did not bind within 10 s";
  for (const auto& fr : frames) ASSERT_EQ(tx->send(fr), CanSendResult::kOk);
  dumper.join();
  const auto recs = readCandumpFile(path);
  ASSERT_EQ(recs.size(), frames.size()) << "candump exit " << rc;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(recs[k].frame, frames[k]) << k;
    EXPECT_EQ(recs[k].interface, iface());
    if (k > 0) {
      EXPECT_GE(recs[k].timestamp_us, recs[k - 1].timestamp_us);
    }
  }
  std::remove(path.c_str());
}

// Issue 18, item 19 on the real bus: the arm bench against a minimal motor
// (a thread answering every frame with a reply) that stops answering after
// 300 frames. The bench latches comm_lost and ends; the last frames on the
// bus must be the disable sequence (zero command, exit motor mode), repeated
// exit_attempts times, and the exit reported as not acknowledged.
TEST(SocketCan, ArmBenchEndsWithTheDisableSequenceWhenTheMotorGoesQuiet) {
  REQUIRE_VCAN();
  const MotorModel model = loadMotorModel("config/arm/motors/ak10-9.yaml");
  const ActuatorConfig& act = model.actuator;
  ArmDriverConfig dc = loadArmDriverConfig("config/arm/driver.yaml");
  dc.reply_format = model.firmware.reply_format;
  const ArmTrajectory traj = loadArmTrajectoryFromString(
      "gains:\n  kp_nm_per_rad: 50\n  kd_nms_per_rad: 1\nzero_first: false\nsettle_s: 0.1\nhold_s: 0.1\n"
      "waypoints:\n  - [0.0, 0.0]\n  - [1.0, -0.2]\n",
      "t.yaml", act);
  auto motor = openBus({CanIdFilter::exact(static_cast<std::uint32_t>(act.can_id))});
  std::atomic<bool> stop{false};
  std::vector<CanFrame> to_motor;
  std::thread motor_thread([&] {
    CanFrame f;
    while (!stop.load()) {
      struct pollfd p{motor->fd(), POLLIN, 0};
      poll(&p, 1, 10);
      while (motor->receive(f)) {
        to_motor.push_back(f);
        if (to_motor.size() > 300) continue;  // quiet from now on
        mit::MotorReply r;
        r.motor_id = act.can_id;
        motor->send(mit::packReply(act, r, model.firmware.reply_format));
      }
    }
  });
  SocketCanOptions so;
  so.interface = iface();
  so.filters.push_back(CanIdFilter::exact(static_cast<std::uint32_t>(act.master_id)));
  SocketCanBus bus(so);
  hil::SocketCanArmBackendOptions bo;
  bo.reply_id = static_cast<std::uint32_t>(act.master_id);
  hil::SocketCanArmBackend backend(bus, bo);
  hil::ArmBenchController bench(act, dc, traj);
  LoopOptions lo;
  lo.max_ticks = bench.maxTicks();
  CycleLoop loop(backend, bench, lo);
  struct Finish final : CycleObserver {
    hil::SocketCanArmBackend& b;
    explicit Finish(hil::SocketCanArmBackend& backend) : b(backend) {}
    void onCycle(const CycleInput&, const SimTruth&, const CycleOutput& out) override {
      if (out.phase == static_cast<int>(hil::BenchPhase::kDone)) b.finish();
    }
  } finish(backend);
  loop.addObserver(&finish);
  loop.run();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // the last frames reach the motor thread
  stop = true;
  motor_thread.join();
  EXPECT_EQ(bench.driver().faults() & kArmFaultCommLost, kArmFaultCommLost);
  EXPECT_EQ(bench.driver().state(), ArmState::kDisabled);
  EXPECT_EQ(bench.driver().exitFrames(), dc.exit_attempts);
  EXPECT_FALSE(bench.driver().exitAcknowledged());
  ASSERT_GE(to_motor.size(), 2u);
  mit::SpecialFrame kind;
  EXPECT_TRUE(mit::isSpecialFrame(to_motor.back(), kind) && kind == mit::SpecialFrame::kExitMotorMode);
  EXPECT_EQ(to_motor[to_motor.size() - 2], mit::packCommand(act, mit::MotorCommand{}).frame);
}

}  // namespace
}  // namespace locoman
