#pragma once
/// @file
/// A deterministic in-process CAN bus with several endpoints, for the
/// simulator and the tests.
///
/// Time is an explicit tick counter owned by the bus. A frame sent by one
/// endpoint during tick t is delivered to every OTHER endpoint and becomes
/// readable there after the next advance(), i.e. in tick t + 1, in send order
/// (a classic CAN bus has one sender at a time, so there is one global order).
/// Injected delays add whole ticks.
///
/// Faults can be injected per endpoint and per direction (what the endpoint
/// transmits, what it receives): drop every Nth frame, drop in a tick window,
/// drop with a probability drawn from an explicitly seeded generator, delay by
/// N ticks, corrupt one byte, duplicate every Nth frame, go silent in a tick
/// window, and bus-off (scheduled or set directly). The same configuration and
/// the same call sequence always give the same deliveries.
///
/// All storage is sized at construction; send(), receive() and advance()
/// never allocate. saveState()/restoreState() capture and reinstate
/// everything that decides future deliveries (for simulator snapshots). A full in-flight queue makes send() return kQueueFull; a
/// full receive queue drops the frame and counts rx_dropped_queue_full.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "locoman/can/can_bus.hpp"
#include "locoman/core/hash.hpp"  // fnv1a64, kFnvOffsetBasis

namespace locoman {

/// Faults applied to the frames crossing one direction of one endpoint.
/// Every "every N" counter counts only the frames this stage sees that match
/// the ID filter; the k-th such frame (k = 1, 2, ...) is affected when
/// k % N == 0. Tick windows are half-open [from, until); an empty window
/// (until <= from) is off. Transmit-side faults are evaluated at the send
/// tick, receive-side faults at the delivery tick.
struct CanDirectionFaults {
  bool match_all_ids = true;          ///< false: only frames with id == match_id are affected
  std::uint32_t match_id = 0;

  std::uint32_t drop_every_n = 0;     ///< 0 = off
  std::uint64_t drop_from_tick = 0;   ///< drop window start (inclusive)
  std::uint64_t drop_until_tick = 0;  ///< drop window end (exclusive)
  double drop_probability = 0.0;      ///< 0..1; uses the generator seeded with `seed`
  std::uint64_t seed = 0;             ///< seed of this stage's generator (splitmix64)

  std::uint32_t delay_ticks = 0;      ///< extra ticks before delivery

  std::uint32_t corrupt_every_n = 0;  ///< 0 = off
  std::uint8_t corrupt_byte = 0;      ///< byte index 0..7 (must be < dlc to have an effect)
  std::uint8_t corrupt_xor = 0xFF;    ///< the byte is XORed with this mask

  std::uint32_t duplicate_every_n = 0;  ///< 0 = off; the affected frame is delivered twice

  std::uint64_t silent_from_tick = 0;   ///< silent window: nothing crosses this direction
  std::uint64_t silent_until_tick = 0;
};

/// All faults of one endpoint.
struct CanEndpointFaults {
  CanDirectionFaults tx;  ///< frames this endpoint transmits
  CanDirectionFaults rx;  ///< frames delivered to this endpoint
  /// Bus-off window [from, until): send() returns kBusOff and nothing is
  /// received; the state returns to error-active afterwards (as after a
  /// controller restart).
  std::uint64_t bus_off_from_tick = 0;
  std::uint64_t bus_off_until_tick = 0;
};

/// Counters of the injected faults, per endpoint (both directions summed).
struct CanFaultCounters {
  std::uint64_t dropped = 0;     ///< by drop_every_n, drop window or drop_probability
  std::uint64_t silenced = 0;    ///< by a silent window or bus-off
  std::uint64_t delayed = 0;
  std::uint64_t corrupted = 0;
  std::uint64_t duplicated = 0;
};

/// Observer of the frames that go onto the wire (after transmit-side faults),
/// e.g. to write a candump log. Called from send() with the send tick.
class CanTrafficObserver {
 public:
  virtual ~CanTrafficObserver() = default;
  virtual void onWireFrame(std::uint64_t tick, std::size_t endpoint, const CanFrame& frame) = 0;
};

class VirtualCanBus {
 public:
  struct Options {
    std::size_t endpoints = 2;           ///< >= 1
    std::size_t in_flight_capacity = 256;  ///< frames on the wire not yet delivered
    std::size_t rx_queue_capacity = 256;   ///< per endpoint, received but not yet read
  };

  /// One endpoint; a CanBus whose send/receive go through this bus.
  class Endpoint : public CanBus {
   public:
    CanSendResult send(const CanFrame& frame) override;
    bool receive(CanFrame& frame) override;
    CanBusState state() const override;
    const CanBusCounters& counters() const override { return counters_; }
    std::size_t index() const { return index_; }
    /// Frames waiting in this endpoint's receive queue.
    std::size_t pending() const;

