#pragma once
/// @file
/// One classic CAN frame as it crosses the cycle boundary.

#include <array>
#include <cstdint>

#include "locoman/core/field_visitor.hpp"

namespace locoman {

struct CanFrame {
  static constexpr std::uint32_t kStandardMask = 0x7FF;
  static constexpr std::uint32_t kExtendedMask = 0x1FFFFFFF;

  std::uint32_t id = 0;      ///< 11-bit (standard) or 29-bit (extended) identifier
  bool extended = false;     ///< 29-bit identifier
  bool rtr = false;          ///< remote transmission request
  bool error = false;        ///< error frame (SocketCAN CAN_ERR_FLAG); data holds the error class
  std::uint8_t dlc = 0;      ///< 0..8
  std::array<std::uint8_t, 8> data{};

  bool operator==(const CanFrame& o) const {
    if (id != o.id || extended != o.extended || rtr != o.rtr || error != o.error || dlc != o.dlc) return false;
    for (int i = 0; i < dlc && i < 8; ++i)
      if (data[i] != o.data[i]) return false;
    return true;
  }
  bool operator!=(const CanFrame& o) const { return !(*this == o); }
};

/// The frame's fields for the log codec (core/field_visitor.hpp).
inline void visit(FieldVisitor& v, CanFrame& f) {
  v.field({"id"}, f.id);
  v.field({"extended"}, f.extended);
  v.field({"rtr"}, f.rtr);
  v.field({"error"}, f.error);
  v.field({"dlc"}, f.dlc);
  visitArray(v, "data", f.data);
}

/// True when the frame can go on a classic CAN bus: dlc <= 8 and the ID fits
/// its format (11 or 29 bits). Error frames carry the error class in the ID
/// (29 bits) and are valid when dlc <= 8.
inline bool isValidCanFrame(const CanFrame& f) {
  if (f.dlc > 8) return false;
  if (f.error) return (f.id & ~CanFrame::kExtendedMask) == 0;
  return (f.id & ~(f.extended ? CanFrame::kExtendedMask : CanFrame::kStandardMask)) == 0;
}

/// Error-frame contents as Linux SocketCAN defines them (linux/can/error.h),
/// restated here so code above src/can needs no kernel header.
namespace can_error {
constexpr std::uint32_t kTxTimeout = 0x001;  ///< ID bit: TX timeout
constexpr std::uint32_t kLostArbitration = 0x002;
constexpr std::uint32_t kController = 0x004;  ///< ID bit: controller problem, details in data[1]
constexpr std::uint32_t kProtocol = 0x008;
constexpr std::uint32_t kTransceiver = 0x010;
constexpr std::uint32_t kNoAck = 0x020;
constexpr std::uint32_t kBusOff = 0x040;
constexpr std::uint32_t kBusError = 0x080;
constexpr std::uint32_t kRestarted = 0x100;  ///< controller restarted (back to error-active)
constexpr std::uint8_t kCtrlRxOverflow = 0x01;  ///< data[1] bits
constexpr std::uint8_t kCtrlTxOverflow = 0x02;
constexpr std::uint8_t kCtrlRxWarning = 0x04;
constexpr std::uint8_t kCtrlTxWarning = 0x08;
constexpr std::uint8_t kCtrlRxPassive = 0x10;
constexpr std::uint8_t kCtrlTxPassive = 0x20;
constexpr std::uint8_t kCtrlActive = 0x40;  ///< back to error-active
constexpr std::uint8_t kErrorFrameDlc = 8;
}  // namespace can_error

}  // namespace locoman
