#include "locoman/runtime/core_controller.hpp"

namespace locoman {

ArmCommand toArmCommand(const ArmSetpoint& s) {
  ArmCommand c;
  c.enable = s.enable;
  c.hold = s.hold;
  c.q_des_rad = s.q_rad;
  c.qd_des_radps = s.qd_radps;
  c.kp_nm_per_rad = s.kp_nm_per_rad;
  c.kd_nms_per_rad = s.kd_nms_per_rad;
  c.tau_ff_nm = s.tau_ff_nm;
  return c;
}

CoreController::CoreController(const RobotModel& model, const LocomotionConfig& loco, const MpcConfig& mpc,
                               const ArmDriverConfig* arm_driver)
    : estimation_(model, loco.tick_s), core_(model, loco, mpc) {
  if (arm_driver) arm_.emplace(model.config().arm.actuator, *arm_driver);
}

void CoreController::step(const CycleInput& in, CycleOutput& out) {
  out.tick = in.tick;
  out.can_tx.clear();
  out.diag.events = 0;
  // Stage 0: sensors -> estimate. The arm angle for the gripper's kinematics is the one the
  // driver measured last tick (the nominal one until it has a reply), as the goal logic uses.
  const double arm_q = arm_ && arm_->joint().valid ? arm_->joint().q_rad : core_.config().start.com_arm_q_rad;
  estimation_.update(in, arm_q, &core_.gait(), estimated_, out.diag.estimation);
  const EstimatedInput& est = estimated_;
  makeGoal(est, goal_, gripper_);

  LocomotionInput li;
  li.tick = in.tick;
  li.q_rad = in.q_rad;
  li.qd_radps = in.qd_radps;
  li.base = est.base;
  out.arm_command = ArmCommand{};
  if (arm_) {
    // The driver runs first so the core sees the arm angle of this tick's reply.
    out.arm_command = toArmCommand(core_.armSetpoint(goal_, li));
    out.diag.events |= arm_->step(in.tick, in.can_rx, out.arm_command, out.can_tx, out.diag.arm);
    li.arm_valid = arm_->joint().valid;
    li.arm_q_rad = arm_->joint().q_rad;
  }
  LocomotionOutput lo;
  core_.step(li, goal_, lo);
  out.joints = lo.joints;
  out.phase = lo.phase;
  out.gripper = gripper_;
  out.diag.mpc = lo.mpc;
  out.diag.loco = lo.diag;
  finishOutput(est, out);
}

CoreController::State CoreController::saveState() const {
  State s{core_.saveState(), arm_, goal_, gripper_, estimation_.saveState()};
  return s;
}

void CoreController::restoreState(const State& s) {
  core_.restoreState(s.core);
  arm_ = s.arm;
  goal_ = s.goal;
  gripper_ = s.gripper;
  estimation_.restoreState(s.estimation);
}

void GoalController::makeGoal(const EstimatedInput& in, LocomotionGoal& goal, GripperCommand& gripper) {
  goal = goal_request_;
  gripper = gripper_request_;
}

}  // namespace locoman
