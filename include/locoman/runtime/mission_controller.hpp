#pragma once
/// @file
/// The mission controller: the mission state machine (mission/) on top of the
/// locomotion core, with the paper's planning stack in between.
///
/// Every tick (CoreController::step calls makeGoal):
///  1. the observation: base, objects, door, gripper point (arm FK at the
///     measured arm angle), arm fault, solver failure streak (MPC and planning),
///     walk-to-pose reached, operator pause / abort (CycleInput::command);
///  2. the mission's update() -> PhaseRequest (phase, targets, safe stop);
///  3. on planning ticks (every planning.period_ticks) while the phase
///     manipulates (reach, lift, carry, place, handle, push), a planning cycle
///     is armed (PlanningPipeline): object planner task from the request
///     (lift / carry / door), pose optimisation inputs from the observation;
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
/// no longer possible.
///
/// CycleOutput::phase is the mission phase index; phaseCount() = "done",
/// phaseCount() + 1 = "safe_stop" (phaseNames()).

#include <memory>
#include <string>
#include <vector>

#include "locoman/config/config_node.hpp"
#include <vector>

#include "locoman/mission/mission.hpp"
#include "locoman/mission/mission_state_machine.hpp"
#include "locoman/planner/object_planner.hpp"
#include "locoman/pose/pose_config.hpp"
#include "locoman/runtime/core_controller.hpp"
#include "locoman/runtime/planning_pipeline.hpp"

namespace locoman {

enum class MissionVariant : int { kBaseline = 0, kLocoManip = 1, kFixedForce = 2 };
const char* missionVariantName(MissionVariant v);
/// "baseline" | "locomanip" | "fixed_force"; throws Error listing them.
MissionVariant missionVariantFromName(const std::string& name);

/// config/controller/mission_controller.yaml
struct MissionControllerConfig {
  int planning_period_ticks = 33;        ///< a planning cycle every this many ticks (about 30 Hz)
  int planning_latency_ticks = 33;       ///< its result is used this many ticks after its start
  int planning_hooks_per_slice = 2;      ///< Ipopt hook points per tick (a slice's work)
  double arm_kp_nm_per_rad = 80.0;       ///< arm tracking gains while manipulating
  double arm_kd_nms_per_rad = 2.5;
  double damped_hold_kd_nms_per_rad = 3.0;  ///< safe stop: damping only
  double sit_height_m = 0.22;            ///< safe stop when standing is impossible
  double com_height_ref_m = 0.0;         ///< pose eq:nlp_cost reference; 0: stand height + CoM offset
};
MissionControllerConfig loadMissionControllerConfig(const std::string& path);
/// Same with `--set` overrides applied to the file's tree first (ConfigNode::loadFile).
MissionControllerConfig loadMissionControllerConfig(const std::string& path, const std::vector<ConfigOverride>& overrides);
MissionControllerConfig loadMissionControllerConfigFromString(const std::string& text, const std::string& source);

class MissionController final : public CoreController {
 public:
  /// `model` and `mission` must outlive the controller.
  MissionController(const RobotModel& model, const Mission& mission, const LocomotionConfig& loco,
                    const MpcConfig& mpc, const ArmDriverConfig* arm_driver, const PlannerConfig& planner,
                    const PoseConfig& pose, const MissionControllerConfig& config, MissionVariant variant);
  ~MissionController() override;

  const MissionState& missionState() const { return mission_state_; }
  const PhaseRequest& lastRequest() const { return request_; }
  const PlanningPipeline& pipeline() const { return *pipeline_; }
  MissionVariant variant() const { return variant_; }
  int phaseCount() const { return static_cast<int>(mission_.phases.size()); }
  /// Names for CycleOutput::phase (phases, then "done", "safe_stop").
  std::vector<std::string> phaseNames() const;
  /// The whole state field by field (src/runtime/controller_state.cpp):
  /// mission state machine, request, the planning pipeline's published plan
  /// (planner forces and object states, pose solution), the object planner,
  /// the pose optimiser's Ipopt warm start, then the core's (`core.`).
  /// Whole only between planning cycles: see snapshotReady().
  void visitState(FieldVisitor& v) override;
  /// True while no planning cycle runs (its state is inside Ipopt, on the
  /// pipeline's coroutine stack): the run log takes snapshots only then.
  bool snapshotReady() const override;

 protected:
  void makeGoal(const CycleInput& in, LocomotionGoal& goal, GripperCommand& gripper) override;
  void finishOutput(const CycleInput& in, CycleOutput& out) override;

 private:
  void warmUpPose();
  MissionObservation observe(const CycleInput& in) const;
  bool manipulating(const PhaseRequest& r) const;
  void armPlanningCycle(const CycleInput& in, const MissionObservation& obs);
  void applyPlan(const CycleInput& in, LocomotionGoal& goal);
  double heldMass() const;
  Vec3 gripperWorld(const CycleInput& in, double arm_q) const;

  const RobotModel& model_;
  const Mission& mission_;
  MissionControllerConfig config_;
  MissionVariant variant_;
  std::unique_ptr<ObjectPlanSource> source_;
  std::unique_ptr<PoseOptimizer> pose_;
  std::unique_ptr<PlanningPipeline> pipeline_;
  MissionState mission_state_;
  PhaseRequest request_;
  int last_phase_ = -2;
  SubPhase last_sub_phase_ = SubPhase::kNone;
  std::uint64_t motion_start_tick_ = 0;   ///< tick the current manipulation motion began
  Vec3 motion_start_gripper_m_ = Vec3::Zero();
  double motion_start_arm_q_rad_ = 0.0;
  MissionDiagnostics diag_;
};

}  // namespace locoman
