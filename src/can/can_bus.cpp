#include "locoman/can/can_bus.hpp"

namespace locoman {

const char* to_string(CanSendResult r) {
  switch (r) {
    case CanSendResult::kOk: return "ok";
    case CanSendResult::kQueueFull: return "queue full";
    case CanSendResult::kBusOff: return "bus-off";
    case CanSendResult::kDown: return "down";
    case CanSendResult::kError: return "error";
  }
  return "unknown";
}

const char* to_string(CanBusState s) {
  switch (s) {
    case CanBusState::kErrorActive: return "error-active";
    case CanBusState::kErrorWarning: return "error-warning";
    case CanBusState::kErrorPassive: return "error-passive";
    case CanBusState::kBusOff: return "bus-off";
  }
  return "unknown";
}

}  // namespace locoman

namespace locoman {

CanBusState stateAfterErrorFrame(CanBusState current, const CanFrame& f) {
  if (!f.error) return current;
  const std::uint32_t cls = f.id;
  if (cls & can_error::kBusOff) return CanBusState::kBusOff;
  CanBusState next = current;
  if (cls & can_error::kRestarted) next = CanBusState::kErrorActive;
  if ((cls & can_error::kController) && f.dlc >= 2) {
    const std::uint8_t ctrl = f.data[1];
    if (ctrl & (can_error::kCtrlRxPassive | can_error::kCtrlTxPassive))
      next = CanBusState::kErrorPassive;
    else if (ctrl & (can_error::kCtrlRxWarning | can_error::kCtrlTxWarning))
      next = CanBusState::kErrorWarning;
    else if (ctrl & can_error::kCtrlActive)
      next = CanBusState::kErrorActive;
  }
  return next;
}

}  // namespace locoman
