// VirtualCanBus::saveState()/restoreState(): a restored bus (the same one or
// a fresh one) delivers exactly what the original delivers, with every fault
// kind active and frames in flight, delayed and unread at the save point;
// bad states are rejected; restore and the traffic after it allocate nothing.

#include <gtest/gtest.h>

#include "support/alloc_counter.hpp"

#include <atomic>
#include <cstdlib>
#include <new>
#include <vector>

#include "locoman/can/virtual_can_bus.hpp"
#include "locoman/core/error.hpp"

namespace locoman {
namespace {

const VirtualCanBus::Options kOptions{3, 64, 32};

CanFrame frame(std::uint32_t id, std::uint8_t first_byte) {
  CanFrame f;
  f.id = id;
  f.dlc = 8;
  for (int i = 0; i < 8; ++i) f.data[i] = static_cast<std::uint8_t>(first_byte + i);
  return f;
}

/// Every fault kind on some endpoint.
void configure(VirtualCanBus& bus) {
  CanEndpointFaults f0;
  f0.tx.drop_probability = 0.3;
  f0.tx.seed = 42;
  f0.tx.delay_ticks = 2;
  f0.tx.duplicate_every_n = 5;
  bus.setFaults(0, f0);
  CanEndpointFaults f1;
  f1.rx.corrupt_every_n = 3;
  f1.rx.corrupt_byte = 1;
  f1.rx.delay_ticks = 3;
  bus.setFaults(1, f1);
  CanEndpointFaults f2;
  f2.rx.drop_every_n = 4;
  f2.rx.drop_probability = 0.1;
  f2.rx.seed = 9;
  f2.rx.drop_from_tick = 20;
  f2.rx.drop_until_tick = 31;  // spans the save tick
  f2.bus_off_from_tick = 30;
  f2.bus_off_until_tick = 35;
  f2.tx.silent_from_tick = 40;
  f2.tx.silent_until_tick = 44;
  bus.setFaults(2, f2);
}

struct Read {
  std::uint64_t k;
  std::size_t endpoint;
  CanFrame frame;
  bool operator==(const Read& o) const { return k == o.k && endpoint == o.endpoint && frame == o.frame; }
};

/// Traffic as a function of the step k only: endpoint 0 sends three frames a
/// tick, endpoint 2 one every third tick; endpoints 0 and 2 read every tick,
/// endpoint 1 only every fourth (so its queue holds frames); an error-passive
/// state is forced at k = 10 and cleared at k = 50. With log == nullptr
/// nothing is recorded (no allocation).
void traffic(VirtualCanBus& bus, std::uint64_t from, std::uint64_t to, std::vector<Read>* log) {
  for (std::uint64_t k = from; k < to; ++k) {
    if (k == 10) bus.setState(1, CanBusState::kErrorPassive);
    if (k == 50) bus.setState(1, CanBusState::kErrorActive);
    for (std::uint32_t j = 0; j < 3; ++j)
      bus.endpoint(0).send(frame(0x100 + static_cast<std::uint32_t>(k % 5) + j, static_cast<std::uint8_t>(k)));
    if (k % 3 == 0) bus.endpoint(2).send(frame(0x200, static_cast<std::uint8_t>(k)));
    bus.advance();
    for (std::size_t e = 0; e < 3; ++e) {
      if (e == 1 && k % 4 != 0) continue;
      CanFrame f;
      while (bus.endpoint(e).receive(f))
        if (log) log->push_back(Read{k, e, f});
    }
  }
}

std::vector<Read> from(const std::vector<Read>& log, std::uint64_t k0) {
  std::vector<Read> out;
  for (const Read& r : log)
    if (r.k >= k0) out.push_back(r);
  return out;
}

constexpr std::uint64_t kSave = 27, kEnd = 80;

TEST(VirtualCanBusSnapshot, RestoredBusDeliversExactlyTheSame) {
  VirtualCanBus ref(kOptions);
  configure(ref);
  std::vector<Read> ref_log;
  traffic(ref, 0, kEnd, &ref_log);

  VirtualCanBus a(kOptions);
  configure(a);
  std::vector<Read> a_log;
  traffic(a, 0, kSave, &a_log);
  const VirtualCanBus::State st = a.saveState();
  // The save point has something everywhere the state must carry it.
  EXPECT_EQ(st.tick, kSave);
  EXPECT_FALSE(st.in_flight.empty());
  EXPECT_FALSE(st.endpoints[1].delayed.empty());
  EXPECT_FALSE(st.endpoints[1].rx_queue.empty());
  EXPECT_GT(st.endpoints[0].tx_matched, 0u);
  EXPECT_NE(st.endpoints[0].tx_rng, 42u);
  EXPECT_EQ(st.endpoints[1].forced, CanBusState::kErrorPassive);
  EXPECT_GT(st.endpoints[0].fault_counters.dropped, 0u);
  EXPECT_GT(st.endpoints[1].fault_counters.corrupted, 0u);
  const std::uint64_t h = hashState(st);

  std::vector<Read> cont;
  traffic(a, kSave, kEnd, &cont);
  const std::vector<Read> expect = from(ref_log, kSave);
  ASSERT_FALSE(expect.empty());
  EXPECT_TRUE(cont == expect);
  EXPECT_EQ(hashState(a.saveState()), hashState(ref.saveState()));

  a.restoreState(st);
  EXPECT_EQ(hashState(a.saveState()), h);
  std::vector<Read> again;
  traffic(a, kSave, kEnd, &again);
  EXPECT_TRUE(again == expect);

  VirtualCanBus fresh(kOptions);  // unconfigured: faults come with the state
  fresh.restoreState(st);
  EXPECT_EQ(hashState(fresh.saveState()), h);
  std::vector<Read> fresh_log;
  traffic(fresh, kSave, kEnd, &fresh_log);
  EXPECT_TRUE(fresh_log == expect);
  for (std::size_t e = 0; e < 3; ++e) {
    const CanBusCounters& c = fresh.endpoint(e).counters();
    const CanBusCounters& r = ref.endpoint(e).counters();
    EXPECT_EQ(c.tx, r.tx);
    EXPECT_EQ(c.rx, r.rx);
    EXPECT_EQ(c.tx_dropped_bus_off, r.tx_dropped_bus_off);
    EXPECT_EQ(c.bus_off_events, r.bus_off_events);
    EXPECT_EQ(c.error_passive_events, r.error_passive_events);
    EXPECT_EQ(fresh.faultCounters(e).dropped, ref.faultCounters(e).dropped);
    EXPECT_EQ(fresh.faultCounters(e).silenced, ref.faultCounters(e).silenced);
  }
  EXPECT_EQ(hashState(fresh.saveState()), hashState(ref.saveState()));

  // Configured but not restored: the continuation differs (the test can fail).
  VirtualCanBus cold(kOptions);
  configure(cold);
  std::vector<Read> cold_log;
  traffic(cold, kSave, kEnd, &cold_log);
  EXPECT_FALSE(cold_log == expect);
}

TEST(VirtualCanBusSnapshot, HashSeesQueuesAndGenerators) {
  VirtualCanBus a(kOptions);
  configure(a);
  traffic(a, 0, kSave, nullptr);
  const VirtualCanBus::State st = a.saveState();
  const std::uint64_t h = hashState(st);
  ASSERT_FALSE(st.in_flight.empty());
  ASSERT_FALSE(st.endpoints[1].rx_queue.empty());
  ASSERT_FALSE(st.endpoints[1].delayed.empty());
  auto v = st;
  v.endpoints[0].tx_rng ^= 1;
  EXPECT_NE(hashState(v), h);
  v = st;
  v.in_flight.front().frame.data[7] ^= 1;
  EXPECT_NE(hashState(v), h);
  v = st;
  v.in_flight.front().due_tick += 1;
  EXPECT_NE(hashState(v), h);
  v = st;
  v.endpoints[1].rx_queue.pop_back();
  EXPECT_NE(hashState(v), h);
  v = st;
  v.endpoints[1].delayed.front().due_tick += 1;
  EXPECT_NE(hashState(v), h);
  v = st;
  v.endpoints[2].faults.bus_off_until_tick += 1;
  EXPECT_NE(hashState(v), h);
  v = st;
  v.endpoints[2].counters.rx_dropped_queue_full += 1;
  EXPECT_NE(hashState(v), h);
  v = st;
  v.endpoints[1].last = CanBusState::kBusOff;
  EXPECT_NE(hashState(v), h);
}

TEST(VirtualCanBusSnapshot, RejectsForeignOrInvalidStatesAndChangesNothing) {
  VirtualCanBus a(kOptions);
  configure(a);
  traffic(a, 0, kSave, nullptr);
  const VirtualCanBus::State st = a.saveState();
  const std::uint64_t h = hashState(st);

  VirtualCanBus two({2, 64, 32});
  const std::uint64_t h_two = hashState(two.saveState());
  EXPECT_THROW(two.restoreState(st), Error);
  EXPECT_EQ(hashState(two.saveState()), h_two);
  VirtualCanBus other_capacity({3, 64, 16});
  EXPECT_THROW(other_capacity.restoreState(st), Error);

  auto bad = st;
  ASSERT_FALSE(bad.in_flight.empty());
  bad.in_flight.front().source = 3;
  EXPECT_THROW(a.restoreState(bad), Error);
  bad = st;
  bad.endpoints[1].faults.rx.corrupt_byte = 8;
  EXPECT_THROW(a.restoreState(bad), Error);
  bad = st;
  bad.endpoints[0].faults.tx.drop_probability = 2.0;
  EXPECT_THROW(a.restoreState(bad), Error);
  bad = st;
  bad.endpoints[2].rx_queue.assign(33, frame(1, 0));
  EXPECT_THROW(a.restoreState(bad), Error);
  bad = st;
  bad.in_flight.assign(65, VirtualCanBus::InFlightFrame{frame(1, 0), 30, 0});
  EXPECT_THROW(a.restoreState(bad), Error);
  EXPECT_EQ(hashState(a.saveState()), h);
}

TEST(VirtualCanBusSnapshot, RestoreAndTheTrafficAfterItAllocateNothing) {
  VirtualCanBus a(kOptions);
  configure(a);
  traffic(a, 0, kSave, nullptr);
  const VirtualCanBus::State st = a.saveState();
  traffic(a, kSave, kEnd, nullptr);
  const long before = test::allocationCount();
  a.restoreState(st);
  traffic(a, kSave, kEnd, nullptr);
  EXPECT_EQ(test::allocationCount() - before, 0);
}

}  // namespace
}  // namespace locoman
