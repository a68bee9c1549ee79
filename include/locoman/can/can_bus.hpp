#pragma once
/// @file
/// The bus interface every CAN user codes against: the in-process
/// VirtualCanBus endpoints (simulation, tests) and SocketCanBus (a real
/// kernel interface such as can0 or vcan0) implement it.
///
/// Both calls are non-blocking and allocate nothing, so they may be used on
/// the 1 kHz path. Errors are reported through return values, state() and
/// counters(), never thrown, so a bus problem never stops the cycle; the user
/// decides the reaction (the arm driver turns bus-off into a fault).

#include <cstdint>

#include "locoman/can/can_frame.hpp"

namespace locoman {

/// Outcome of one CanBus::send().
enum class CanSendResult : std::uint8_t {
  kOk = 0,         ///< accepted for transmission
  kQueueFull = 1,  ///< transmit queue full (ENOBUFS / EAGAIN); frame dropped, counted
  kBusOff = 2,     ///< controller is bus-off; frame dropped
  kDown = 3,       ///< interface down or endpoint closed; frame dropped
  kError = 4,      ///< any other failure (invalid frame, unexpected errno); frame dropped
};

/// Fault-confinement state of the CAN controller (ISO 11898-1), as far as the
/// implementation can observe it.
enum class CanBusState : std::uint8_t {
  kErrorActive = 0,   ///< normal operation
  kErrorWarning = 1,  ///< an error counter passed 96 (still active; informative)
  kErrorPassive = 2,  ///< an error counter passed 127
  kBusOff = 3,        ///< transmit error counter passed 255; no traffic until restart
};

/// Cumulative counters since construction (or the last reset_counters()).
struct CanBusCounters {
  std::uint64_t tx = 0;                     ///< frames accepted by send()
  std::uint64_t rx = 0;                     ///< data/RTR frames returned by receive()
  std::uint64_t tx_dropped_queue_full = 0;  ///< send() -> kQueueFull
  std::uint64_t tx_dropped_bus_off = 0;     ///< send() -> kBusOff
  std::uint64_t tx_dropped_down = 0;        ///< send() -> kDown
  std::uint64_t tx_errors = 0;              ///< send() -> kError
  std::uint64_t rx_errors = 0;              ///< failed reads, truncated/malformed frames, rx overruns
  std::uint64_t rx_dropped_queue_full = 0;  ///< frames lost because the receive queue was full
  std::uint64_t error_frames = 0;           ///< error frames seen (SocketCAN CAN_ERR_FLAG)
  std::uint64_t bus_off_events = 0;         ///< transitions into kBusOff
  std::uint64_t error_passive_events = 0;   ///< transitions into kErrorPassive
};

/// Returns a short lower-case name ("ok", "queue full", ...).
const char* to_string(CanSendResult r);
/// Returns a short lower-case name ("error-active", "bus-off", ...).
const char* to_string(CanBusState s);

/// The controller state after an error frame (SocketCAN encoding, see
/// can_error in can_frame.hpp): bus-off -> kBusOff; restarted -> kErrorActive;
/// a controller report (data[1]) of passive -> kErrorPassive, warning ->
/// kErrorWarning, active -> kErrorActive; anything else leaves @p current.
CanBusState stateAfterErrorFrame(CanBusState current, const CanFrame& error_frame);

/// A non-blocking CAN bus endpoint.
class CanBus {
 public:
  virtual ~CanBus() = default;

  /// Queues one frame for transmission without blocking. On any result other
  /// than kOk the frame is dropped and the matching counter incremented.
  virtual CanSendResult send(const CanFrame& frame) = 0;

  /// Pops the oldest received data/RTR frame into @p frame without blocking;
  /// returns false when none is pending. Error frames are consumed internally
  /// (they update state() and counters().error_frames), unless the
  /// implementation documents otherwise.
  virtual bool receive(CanFrame& frame) = 0;

  /// Current controller state.
  virtual CanBusState state() const = 0;

  /// Cumulative counters.
  virtual const CanBusCounters& counters() const = 0;
};

}  // namespace locoman
