// VirtualCanBus: delivery tick and order, queue limits, and every injected fault.

#include <gtest/gtest.h>

#include "support/alloc_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <memory>
#include <new>
#include <vector>

#include "locoman/can/virtual_can_bus.hpp"
#include "locoman/core/error.hpp"

namespace locoman {
namespace {

CanFrame frame(std::uint32_t id, std::uint8_t first_byte = 0, std::uint8_t dlc = 8) {
  CanFrame f;
  f.id = id;
  f.dlc = dlc;
  for (int i = 0; i < dlc; ++i) f.data[i] = static_cast<std::uint8_t>(first_byte + i);
  return f;
}

std::vector<CanFrame> drain(CanBus& bus) {
  std::vector<CanFrame> out;
  CanFrame f;
  while (bus.receive(f)) out.push_back(f);
  return out;
}

/// Sends one frame per tick from endpoint 0 (id 0x100 + k, byte k) for `n`
/// ticks and returns, per tick, what endpoint 1 read after the advance.
std::vector<std::vector<CanFrame>> pump(VirtualCanBus& bus, int n, int extra_ticks = 5) {
  std::vector<std::vector<CanFrame>> got;
  for (int k = 0; k < n + extra_ticks; ++k) {
    if (k < n) {
      EXPECT_EQ(bus.endpoint(0).send(frame(0x100 + k, static_cast<std::uint8_t>(k))), CanSendResult::kOk);
    }
    bus.advance();
    got.push_back(drain(bus.endpoint(1)));
  }
  return got;
}

std::vector<std::uint32_t> ids(const std::vector<std::vector<CanFrame>>& per_tick) {
  std::vector<std::uint32_t> out;
  for (const auto& t : per_tick)
    for (const auto& f : t) out.push_back(f.id);
  return out;
}

TEST(VirtualCanBus, DeliversNextTickToAllOtherEndpointsInSendOrder) {
  VirtualCanBus bus({3, 64, 64});
  EXPECT_EQ(bus.tick(), 0u);
  ASSERT_EQ(bus.endpoint(0).send(frame(0x10)), CanSendResult::kOk);
  ASSERT_EQ(bus.endpoint(1).send(frame(0x20)), CanSendResult::kOk);
  ASSERT_EQ(bus.endpoint(0).send(frame(0x11)), CanSendResult::kOk);
  // Nothing is readable within the same tick.
  CanFrame f;
  for (std::size_t i = 0; i < 3; ++i) EXPECT_FALSE(bus.endpoint(i).receive(f));
  bus.advance();
  EXPECT_EQ(bus.tick(), 1u);
  auto r0 = drain(bus.endpoint(0));
  auto r1 = drain(bus.endpoint(1));
  auto r2 = drain(bus.endpoint(2));
  ASSERT_EQ(r0.size(), 1u);  // not its own frames
  EXPECT_EQ(r0[0].id, 0x20u);
  ASSERT_EQ(r1.size(), 2u);
  EXPECT_EQ(r1[0].id, 0x10u);
  EXPECT_EQ(r1[1].id, 0x11u);
  ASSERT_EQ(r2.size(), 3u);
  EXPECT_EQ(r2[0].id, 0x10u);
  EXPECT_EQ(r2[1].id, 0x20u);
  EXPECT_EQ(r2[2].id, 0x11u);
  EXPECT_EQ(r2[0], frame(0x10));
  EXPECT_EQ(bus.endpoint(0).counters().tx, 2u);
  EXPECT_EQ(bus.endpoint(2).counters().rx, 3u);
  bus.advance();
  for (std::size_t i = 0; i < 3; ++i) EXPECT_FALSE(bus.endpoint(i).receive(f));
}

TEST(VirtualCanBus, UnreadFramesStayQueuedAcrossTicks) {
  VirtualCanBus bus;
  bus.endpoint(0).send(frame(1));
  bus.advance();
  bus.endpoint(0).send(frame(2));
  bus.advance();
  EXPECT_EQ(bus.endpoint(1).pending(), 2u);
  auto r = drain(bus.endpoint(1));
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].id, 1u);
  EXPECT_EQ(r[1].id, 2u);
}

