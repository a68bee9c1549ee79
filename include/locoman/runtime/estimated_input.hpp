#pragma once
/// @file
/// What a controller's goal logic reads each tick: the CycleInput after the
/// controller's estimation stage (CoreController::step, first stage). The
/// base state and foot contacts are the state estimator's, the objects and
/// the door the observation tracker's (runtime/observation_tracker.hpp, with
/// their ages); joints, commands and CAN frames are the sensors' as received.
/// It keeps the field names of the CycleInput the controllers read before the
/// estimator existed, so the goal logic changed only in its parameter type.

#include <array>
#include <cstdint>

#include "locoman/runtime/cycle_records.hpp"

namespace locoman {

struct EstimatedInput {
  std::uint64_t tick = 0;
  LegJointArray q_rad{};
  LegJointArray qd_radps{};
  BaseStateEstimate base;                       ///< the estimator's; valid = false: diverged / not started
  std::array<bool, kNumLegs> foot_contact{};    ///< the contact estimator's decision
  CanFrameList can_rx;
  OperatorCommand command;
  ObjectObservationList objects{};              ///< tracked objects (valid: seen at least once)
  DoorObservation door;
};

}  // namespace locoman
