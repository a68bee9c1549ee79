#include "locoman/runtime/mission_controller.hpp"

#include <algorithm>
#include <cmath>

#include "locoman/config/config_node.hpp"
#include "locoman/core/error.hpp"
#include "locoman/core/rotation.hpp"
#include "locoman/core/tick.hpp"
#include "locoman/pose/pose_nlp.hpp"

namespace locoman {
namespace {

MissionControllerConfig parseRoot(const ConfigNode& root) {
  MissionControllerConfig c;
  const ConfigNode p = root.child("planning");
  c.planning_period_ticks = p.getInt("period_ticks", 1, 1000);
  c.planning_latency_ticks = p.getInt("latency_ticks", 2, 1000);
  c.planning_hooks_per_slice = p.getInt("hooks_per_slice", 1, 100);
  const ConfigNode a = root.child("arm");
  c.arm_kp_nm_per_rad = a.getDouble("kp_nm_per_rad", 0.0, 500.0);
  c.arm_kd_nms_per_rad = a.getDouble("kd_nms_per_rad", 0.0, 5.0);
  c.damped_hold_kd_nms_per_rad = a.getDouble("damped_hold_kd_nms_per_rad", 0.0, 5.0);
  c.arm_stow_q_rad = a.getDouble("stow_q_rad", -1.2, 1.9);
  c.arm_stow_speed_radps = a.getDouble("stow_speed_radps", 0.05, 10.0);
  const ConfigNode re = root.child("reach");
  c.reach_integral_gain_per_s = re.getDouble("integral_gain_per_s", 0.0, 20.0);
  c.reach_correction_max_m = re.getDouble("correction_max_m", 0.0, 0.2);
  c.reach_clearance_m = re.getDouble("clearance_m", 0.0, 0.05);
  const ConfigNode s = root.child("safe_stop");
  c.sit_height_m = s.getDouble("sit_height_m", 0.05, 0.6);
  c.abort_arm_disable_ticks = static_cast<int>(std::lround(s.getDouble("abort_arm_disable_s", 0.0, 10.0) / kTickSeconds));
  const ConfigNode po = root.child("pose");
  c.com_height_ref_m = po.getDouble("com_height_ref_m", 0.0, 1.0);
  root.finish();
  return c;
}

double lerp(double a, double b, double w) { return a + (b - a) * w; }

}  // namespace

const char* missionVariantName(MissionVariant v) {
  switch (v) {
    case MissionVariant::kBaseline: return "baseline";
    case MissionVariant::kLocoManip: return "locomanip";
    case MissionVariant::kFixedForce: return "fixed_force";
  }
  return "?";
}

MissionVariant missionVariantFromName(const std::string& name) {
  if (name == "baseline") return MissionVariant::kBaseline;
  if (name == "locomanip") return MissionVariant::kLocoManip;
  if (name == "fixed_force") return MissionVariant::kFixedForce;
  throw Error("unknown controller '" + name + "' (expected locomanip, baseline or fixed_force)");
}

MissionControllerConfig loadMissionControllerConfig(const std::string& path) {
  return parseRoot(ConfigNode::loadFile(path));
}

MissionControllerConfig loadMissionControllerConfig(const std::string& path, const std::vector<ConfigOverride>& overrides) {
  return parseRoot(ConfigNode::loadFile(path, overrides));
}

MissionControllerConfig loadMissionControllerConfigFromString(const std::string& text, const std::string& source) {
  return parseRoot(ConfigNode::loadString(text, source));
}

MissionController::MissionController(const RobotModel& model, const Mission& mission, const LocomotionConfig& loco,
                                     const MpcConfig& mpc, const ArmDriverConfig* arm_driver,
                                     const PlannerConfig& planner, const PoseConfig& pose,
                                     const MissionControllerConfig& config, MissionVariant variant)
    : CoreController(model, loco, mpc, arm_driver),
      model_(model),
      mission_(mission),
      config_(config),
      variant_(variant),
      mission_state_(initialMissionState(mission)) {
  DoorModelParams door;
  if (mission.world.door.enabled) door = doorModelFromWorld(mission.world.door);
  door_model_ = door;
  if (variant == MissionVariant::kFixedForce)
    source_ = std::make_unique<FixedForcePlanner>(mpc.horizon, mpc.dt_s, model.gravity(), door);
  else
    source_ = std::make_unique<ObjectPlanner>(planner, mpc.horizon, mpc.dt_s, model.gravity(), door);
  pose_ = std::make_unique<PoseOptimizer>(model, pose);
  warmUpPose();
  pipeline_ = std::make_unique<PlanningPipeline>(*source_, *pose_, config.planning_latency_ticks,
                                                 config.planning_hooks_per_slice);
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
  const Vec3 gripper = model_.gripperPositionWorld(stand, config().start.com_arm_q_rad);
  for (int k = 0; k < in.num_knots; ++k) {
    in.knots[static_cast<std::size_t>(k)].gripper_target_m = gripper;
    in.knots[static_cast<std::size_t>(k)].com_height_ref_m = config().start.default_height_m;
  }
  pose_->solve(in);
  pose_->setState(PoseOptimizer::State{});
}

std::vector<std::string> MissionController::phaseNames() const {
  std::vector<std::string> names;
  for (const ::locoman::Phase& p : mission_.phases) names.push_back(p.name);
  names.push_back("done");
  names.push_back("safe_stop");
  return names;
}

Vec3 MissionController::gripperWorld(const CycleInput& in, double arm_q) const {
  BasePose pose;
  pose.position_m = in.base.position_m;
  pose.rpy_rad = in.base.rpy_rad;
  return model_.gripperPositionWorld(pose, arm_q);
}

MissionObservation MissionController::observe(const CycleInput& in) const {
  MissionObservation o;
  o.base_valid = in.base.valid;
  o.base_position_m = in.base.position_m;
  o.base_rpy_rad = in.base.rpy_rad;
  o.base_velocity_mps = in.base.velocity_mps;
  const int n = std::min<int>(static_cast<int>(mission_.world.boxes.size()), kMaxObservedObjects);
  for (int i = 0; i < n; ++i) {
    const ObjectObservation& ob = in.objects[static_cast<std::size_t>(i)];
    o.objects[static_cast<std::size_t>(i)].position_m = ob.position_m;
    o.objects[static_cast<std::size_t>(i)].rpy_rad = eulerFromQuaternion(ob.orientation);
    o.objects[static_cast<std::size_t>(i)].attached = ob.valid && ob.attached;
  }
  if (in.door.valid) {
    o.door_angle_rad = in.door.angle_rad;
    o.handle_angle_rad = in.door.handle_angle_rad;
    o.handle_attached = in.door.handle_attached;
  }
  const ArmDriver* arm = armDriver();
  o.arm_q_rad = arm && arm->joint().valid ? arm->joint().q_rad : config().start.com_arm_q_rad;
  o.gripper_position_m = gripperWorld(in, o.arm_q_rad);
  o.gripper_closed = mission_state_.gripper == MissionGripper::kClose;
  o.arm_fault = arm && arm->diagnostics().fault_flags != 0;
  o.consecutive_solver_failures = std::max(static_cast<int>(core().state().mpc.diagnostics.consecutive_failures),
                                           pipeline_->diagnostics().consecutive_failures);
  o.pose_reached = core().state().pose_reached;
  o.operator_pause = in.command.pause;
  o.operator_abort = in.command.stop;
  return o;
}

bool MissionController::manipulating(const PhaseRequest& r) const {
  if (r.safe_stop != SafeStopKind::kNone || r.paused) return false;
  switch (r.arm) {
    case ArmMode::kReach:
    case ArmMode::kLift:
    case ArmMode::kCarry:
    case ArmMode::kPlace:
    case ArmMode::kHandle:
    case ArmMode::kPushDoor: return true;
    default: return false;
  }
}

double MissionController::heldMass() const {
  const int i = mission_state_.held_object >= 0 ? mission_state_.held_object : request_.object;
  if (i < 0 || i >= static_cast<int>(mission_.world.boxes.size())) return 0.0;
  return mission_.world.boxes[static_cast<std::size_t>(i)].mass_kg;
}

void MissionController::armPlanningCycle(const CycleInput& in, const MissionObservation& obs) {
  const PhaseRequest& r = request_;
  const MpcConfig& mpc = mpcConfig();
  const double tick_s = config().tick_s;
  PlanningJob job;
  job.force_to_pose = variant_ != MissionVariant::kBaseline;
  PoseInput& pi = job.pose;
  pi.num_knots = mpc.horizon;
  const double arm_q = obs.arm_q_rad;
  pi.com_offset_legs_body_m =
      legController().centerOfMassInBody(in.q_rad, arm_q) - armComOffsetInBody(model_, arm_q);
  const double ground = core().groundZ();
  const double com_ref = config_.com_height_ref_m > 0.0
                             ? config_.com_height_ref_m
                             : ground + r.stand_height_m + pi.com_offset_legs_body_m.z();
  for (int k = 0; k < pi.num_knots; ++k) {
    PoseKnotInput& kn = pi.knots[static_cast<std::size_t>(k)];
    kn.com_height_ref_m = com_ref;
    kn.rpy_ref_rad = Vec3(0.0, 0.0, in.base.rpy_rad.z());
    kn.ground_height_m = ground;
  }
  const int obj = r.object;
  const bool have_obj = obj >= 0 && obj < static_cast<int>(mission_.world.boxes.size());
  Vec3 grasp = r.grasp_point_m;
  Vec3 obj_vel = Vec3::Zero();
  if (have_obj) {
    const auto oi = static_cast<std::size_t>(obj);
    const BoxConfig& box = mission_.world.boxes[oi];
    grasp = graspPointWorld(box, obs.objects[oi].position_m, obs.objects[oi].rpy_rad);
    if (oi < in.objects.size()) obj_vel = in.objects[oi].velocity_mps;
  }
  const double mass = heldMass();
  switch (r.arm) {
    case ArmMode::kReach: {
      // The link's tip is a hemisphere of the link radius: resting on a top
      // face at the link's angle to the horizontal, the gripper point is
      // r (1 - sin(angle)) above it. Aim there (plus a clearance), so the tip
      // arrives instead of landing short and dragging on the face.
      // The door's reach points (lever grasp, push reach) already stand off the surfaces they face.
      const double r_link = model_.config().arm.link_radius_m;
      const double angle = std::clamp(obs.arm_q_rad + in.base.rpy_rad.y(), 0.0, 0.5 * M_PI);
      const Vec3 target =
          have_obj ? Vec3(r.grasp_point_m + Vec3(0.0, 0.0, r_link * (1.0 - std::sin(angle)) + config_.reach_clearance_m))
                   : r.grasp_point_m;
      // Integral action on what remains (slow horizontal trunk tracking, the
      // arm PD's steady-state error): the target given to the pose
      // optimisation moves by the accumulated error, bounded.
      const double period_s = static_cast<double>(config_.planning_period_ticks) * tick_s;
      reach_correction_m_ += config_.reach_integral_gain_per_s * period_s * (target - obs.gripper_position_m);
      const double n = reach_correction_m_.norm();
      if (n > config_.reach_correction_max_m) reach_correction_m_ *= config_.reach_correction_max_m / n;
      job.has_task = false;
      job.static_target_m = target + reach_correction_m_;
      break;
    }
    case ArmMode::kLift:
    case ArmMode::kPlace: {
      job.has_task = true;
      job.task.kind = ObjectTaskKind::kLift;
      LiftTask& t = job.task.lift;
      t.mass_kg = mass > 0.0 ? mass : 0.1;
      t.start_position_world_m = motion_start_gripper_m_;
      t.command = LiftCommand::kTime;
      if (r.arm == ArmMode::kLift && r.lift_by_arm_angle) {
        BasePose bp;
        bp.position_m = in.base.position_m;
        bp.rpy_rad = in.base.rpy_rad;
        t.target_height_m = model_.gripperPositionWorld(bp, r.lift_arm_angle_rad).z();
        t.lift_time_s = std::max(static_cast<double>(r.lift_ticks) * tick_s, tick_s);
        t.elapsed_s = static_cast<double>(in.tick - motion_start_tick_) * tick_s;
      } else {
        const ObjectMotion& m = r.object_motion;
        t.target_height_m = motion_start_gripper_m_.z() + (m.target_z_m - m.start_z_m);
        t.lift_time_s = std::max(static_cast<double>(m.duration_ticks) * tick_s, tick_s);
        t.elapsed_s = in.tick >= m.start_tick ? static_cast<double>(in.tick - m.start_tick) * tick_s : 0.0;
      }
      // x_0 of eq:obj_dyn at the gripper (the held object is fixed to it), like the reference.
      t.height_m = mission_state_.held_object >= 0 ? obs.gripper_position_m.z() : grasp.z();
      t.velocity_mps = obj_vel.z();
      break;
    }
    case ArmMode::kCarry: {
      job.has_task = true;
      job.task.kind = ObjectTaskKind::kCarry;
      CarryTask& t = job.task.carry;
      t.mass_kg = mass > 0.0 ? mass : 0.1;
      t.position_world_m = grasp;
      t.velocity_world_mps = obj_vel;
      // The gripper rides with the trunk: its planned path follows the base's velocity.
      const Vec3 v(in.base.velocity_mps.x(), in.base.velocity_mps.y(), 0.0);
      // Carried at the height it was lifted to (the height at the carry's start).
      for (int k = 0; k < mpc.horizon; ++k) {
        Vec3 target = grasp + v * ((k + 1) * mpc.dt_s);
        target.z() = motion_start_gripper_m_.z();
        t.gripper_target_world_m[static_cast<std::size_t>(k)] = target;
      }
      break;
    }
    case ArmMode::kHandle:
    case ArmMode::kPushDoor:
      fillDoorPlanningJob(door_model_, mission_.phases[static_cast<std::size_t>(r.phase)].door, r, door_start_,
                          in.tick, tick_s, obs, in.door.rate_radps, job);
      break;
    default:
      job.has_task = false;
      job.static_target_m = obs.gripper_position_m;
      break;
  }
  if (r.phase_kind == PhaseKind::kOpenDoor) addDoorFrameObstacles(mission_.world.door, pi);
  pipeline_->start(job, in.tick);
}

void MissionController::applyPlan(const CycleInput& in, LocomotionGoal& goal) {
  const ManipulationPlan& p = pipeline_->published();
  const MpcConfig& mpc = mpcConfig();
  const double tick_s = config().tick_s;
  if (!p.valid || p.num_knots <= 0) return;
  const double tau_s = static_cast<double>(in.tick - p.base_tick) * tick_s;
  const Vec3 p_des = core().state().p_des;
  const double yaw = in.base.rpy_rad.z();
  auto knotAt = [&](double t_s, double& w) {
    // Knot j is the pose at base + (j + 1) dt.
    const double x = std::clamp(t_s / p.dt_s - 1.0, 0.0, static_cast<double>(p.num_knots - 1));
    const int j = std::min(static_cast<int>(x), p.num_knots - 1);
    w = x - j;
    return j;
  };
  goal.has_body_reference = true;
  for (int k = 0; k < mpc.horizon; ++k) {
    double w = 0.0;
    const int j = knotAt(tau_s + (k + 1) * mpc.dt_s, w);
    const int j1 = std::min(j + 1, p.num_knots - 1);
    const PoseReference& a = p.pose.knots[static_cast<std::size_t>(j)];
    const PoseReference& b = p.pose.knots[static_cast<std::size_t>(j1)];
    BodyReference& br = goal.body[static_cast<std::size_t>(k)];
    br.height_m = lerp(a.trunk_position_m.z(), b.trunk_position_m.z(), w) - core().groundZ();
    br.roll_rad = lerp(a.rpy_rad.x(), b.rpy_rad.x(), w);
    br.pitch_rad = lerp(a.rpy_rad.y(), b.rpy_rad.y(), w);
    br.yaw_offset_rad = 0.0;
    // Horizontal trunk offset from the path reference, in the yaw-aligned frame.
    const double dx = lerp(a.trunk_position_m.x(), b.trunk_position_m.x(), w) - p_des.x();
    const double dy = lerp(a.trunk_position_m.y(), b.trunk_position_m.y(), w) - p_des.y();
    br.offset_x_m = std::cos(yaw) * dx + std::sin(yaw) * dy;
    br.offset_y_m = -std::sin(yaw) * dx + std::cos(yaw) * dy;
    const Vec3 f = w * p.force_on_robot_world_n[static_cast<std::size_t>(j1)] +
                   (1.0 - w) * p.force_on_robot_world_n[static_cast<std::size_t>(j)];
    goal.manipulation_force_world_n[static_cast<std::size_t>(k)] = f;
  }
  // eq:fm_constr: the known manipulation force, unless the baseline (no object in the MPC).
  const bool held = mission_state_.held_object >= 0;
  goal.has_manipulation_force = held && variant_ != MissionVariant::kBaseline;
  goal.manipulation_point = ManipulationPoint::kGripper;

  // Arm: q from the pose at this instant, feed-forward tau = J_arm^T f (on the object).
  double w = 0.0;
  const int j = knotAt(tau_s, w);
  const int j1 = std::min(j + 1, p.num_knots - 1);
  const PoseReference& a = p.pose.knots[static_cast<std::size_t>(j)];
  const PoseReference& b = p.pose.knots[static_cast<std::size_t>(j1)];
  goal.arm.enable = true;
  goal.arm.hold = false;
  goal.arm.q_rad = lerp(a.arm_q_rad, b.arm_q_rad, w);
  goal.arm.qd_radps = (b.arm_q_rad - a.arm_q_rad) / p.dt_s;
  if (j == j1) goal.arm.qd_radps = 0.0;
  goal.arm.has_gains = true;
  goal.arm.kp_nm_per_rad = config_.arm_kp_nm_per_rad;
  goal.arm.kd_nms_per_rad = config_.arm_kd_nms_per_rad;
  double tau_ff = 0.0;
  if (held) {
    if (variant_ == MissionVariant::kBaseline) {
      // The arm's own payload compensation: the static weight through J_arm^T.
      BasePose bp;
      bp.position_m = in.base.position_m;
      bp.rpy_rad = in.base.rpy_rad;
      tau_ff = model_.armJacobianWorld(bp, goal.arm.q_rad).dot(Vec3(0.0, 0.0, heldMass() * model_.gravity()));
    } else {
      tau_ff = lerp(a.arm_torque_nm, b.arm_torque_nm, w);
    }
  }
  goal.arm.tau_ff_nm = tau_ff;
  if (request_.arm == ArmMode::kLift && request_.lift_by_arm_angle) {
    // A lift to an arm angle: the joint follows the minimum-jerk profile of
    // the object planner's lift (object_task.hpp) itself; the pose
    // optimisation places the trunk for the gripper path that results.
    const double T = std::max(static_cast<double>(request_.lift_ticks) * tick_s, tick_s);
    const double t = static_cast<double>(in.tick - motion_start_tick_) * tick_s;
    double q = 0.0, qd = 0.0;
    minimumJerkProfile(motion_start_arm_q_rad_, request_.lift_arm_angle_rad, T, t, q, qd);
    goal.arm.q_rad = q;
    goal.arm.qd_radps = qd;
  }
}

void MissionController::stowArm(const CycleInput& in, const MissionObservation& obs, LocomotionGoal& g) {
  // The arm is wherever it was when the mission began (a motor that was off
  // hangs); a reach that starts hanging pushes the object away. Without an
  // object, the arm moves to its stow angle at a bounded rate and holds it.
  const PhaseRequest& r = request_;
  const ArmDriver* arm = armDriver();
  const bool joint_known = !arm || arm->joint().valid;
  if (r.arm != ArmMode::kHold || r.paused || mission_state_.held_object >= 0 || !joint_known) {
    stow_start_tick_ = -1;
    return;
  }
  if (stow_start_tick_ < 0) {
    stow_start_tick_ = static_cast<std::int64_t>(in.tick);
    stow_start_q_rad_ = obs.arm_q_rad;
  }
  const double tick_s = config().tick_s;
  const double T = std::max(std::abs(config_.arm_stow_q_rad - stow_start_q_rad_) / config_.arm_stow_speed_radps, tick_s);
  const double t = static_cast<double>(in.tick - static_cast<std::uint64_t>(stow_start_tick_)) * tick_s;
  double q = 0.0, qd = 0.0;
  minimumJerkProfile(stow_start_q_rad_, config_.arm_stow_q_rad, T, t, q, qd);
  g.arm.hold = false;
  g.arm.q_rad = q;
  g.arm.qd_radps = qd;
  g.arm.tau_ff_nm = 0.0;
  g.arm.has_gains = true;
  g.arm.kp_nm_per_rad = config_.arm_kp_nm_per_rad;
  g.arm.kd_nms_per_rad = config_.arm_kd_nms_per_rad;
}

void MissionController::makeGoal(const CycleInput& in, LocomotionGoal& goal, GripperCommand& gripper) {
  const MissionObservation obs = observe(in);
  request_ = update(mission_, in.tick, obs, mission_state_);
  const PhaseRequest& r = request_;

  if (r.phase != last_phase_ || r.sub_phase != last_sub_phase_) {
    // A new motion: the plan of the last one must not leak into it.
    last_phase_ = r.phase;
    last_sub_phase_ = r.sub_phase;
    motion_start_tick_ = in.tick;
    // Where the gripper is when the motion starts: a held object moves rigidly with it.
    motion_start_gripper_m_ = r.arm == ArmMode::kReach ? r.grasp_point_m : obs.gripper_position_m;
    motion_start_arm_q_rad_ = obs.arm_q_rad;
    door_start_ = doorMotionStart(in.tick, obs);
    reach_correction_m_ = Vec3::Zero();
    pipeline_->invalidate();
  }

  LocomotionGoal g;
  switch (r.locomotion) {
    case MotionRequest::kStand:
      g.mode = LocomotionMode::kStand;
      g.height_m = r.stand_height_m;
      break;
    case MotionRequest::kVelocity:
      g.mode = LocomotionMode::kVelocity;
      g.gait = config().walking_gait;
      g.vx_mps = r.velocity.x();
      g.vy_mps = r.velocity.y();
      g.yaw_rate_radps = r.velocity.z();
      g.height_m = r.stand_height_m;
      break;
    case MotionRequest::kWalkToPose:
      g.mode = LocomotionMode::kWalkToPose;
      g.gait = config().walking_gait;
      g.pose.x_m = r.walk_goal.x_m;
      g.pose.y_m = r.walk_goal.y_m;
      g.pose.yaw_rad = r.walk_goal.yaw_rad;
      g.pose.max_speed_mps = r.walk_speed_mps;
      g.height_m = r.stand_height_m;
      break;
    case MotionRequest::kSitDown:
      g.mode = LocomotionMode::kStand;
      g.height_m = config_.sit_height_m;
      break;
    case MotionRequest::kFollowPlan:
      // Stands until a plan is published; applyDoorGoal then walks along it.
      g.mode = LocomotionMode::kStand;
      g.height_m = r.stand_height_m;
      break;
  }
  if (r.locomotion == MotionRequest::kWalkToPose && r.phase >= 0) {
    const ::locoman::Phase& ph = mission_.phases[static_cast<std::size_t>(r.phase)];
    g.pose.position_tolerance_m = ph.walk_to.position_tolerance_m;
    g.pose.yaw_tolerance_rad = ph.walk_to.yaw_tolerance_rad;
  }
  g.arm.enable = true;
  g.arm.hold = true;
  stowArm(in, obs, g);

  const bool manip = manipulating(r);
  if (manip) {
    const auto period = static_cast<std::uint64_t>(config_.planning_period_ticks);
    if ((in.tick - motion_start_tick_) % period == 0 && !pipeline_->busy()) armPlanningCycle(in, obs);
  }
  pipeline_->step(in.tick);
  if (manip) applyPlan(in, g);
  if (manip && doorTaskMode(r.arm))
    applyDoorGoal(pipeline_->published(), r, variant_ != MissionVariant::kBaseline, core().state().p_des,
                  core().state().yaw_des, config(),
                  mpcConfig().horizon, mpcConfig().dt_s, in.tick, config().tick_s, config().walking_gait, g);

  if (r.arm == ArmMode::kDampedHold || r.safe_stop != SafeStopKind::kNone) {
    g.arm.enable = true;
    g.arm.hold = false;
    g.arm.q_rad = obs.arm_q_rad;
    g.arm.qd_radps = 0.0;
    g.arm.tau_ff_nm = 0.0;
    g.arm.has_gains = true;
    g.arm.kp_nm_per_rad = 0.0;
    g.arm.kd_nms_per_rad = config_.damped_hold_kd_nms_per_rad;
    g.has_body_reference = false;
    g.has_manipulation_force = false;
  }
  // Operator abort: after the damped hold has let a loaded arm settle, the
  // motor is disabled the safe way (the driver: zero command, exit motor mode).
  if (r.status == MissionStatus::kAborted) {
    if (aborted_at_tick_ < 0) aborted_at_tick_ = static_cast<std::int64_t>(in.tick);
    if (static_cast<std::int64_t>(in.tick) >= aborted_at_tick_ + config_.abort_arm_disable_ticks) g.arm.enable = false;
  }
  goal = g;
  gripper = r.gripper == MissionGripper::kClose ? GripperCommand::kClose : GripperCommand::kOpen;

  const PlanningPipelineDiagnostics& pd = pipeline_->diagnostics();
  diag_.phase = r.phase;
  diag_.status = static_cast<std::int32_t>(r.status);
  diag_.sub_phase = static_cast<std::int32_t>(r.sub_phase);
  diag_.safe_stop = static_cast<std::int32_t>(r.safe_stop);
  diag_.held_object = mission_state_.held_object;
  diag_.planning_published = static_cast<std::uint32_t>(pd.cycles_published);
  diag_.planning_late = static_cast<std::uint32_t>(pd.cycles_late);
  diag_.planner_failures = static_cast<std::uint32_t>(pd.planner_failures);
  diag_.pose_failures = static_cast<std::uint32_t>(pd.pose_failures);
  diag_.pose_iterations = pd.last_pose_iterations;
  diag_.planning_slices = pd.last_slices;
  diag_.manipulation_force_world_n = g.has_manipulation_force ? g.manipulation_force_world_n[0] : Vec3(Vec3::Zero());
  diag_.ref_height_m = g.has_body_reference ? g.body[0].height_m : g.height_m;
  diag_.ref_roll_rad = g.has_body_reference ? g.body[0].roll_rad : 0.0;
  diag_.ref_pitch_rad = g.has_body_reference ? g.body[0].pitch_rad : 0.0;
  diag_.arm_q_target_rad = g.arm.hold ? obs.arm_q_rad : g.arm.q_rad;
  diag_.arm_tau_ff_nm = g.arm.tau_ff_nm;
}

void MissionController::finishOutput(const CycleInput&, CycleOutput& out) {
  out.diag.mission = diag_;
  const int n = phaseCount();
  if (request_.safe_stop != SafeStopKind::kNone || request_.status == MissionStatus::kFailed ||
      request_.status == MissionStatus::kAborted)
    out.phase = n + 1;
  else if (request_.status == MissionStatus::kSucceeded)
    out.phase = n;
  else
    out.phase = std::max(request_.phase, 0);
}

}  // namespace locoman