TEST(VirtualCanBus, RejectsInvalidFramesAndOptions) {
  VirtualCanBus bus;
  CanFrame f = frame(0x800);  // does not fit 11 bits
  EXPECT_EQ(bus.endpoint(0).send(f), CanSendResult::kError);
  f.extended = true;
  EXPECT_EQ(bus.endpoint(0).send(f), CanSendResult::kOk);
  f = frame(1);
  f.dlc = 9;
  EXPECT_EQ(bus.endpoint(0).send(f), CanSendResult::kError);
  EXPECT_EQ(bus.endpoint(0).counters().tx_errors, 2u);
  EXPECT_THROW(VirtualCanBus({0, 4, 4}), Error);
  EXPECT_THROW(VirtualCanBus({2, 0, 4}), Error);
  EXPECT_THROW(VirtualCanBus({2, 4, 0}), Error);
  EXPECT_THROW(bus.endpoint(2), Error);
  CanEndpointFaults bad;
  bad.rx.corrupt_byte = 8;
  EXPECT_THROW(bus.setFaults(0, bad), Error);
  bad = {};
  bad.tx.drop_probability = 1.5;
  EXPECT_THROW(bus.setFaults(0, bad), Error);
  EXPECT_THROW(bus.setFaults(5, CanEndpointFaults{}), Error);
}

TEST(VirtualCanBus, FullWireReportsQueueFullAndFullRxQueueCountsDrops) {
  VirtualCanBus bus({2, 3, 2});
  for (int i = 0; i < 3; ++i) EXPECT_EQ(bus.endpoint(0).send(frame(i)), CanSendResult::kOk);
  EXPECT_EQ(bus.endpoint(0).send(frame(9)), CanSendResult::kQueueFull);
  EXPECT_EQ(bus.endpoint(0).counters().tx_dropped_queue_full, 1u);
  EXPECT_EQ(bus.endpoint(0).counters().tx, 3u);
  bus.advance();
  // Receive queue holds 2; the third is dropped and counted.
  EXPECT_EQ(bus.endpoint(1).counters().rx_dropped_queue_full, 1u);
  auto r = drain(bus.endpoint(1));
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].id, 0u);
  EXPECT_EQ(r[1].id, 1u);
}

TEST(VirtualCanBus, DropEveryNthOnTransmit) {
  VirtualCanBus bus;
  CanEndpointFaults f;
  f.tx.drop_every_n = 3;
  bus.setFaults(0, f);
  auto got = ids(pump(bus, 9));
  EXPECT_EQ(got, (std::vector<std::uint32_t>{0x100, 0x101, 0x103, 0x104, 0x106, 0x107}));
  EXPECT_EQ(bus.faultCounters(0).dropped, 3u);
  EXPECT_EQ(bus.endpoint(0).counters().tx, 9u);  // the sender cannot tell
}

TEST(VirtualCanBus, DropWindowOnReceiveUsesDeliveryTick) {
  VirtualCanBus bus;
  CanEndpointFaults f;
  f.rx.drop_from_tick = 3;  // frames delivered in ticks 3 and 4 (sent in 2 and 3)
  f.rx.drop_until_tick = 5;
  bus.setFaults(1, f);
  auto got = ids(pump(bus, 6));
  EXPECT_EQ(got, (std::vector<std::uint32_t>{0x100, 0x101, 0x104, 0x105}));
  EXPECT_EQ(bus.faultCounters(1).dropped, 2u);
}

