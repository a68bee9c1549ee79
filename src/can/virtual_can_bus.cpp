#include "locoman/can/virtual_can_bus.hpp"

#include <string>

#include "locoman/core/error.hpp"

namespace locoman {

namespace {

/// splitmix64: small, seedable, the same on every platform.
std::uint64_t splitmix64(std::uint64_t& s) {
  std::uint64_t z = (s += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

bool inWindow(std::uint64_t t, std::uint64_t from, std::uint64_t until) { return from < until && t >= from && t < until; }

bool everyN(std::uint64_t k, std::uint32_t n) { return n != 0 && k % n == 0; }

/// A queue with capacity fixed at construction that keeps insertion order and
/// allows removing due entries from anywhere (stable compaction).
template <typename T>
class FixedQueue {
 public:
  explicit FixedQueue(std::size_t capacity) : items_(capacity) {}
  std::size_t size() const { return size_; }
  bool full() const { return size_ == items_.size(); }
  std::size_t free() const { return items_.size() - size_; }
  bool push(const T& item) {
    if (full()) return false;
    items_[(head_ + size_) % items_.size()] = item;
    ++size_;
    return true;
  }
  bool pop(T& item) {
    if (size_ == 0) return false;
    item = items_[head_];
    head_ = (head_ + 1) % items_.size();
    --size_;
    return true;
  }
  std::size_t capacity() const { return items_.size(); }
  void clear() {
    head_ = 0;
    size_ = 0;
  }
  T& at(std::size_t i) { return items_[(head_ + i) % items_.size()]; }
  const T& at(std::size_t i) const { return items_[(head_ + i) % items_.size()]; }
  /// Calls f(item) for each entry in order; entries for which f returns true
  /// are removed, the others keep their order.
  template <typename F>
  void removeIf(F&& f) {
    std::size_t kept = 0;
    for (std::size_t i = 0; i < size_; ++i) {
      T& item = at(i);
      if (!f(item)) {
        if (kept != i) at(kept) = item;
        ++kept;
      }
    }
    size_ = kept;
  }

 private:
  std::vector<T> items_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

/// What a fault stage decided for one frame.
struct StageResult {
  bool pass = true;       ///< false: the frame is gone
  int copies = 1;         ///< 1 or 2 (duplicate)
  std::uint32_t delay = 0;
};

struct Stage {
  CanDirectionFaults cfg;
  std::uint64_t matched = 0;
  std::uint64_t rng = 0;

  void reset(const CanDirectionFaults& c) {
    cfg = c;
    matched = 0;
    rng = c.seed;
  }

  /// Applies this stage's faults at tick t; may modify the frame (corrupt).
  StageResult apply(std::uint64_t t, CanFrame& f, CanFaultCounters& fc) {
    StageResult r;
    if (!cfg.match_all_ids && f.id != cfg.match_id) return r;
    const std::uint64_t k = ++matched;
    if (inWindow(t, cfg.silent_from_tick, cfg.silent_until_tick)) {
      ++fc.silenced;
      r.pass = false;
      return r;
    }
    bool drop = everyN(k, cfg.drop_every_n) || inWindow(t, cfg.drop_from_tick, cfg.drop_until_tick);
    if (cfg.drop_probability > 0.0) {
      // Always draw when enabled, so the sequence depends only on the frame count.
      const double u = static_cast<double>(splitmix64(rng) >> 11) * (1.0 / 9007199254740992.0);
      drop = drop || u < cfg.drop_probability;
    }
    if (drop) {
      ++fc.dropped;
      r.pass = false;
      return r;
    }
    if (everyN(k, cfg.corrupt_every_n) && cfg.corrupt_byte < f.dlc) {
      f.data[cfg.corrupt_byte] ^= cfg.corrupt_xor;
      ++fc.corrupted;
    }
    if (everyN(k, cfg.duplicate_every_n)) {
      r.copies = 2;
      ++fc.duplicated;
    }
    if (cfg.delay_ticks > 0) {
      r.delay = cfg.delay_ticks;
      ++fc.delayed;
    }
    return r;
  }
};

struct WireEntry {
  CanFrame frame;
  std::uint64_t due = 0;
  std::size_t source = 0;
};

struct DelayedEntry {
  CanFrame frame;
  std::uint64_t due = 0;
};

void validateDirection(const CanDirectionFaults& d, std::size_t i, const char* dir) {
  // The message is built only on failure, so a valid check allocates nothing (restoreState).
  const auto where = [&] { return "VirtualCanBus endpoint " + std::to_string(i) + " " + dir + " faults: "; };
  if (d.corrupt_byte > 7) throw Error(where() + "corrupt_byte must be 0..7, got " + std::to_string(d.corrupt_byte));
  if (!(d.drop_probability >= 0.0 && d.drop_probability <= 1.0))
    throw Error(where() + "drop_probability must be in [0, 1], got " + std::to_string(d.drop_probability));
  if (!d.match_all_ids && d.match_id > CanFrame::kExtendedMask) throw Error(where() + "match_id does not fit 29 bits");
}

struct EndpointImpl {
  explicit EndpointImpl(std::size_t rx_capacity) : rxq(rx_capacity), delayed(rx_capacity) {}
  Stage tx, rx;
  std::uint64_t bus_off_from = 0, bus_off_until = 0;
  CanBusState forced = CanBusState::kErrorActive;
  CanBusState last = CanBusState::kErrorActive;  ///< for transition counting
  FixedQueue<CanFrame> rxq;
  FixedQueue<DelayedEntry> delayed;
  CanFaultCounters faults{};
};

}  // namespace

struct VirtualCanBus::Impl {
  Impl(const Options& o) : wire(o.in_flight_capacity) {
    eps.reserve(o.endpoints);
    for (std::size_t i = 0; i < o.endpoints; ++i) eps.emplace_back(o.rx_queue_capacity);
  }
  FixedQueue<WireEntry> wire;
  std::vector<EndpointImpl> eps;
};

VirtualCanBus::VirtualCanBus(const Options& o) {
  if (o.endpoints == 0) throw Error("VirtualCanBus: endpoints must be >= 1");
  if (o.in_flight_capacity == 0) throw Error("VirtualCanBus: in_flight_capacity must be >= 1");
  if (o.rx_queue_capacity == 0) throw Error("VirtualCanBus: rx_queue_capacity must be >= 1");
  impl_ = std::make_unique<Impl>(o);
  endpoints_.reserve(o.endpoints);
  for (std::size_t i = 0; i < o.endpoints; ++i) endpoints_.emplace_back(new Endpoint(this, i));
}

VirtualCanBus::~VirtualCanBus() = default;

std::size_t VirtualCanBus::endpointCount() const { return endpoints_.size(); }

VirtualCanBus::Endpoint& VirtualCanBus::endpoint(std::size_t i) {
  if (i >= endpoints_.size())
    throw Error("VirtualCanBus: endpoint " + std::to_string(i) + " out of range (have " +
                std::to_string(endpoints_.size()) + ")");
  return *endpoints_[i];
}

const VirtualCanBus::Endpoint& VirtualCanBus::endpoint(std::size_t i) const {
  return const_cast<VirtualCanBus*>(this)->endpoint(i);
}

const CanFaultCounters& VirtualCanBus::faultCounters(std::size_t i) const {
  endpoint(i);  // range check
  return impl_->eps[i].faults;
}

void VirtualCanBus::setFaults(std::size_t i, const CanEndpointFaults& f) {
  endpoint(i);
  validateDirection(f.tx, i, "tx");
  validateDirection(f.rx, i, "rx");
  EndpointImpl& e = impl_->eps[i];
  e.tx.reset(f.tx);
  e.rx.reset(f.rx);
  e.bus_off_from = f.bus_off_from_tick;
  e.bus_off_until = f.bus_off_until_tick;
  refreshState(i);
}

void VirtualCanBus::setState(std::size_t i, CanBusState s) {
  endpoint(i);
  impl_->eps[i].forced = s;
  refreshState(i);
}

CanBusState VirtualCanBus::stateOf(std::size_t i) const {
  const EndpointImpl& e = impl_->eps[i];
  if (inWindow(tick_, e.bus_off_from, e.bus_off_until)) return CanBusState::kBusOff;
  return e.forced;
}

void VirtualCanBus::refreshState(std::size_t i) {
  EndpointImpl& e = impl_->eps[i];
  const CanBusState now = stateOf(i);
  if (now != e.last) {
    CanBusCounters& c = endpoints_[i]->counters_;
    if (now == CanBusState::kBusOff) ++c.bus_off_events;
    if (now == CanBusState::kErrorPassive) ++c.error_passive_events;
    e.last = now;
  }
}

CanSendResult VirtualCanBus::sendFrom(std::size_t i, const CanFrame& frame) {
  CanBusCounters& c = endpoints_[i]->counters_;
  EndpointImpl& e = impl_->eps[i];
  if (!isValidCanFrame(frame)) {
    ++c.tx_errors;
    return CanSendResult::kError;
  }
  if (stateOf(i) == CanBusState::kBusOff) {
    ++c.tx_dropped_bus_off;
    return CanSendResult::kBusOff;
  }
  if (impl_->wire.full()) {
    ++c.tx_dropped_queue_full;
    return CanSendResult::kQueueFull;
  }
  ++c.tx;
  CanFrame f = frame;
  const StageResult r = e.tx.apply(tick_, f, e.faults);
  if (!r.pass) return CanSendResult::kOk;  // the sender cannot tell
  for (int copy = 0; copy < r.copies; ++copy) {
    if (!impl_->wire.push(WireEntry{f, tick_ + 1 + r.delay, i})) break;  // duplicate lost on a full wire
    if (observer_) observer_->onWireFrame(tick_, i, f);
  }
  return CanSendResult::kOk;
}

void VirtualCanBus::deliver(std::size_t i, const CanFrame& f) {
  EndpointImpl& e = impl_->eps[i];
  if (!e.rxq.push(f)) ++endpoints_[i]->counters_.rx_dropped_queue_full;
}

void VirtualCanBus::advance() {
  ++tick_;
  const std::size_t n = endpoints_.size();
  for (std::size_t i = 0; i < n; ++i) refreshState(i);
  // Frames held back by a receive-side delay were sent earlier than anything
  // still on the wire, so they go first.
  for (std::size_t i = 0; i < n; ++i) {
    EndpointImpl& e = impl_->eps[i];
    e.delayed.removeIf([&](DelayedEntry& d) {
      if (d.due > tick_) return false;
      if (stateOf(i) == CanBusState::kBusOff)
        ++e.faults.silenced;
      else
        deliver(i, d.frame);
      return true;
    });
  }
  impl_->wire.removeIf([&](WireEntry& w) {
    if (w.due > tick_) return false;
    for (std::size_t i = 0; i < n; ++i) {
      if (i == w.source) continue;
      EndpointImpl& e = impl_->eps[i];
      if (stateOf(i) == CanBusState::kBusOff) {
        ++e.faults.silenced;
        continue;
      }
      CanFrame f = w.frame;
      const StageResult r = e.rx.apply(tick_, f, e.faults);
      if (!r.pass) continue;
      for (int copy = 0; copy < r.copies; ++copy) {
        if (r.delay == 0) {
          deliver(i, f);
        } else if (!e.delayed.push(DelayedEntry{f, tick_ + r.delay})) {
          ++endpoints_[i]->counters_.rx_dropped_queue_full;
        }
      }
    }
    return true;
  });
}

bool VirtualCanBus::receiveAt(std::size_t i, CanFrame& out) {
  EndpointImpl& e = impl_->eps[i];
  CanBusCounters& c = endpoints_[i]->counters_;
  CanFrame f;
  while (e.rxq.pop(f)) {
    if (f.error) {
      // Error frames are consumed here, like SocketCanBus does.
      ++c.error_frames;
      e.forced = stateAfterErrorFrame(e.forced, f);
      refreshState(i);
      continue;
    }
    ++c.rx;
    out = f;
    return true;
  }
  return false;
}

VirtualCanBus::State VirtualCanBus::saveState() const {
  State st;
  st.tick = tick_;
  st.in_flight_capacity = impl_->wire.capacity();
  st.rx_queue_capacity = impl_->eps.front().rxq.capacity();
  st.in_flight.reserve(impl_->wire.size());
  for (std::size_t k = 0; k < impl_->wire.size(); ++k) {
    const WireEntry& w = impl_->wire.at(k);
    st.in_flight.push_back(InFlightFrame{w.frame, w.due, w.source});
  }
  st.endpoints.resize(impl_->eps.size());
  for (std::size_t i = 0; i < impl_->eps.size(); ++i) {
    const EndpointImpl& e = impl_->eps[i];
    EndpointState& o = st.endpoints[i];
    o.faults.tx = e.tx.cfg;
    o.faults.rx = e.rx.cfg;
    o.faults.bus_off_from_tick = e.bus_off_from;
    o.faults.bus_off_until_tick = e.bus_off_until;
    o.tx_matched = e.tx.matched;
    o.rx_matched = e.rx.matched;
    o.tx_rng = e.tx.rng;
    o.rx_rng = e.rx.rng;
    o.forced = e.forced;
    o.last = e.last;
    o.counters = endpoints_[i]->counters_;
    o.fault_counters = e.faults;
    o.rx_queue.reserve(e.rxq.size());
    for (std::size_t k = 0; k < e.rxq.size(); ++k) o.rx_queue.push_back(e.rxq.at(k));
    o.delayed.reserve(e.delayed.size());
    for (std::size_t k = 0; k < e.delayed.size(); ++k)
      o.delayed.push_back(DelayedFrame{e.delayed.at(k).frame, e.delayed.at(k).due});
  }
  return st;
}

void VirtualCanBus::restoreState(const State& st) {
  // Validate everything first so a bad state leaves the bus untouched.
  const std::size_t n = impl_->eps.size();
  const std::size_t rx_cap = impl_->eps.front().rxq.capacity();
  if (st.endpoints.size() != n)
    throw Error("VirtualCanBus::restoreState: state has " + std::to_string(st.endpoints.size()) +
                " endpoints, bus has " + std::to_string(n));
  if (st.in_flight_capacity != impl_->wire.capacity() || st.rx_queue_capacity != rx_cap)
    throw Error("VirtualCanBus::restoreState: state was saved from a bus with other capacities (in flight " +
                std::to_string(st.in_flight_capacity) + ", rx " + std::to_string(st.rx_queue_capacity) +
                "; this bus " + std::to_string(impl_->wire.capacity()) + ", " + std::to_string(rx_cap) + ")");
  if (st.in_flight.size() > impl_->wire.capacity())
    throw Error("VirtualCanBus::restoreState: more in-flight frames than capacity");
  for (const InFlightFrame& w : st.in_flight)
    if (w.source >= n) throw Error("VirtualCanBus::restoreState: in-flight frame from endpoint " +
                                   std::to_string(w.source) + " out of range");
  for (std::size_t i = 0; i < n; ++i) {
    const EndpointState& o = st.endpoints[i];
    if (o.rx_queue.size() > rx_cap || o.delayed.size() > rx_cap)
      throw Error("VirtualCanBus::restoreState: endpoint " + std::to_string(i) + " queue exceeds capacity");
    validateDirection(o.faults.tx, i, "tx");
    validateDirection(o.faults.rx, i, "rx");
  }
  tick_ = st.tick;
  impl_->wire.clear();
  for (const InFlightFrame& w : st.in_flight) impl_->wire.push(WireEntry{w.frame, w.due_tick, w.source});
  for (std::size_t i = 0; i < n; ++i) {
    const EndpointState& o = st.endpoints[i];
    EndpointImpl& e = impl_->eps[i];
    e.tx.cfg = o.faults.tx;
    e.rx.cfg = o.faults.rx;
    e.bus_off_from = o.faults.bus_off_from_tick;
    e.bus_off_until = o.faults.bus_off_until_tick;
    e.tx.matched = o.tx_matched;
    e.rx.matched = o.rx_matched;
    e.tx.rng = o.tx_rng;
    e.rx.rng = o.rx_rng;
    e.forced = o.forced;
    e.last = o.last;
    endpoints_[i]->counters_ = o.counters;
    e.faults = o.fault_counters;
    e.rxq.clear();
    for (const CanFrame& f : o.rx_queue) e.rxq.push(f);
    e.delayed.clear();
    for (const DelayedFrame& d : o.delayed) e.delayed.push(DelayedEntry{d.frame, d.due_tick});
  }
}


namespace {

/// Field-by-field hashing (struct bytes would include padding).
struct Hasher {
  std::uint64_t h = kFnvOffsetBasis;
  void u64(std::uint64_t v) { fnv1a64(h, &v, sizeof v); }
  void u8(std::uint8_t v) { fnv1a64(h, &v, 1); }
  void b(bool v) { u8(v ? 1 : 0); }
  void f64(double v) { fnv1a64(h, &v, sizeof v); }
  void frame(const CanFrame& f) {
    u64(f.id);
    b(f.extended);
    b(f.rtr);
    b(f.error);
    u8(f.dlc);
    fnv1a64(h, f.data.data(), f.data.size());
  }
  void dir(const CanDirectionFaults& d) {
    b(d.match_all_ids);
    u64(d.match_id);
    u64(d.drop_every_n);
    u64(d.drop_from_tick);
    u64(d.drop_until_tick);
    f64(d.drop_probability);
    u64(d.seed);
    u64(d.delay_ticks);
    u64(d.corrupt_every_n);
    u8(d.corrupt_byte);
    u8(d.corrupt_xor);
    u64(d.duplicate_every_n);
    u64(d.silent_from_tick);
    u64(d.silent_until_tick);
  }
};

}  // namespace

std::uint64_t hashState(const VirtualCanBus::State& st) {
  Hasher x;
  x.u64(st.tick);
  x.u64(st.in_flight_capacity);
  x.u64(st.rx_queue_capacity);
  x.u64(st.in_flight.size());
  for (const auto& w : st.in_flight) {
    x.frame(w.frame);
    x.u64(w.due_tick);
    x.u64(w.source);
  }
  x.u64(st.endpoints.size());
  for (const auto& e : st.endpoints) {
    x.dir(e.faults.tx);
    x.dir(e.faults.rx);
    x.u64(e.faults.bus_off_from_tick);
    x.u64(e.faults.bus_off_until_tick);
    x.u64(e.tx_matched);
    x.u64(e.rx_matched);
    x.u64(e.tx_rng);
    x.u64(e.rx_rng);
    x.u8(static_cast<std::uint8_t>(e.forced));
    x.u8(static_cast<std::uint8_t>(e.last));
    const CanBusCounters& c = e.counters;
    for (std::uint64_t v : {c.tx, c.rx, c.tx_dropped_queue_full, c.tx_dropped_bus_off, c.tx_dropped_down, c.tx_errors,
                            c.rx_errors, c.rx_dropped_queue_full, c.error_frames, c.bus_off_events,
                            c.error_passive_events})
      x.u64(v);
    const CanFaultCounters& f = e.fault_counters;
    for (std::uint64_t v : {f.dropped, f.silenced, f.delayed, f.corrupted, f.duplicated}) x.u64(v);
    x.u64(e.rx_queue.size());
    for (const CanFrame& fr : e.rx_queue) x.frame(fr);
    x.u64(e.delayed.size());
    for (const auto& d : e.delayed) {
      x.frame(d.frame);
      x.u64(d.due_tick);
    }
  }
  return x.h;
}

std::size_t VirtualCanBus::pendingAt(std::size_t i) const { return impl_->eps[i].rxq.size(); }

CanSendResult VirtualCanBus::Endpoint::send(const CanFrame& frame) { return bus_->sendFrom(index_, frame); }
bool VirtualCanBus::Endpoint::receive(CanFrame& frame) { return bus_->receiveAt(index_, frame); }
CanBusState VirtualCanBus::Endpoint::state() const { return bus_->stateOf(index_); }
std::size_t VirtualCanBus::Endpoint::pending() const { return bus_->pendingAt(index_); }

}  // namespace locoman
