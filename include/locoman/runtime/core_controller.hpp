#pragma once
/// @file
/// Controllers on top of the LocomotionCore (locomotion/locomotion_core.hpp).
///
/// CoreController does the runtime's part of every tick and leaves one thing
/// to its subclass, makeGoal(): what the robot should do (a LocomotionGoal)
/// and the gripper command. Each tick it
///   0. runs the estimation stage (runtime/estimation_stage.hpp): the sensors
///      of the CycleInput become the EstimatedInput (estimated base state and
///      contacts, tracked objects and door) that everything below reads;
///   1. asks makeGoal() for the goal and the gripper command;
///   2. resolves the goal's arm request (LocomotionCore::armSetpoint), steps
///      the optional arm driver with it (the driver consumes in.can_rx and
///      appends its frame to out.can_tx) and records the command in
///      out.arm_command;
///   3. steps the core with the base state, the joints and the arm angle the
///      driver measured, and copies its joint commands, phase and
///      diagnostics into the output record; out.gripper = the gripper command.
///
/// Subclasses: WalkController (the goal from the operator command,
/// walk_controller.hpp), GoalController (a goal the caller sets, below), the
/// mission controller. All mutable state of CoreController is in State
/// (saveState / restoreState: a copy; the ArmDriver is a value), so a run can
/// be resumed from a copy bit for bit (the replay step debugger's goto).
/// Allocation-free in step().

#include <cstdint>
#include <optional>

#include "locoman/arm/arm_driver.hpp"
#include "locoman/locomotion/locomotion_core.hpp"
#include "locoman/locomotion/locomotion_goal.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/runtime/controller.hpp"
#include "locoman/runtime/estimated_input.hpp"
#include "locoman/runtime/estimation_stage.hpp"

namespace locoman {

/// The arm driver command for a core arm setpoint (one to one).
ArmCommand toArmCommand(const ArmSetpoint& setpoint);

class CoreController : public SnapshotableController {
 public:
  /// Output phases (CycleOutput::phase) = LocomotionCore::Phase.
  enum Phase : int {
    kStandUp = LocomotionCore::kStandUp,
    kBalance = LocomotionCore::kBalance,
    kWalking = LocomotionCore::kGoal,  ///< the goal phase (walking or standing on command)
    kHoldNoEstimate = LocomotionCore::kHoldNoEstimate,
  };

  struct State {
    LocomotionCore::State core;
    std::optional<ArmDriver> arm;      ///< the arm driver, if the controller has one
    LocomotionGoal goal;               ///< the goal of the latest tick (GoalController: the one set)
    GripperCommand gripper = GripperCommand::kKeep;
    EstimationStage::State estimation;
  };

  /// `model` must outlive the controller. `arm_driver` (may be null): when
  /// given, the controller owns an arm driver for the robot's actuator.
  CoreController(const RobotModel& model, const LocomotionConfig& loco, const MpcConfig& mpc,
                 const ArmDriverConfig* arm_driver = nullptr);

  void step(const CycleInput& in, CycleOutput& out) final;

  /// A copy of the whole state. Allocates (the arm driver's configuration
  /// strings): call it outside the 1 kHz path, like SimPlant::snapshot().
  State saveState() const;
  /// Restores a state saved from a controller built with the same model and configs.
  void restoreState(const State& state);
  /// The whole State field by field (src/runtime/controller_state.cpp):
  /// locomotion core (gait, swings, MPC plan, input and fallback), goal,
  /// gripper command, arm driver. Saves, loads (run log snapshots) and prints.
  void visitState(FieldVisitor& v) override;

  const LocomotionCore& core() const { return core_; }
  const LocomotionGoal& goal() const { return goal_; }
  GripperCommand gripper() const { return gripper_; }
  const GaitScheduler& gait() const { return core_.gait(); }
  const MpcOutput& lastPlan() const { return core_.lastPlan(); }
  const MpcInput& lastMpcInput() const { return core_.lastMpcInput(); }
  const LegController& legController() const { return core_.legController(); }
  const LocomotionConfig& config() const { return core_.config(); }
  const MpcConfig& mpcConfig() const { return core_.mpcConfig(); }
  const Vec3& standJoints(int leg) const { return core_.standJoints(leg); }
  std::uint64_t balanceStartTick() const { return core_.balanceStartTick(); }
  std::uint64_t walkStartTick() const { return core_.goalStartTick(); }
  const Vec3& filteredCommand() const { return core_.filteredCommand(); }
  const ArmDriver* armDriver() const { return arm_ ? &*arm_ : nullptr; }
  /// The estimation stage's result of the latest tick (what makeGoal() read).
  const EstimatedInput& estimated() const { return estimated_; }
  const EstimationStage& estimation() const { return estimation_; }
  /// The state estimator's configuration (config/controller/estimation.yaml) and
  /// the start position it is told; before the first step (default: EstimationConfig{}, the origin).
  void configureEstimator(const EstimationConfig& config, const Vec3& start_position_m) {
    estimation_.configureEstimator(config, start_position_m);
  }
  /// Benchmarks only (LocomotionCore::setSolvesSuppressed).
  void setSolvesSuppressed(bool suppressed) { core_.setSolvesSuppressed(suppressed); }

 protected:
  /// Updates the goal and the gripper command for this tick (both keep their
  /// previous value unless written).
  virtual void makeGoal(const EstimatedInput& in, LocomotionGoal& goal, GripperCommand& gripper) = 0;
  /// Called at the end of every step with the filled record (e.g. the mission
  /// controller's phase index instead of the core's); default: nothing.
  virtual void finishOutput(const EstimatedInput& in, CycleOutput& out) {}
  /// The objects and door the estimation stage tracks (the mission controller, at construction).
  void configureObservations(const ObservationTrackerConfig& config) { estimation_.configureObservations(config); }

 private:
  EstimationStage estimation_;
  EstimatedInput estimated_;  ///< rebuilt every tick from the input and estimation_ (not state)
  LocomotionCore core_;
  std::optional<ArmDriver> arm_;
  LocomotionGoal goal_;
  GripperCommand gripper_ = GripperCommand::kKeep;
};

/// Follows the goal and gripper command the caller sets between ticks
/// (scripted tests, tools; the mission controller fills it from a mission).
class GoalController final : public CoreController {
 public:
  using CoreController::CoreController;
  void setGoal(const LocomotionGoal& goal) { goal_request_ = goal; }
  void setGripper(GripperCommand command) { gripper_request_ = command; }

 protected:
  void makeGoal(const EstimatedInput& in, LocomotionGoal& goal, GripperCommand& gripper) override;

 private:
  LocomotionGoal goal_request_;
  GripperCommand gripper_request_ = GripperCommand::kKeep;
};

}  // namespace locoman