TEST(VirtualCanBus, ReceiveFaultsAffectOnlyThatEndpoint) {
  VirtualCanBus bus({3, 64, 64});
  CanEndpointFaults f;
  f.rx.drop_every_n = 1;
  bus.setFaults(2, f);
  bus.endpoint(0).send(frame(7));
  bus.advance();
  EXPECT_EQ(drain(bus.endpoint(1)).size(), 1u);
  EXPECT_EQ(drain(bus.endpoint(2)).size(), 0u);
}

TEST(VirtualCanBus, SeededProbabilisticDropIsReproducible) {
  auto run = [](std::uint64_t seed) {
    VirtualCanBus bus({2, 8, 8});
    CanEndpointFaults f;
    f.tx.drop_probability = 0.3;
    f.tx.seed = seed;
    bus.setFaults(0, f);
    return ids(pump(bus, 200, 1));
  };
  const auto a = run(42), b = run(42), c = run(7);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  // About 30 % dropped (binomial, 200 trials: far outside 3 sigma would be < 40 or > 80 kept lost).
  EXPECT_GT(a.size(), 110u);
  EXPECT_LT(a.size(), 170u);
}

TEST(VirtualCanBus, DelayOnTransmitAddsTicksAndKeepsOrder) {
  VirtualCanBus bus;
  CanEndpointFaults f;
  f.tx.delay_ticks = 3;
  bus.setFaults(0, f);
  auto per_tick = pump(bus, 3, 6);
  // Sent in ticks 0, 1, 2 -> delivered after advance to 4, 5, 6 (indices 3, 4, 5).
  for (int k = 0; k < 9; ++k) {
    if (k >= 3 && k <= 5) {
      ASSERT_EQ(per_tick[k].size(), 1u) << k;
      EXPECT_EQ(per_tick[k][0].id, 0x100u + (k - 3));
    } else {
      EXPECT_TRUE(per_tick[k].empty()) << k;
    }
  }
  EXPECT_EQ(bus.faultCounters(0).delayed, 3u);
}

TEST(VirtualCanBus, DelayOnReceiveLetsOtherTrafficOvertake) {
  VirtualCanBus bus({3, 64, 64});
  CanEndpointFaults f;
  f.rx.delay_ticks = 2;
  f.rx.match_all_ids = false;
  f.rx.match_id = 0x10;  // only frames with id 0x10 are held back at endpoint 2
  bus.setFaults(2, f);
  bus.endpoint(0).send(frame(0x10));
  bus.endpoint(1).send(frame(0x20));
  bus.advance();  // tick 1
  auto a = drain(bus.endpoint(2));
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].id, 0x20u);
  bus.advance();  // tick 2
  EXPECT_TRUE(drain(bus.endpoint(2)).empty());
  bus.endpoint(1).send(frame(0x21));
  bus.advance();  // tick 3: the delayed frame first (sent earlier), then the fresh one
  auto b = drain(bus.endpoint(2));
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0].id, 0x10u);
  EXPECT_EQ(b[1].id, 0x21u);
  // Endpoint 1 got 0x10 undelayed.
  auto c = drain(bus.endpoint(1));
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].id, 0x10u);
}

TEST(VirtualCanBus, CorruptsOneByteOfEveryNthFrame) {
  VirtualCanBus bus;
  CanEndpointFaults f;
  f.rx.corrupt_every_n = 2;
  f.rx.corrupt_byte = 7;
  f.rx.corrupt_xor = 0x0F;
  bus.setFaults(1, f);
  auto per_tick = pump(bus, 4, 1);
  std::vector<CanFrame> got;
  for (auto& t : per_tick)
    for (auto& fr : t) got.push_back(fr);
  ASSERT_EQ(got.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    CanFrame expect = frame(0x100 + k, static_cast<std::uint8_t>(k));
    if (k % 2 == 1) expect.data[7] ^= 0x0F;
    EXPECT_EQ(got[k], expect) << k;
  }
  EXPECT_EQ(bus.faultCounters(1).corrupted, 2u);
  // A byte beyond the DLC cannot be corrupted: the frame passes unchanged.
  bus.endpoint(0).send(frame(0x55, 0, 2));
  bus.endpoint(0).send(frame(0x56, 0, 2));
  bus.advance();
  auto r = drain(bus.endpoint(1));
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[1], frame(0x56, 0, 2));
}

