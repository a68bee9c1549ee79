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

#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "locoman/config/config_node.hpp"
#include "locoman/core/tick.hpp"
#include <vector>

#include "locoman/mission/mission.hpp"
#include "locoman/mission/mission_state_machine.hpp"
#include "locoman/planner/object_planner.hpp"
#include "locoman/pose/pose_config.hpp"
#include "locoman/runtime/core_controller.hpp"
#include "locoman/runtime/door_motion.hpp"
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
  int planning_hooks_per_slice = 1;      ///< Ipopt hook points per tick (a slice's work)
  /// Hook points that end a slice (poseHookBit); the others do not count.
  std::uint8_t planning_yield_points = kAllPoseHookPoints;
  int plan_blend_ticks = 33;             ///< a new plan takes over from the last one linearly over this many ticks (0: at once)
  double arm_kp_nm_per_rad = 80.0;       ///< arm tracking gains while manipulating
  double arm_kd_nms_per_rad = 2.5;
  double damped_hold_kd_nms_per_rad = 3.0;  ///< safe stop: damping only
  double arm_stow_q_rad = 0.0;           ///< arm angle without an object (hold phases), reached at
  double arm_stow_speed_radps = 1.0;     ///< about this mean rate (minimum-jerk)
  double reach_integral_gain_per_s = 1.0;  ///< reach: target += gain * dt * (grasp point - gripper)
  double reach_correction_max_m = 0.03;    ///< bound of that correction
  double reach_clearance_m = 0.005;        ///< reach: the tip's aim above its resting height on the face
  double reach_com_shift_max_m = 0.02;     ///< reach: the pose's horizontal CoM within this of the feet's centre (-1: off)
  /// The planner's vertical force on a held object is bounded by what the arm
  /// can hold: this fraction of its torque limit over the load's lever (0: off) ...
  double arm_capacity_fraction = 1.0;
  double arm_capacity_min_lever_m = 0.05;  ///< ... with the lever at least this
  double sit_height_m = 0.22;            ///< safe stop when standing is impossible
  /// Once the mission has failed or was aborted: the final, damped hold lasts
  /// this long, then the arm motor is disabled. After success the arm holds
  /// (the payload compensated) through the post-mission hold, then is disabled.
  int abort_arm_disable_ticks = 500;
  /// After the mission's end (its last phase succeeded, or its safe stop began) the run goes on this
  /// long, standing still with a held payload compensated, and every tick of it is judged like the
  /// mission's (`locoman run`: a fall-limit breach in it fails the run, `fell_after_mission`).
  double post_mission_hold_s = 3.0;
  /// The post-mission hold in ticks (of kTickSeconds, the tick every config is checked against).
  std::int64_t postMissionHoldTicks() const { return std::llround(post_mission_hold_s / kTickSeconds); }
  double com_height_ref_m = 0.0;         ///< pose eq:nlp_cost reference; 0: stand height + CoM offset
  /// Static balance of the pose optimisation: the CoM of robot and held object
  /// stays this far inside the feet's rectangle (< 0: no bound).
  double support_margin_m = 0.06;
  double support_weight = 1.0e4;         ///< its penalty outside, 1/m^2 (pose eq:nlp_cost units)
  /// Walking with a held load: the footholds shift under the CoM of robot and load, at most this far.
  double foothold_shift_max_m = 0.2;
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
  void makeGoal(const EstimatedInput& in, LocomotionGoal& goal, GripperCommand& gripper) override;
  void finishOutput(const EstimatedInput& in, CycleOutput& out) override;

 private:
  void warmUpPose();
  MissionObservation observe(const EstimatedInput& in) const;
  bool manipulating(const PhaseRequest& r) const;
  void armPlanningCycle(const EstimatedInput& in, const MissionObservation& obs);
  /// The vertical force the arm can hold on the held object now (0: none held).
  double armLiftCapacity(const EstimatedInput& in, const MissionObservation& obs) const;
  /// PoseInput's static-balance region from the feet (and the held object's mass and CoM offset).
  void setSupportRegion(const EstimatedInput& in, const MissionObservation& obs, PoseInput& pi) const;
  /// One instant of a plan resampled at a tick: MPC-step references and the arm's target now.
  struct PlanSample {
    std::array<BodyReference, kMpcMaxHorizon> body{};
    std::array<Vec3, kMpcMaxHorizon> force_on_robot_n{};  ///< per MPC step, world
    std::array<Vec3, kMpcMaxHorizon> gripper_m{};         ///< planned gripper point per MPC step, world
    double arm_q_rad = 0.0;                               ///< the pose optimisation's q_arm now
    double arm_qd_radps = 0.0;
    Vec3 gripper_now_m = Vec3::Zero();                    ///< planned gripper point now
    Vec3 gripper_velocity_mps = Vec3::Zero();
    Vec3 force_on_robot_now_n = Vec3::Zero();
  };
  void samplePlan(const ManipulationPlan& p, const EstimatedInput& in, PlanSample& out) const;
  /// to = from + w (to - from), field by field (MPC steps 0 .. horizon - 1).
  static void blendSample(const PlanSample& from, double w, int horizon, PlanSample& to);
  void applyPlan(const EstimatedInput& in, const MissionObservation& obs, LocomotionGoal& goal);
  double heldMass() const;
  void stowArm(const EstimatedInput& in, const MissionObservation& obs, LocomotionGoal& g);
  Vec3 gripperWorld(const EstimatedInput& in, double arm_q) const;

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
  DoorModelParams door_model_;            ///< the world's door (planner model), for the door sub-phases
  DoorMotionStart door_start_;            ///< door state when the current door motion began
  std::int64_t ended_at_tick_ = -1;       ///< first tick after the mission ended (any end; -1: running)
  std::int64_t stow_start_tick_ = -1;     ///< start of the current stow motion (-1: not stowing)
  double stow_start_q_rad_ = 0.0;
  Vec3 reach_correction_m_ = Vec3::Zero();  ///< reach: accumulated gripper error (integral action)
  // The plan in use and the one it replaced (blended out over plan_blend_ticks).
  ManipulationPlan active_plan_;
  ManipulationPlan previous_plan_;
  std::uint64_t active_since_tick_ = 0;
  PlanSample sample_;            ///< scratch of applyPlan (no state across ticks)
  PlanSample previous_sample_;   ///< scratch of applyPlan
  MissionDiagnostics diag_;
};

}  // namespace locoman
