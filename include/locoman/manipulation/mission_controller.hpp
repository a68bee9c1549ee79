#pragma once
/// @file
/// The mission controller: the mission state machine (mission/) on top of the
/// locomotion core, with the paper's planning stack in between.
///
/// Its pieces are pure functions of this folder (manipulation/), each with
/// its unit tests: the context gathered from the cycle input in one place
/// (context(), manipulation_context.hpp), the planning job
/// (planning_job.hpp), the plan's sample (plan_sample.hpp), the goal
/// (manipulation_goal.hpp), the config and the variant's policy
/// (mission_controller_config.hpp). This class keeps the state (State, one
/// value) and the order of the steps.
///
/// Every tick (CoreController::step calls makeGoal):
///  1. the observation: base, objects, door, gripper point (arm FK at the
///     measured arm angle), arm fault, solver failure streak (MPC and planning),
///     walk-to-pose reached, operator pause / abort (CycleInput::command);
///  2. the mission's update() -> PhaseRequest (phase, targets, safe stop);
///  3. on planning ticks (every planning.period_ticks) while the phase
///     manipulates (reach, lift, carry, place, handle, push), a planning cycle
///     is armed (PlanningPipeline): object planner task from the request
///     (lift / carry / door; the door's in runtime/door_motion.hpp), pose
///     optimisation inputs from the observation;
///     every tick the pipeline runs one slice and publishes at a fixed latency;
///  4. the LocomotionGoal: locomotion mode and targets from the request; body
///     references (height, roll, pitch, horizontal offset) and the arm target
///     and feed-forward from the published plan, resampled at this tick; the
///     manipulation force per MPC step from the plan (variants below);
///  5. the gripper command from the request.
///
/// Variants (`--controller`): locomanip (planner -> pose -> MPC with f_m,
/// eq:fm_constr), fixed_force (the planner replaced by the object's weight,
/// FixedForcePlanner), baseline (the same references for reaching, but the
/// pose optimisation and the MPC see no manipulation force: the paper's
/// baseline MPC knows nothing of the object). In every variant the arm's own
/// joint controller carries the held object's static weight (J^T m g) as
/// feed-forward, as an arm with a payload setting would.
///
/// Safe stop (docs/faults.md): arm damped hold (kp 0), legs stand still at the
/// stop height, or sit down (height safe_stop.sit_height_m) when standing is
/// no longer possible. After any end of the mission (success, failure, an
/// operator abort) the arm motor is disabled (zero command, exit motor mode)
/// safe_stop.abort_arm_disable_s later.
///
/// CycleOutput::phase is the mission phase index; phaseCount() = "done",
/// phaseCount() + 1 = "safe_stop" (phaseNames()).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "locoman/manipulation/manipulation_context.hpp"
#include "locoman/manipulation/mission_controller_config.hpp"
#include "locoman/manipulation/plan_sample.hpp"
#include "locoman/mission/mission.hpp"
#include "locoman/mission/mission_state_machine.hpp"
#include "locoman/planner/object_planner.hpp"
#include "locoman/pose/pose_config.hpp"
#include "locoman/runtime/core_controller.hpp"
#include "locoman/runtime/diagnostics.hpp"
#include "locoman/runtime/door_motion.hpp"
#include "locoman/runtime/planning_pipeline.hpp"

namespace locoman {

class MissionController final : public CoreController {
 public:
  /// Everything of the mission controller that changes from tick to tick (the mission's state machine,
  /// with the current motion's start, included), but the planning pipeline,
  /// the planners' warm starts and the core's (visitState visits those after it).
  struct State {
    MissionState mission;
    PhaseRequest request;              ///< the mission's request of the latest tick
    std::int64_t ended_at_tick = -1;   ///< first tick after the mission ended (any end; -1: running)
    std::int64_t stow_start_tick = -1; ///< start of the current stow motion (-1: not stowing)
    double stow_start_q_rad = 0.0;
    Vec3 reach_correction_m = Vec3::Zero();  ///< reach: accumulated gripper error (integral action)
    // The plan in use and the one it replaced (blended out over plan_blend_ticks).
    ManipulationPlan active_plan;
    ManipulationPlan previous_plan;
    std::uint64_t active_since_tick = 0;
    MissionDiagnostics diag;
  };

  /// `model` and `mission` must outlive the controller.
  MissionController(const RobotModel& model, const Mission& mission, const LocomotionConfig& loco,
                    const MpcConfig& mpc, const ArmDriverConfig* arm_driver, const PlannerConfig& planner,
                    const PoseConfig& pose, const MissionControllerConfig& config, MissionVariant variant);
  ~MissionController() override;

  const MissionState& missionState() const { return s_.mission; }
  const PhaseRequest& lastRequest() const { return s_.request; }
  const PlanningPipeline& pipeline() const { return *pipeline_; }
  MissionVariant variant() const { return variant_; }
  int phaseCount() const { return static_cast<int>(setup_.mission.phases.size()); }
  /// Names for CycleOutput::phase (phases, then "done", "safe_stop").
  std::vector<std::string> phaseNames() const;
  /// The whole state field by field (src/manipulation/mission_controller_state.cpp):
  /// State, the planning pipeline's published plan (planner forces and object states, pose solution),
  /// the object planner, the pose optimiser's Ipopt warm start, then the core's (`core.`).
  /// Whole only between planning cycles: see snapshotReady().
  void visitState(FieldVisitor& v) override;
  /// True while no planning cycle runs (its state is inside Ipopt, on the
  /// pipeline's coroutine stack): the run log takes snapshots only then.
  bool snapshotReady() const override;

 protected:
  void makeGoal(const EstimatedInput& in, LocomotionGoal& goal, GripperCommand& gripper) override;
  void finishOutput(const EstimatedInput& in, CycleOutput& out) override;

 private:
  void warmUpPose();
  /// The one place that reads the cycle input, the arm driver and the core for the pieces.
  ManipulationContext context(const EstimatedInput& in) const;
  void updateStow(const ManipulationContext& ctx, LocomotionGoal& g);
  void applyPlan(const ManipulationContext& ctx, LocomotionGoal& goal);
  void updateDiagnostics(const LocomotionGoal& g, double arm_q_rad);

  ManipulationSetup setup_;
  MissionVariant variant_;
  std::unique_ptr<ObjectPlanSource> source_;
  std::unique_ptr<PoseOptimizer> pose_;
  std::unique_ptr<PlanningPipeline> pipeline_;
  State s_;
  PlanSample sample_;            ///< scratch of applyPlan (no state across ticks)
  PlanSample previous_sample_;   ///< scratch of applyPlan
};

}  // namespace locoman
