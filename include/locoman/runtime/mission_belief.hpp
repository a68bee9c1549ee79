#pragma once
/// @file
/// What the mission controller believes of the mission's objects and door,
/// as the estimation stage needs it (runtime/observation_tracker.hpp).

#include "locoman/mission/mission.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/runtime/observation_tracker.hpp"

namespace locoman {

/// The tracker's configuration for a mission: its boxes' grasp points, its door.
ObservationTrackerConfig missionObservationConfig(const Mission& mission, const RobotModel& model);

}  // namespace locoman
