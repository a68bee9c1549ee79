#include "locoman/runtime/walk_controller.hpp"

namespace locoman {

void WalkController::makeGoal(const EstimatedInput& in, LocomotionGoal& goal, GripperCommand& gripper) {
  const OperatorCommand& c = in.command;
  goal.mode = (c.stop || c.pause) ? LocomotionMode::kStand : LocomotionMode::kVelocity;
  goal.gait = config().walking_gait;
  goal.vx_mps = c.vx_mps;
  goal.vy_mps = c.vy_mps;
  goal.yaw_rate_radps = c.yaw_rate_radps;
  goal.height_m = c.height_m;
  goal.has_body_reference = false;
  goal.arm = ArmGoal{};  // enabled, holding
  goal.has_manipulation_force = false;
  gripper = GripperCommand::kKeep;
}

}  // namespace locoman
