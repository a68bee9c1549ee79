#pragma once
/// @file
/// One classic CAN frame as it crosses the cycle boundary.

#include <array>
#include <cstdint>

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

}  // namespace locoman