TEST(VirtualCanBus, DuplicatesEveryNthFrame) {
  VirtualCanBus bus;
  CanEndpointFaults f;
  f.tx.duplicate_every_n = 2;
  bus.setFaults(0, f);
  auto got = ids(pump(bus, 4));
  EXPECT_EQ(got, (std::vector<std::uint32_t>{0x100, 0x101, 0x101, 0x102, 0x103, 0x103}));
  EXPECT_EQ(bus.faultCounters(0).duplicated, 2u);
}

TEST(VirtualCanBus, SilentWindowStopsTransmitAndReceive) {
  VirtualCanBus bus;
  CanEndpointFaults f;
  f.tx.silent_from_tick = 2;
  f.tx.silent_until_tick = 4;
  bus.setFaults(0, f);
  auto got = ids(pump(bus, 6));
  EXPECT_EQ(got, (std::vector<std::uint32_t>{0x100, 0x101, 0x104, 0x105}));
  EXPECT_EQ(bus.faultCounters(0).silenced, 2u);
  // Receive-side silence at endpoint 1 hides the other direction only.
  VirtualCanBus bus2;
  CanEndpointFaults g;
  g.rx.silent_from_tick = 0;
  g.rx.silent_until_tick = 100;
  bus2.setFaults(1, g);
  bus2.endpoint(0).send(frame(1));
  bus2.endpoint(1).send(frame(2));
  bus2.advance();
  EXPECT_TRUE(drain(bus2.endpoint(1)).empty());
  EXPECT_EQ(drain(bus2.endpoint(0)).size(), 1u);
}

TEST(VirtualCanBus, IdFilterLimitsFaultsToOneId) {
  VirtualCanBus bus;
  CanEndpointFaults f;
  f.tx.match_all_ids = false;
  f.tx.match_id = 0x102;
  f.tx.drop_every_n = 1;
  bus.setFaults(0, f);
  auto got = ids(pump(bus, 4));
  EXPECT_EQ(got, (std::vector<std::uint32_t>{0x100, 0x101, 0x103}));
}

TEST(VirtualCanBus, ScheduledBusOffBlocksTrafficAndRecovers) {
  VirtualCanBus bus;
  CanEndpointFaults f;
  f.bus_off_from_tick = 2;
  f.bus_off_until_tick = 4;
  bus.setFaults(1, f);
  std::vector<CanSendResult> results;
  std::vector<CanBusState> states;
  std::vector<std::size_t> received;
  for (int k = 0; k < 6; ++k) {
    states.push_back(bus.endpoint(1).state());
    results.push_back(bus.endpoint(1).send(frame(0x200 + k)));
    bus.endpoint(0).send(frame(0x300 + k));
    bus.advance();
    received.push_back(drain(bus.endpoint(1)).size());
  }
  using S = CanBusState;
  using R = CanSendResult;
  EXPECT_EQ(states, (std::vector<S>{S::kErrorActive, S::kErrorActive, S::kBusOff, S::kBusOff, S::kErrorActive,
                                    S::kErrorActive}));
  EXPECT_EQ(results, (std::vector<R>{R::kOk, R::kOk, R::kBusOff, R::kBusOff, R::kOk, R::kOk}));
  // Delivered in ticks 1..6; ticks 2 and 3 fall in the window.
  EXPECT_EQ(received, (std::vector<std::size_t>{1, 0, 0, 1, 1, 1}));
  EXPECT_EQ(bus.endpoint(1).counters().bus_off_events, 1u);
  EXPECT_EQ(bus.endpoint(1).counters().tx_dropped_bus_off, 2u);
  // Endpoint 0 saw only what endpoint 1 sent outside the window.
  EXPECT_EQ(ids({drain(bus.endpoint(0))}), (std::vector<std::uint32_t>{0x200, 0x201, 0x204, 0x205}));
}

