#pragma once
/// @file
/// The arm bench's IO backend over a real SocketCAN interface. write() sends
/// the controller's frames and then waits (ppoll, at most reply_wait_ns) for
/// the motor's reply, timestamping send and arrival with the monotonic clock:
/// that is the round-trip latency, measured here, outside the controller.
/// Frames received during the wait and in read() form the next CycleInput's
/// can_rx, in arrival order. A transition of the bus into bus-off is handed
/// to the controller as an error frame with class CAN_ERR_BUSOFF (0x40), as
/// the arm driver expects. Optionally every frame sent and received is
/// written to a candump log. There is no robot body: leg fields stay zero.

#include <csignal>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "locoman/can/candump.hpp"
#include "locoman/can/socketcan_bus.hpp"
#include "locoman/runtime/controller.hpp"

namespace locoman::hil {

struct SocketCanArmBackendOptions {
  std::uint32_t reply_id = 0;           ///< CAN id the motor replies on (master id)
  /// Longest wait for a reply after sending. Up to the period keeps 1 kHz;
  /// longer stretches slow cycles instead of missing replies (slow hosts, UML).
  std::int64_t reply_wait_ns = 900'000;
  std::string can_log_path;             ///< empty: no log
  std::size_t max_latency_samples = 600'000;  ///< preallocated (10 min at 1 kHz)
};

struct SocketCanArmBackendStats {
  std::uint64_t frames_sent = 0;
  std::uint64_t send_failures = 0;     ///< the bus refused a frame (queue full, bus-off, down)
  std::uint64_t frames_received = 0;
  std::uint64_t rx_overflow = 0;       ///< frames dropped because the input's list was full
  std::uint64_t reply_timeouts = 0;    ///< waits that ended without a reply
  std::vector<std::int64_t> latency_ns;  ///< one per answered send, in order
};

class SocketCanArmBackend final : public IoBackend {
 public:
  /// `bus` is not owned. Throws Error if the log cannot be created.
  SocketCanArmBackend(SocketCanBus& bus, const SocketCanArmBackendOptions& options);
  ~SocketCanArmBackend() override;

  bool read(std::uint64_t tick, CycleInput& in) override;
  void write(const CycleOutput& out) override;

  /// The next read() returns false (the bench has finished).
  void finish() { finished_ = true; }
  /// While *flag != 0, every input carries OperatorCommand::stop (SIGINT).
  void setStopFlag(const volatile std::sig_atomic_t* flag) { stop_flag_ = flag; }
  const SocketCanArmBackendStats& stats() const { return stats_; }
  /// Restarts the backend's clock (log timestamps and elapsedSeconds() count from here).
  void startClock();
  /// Monotonic seconds since construction or startClock().
  double elapsedSeconds() const;
  /// Flushes the candump log (if any); throws Error if writing failed.
  void flushLog();
  /// Starts the candump log at `path` (before the run; instead of
  /// options.can_log_path, for a caller that opens its outputs after the
  /// backend is built). Throws Error if it cannot be created.
  void logCanTraffic(const std::string& path);

 private:
  void take(const CanFrame& f, std::int64_t now_ns);

  SocketCanBus& bus_;
  SocketCanArmBackendOptions options_;
  std::unique_ptr<CandumpWriter> log_;
  CanFrameList pending_;
  bool finished_ = false;
  bool reported_bus_off_ = false;
  const volatile std::sig_atomic_t* stop_flag_ = nullptr;
  std::int64_t t0_ns_ = 0;
  SocketCanArmBackendStats stats_;
};

}  // namespace locoman::hil
