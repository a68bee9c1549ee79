#include "locoman/manipulation/mission_controller.hpp"

#include <algorithm>

#include "locoman/core/error.hpp"
#include "locoman/manipulation/manipulation_goal.hpp"
#include "locoman/manipulation/planning_job.hpp"
#include "locoman/pose/pose_nlp.hpp"
#include "locoman/runtime/mission_belief.hpp"

namespace locoman {
namespace {

ManipulationSetup makeSetup(const RobotModel& model, const LegController& legs, const Mission& mission,
                            const LocomotionConfig& loco, const MpcConfig& mpc, const MissionControllerConfig& config,
                            MissionVariant variant) {
  ManipulationSetup s{model, legs, mission, loco, config, variantPolicy(variant), mpc.horizon, mpc.dt_s, loco.tick_s,
                      DoorModelParams{}};
  if (mission.belief.door.enabled) s.door_model = mission.belief.door.model;
  return s;
}

}  // namespace

MissionController::MissionController(const RobotModel& model, const Mission& mission, const LocomotionConfig& loco,
                                     const MpcConfig& mpc, const ArmDriverConfig* arm_driver,
                                     const PlannerConfig& planner, const PoseConfig& pose,
                                     const MissionControllerConfig& config, MissionVariant variant)
    : CoreController(model, loco, mpc, arm_driver),
      setup_(makeSetup(model, legController(), mission, CoreController::config(), mpc, config, variant)),
      variant_(variant) {
  configureObservations(missionObservationConfig(mission, model));
  s_.mission = initialMissionState(mission);
  const DoorModelParams& door = setup_.door_model;
  if (setup_.policy.fixed_force_planner)
    source_ = std::make_unique<FixedForcePlanner>(mpc.horizon, mpc.dt_s, model.gravity(), door);
  else
    source_ = std::make_unique<ObjectPlanner>(planner, mpc.horizon, mpc.dt_s, model.gravity(), door);
  pose_ = std::make_unique<PoseOptimizer>(model, pose);
  warmUpPose();
  pipeline_ = std::make_unique<PlanningPipeline>(*source_, *pose_, config.planning_latency_ticks,
                                                 config.planning_hooks_per_slice, config.planning_yield_points);
  if (mpc.horizon > kPoseMaxKnots) throw Error("mission controller: MPC horizon exceeds the pose knots");
}

MissionController::~MissionController() = default;

void MissionController::warmUpPose() {
  // Ipopt's first solve sets up its structures (allocations, MUMPS analysis):
  // done here, at construction, instead of inside a 1 kHz tick. The state is
  // reset afterwards, so the first real solve starts as if cold.
  PoseInput in;
  in.num_knots = mpcConfig().horizon;
  BasePose stand;
  stand.position_m = Vec3(0.0, 0.0, config().start.default_height_m);
  const Vec3 gripper = setup_.model.gripperPositionWorld(stand, config().start.com_arm_q_rad);
  for (int k = 0; k < in.num_knots; ++k) {
    in.knots[static_cast<std::size_t>(k)].gripper_target_m = gripper;
    in.knots[static_cast<std::size_t>(k)].com_height_ref_m = config().start.default_height_m;
  }
  pose_->solve(in);
  pose_->setState(PoseOptimizer::State{});
}

std::vector<std::string> MissionController::phaseNames() const {
  std::vector<std::string> names;
  for (const ::locoman::Phase& p : setup_.mission.phases) names.push_back(p.name);
  names.push_back("done");
  names.push_back("safe_stop");
  return names;
}

ManipulationContext MissionController::context(const EstimatedInput& in) const {
  ManipulationContext c;
  c.tick = in.tick;
  c.base = in.base;
  c.leg_q_rad = in.q_rad;
  const ArmDriver* arm = armDriver();
  c.arm_joint_known = !arm || arm->joint().valid;
  c.arm_q_rad = arm && arm->joint().valid ? arm->joint().q_rad : config().start.com_arm_q_rad;
  c.arm_fault = arm && arm->diagnostics().fault_flags != 0;
  c.gripper_m = gripperAt(setup_.model, c.base, c.arm_q_rad);
  c.objects = in.objects;
  c.door = in.door;
  const LocomotionCore::State& core_state = core().state();
  c.locomotion.pose_reached = core_state.pose_reached;
  c.locomotion.consecutive_solver_failures = static_cast<int>(core_state.mpc.diagnostics.consecutive_failures);
  c.locomotion.ground_z_m = core().groundZ();
  c.locomotion.p_des_m = core_state.p_des;
  c.locomotion.yaw_des_rad = core_state.yaw_des;
  c.planning_consecutive_failures = pipeline_->diagnostics().consecutive_failures;
  c.operator_pause = in.command.pause;
  c.operator_abort = in.command.stop;
  return c;
}

void MissionController::updateStow(const ManipulationContext& ctx, LocomotionGoal& g) {
  // The arm is wherever it was when the mission began (a motor that was off
  // hangs); a reach that starts hanging pushes the object away. Without an
  // object, the arm moves to its stow angle at a bounded rate and holds it.
  const PhaseRequest& r = s_.request;
  if (r.arm != ArmMode::kHold || r.paused || s_.mission.held_object >= 0 || !ctx.arm_joint_known) {
    s_.stow_start_tick = -1;
    return;
  }
  if (s_.stow_start_tick < 0) {
    s_.stow_start_tick = static_cast<std::int64_t>(ctx.tick);
    s_.stow_start_q_rad = ctx.arm_q_rad;
  }
  stowArmGoal(setup_.config, static_cast<std::uint64_t>(s_.stow_start_tick), s_.stow_start_q_rad, ctx.tick,
              setup_.tick_s, g);
}

void MissionController::applyPlan(const ManipulationContext& ctx, LocomotionGoal& goal) {
  const ManipulationPlan& pub = pipeline_->published();
  if (pub.valid && pub.num_knots > 0 && (!s_.active_plan.valid || pub.base_tick != s_.active_plan.base_tick)) {
    // A new plan: the one in use until now is blended out over blend_ticks (no step in the references).
    s_.previous_plan = s_.active_plan;
    s_.active_plan = pub;
    s_.active_since_tick = ctx.tick;
  }
  const ManipulationPlan& p = s_.active_plan;
  if (!p.valid || p.num_knots <= 0) return;
  PlanSampleFrame f;
  f.horizon = setup_.horizon;
  f.mpc_dt_s = setup_.mpc_dt_s;
  f.ground_z_m = ctx.locomotion.ground_z_m;
  f.p_des_m = ctx.locomotion.p_des_m;
  f.yaw_rad = ctx.base.rpy_rad.z();
  f.tau_s = static_cast<double>(ctx.tick - p.base_tick) * setup_.tick_s;
  samplePlan(p, f, sample_);
  const auto since = static_cast<double>(ctx.tick - s_.active_since_tick);
  const int blend = setup_.config.plan_blend_ticks;
  if (s_.previous_plan.valid && s_.previous_plan.num_knots > 0 && blend > 0 && since < blend) {
    f.tau_s = static_cast<double>(ctx.tick - s_.previous_plan.base_tick) * setup_.tick_s;
    samplePlan(s_.previous_plan, f, previous_sample_);
    blendSample(previous_sample_, since / blend, setup_.horizon, sample_);
  }
  planGoal(setup_, ctx, s_.request, s_.mission.held_object, sample_, s_.request.motion, goal);
}

void MissionController::makeGoal(const EstimatedInput& in, LocomotionGoal& goal, GripperCommand& gripper) {
  const ManipulationContext ctx = context(in);
  MissionObservation obs = missionObservation(ctx, setup_.mission, s_.mission.gripper == MissionGripper::kClose);
  // Where the latest request's lift to an arm angle holds the object once it is done.
  if (s_.request.arm == ArmMode::kLift && s_.request.lift_by_arm_angle)
    obs.lift_angle_gripper_m = gripperAt(setup_.model, ctx.base, s_.request.lift_arm_angle_rad);
  s_.request = update(setup_.mission, in.tick, obs, s_.mission);
  const PhaseRequest& r = s_.request;
  if (r.motion_started) {
    // A new motion: the plan and the reach correction of the last one must not leak into it.
    s_.reach_correction_m = Vec3::Zero();
    pipeline_->invalidate();
  }

  LocomotionGoal g;
  requestGoal(setup_, r, g);
  updateStow(ctx, g);

  const bool manip = manipulating(r);
  if (manip) {
    const auto period = static_cast<std::uint64_t>(setup_.config.planning_period_ticks);
    if ((in.tick - r.motion.tick) % period == 0 && !pipeline_->busy()) {
      PlanningJob job;
      makePlanningJob(setup_, ctx, obs, r, s_.mission.held_object, r.motion, doorMotionStart(r.motion),
                      s_.reach_correction_m, job);
      pipeline_->start(job, in.tick);
    }
  }
  pipeline_->step(in.tick);
  if (manip) {
    applyPlan(ctx, g);
  } else {
    // Out of manipulation: no old plan may come back in the next manipulating phase.
    s_.active_plan.valid = false;
    s_.previous_plan.valid = false;
  }
  if (manip && doorTaskMode(r.arm))
    applyDoorGoal(pipeline_->published(), r, setup_.policy.force_to_mpc, ctx.locomotion.p_des_m,
                  ctx.base, ctx.locomotion.yaw_des_rad, config(), setup_.horizon, setup_.mpc_dt_s, in.tick, setup_.tick_s,
                  config().walking_gait, g);

  if (r.arm == ArmMode::kDampedHold || r.safe_stop != SafeStopKind::kNone) safeStopGoal(setup_.config, ctx.arm_q_rad, g);
  // The mission has ended (success, a failure and its safe stop, an operator
  // abort): after the final hold (damped on a safe stop) has let a loaded arm
  // settle, the motor is disabled the safe way (the driver: zero command, exit
  // motor mode), so that no run ends with the motor left in motor mode.
  if (r.status == MissionStatus::kSucceeded || r.status == MissionStatus::kFailed ||
      r.status == MissionStatus::kAborted) {
    if (s_.ended_at_tick < 0) s_.ended_at_tick = static_cast<std::int64_t>(in.tick);
    if (armDisableDue(setup_.config, r.status, s_.ended_at_tick, in.tick)) g.arm.enable = false;
  }
  goal = g;
  gripper = r.gripper == MissionGripper::kClose ? GripperCommand::kClose : GripperCommand::kOpen;
  updateDiagnostics(g, ctx.arm_q_rad);
}

void MissionController::updateDiagnostics(const LocomotionGoal& g, double arm_q_rad) {
  const PhaseRequest& r = s_.request;
  const PlanningPipelineDiagnostics& pd = pipeline_->diagnostics();
  MissionDiagnostics& d = s_.diag;
  d.phase = r.phase;
  d.status = static_cast<std::int32_t>(r.status);
  d.sub_phase = static_cast<std::int32_t>(r.sub_phase);
  d.safe_stop = static_cast<std::int32_t>(r.safe_stop);
  d.held_object = s_.mission.held_object;
  d.planning_published = static_cast<std::uint32_t>(pd.cycles_published);
  d.planning_late = static_cast<std::uint32_t>(pd.cycles_late);
  d.planner_failures = static_cast<std::uint32_t>(pd.planner_failures);
  d.pose_failures = static_cast<std::uint32_t>(pd.pose_failures);
  d.pose_iterations = pd.last_pose_iterations;
  d.planning_slices = pd.last_slices;
  d.manipulation_force_world_n = g.has_manipulation_force ? g.manipulation_force_world_n[0] : Vec3(Vec3::Zero());
  d.ref_height_m = g.has_body_reference ? g.body[0].height_m : g.height_m;
  d.ref_roll_rad = g.has_body_reference ? g.body[0].roll_rad : 0.0;
  d.ref_pitch_rad = g.has_body_reference ? g.body[0].pitch_rad : 0.0;
  d.arm_q_target_rad = g.arm.hold ? arm_q_rad : g.arm.q_rad;
  d.arm_tau_ff_nm = g.arm.tau_ff_nm;
  d.observation_paused = r.observation_paused ? 1 : 0;
}

void MissionController::finishOutput(const EstimatedInput&, CycleOutput& out) {
  out.diag.mission = s_.diag;
  const int n = phaseCount();
  const PhaseRequest& r = s_.request;
  if (r.safe_stop != SafeStopKind::kNone || r.status == MissionStatus::kFailed || r.status == MissionStatus::kAborted)
    out.phase = n + 1;
  else if (r.status == MissionStatus::kSucceeded)
    out.phase = n;
  else
    out.phase = std::max(r.phase, 0);
}

}  // namespace locoman
