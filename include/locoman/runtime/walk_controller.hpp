#pragma once
/// @file
/// The walking controller (baseline convex MPC, no manipulation force): a
/// CoreController whose goal comes from the operator command.
///
/// Goal each tick (CycleInput::command):
///  - stop or pause set: LocomotionMode::kStand (the gait returns to stand at
///    the next safe tick, the velocity command ramps to zero);
///  - otherwise kVelocity at (vx, vy, yaw rate) with the configured
///    walking_gait (locomotion.yaml, or --gait);
///  - height: command.height_m (0: the configured default); level trunk;
///  - the arm (if a driver is given): enabled and holding its position.
///
/// Phases (CycleOutput::phase): kStandUp, kBalance, kWalking (the goal phase),
/// kHoldNoEstimate; see locomotion/locomotion_core.hpp.

#include "locoman/runtime/core_controller.hpp"

namespace locoman {

class WalkController final : public CoreController {
 public:
  using CoreController::CoreController;

 protected:
  void makeGoal(const EstimatedInput& in, LocomotionGoal& goal, GripperCommand& gripper) override;
};

}  // namespace locoman
