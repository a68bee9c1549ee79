#pragma once
/// @file
/// A CanBus on a real Linux SocketCAN interface (can0, vcan0, ...): one
/// PF_CAN / SOCK_RAW / CAN_RAW socket, non-blocking.
///
/// - Receive filters (CAN_RAW_FILTER) limit what receive() returns, e.g. to
///   the motor's reply IDs; no filter receives every data frame.
/// - Error frames are enabled (CAN_RAW_ERR_FILTER) and consumed inside
///   receive(): they update state() (bus-off, error-passive / warning,
///   restarted) and counters().error_frames; the latest is kept for
///   diagnostics (lastErrorFrame()).
/// - send() never blocks: a full transmit queue (ENOBUFS / EAGAIN) returns
///   kQueueFull and is counted; a down interface (ENETDOWN) returns kDown.
/// - Frames the kernel dropped because our receive queue was full are counted
///   (SO_RXQ_OVFL) in counters().rx_dropped_queue_full. The kernel stamps its
///   cumulative drop count on frames queued after a loss, so the counter
///   catches up when the next frame is received.
///
/// Construction fails with a clear Error when the kernel has no CAN support
/// (socket() -> EAFNOSUPPORT), the interface does not exist, or it is down.
/// Only this file's implementation includes socket headers in src/.

#include <cstdint>
#include <string>
#include <vector>

#include "locoman/can/can_bus.hpp"

namespace locoman {

/// One kernel receive filter: a frame passes when
/// (frame_id & mask) == (id & mask), where both sides include the extended
/// and RTR flag bits. Build it with exact() or withMask().
struct CanIdFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
  bool extended = false;
  /// Only data frames with exactly this ID and format.
  static CanIdFilter exact(std::uint32_t id, bool extended = false);
  /// Data frames of this format whose ID matches under the given bit mask.
  static CanIdFilter withMask(std::uint32_t id, std::uint32_t mask, bool extended = false);
};

struct SocketCanOptions {
  std::string interface;              ///< e.g. "can0", "vcan0"
  std::vector<CanIdFilter> filters;   ///< empty: every data frame
  bool error_frames = true;           ///< subscribe to all error-frame classes
  bool receive_own_frames = false;    ///< CAN_RAW_RECV_OWN_MSGS
  int receive_buffer_bytes = 0;       ///< SO_RCVBUF; 0 = kernel default
};

class SocketCanBus : public CanBus {
 public:
  /// Opens and binds the socket. Throws Error naming the interface and the
  /// cause (no kernel CAN support, interface missing, interface down,
  /// permission, invalid filter).
  explicit SocketCanBus(const SocketCanOptions& options);
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  CanSendResult send(const CanFrame& frame) override;
  bool receive(CanFrame& frame) override;
  CanBusState state() const override { return state_; }
  const CanBusCounters& counters() const override { return counters_; }

  /// The socket, for poll()/select() by code outside the deterministic core.
  int fd() const { return fd_; }
  const std::string& interfaceName() const { return options_.interface; }
  /// The most recent error frame received (error == false if none yet).
  const CanFrame& lastErrorFrame() const { return last_error_; }
  /// errno of the most recent failed send() or receive() (0 if none).
  int lastErrno() const { return last_errno_; }

  /// True when socket(PF_CAN, SOCK_RAW, CAN_RAW) works on this kernel;
  /// otherwise false and a reason in @p why (if given).
  static bool kernelHasCan(std::string* why = nullptr);
  /// True when the named interface exists and is up; otherwise false and a
  /// reason in @p why (if given).
  static bool interfaceUp(const std::string& name, std::string* why = nullptr);

 private:
  void noteState(CanBusState next);

  SocketCanOptions options_;
  int fd_ = -1;
  CanBusState state_ = CanBusState::kErrorActive;
  CanBusCounters counters_{};
  CanFrame last_error_{};
  int last_errno_ = 0;
};

}  // namespace locoman