TEST(VirtualCanBus, ForcedStatesAndErrorFramesOverTheBus) {
  VirtualCanBus bus;
  bus.setState(0, CanBusState::kErrorPassive);
  EXPECT_EQ(bus.endpoint(0).state(), CanBusState::kErrorPassive);
  EXPECT_EQ(bus.endpoint(0).send(frame(1)), CanSendResult::kOk);  // passive still transmits
  EXPECT_EQ(bus.endpoint(0).counters().error_passive_events, 1u);
  bus.setState(0, CanBusState::kBusOff);
  EXPECT_EQ(bus.endpoint(0).send(frame(1)), CanSendResult::kBusOff);
  bus.setState(0, CanBusState::kErrorActive);
  EXPECT_EQ(bus.endpoint(0).send(frame(1)), CanSendResult::kOk);

  // An error frame (bus-off class) sent by endpoint 0 drives endpoint 1's state.
  CanFrame err;
  err.error = true;
  err.id = can_error::kBusOff;
  err.dlc = can_error::kErrorFrameDlc;
  EXPECT_EQ(bus.endpoint(0).send(err), CanSendResult::kOk);
  bus.advance();
  CanFrame f;
  int data_frames = 0;
  while (bus.endpoint(1).receive(f)) ++data_frames;
  EXPECT_EQ(data_frames, 2);  // the two data frames; the error frame is consumed
  EXPECT_EQ(bus.endpoint(1).counters().error_frames, 1u);
  EXPECT_EQ(bus.endpoint(1).state(), CanBusState::kBusOff);
  EXPECT_EQ(bus.endpoint(1).counters().bus_off_events, 1u);
  // Controller report "passive" then "restarted".
  bus.setState(1, CanBusState::kErrorActive);
  err.id = can_error::kController;
  err.data[1] = can_error::kCtrlTxPassive;
  bus.endpoint(0).send(err);
  bus.advance();
  EXPECT_FALSE(bus.endpoint(1).receive(f));
  EXPECT_EQ(bus.endpoint(1).state(), CanBusState::kErrorPassive);
  err.id = can_error::kRestarted;
  err.data[1] = 0;
  bus.endpoint(0).send(err);
  bus.advance();
  EXPECT_FALSE(bus.endpoint(1).receive(f));
  EXPECT_EQ(bus.endpoint(1).state(), CanBusState::kErrorActive);
}

TEST(VirtualCanBus, ObserverSeesWireFramesAfterTransmitFaults) {
  struct Tap : CanTrafficObserver {
    std::vector<std::pair<std::uint64_t, std::size_t>> seen;
    void onWireFrame(std::uint64_t tick, std::size_t ep, const CanFrame&) override { seen.emplace_back(tick, ep); }
  } tap;
  VirtualCanBus bus;
  bus.setObserver(&tap);
  CanEndpointFaults f;
  f.tx.drop_every_n = 2;
  bus.setFaults(1, f);
  bus.endpoint(0).send(frame(1));
  bus.advance();
  bus.endpoint(1).send(frame(2));
  bus.endpoint(1).send(frame(3));  // dropped: never on the wire
  bus.advance();
  ASSERT_EQ(tap.seen.size(), 2u);
  EXPECT_EQ(tap.seen[0], std::make_pair(std::uint64_t{0}, std::size_t{0}));
  EXPECT_EQ(tap.seen[1], std::make_pair(std::uint64_t{1}, std::size_t{1}));
}