   private:
    friend class VirtualCanBus;
    Endpoint(VirtualCanBus* bus, std::size_t index) : bus_(bus), index_(index) {}
    VirtualCanBus* bus_;
    std::size_t index_;
    CanBusCounters counters_{};
  };

  /// Throws Error on invalid options (no endpoints, zero capacities).
  explicit VirtualCanBus(const Options& options);
  VirtualCanBus() : VirtualCanBus(Options{}) {}
  ~VirtualCanBus();
  VirtualCanBus(const VirtualCanBus&) = delete;
  VirtualCanBus& operator=(const VirtualCanBus&) = delete;

  std::size_t endpointCount() const;
  /// Throws Error if i is out of range.
  Endpoint& endpoint(std::size_t i);
  const Endpoint& endpoint(std::size_t i) const;

  /// Current tick (starts at 0).
  std::uint64_t tick() const { return tick_; }
  /// Ends the current tick: tick() becomes tick() + 1 and every frame due by
  /// then is moved into the receive queues of the other endpoints.
  void advance();

  /// Replaces the faults of endpoint i (also resets its "every N" counters and
  /// reseeds its generators). Throws Error on invalid values (index, byte
  /// index > 7, probability outside [0, 1]).
  void setFaults(std::size_t i, const CanEndpointFaults& faults);
  /// Removes all faults of endpoint i.
  void clearFaults(std::size_t i) { setFaults(i, CanEndpointFaults{}); }
  const CanFaultCounters& faultCounters(std::size_t i) const;

  /// Forces the controller state of endpoint i (e.g. kErrorPassive, kBusOff)
  /// until changed again; a scheduled bus-off window takes precedence while
  /// it is active. kBusOff blocks traffic like the window does. An error
  /// frame received by the endpoint changes this state too (see
  /// stateAfterErrorFrame), so a test can also drive it over the bus.
  void setState(std::size_t i, CanBusState state);

  /// Observer of wire traffic, or nullptr. Not owned.
  void setObserver(CanTrafficObserver* observer) { observer_ = observer; }

  /// A frame on the wire, not yet delivered.
  struct InFlightFrame {
    CanFrame frame;
    std::uint64_t due_tick = 0;  ///< bus tick at which it is delivered
    std::size_t source = 0;      ///< sending endpoint
  };
  /// A frame held back by a receive-side delay.
  struct DelayedFrame {
    CanFrame frame;
    std::uint64_t due_tick = 0;
  };
  /// One endpoint's complete state.
  struct EndpointState {
    CanEndpointFaults faults;          ///< the configuration last set
    std::uint64_t tx_matched = 0;      ///< frames seen by the tx fault stage ("every N" count)
    std::uint64_t rx_matched = 0;
    std::uint64_t tx_rng = 0;          ///< splitmix64 state of the tx stage's generator
    std::uint64_t rx_rng = 0;
    CanBusState forced = CanBusState::kErrorActive;  ///< set by setState() or error frames
    CanBusState last = CanBusState::kErrorActive;    ///< last observed state (transition counting)
    CanBusCounters counters;
    CanFaultCounters fault_counters;
    std::vector<CanFrame> rx_queue;    ///< received, not yet read, oldest first
    std::vector<DelayedFrame> delayed; ///< in the order they were held back
  };
  /// Everything that affects the bus's future behaviour, as a value (the
  /// observer is not part of it: it is a connection, not state).
  struct State {
    std::uint64_t tick = 0;
    std::size_t in_flight_capacity = 0;
    std::size_t rx_queue_capacity = 0;
    std::vector<InFlightFrame> in_flight;  ///< in send order
    std::vector<EndpointState> endpoints;
  };

  /// Captures the full state (allocates; not for the 1 kHz path of a controller).
  State saveState() const;
  /// Reinstates a state saved from a bus with the same options; afterwards
  /// the bus behaves exactly as the saved one did. Does not allocate. Throws
  /// Error (and changes nothing) if the endpoint count or capacities differ,
  /// a queue holds more than its capacity, a source index is out of range or
  /// a fault configuration is invalid.
  void restoreState(const State& state);

 private:
  struct Impl;
  CanSendResult sendFrom(std::size_t i, const CanFrame& frame);
  bool receiveAt(std::size_t i, CanFrame& frame);
  CanBusState stateOf(std::size_t i) const;
  std::size_t pendingAt(std::size_t i) const;
  void refreshState(std::size_t i);
  void deliver(std::size_t i, const CanFrame& frame);

  std::uint64_t tick_ = 0;
  CanTrafficObserver* observer_ = nullptr;
  std::vector<std::unique_ptr<Endpoint>> endpoints_;
  std::unique_ptr<Impl> impl_;
};

/// FNV-1a 64 over every field of `state` (field by field, no padding bytes).
std::uint64_t hashState(const VirtualCanBus::State& state);

}  // namespace locoman
