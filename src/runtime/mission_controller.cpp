#include "locoman/runtime/mission_controller.hpp"

#include <algorithm>
#include <cmath>

#include "locoman/config/config_node.hpp"
#include "locoman/core/error.hpp"
#include "locoman/core/rotation.hpp"
#include "locoman/core/tick.hpp"
#include "locoman/pose/pose_nlp.hpp"
#include "locoman/runtime/mission_belief.hpp"

namespace locoman {
namespace {

MissionControllerConfig parseRoot(const ConfigNode& root) {
  MissionControllerConfig c;
  const ConfigNode p = root.child("planning");
  c.planning_period_ticks = p.getInt("period_ticks", 1, 1000);
  c.planning_latency_ticks = p.getInt("latency_ticks", 2, 1000);
  c.planning_hooks_per_slice = p.getInt("hooks_per_slice", 1, 100);
  const ConfigNode y = p.child("yield_at");
  c.planning_yield_points = 0;
  const std::pair<const char*, PoseHookPoint> kinds[] = {{"iteration_end", PoseHookPoint::kIterationEnd},
                                                         {"hessian", PoseHookPoint::kHessian},
                                                         {"trial_point", PoseHookPoint::kTrialPoint},
                                                         {"between_solves", PoseHookPoint::kBetweenSolves}};
  for (const auto& k : kinds)
    if (y.getBool(k.first)) c.planning_yield_points |= poseHookBit(k.second);
  if (c.planning_yield_points == 0) y.fail("hessian", "at least one hook point must end a slice");
  c.plan_blend_ticks = p.getInt("blend_ticks", 0, 1000);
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
  c.reach_com_shift_max_m = re.getDouble("com_shift_max_m", -1.0, 0.3);
  c.arm_capacity_fraction = a.getDouble("capacity_fraction", 0.0, 1.0);
  c.arm_capacity_min_lever_m = a.getDouble("capacity_min_lever_m", 0.01, 1.0);
  const ConfigNode s = root.child("safe_stop");
  c.sit_height_m = s.getDouble("sit_height_m", 0.05, 0.6);
  c.abort_arm_disable_ticks = static_cast<int>(std::lround(s.getDouble("abort_arm_disable_s", 0.0, 10.0) / kTickSeconds));
  const ConfigNode po = root.child("pose");
  c.com_height_ref_m = po.getDouble("com_height_ref_m", 0.0, 1.0);
  c.support_margin_m = po.getDouble("support_margin_m", -1.0, 0.5);
  c.support_weight = po.getDouble("support_weight_per_m2", 0.0, 1.0e9);
  c.foothold_shift_max_m = root.child("carry").getDouble("foothold_shift_max_m", 0.0, 0.3);
  c.post_mission_hold_s = root.child("run").getDouble("post_mission_hold_s", 0.0, 60.0);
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
  configureObservations(missionObservationConfig(mission, model));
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

Vec3 MissionController::gripperWorld(const EstimatedInput& in, double arm_q) const {
  BasePose pose;
  pose.position_m = in.base.position_m;
  pose.rpy_rad = in.base.rpy_rad;
  return model_.gripperPositionWorld(pose, arm_q);
}

MissionObservation MissionController::observe(const EstimatedInput& in) const {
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

double MissionController::armLiftCapacity(const EstimatedInput& in, const MissionObservation& obs) const {
  const int held = mission_state_.held_object;
  if (held < 0 || held >= static_cast<int>(mission_.world.boxes.size()) || config_.arm_capacity_fraction <= 0.0)
    return 0.0;
  // The vertical force the arm can hold at the load's centre of mass: its
  // torque limit (less the link's own weight) over the horizontal lever.
  BasePose base;
  base.position_m = in.base.position_m;
  base.rpy_rad = in.base.rpy_rad;
  const RobotConfig& rc = model_.config();
  const double tau_max = config_.arm_capacity_fraction * rc.arm.actuator.torque_limit_nm;
  const Vec3 hinge = model_.armHingeWorld(base);
  const Vec3 grip = obs.gripper_position_m;
  const double link_tau = rc.arm.link_mass_kg * model_.gravity() * 0.5 * std::hypot(grip.x() - hinge.x(), grip.y() - hinge.y());
  const Vec3 com = in.objects[static_cast<std::size_t>(held)].position_m;
  const double lever = std::max(std::hypot(com.x() - hinge.x(), com.y() - hinge.y()), config_.arm_capacity_min_lever_m);
  return std::max(0.0, tau_max - link_tau) / lever;
}

void MissionController::setSupportRegion(const EstimatedInput& in, const MissionObservation& obs, PoseInput& pi) const {
  if (config_.support_margin_m < 0.0) return;  // static-balance bound off
  const MpcConfig& mpc = mpcConfig();
  // The feet as they stand, in the yaw-aligned frame about their centroid.
  BaseKinematics base;
  base.position_m = in.base.position_m;
  base.R = rotationFromEuler(in.base.rpy_rad);
  std::array<Vec3, kNumLegs> feet{};
  Vec3 centre = Vec3::Zero();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 q(in.q_rad[leg * 3], in.q_rad[leg * 3 + 1], in.q_rad[leg * 3 + 2]);
    feet[static_cast<std::size_t>(leg)] = legController().footPositionWorld(leg, q, base);
    centre += feet[static_cast<std::size_t>(leg)] / static_cast<double>(kNumLegs);
  }
  const double yaw = in.base.rpy_rad.z();
  const double c = std::cos(yaw), sn = std::sin(yaw);
  double hx = 0.0, hy = 0.0;
  for (const Vec3& f : feet) {
    const Vec3 d = f - centre;
    hx = std::max(hx, std::abs(c * d.x() + sn * d.y()));
    hy = std::max(hy, std::abs(-sn * d.x() + c * d.y()));
  }
  hx = std::max(0.0, hx - config_.support_margin_m);
  hy = std::max(0.0, hy - config_.support_margin_m);
  // The largest world-aligned box inside that yawed rectangle: |c| a + |s| b <= hx, |s| a + |c| b <= hy.
  const double ac = std::abs(c), as = std::abs(sn), det = ac * ac - as * as;
  double a = hx, b = hy;
  if (as > 1e-9) {
    a = det > 1e-6 ? (ac * hx - as * hy) / det : 0.0;
    b = det > 1e-6 ? (ac * hy - as * hx) / det : 0.0;
    if (a <= 0.0 || b <= 0.0) a = b = std::min(hx, hy) / (ac + as);
  }
  pi.has_support = true;
  pi.support_weight = config_.support_weight;
  const int held = mission_state_.held_object;
  if (held >= 0 && held < static_cast<int>(mission_.world.boxes.size()) && variant_ != MissionVariant::kBaseline) {
    // The baseline knows nothing of the object (as its MPC): its balance bound is the robot's alone.
    pi.held_mass_kg = mission_.world.boxes[static_cast<std::size_t>(held)].mass_kg;
    pi.held_com_offset_m = in.objects[static_cast<std::size_t>(held)].position_m - obs.gripper_position_m;
  }
  // The region moves with the base while walking (footholds follow the trunk).
  const Vec3 v(in.base.velocity_mps.x(), in.base.velocity_mps.y(), 0.0);
  for (int k = 0; k < pi.num_knots; ++k) {
    PoseKnotInput& kn = pi.knots[static_cast<std::size_t>(k)];
    const Vec3 ck = centre + v * ((k + 1) * mpc.dt_s);
    kn.support_min_x_m = ck.x() - a;
    kn.support_max_x_m = ck.x() + a;
    kn.support_min_y_m = ck.y() - b;
    kn.support_max_y_m = ck.y() + b;
  }
}

void MissionController::armPlanningCycle(const EstimatedInput& in, const MissionObservation& obs) {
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
  setSupportRegion(in, obs, pi);
  const int obj = r.object;
  const bool have_obj = obj >= 0 && obj < static_cast<int>(mission_.world.boxes.size());
  Vec3 grasp = r.grasp_point_m;
  Vec3 obj_vel = Vec3::Zero();
  if (have_obj) {
    const auto oi = static_cast<std::size_t>(obj);
    const BoxConfig& box = mission_.world.boxes[oi];
    grasp = graspPointWorld(box, obs.objects[oi].position_m, rotationFromEuler(obs.objects[oi].rpy_rad));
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
      if (config_.reach_com_shift_max_m >= 0.0 && pi.has_support) {
        // The feet stay planted: the CoM stays over their centre (the support
        // box's), within the shift (else the NLP slides the trunk at no cost
        // and the weights' trade of height against pitch never shows).
        const double d = config_.reach_com_shift_max_m;
        for (int k = 0; k < pi.num_knots; ++k) {
          PoseKnotInput& kn = pi.knots[static_cast<std::size_t>(k)];
          const double cx = 0.5 * (kn.support_min_x_m + kn.support_max_x_m);
          const double cy = 0.5 * (kn.support_min_y_m + kn.support_max_y_m);
          kn.support_min_x_m = std::max(kn.support_min_x_m, cx - d);
          kn.support_max_x_m = std::min(kn.support_max_x_m, cx + d);
          kn.support_min_y_m = std::max(kn.support_min_y_m, cy - d);
          kn.support_max_y_m = std::min(kn.support_max_y_m, cy + d);
        }
      }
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
      t.vertical_force_limit_n = armLiftCapacity(in, obs);
      break;
    }
    case ArmMode::kCarry: {
      job.has_task = true;
      job.task.kind = ObjectTaskKind::kCarry;
      CarryTask& t = job.task.carry;
      t.mass_kg = mass > 0.0 ? mass : 0.1;
      t.position_world_m = grasp;
      t.velocity_world_mps = obj_vel;
      t.vertical_force_limit_n = armLiftCapacity(in, obs);
      // The gripper rides with the trunk: its planned path follows the base's velocity.
      const Vec3 v(in.base.velocity_mps.x(), in.base.velocity_mps.y(), 0.0);
      // Static balance: when the CoM of robot and object is outside the support
      // region, robot and object shift together (the arm keeps its angle) until
      // it is inside, ramped over the horizon.
      const Vec3 robot_com = in.base.position_m + rotationFromEuler(in.base.rpy_rad) *
                                                      legController().centerOfMassInBody(in.q_rad, arm_q);
      const double M = model_.totalMass(), m = pi.held_mass_kg;
      const Vec3 com_now = (M * robot_com + m * (grasp + pi.held_com_offset_m)) / (M + m);
      // Carried at the height it was lifted to (the height at the carry's start).
      for (int k = 0; k < mpc.horizon; ++k) {
        const double tk = (k + 1) * mpc.dt_s;
        Vec3 target = grasp + v * tk;
        if (pi.has_support) {
          const PoseKnotInput& kn = pi.knots[static_cast<std::size_t>(k)];
          const Vec3 c = com_now + v * tk;
          const double ramp = static_cast<double>(k + 1) / mpc.horizon;
          target.x() += ramp * (std::clamp(c.x(), kn.support_min_x_m, kn.support_max_x_m) - c.x());
          target.y() += ramp * (std::clamp(c.y(), kn.support_min_y_m, kn.support_max_y_m) - c.y());
        }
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

void MissionController::samplePlan(const ManipulationPlan& p, const EstimatedInput& in, PlanSample& out) const {
  const MpcConfig& mpc = mpcConfig();
  const double tau_s = static_cast<double>(in.tick - p.base_tick) * config().tick_s;
  const Vec3 p_des = core().state().p_des;
  const double yaw = in.base.rpy_rad.z();
  auto knotAt = [&](double t_s, double& w) {
    // Knot j is the pose at base + (j + 1) dt.
    const double x = std::clamp(t_s / p.dt_s - 1.0, 0.0, static_cast<double>(p.num_knots - 1));
    const int j = std::min(static_cast<int>(x), p.num_knots - 1);
    w = x - j;
    return j;
  };
  for (int k = 0; k < mpc.horizon; ++k) {
    double w = 0.0;
    const int j = knotAt(tau_s + (k + 1) * mpc.dt_s, w);
    const int j1 = std::min(j + 1, p.num_knots - 1);
    const PoseReference& a = p.pose.knots[static_cast<std::size_t>(j)];
    const PoseReference& b = p.pose.knots[static_cast<std::size_t>(j1)];
    BodyReference& br = out.body[static_cast<std::size_t>(k)];
    br.height_m = lerp(a.trunk_position_m.z(), b.trunk_position_m.z(), w) - core().groundZ();
    br.roll_rad = lerp(a.rpy_rad.x(), b.rpy_rad.x(), w);
    br.pitch_rad = lerp(a.rpy_rad.y(), b.rpy_rad.y(), w);
    br.yaw_offset_rad = 0.0;
    // Horizontal trunk offset from the path reference, in the yaw-aligned frame.
    const double dx = lerp(a.trunk_position_m.x(), b.trunk_position_m.x(), w) - p_des.x();
    const double dy = lerp(a.trunk_position_m.y(), b.trunk_position_m.y(), w) - p_des.y();
    br.offset_x_m = std::cos(yaw) * dx + std::sin(yaw) * dy;
    br.offset_y_m = -std::sin(yaw) * dx + std::cos(yaw) * dy;
    out.force_on_robot_n[static_cast<std::size_t>(k)] =
        w * p.force_on_robot_world_n[static_cast<std::size_t>(j1)] +
        (1.0 - w) * p.force_on_robot_world_n[static_cast<std::size_t>(j)];
    out.gripper_m[static_cast<std::size_t>(k)] = (1.0 - w) * a.gripper_m + w * b.gripper_m;
  }
  double w = 0.0;
  const int j = knotAt(tau_s, w);
  const int j1 = std::min(j + 1, p.num_knots - 1);
  const PoseReference& a = p.pose.knots[static_cast<std::size_t>(j)];
  const PoseReference& b = p.pose.knots[static_cast<std::size_t>(j1)];
  out.arm_q_rad = lerp(a.arm_q_rad, b.arm_q_rad, w);
  out.arm_qd_radps = j == j1 ? 0.0 : (b.arm_q_rad - a.arm_q_rad) / p.dt_s;
  out.gripper_now_m = (1.0 - w) * a.gripper_m + w * b.gripper_m;
  out.gripper_velocity_mps = j == j1 ? Vec3(Vec3::Zero()) : Vec3((b.gripper_m - a.gripper_m) / p.dt_s);
  out.force_on_robot_now_n = w * p.force_on_robot_world_n[static_cast<std::size_t>(j1)] +
                             (1.0 - w) * p.force_on_robot_world_n[static_cast<std::size_t>(j)];
}

void MissionController::blendSample(const PlanSample& from, double w, int horizon, PlanSample& to) {
  auto mix = [w](double a, double b) { return a + (b - a) * w; };
  for (std::size_t k = 0; k < static_cast<std::size_t>(horizon); ++k) {
    BodyReference& b = to.body[k];
    const BodyReference& a = from.body[k];
    b.height_m = mix(a.height_m, b.height_m);
    b.roll_rad = mix(a.roll_rad, b.roll_rad);
    b.pitch_rad = mix(a.pitch_rad, b.pitch_rad);
    b.yaw_offset_rad = mix(a.yaw_offset_rad, b.yaw_offset_rad);
    b.offset_x_m = mix(a.offset_x_m, b.offset_x_m);
    b.offset_y_m = mix(a.offset_y_m, b.offset_y_m);
    to.force_on_robot_n[k] = from.force_on_robot_n[k] + (to.force_on_robot_n[k] - from.force_on_robot_n[k]) * w;
    to.gripper_m[k] = from.gripper_m[k] + (to.gripper_m[k] - from.gripper_m[k]) * w;
  }
  to.arm_q_rad = mix(from.arm_q_rad, to.arm_q_rad);
  to.arm_qd_radps = mix(from.arm_qd_radps, to.arm_qd_radps);
  to.gripper_now_m = from.gripper_now_m + (to.gripper_now_m - from.gripper_now_m) * w;
  to.gripper_velocity_mps = from.gripper_velocity_mps + (to.gripper_velocity_mps - from.gripper_velocity_mps) * w;
  to.force_on_robot_now_n = from.force_on_robot_now_n + (to.force_on_robot_now_n - from.force_on_robot_now_n) * w;
}

void MissionController::applyPlan(const EstimatedInput& in, const MissionObservation& obs, LocomotionGoal& goal) {
  const ManipulationPlan& pub = pipeline_->published();
  if (pub.valid && pub.num_knots > 0 && (!active_plan_.valid || pub.base_tick != active_plan_.base_tick)) {
    // A new plan: the one in use until now is blended out over blend_ticks (no step in the references).
    previous_plan_ = active_plan_;
    active_plan_ = pub;
    active_since_tick_ = in.tick;
  }
  const ManipulationPlan& p = active_plan_;
  const MpcConfig& mpc = mpcConfig();
  const double tick_s = config().tick_s;
  if (!p.valid || p.num_knots <= 0) return;
  PlanSample& s = sample_;
  samplePlan(p, in, s);
  const auto since = static_cast<double>(in.tick - active_since_tick_);
  if (previous_plan_.valid && previous_plan_.num_knots > 0 && config_.plan_blend_ticks > 0 &&
      since < config_.plan_blend_ticks) {
    samplePlan(previous_plan_, in, previous_sample_);
    blendSample(previous_sample_, since / config_.plan_blend_ticks, mpc.horizon, s);
  }
  BasePose base;
  base.position_m = in.base.position_m;
  base.rpy_rad = in.base.rpy_rad;

  goal.has_body_reference = true;
  for (int k = 0; k < mpc.horizon; ++k) {
    goal.body[static_cast<std::size_t>(k)] = s.body[static_cast<std::size_t>(k)];
    goal.manipulation_force_world_n[static_cast<std::size_t>(k)] = s.force_on_robot_n[static_cast<std::size_t>(k)];
  }
  // eq:fm_constr: the known manipulation force, unless the baseline (no object in the MPC).
  const int held_index = mission_state_.held_object;
  const bool held = held_index >= 0 && held_index < static_cast<int>(mission_.world.boxes.size()) &&
                    static_cast<std::size_t>(held_index) < in.objects.size();
  goal.has_manipulation_force = held && variant_ != MissionVariant::kBaseline;
  // The held object is fixed to the gripper at its grasp point; its weight and
  // inertia act at its centre of mass, which sits off the gripper point (a box
  // held at its top face: below it, and ahead of it once the arm has turned it).
  Vec3 object_com = obs.gripper_position_m;
  if (held) object_com = in.objects[static_cast<std::size_t>(held_index)].position_m;
  const Vec3 com_from_gripper = object_com - obs.gripper_position_m;
  goal.manipulation_point = held ? ManipulationPoint::kGiven : ManipulationPoint::kGripper;
  if (held && variant_ != MissionVariant::kBaseline) {
    // Walking with the load: the feet step around the CoM of robot and load
    // (8 kg at the gripper puts it about 0.17 m ahead of the trunk's).
    const Mat3 R = rotationFromEuler(in.base.rpy_rad);
    const double m = heldMass(), M = model_.totalMass();
    const Vec3 robot_com = legController().centerOfMassInBody(in.q_rad, obs.arm_q_rad);
    const Vec3 d = (m / (M + m)) * (R.transpose() * (object_com - in.base.position_m) - robot_com);
    Vec3 shift(d.x(), d.y(), 0.0);
    const double n = shift.norm();
    if (n > config_.foothold_shift_max_m && n > 0.0) shift *= config_.foothold_shift_max_m / n;
    goal.foothold_shift_body_m = shift;
  }
  if (held) {
    for (int k = 0; k < mpc.horizon; ++k)
      goal.manipulation_point_world_m[static_cast<std::size_t>(k)] = s.gripper_m[static_cast<std::size_t>(k)] + com_from_gripper;
  }

  // Arm: the joint angle that puts the gripper on the plan's gripper point from
  // the trunk pose as it is (a trunk lagging its reference does not carry the
  // object off its path), feed-forward = the torque that applies the planned
  // force at the held object's centre of mass (J_arm^T f_m for a force at the gripper).
  goal.arm.enable = true;
  goal.arm.hold = false;
  goal.arm.q_rad = s.arm_q_rad;
  goal.arm.qd_radps = s.arm_qd_radps;
  const bool cartesian = request_.arm == ArmMode::kReach || request_.arm == ArmMode::kLift ||
                         request_.arm == ArmMode::kCarry || request_.arm == ArmMode::kPlace;
  if (cartesian) {
    goal.arm.q_rad = model_.armAngleToward(base, s.gripper_now_m);
    const Vec3 J = model_.armJacobianWorld(base, goal.arm.q_rad);
    const double jj = J.squaredNorm();
    goal.arm.qd_radps = jj > 0.0 ? J.dot(s.gripper_velocity_mps) / jj : 0.0;
  }
  goal.arm.has_gains = true;
  goal.arm.kp_nm_per_rad = config_.arm_kp_nm_per_rad;
  goal.arm.kd_nms_per_rad = config_.arm_kd_nms_per_rad;
  double tau_ff = 0.0;
  if (held) {
    // The baseline's arm has its own payload compensation (the static weight);
    // the others apply the planned force on the object (-f on the robot).
    const Vec3 f_obj = variant_ == MissionVariant::kBaseline ? Vec3(0.0, 0.0, heldMass() * model_.gravity())
                                                             : Vec3(-s.force_on_robot_now_n);
    tau_ff = model_.armTorqueForForceAt(base, object_com, f_obj);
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

void MissionController::stowArm(const EstimatedInput& in, const MissionObservation& obs, LocomotionGoal& g) {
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

void MissionController::makeGoal(const EstimatedInput& in, LocomotionGoal& goal, GripperCommand& gripper) {
  const MissionObservation obs = observe(in);
  const bool was_arm_angle_lift = request_.arm == ArmMode::kLift && request_.lift_by_arm_angle;
  const double lifted_arm_angle_rad = request_.lift_arm_angle_rad;
  const MissionStatus was_status = request_.status;
  const ArmMode was_arm = request_.arm;
  request_ = update(mission_, in.tick, obs, mission_state_);
  const PhaseRequest& r = request_;
  // The mission's end is a new motion when the arm's task changes with it (a
  // last phase that lifts: the post-mission hold carries the object where the
  // lift put it, as a wait after the lift would); a hold that continues the
  // last phase's task (wait, stand) or leaves manipulation (release) goes on undisturbed.
  const bool end_changes_task = was_status == MissionStatus::kRunning && r.status == MissionStatus::kSucceeded &&
                                r.arm != was_arm && manipulating(r);

  if (r.phase != last_phase_ || r.sub_phase != last_sub_phase_ || end_changes_task) {
    // A new motion: the plan of the last one must not leak into it.
    last_phase_ = r.phase;
    last_sub_phase_ = r.sub_phase;
    motion_start_tick_ = in.tick;
    // Where the gripper is when the motion starts: a held object moves rigidly with it.
    motion_start_gripper_m_ = r.arm == ArmMode::kReach ? r.grasp_point_m : obs.gripper_position_m;
    // After a lift to an arm angle (done within its tolerance, maybe still
    // moving) the object is held where that angle puts it, not where it was.
    if (was_arm_angle_lift && r.arm == ArmMode::kCarry)
      motion_start_gripper_m_ = gripperWorld(in, lifted_arm_angle_rad);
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
  if (manip) {
    applyPlan(in, obs, g);
  } else {
    // Out of manipulation: no old plan may come back in the next manipulating phase.
    active_plan_.valid = false;
    previous_plan_.valid = false;
  }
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
  // The mission has ended (success, a failure and its safe stop, an operator
  // abort): after the final hold (damped on a safe stop) has let a loaded arm
  // settle, the motor is disabled the safe way (the driver: zero command, exit
  // motor mode), so that no run ends with the motor left in motor mode.
  if (r.status == MissionStatus::kSucceeded || r.status == MissionStatus::kFailed ||
      r.status == MissionStatus::kAborted) {
    if (ended_at_tick_ < 0) ended_at_tick_ = static_cast<std::int64_t>(in.tick);
    // After success the arm keeps the payload through the post-mission hold; after a failure or an
    // abort the damped hold lasts abort_arm_disable_s.
    const std::int64_t hold_ticks =
        r.status == MissionStatus::kSucceeded ? config_.postMissionHoldTicks()
                                              : static_cast<std::int64_t>(config_.abort_arm_disable_ticks);
    if (static_cast<std::int64_t>(in.tick) >= ended_at_tick_ + hold_ticks) g.arm.enable = false;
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

void MissionController::finishOutput(const EstimatedInput&, CycleOutput& out) {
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