TEST(VirtualCanBus, SameScenarioGivesSameDeliveries) {
  auto run = [] {
    VirtualCanBus bus({3, 32, 32});
    CanEndpointFaults a;
    a.tx.drop_every_n = 5;
    a.tx.duplicate_every_n = 3;
    a.rx.delay_ticks = 1;
    bus.setFaults(0, a);
    CanEndpointFaults b;
    b.rx.corrupt_every_n = 4;
    b.rx.corrupt_byte = 1;
    b.bus_off_from_tick = 20;
    b.bus_off_until_tick = 25;
    bus.setFaults(2, b);
    std::vector<CanFrame> log;
    for (int k = 0; k < 60; ++k) {
      for (std::size_t e = 0; e < 3; ++e) bus.endpoint(e).send(frame(0x100 * (e + 1) + (k % 16), k));
      bus.advance();
      for (std::size_t e = 0; e < 3; ++e)
        for (auto& f : drain(bus.endpoint(e))) log.push_back(f);
    }
    return log;
  };
  EXPECT_EQ(run(), run());
}

TEST(VirtualCanBus, SteadyStateAllocatesNothing) {
  struct Tap : CanTrafficObserver {
    std::uint64_t n = 0;
    void onWireFrame(std::uint64_t, std::size_t, const CanFrame&) override { ++n; }
  } tap;
  VirtualCanBus bus({3, 16, 16});
  bus.setObserver(&tap);
  CanEndpointFaults a;
  a.tx.drop_every_n = 5;
  a.tx.duplicate_every_n = 3;
  a.tx.delay_ticks = 2;
  a.rx.drop_probability = 0.1;
  a.rx.seed = 3;
  bus.setFaults(0, a);
  CanEndpointFaults b;
  b.rx.corrupt_every_n = 2;
  b.rx.delay_ticks = 1;
  b.bus_off_from_tick = 100;
  b.bus_off_until_tick = 150;
  bus.setFaults(1, b);
  CanFrame err;
  err.error = true;
  err.id = can_error::kController;
  err.dlc = 8;
  err.data[1] = can_error::kCtrlTxWarning;
  const long before = test::allocationCount();
  CanFrame f;
  for (int k = 0; k < 1000; ++k) {
    for (std::size_t e = 0; e < 3; ++e) bus.endpoint(e).send(frame(0x10 + e, k));
    if (k % 100 == 0) bus.endpoint(2).send(err);
    bus.advance();
    for (std::size_t e = 0; e < 3; ++e)
      while (bus.endpoint(e).receive(f)) {
      }
  }
  EXPECT_EQ(test::allocationCount() - before, 0);
  // The counter does see allocations (the check above can fail).
  const long probe = test::allocationCount();
  auto v = std::make_unique<std::vector<int>>(10);
  EXPECT_GT(test::allocationCount() - probe, 0);
  EXPECT_GT(tap.n, 2000u);
  EXPECT_GT(bus.endpoint(2).counters().rx, 1500u);
}

TEST(CanBus, NamesAndErrorFrameStates) {
  EXPECT_STREQ(to_string(CanSendResult::kQueueFull), "queue full");
  EXPECT_STREQ(to_string(CanBusState::kBusOff), "bus-off");
  CanFrame e;
  e.error = true;
  e.dlc = 8;
  e.id = can_error::kController;
  e.data[1] = can_error::kCtrlRxWarning;
  EXPECT_EQ(stateAfterErrorFrame(CanBusState::kErrorActive, e), CanBusState::kErrorWarning);
  e.data[1] = can_error::kCtrlActive;
  EXPECT_EQ(stateAfterErrorFrame(CanBusState::kErrorPassive, e), CanBusState::kErrorActive);
  e.id = can_error::kNoAck;
  EXPECT_EQ(stateAfterErrorFrame(CanBusState::kErrorPassive, e), CanBusState::kErrorPassive);
  CanFrame d;  // not an error frame
  EXPECT_EQ(stateAfterErrorFrame(CanBusState::kBusOff, d), CanBusState::kBusOff);
}

}  // namespace
}  // namespace locoman
