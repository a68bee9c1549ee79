#pragma once
/// @file
/// Writes a VirtualCanBus's wire traffic as a candump log (e.g. a run's
/// can.log): attach with `bus.setObserver(&logger)`. Each frame is stamped
/// with its send tick (epoch_us + tick * tick_period_us), never a clock, so
/// the same run writes the same bytes. Outside the deterministic core: the
/// simulator's IO backend owns the bus and the logger.

#include <cstdint>

#include "locoman/can/candump.hpp"
#include "locoman/can/virtual_can_bus.hpp"

namespace locoman {

class CandumpBusLogger final : public CanTrafficObserver {
 public:
  /// @p writer is not owned and must outlive the logger.
  explicit CandumpBusLogger(CandumpWriter& writer, std::uint64_t tick_period_us = 1000, std::uint64_t epoch_us = 0)
      : writer_(writer), tick_period_us_(tick_period_us), epoch_us_(epoch_us) {}

  /// Writes one line; a failing stream throws Error out of the bus's send().
  void onWireFrame(std::uint64_t tick, std::size_t /*endpoint*/, const CanFrame& frame) override {
    writer_.write(tickTimestampUs(tick, tick_period_us_, epoch_us_), frame);
  }

 private:
  CandumpWriter& writer_;
  std::uint64_t tick_period_us_;
  std::uint64_t epoch_us_;
};

}  // namespace locoman
