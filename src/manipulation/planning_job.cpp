#include "locoman/manipulation/planning_job.hpp"

#include <algorithm>
#include <cmath>

#include "locoman/core/rotation.hpp"
#include "locoman/pose/pose_nlp.hpp"

namespace locoman {
namespace {

BasePose basePose(const BaseStateEstimate& b) {
  BasePose p;
  p.position_m = b.position_m;
  p.rpy_rad = b.rpy_rad;
  return p;
}

/// Reach: the feet stay planted, so the CoM stays over their centre (the support box's), within
/// `d` (else the NLP slides the trunk at no cost and the weights' trade of height against pitch never shows).
void limitComShift(double d, PoseInput& pi) {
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

}  // namespace

double armLiftCapacity(const ManipulationSetup& s, const ManipulationContext& ctx, int held) {
  if (!isBox(s.mission, held) || s.config.arm_capacity_fraction <= 0.0) return 0.0;
  // The vertical force the arm can hold at the load's centre of mass: its
  // torque limit (less the link's own weight) over the horizontal lever.
  const BasePose base = basePose(ctx.base);
  const RobotConfig& rc = s.model.config();
  const double tau_max = s.config.arm_capacity_fraction * rc.arm.actuator.torque_limit_nm;
  const Vec3 hinge = s.model.armHingeWorld(base);
  const Vec3 grip = ctx.gripper_m;
  const double link_tau =
      rc.arm.link_mass_kg * s.model.gravity() * 0.5 * std::hypot(grip.x() - hinge.x(), grip.y() - hinge.y());
  const Vec3 com = ctx.objects[static_cast<std::size_t>(held)].position_m;
  const double lever = std::max(std::hypot(com.x() - hinge.x(), com.y() - hinge.y()), s.config.arm_capacity_min_lever_m);
  return std::max(0.0, tau_max - link_tau) / lever;
}

void setSupportRegion(const ManipulationSetup& s, const ManipulationContext& ctx, int held, PoseInput& pi) {
  if (s.config.support_margin_m < 0.0) return;  // static-balance bound off
  // The feet as they stand, in the yaw-aligned frame about their centroid.
  BaseKinematics base;
  base.position_m = ctx.base.position_m;
  base.R = rotationFromEuler(ctx.base.rpy_rad);
  std::array<Vec3, kNumLegs> feet{};
  Vec3 centre = Vec3::Zero();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 q(ctx.leg_q_rad[leg * 3], ctx.leg_q_rad[leg * 3 + 1], ctx.leg_q_rad[leg * 3 + 2]);
    feet[static_cast<std::size_t>(leg)] = s.legs.footPositionWorld(leg, q, base);
    centre += feet[static_cast<std::size_t>(leg)] / static_cast<double>(kNumLegs);
  }
  const double yaw = ctx.base.rpy_rad.z();
  const double c = std::cos(yaw), sn = std::sin(yaw);
  double hx = 0.0, hy = 0.0;
  for (const Vec3& f : feet) {
    const Vec3 d = f - centre;
    hx = std::max(hx, std::abs(c * d.x() + sn * d.y()));
    hy = std::max(hy, std::abs(-sn * d.x() + c * d.y()));
  }
  hx = std::max(0.0, hx - s.config.support_margin_m);
  hy = std::max(0.0, hy - s.config.support_margin_m);
  // The largest world-aligned box inside that yawed rectangle: |c| a + |s| b <= hx, |s| a + |c| b <= hy.
  const double ac = std::abs(c), as = std::abs(sn), det = ac * ac - as * as;
  double a = hx, b = hy;
  if (as > 1e-9) {
    a = det > 1e-6 ? (ac * hx - as * hy) / det : 0.0;
    b = det > 1e-6 ? (ac * hy - as * hx) / det : 0.0;
    if (a <= 0.0 || b <= 0.0) a = b = std::min(hx, hy) / (ac + as);
  }
  pi.has_support = true;
  pi.support_weight = s.config.support_weight;
  if (isBox(s.mission, held) && s.policy.force_to_pose) {
    // The baseline knows nothing of the object (as its MPC): its balance bound is the robot's alone.
    pi.held_mass_kg = s.mission.belief.boxes[static_cast<std::size_t>(held)].mass_kg;
    pi.held_com_offset_m = ctx.objects[static_cast<std::size_t>(held)].position_m - ctx.gripper_m;
  }
  // The region moves with the base while walking (footholds follow the trunk).
  const Vec3 v(ctx.base.velocity_mps.x(), ctx.base.velocity_mps.y(), 0.0);
  for (int k = 0; k < pi.num_knots; ++k) {
    PoseKnotInput& kn = pi.knots[static_cast<std::size_t>(k)];
    const Vec3 ck = centre + v * ((k + 1) * s.mpc_dt_s);
    kn.support_min_x_m = ck.x() - a;
    kn.support_max_x_m = ck.x() + a;
    kn.support_min_y_m = ck.y() - b;
    kn.support_max_y_m = ck.y() + b;
  }
}

void makePlanningJob(const ManipulationSetup& s, const ManipulationContext& ctx, const MissionObservation& obs,
                     const PhaseRequest& r, int held, const MotionStart& motion, const DoorMotionStart& door,
                     Vec3& reach_correction_m, PlanningJob& job) {
  const double tick_s = s.tick_s;
  const std::uint64_t tick = ctx.tick;
  job = PlanningJob{};
  job.force_to_pose = s.policy.force_to_pose;
  PoseInput& pi = job.pose;
  pi.num_knots = s.horizon;
  const double arm_q = ctx.arm_q_rad;
  pi.com_offset_legs_body_m = s.legs.centerOfMassInBody(ctx.leg_q_rad, arm_q) - armComOffsetInBody(s.model, arm_q);
  const double ground = ctx.locomotion.ground_z_m;
  const double com_ref = s.config.com_height_ref_m > 0.0 ? s.config.com_height_ref_m
                                                         : ground + r.stand_height_m + pi.com_offset_legs_body_m.z();
  for (int k = 0; k < pi.num_knots; ++k) {
    PoseKnotInput& kn = pi.knots[static_cast<std::size_t>(k)];
    kn.com_height_ref_m = com_ref;
    kn.rpy_ref_rad = Vec3(0.0, 0.0, ctx.base.rpy_rad.z());
    kn.ground_height_m = ground;
  }
  setSupportRegion(s, ctx, held, pi);
  // A release hands the weight over to the surface (heldWeightFraction): the plan holds what is left
  // of it a planning period ahead, when the plan is in use, so no weight is left when the release ends.
  const double weight_fraction =
      heldWeightFraction(s.mission, r, tick + static_cast<std::uint64_t>(s.config.planning_period_ticks));
  pi.held_mass_kg *= weight_fraction;
  const int obj = r.object;
  const bool have_obj = isBox(s.mission, obj);
  Vec3 grasp = r.grasp_point_m;
  Vec3 obj_vel = Vec3::Zero();
  if (have_obj) {
    const auto oi = static_cast<std::size_t>(obj);
    const BoxBelief& box = s.mission.belief.boxes[oi];
    grasp = graspPointWorld(box, obs.objects[oi].position_m, rotationFromEuler(obs.objects[oi].rpy_rad));
    if (oi < ctx.objects.size()) obj_vel = ctx.objects[oi].velocity_mps;
  }
  const double mass = heldMass(s.mission, held, r) * weight_fraction;
  // The object task of the arm's mode while the mission runs the object planner, else a static target.
  const ArmMode task = r.object_planner_active || r.arm == ArmMode::kReach ? r.arm : ArmMode::kHold;
  switch (task) {
    case ArmMode::kReach: {
      // The link's tip is a hemisphere of the link radius: resting on a top
      // face at the link's angle to the horizontal, the gripper point is
      // r (1 - sin(angle)) above it. Aim there (plus a clearance), so the tip
      // arrives instead of landing short and dragging on the face.
      // The door's reach points (lever grasp, push reach) already stand off the surfaces they face.
      const double r_link = s.model.config().arm.link_radius_m;
      const double angle = std::clamp(obs.arm_q_rad + ctx.base.rpy_rad.y(), 0.0, 0.5 * M_PI);
      const Vec3 target =
          have_obj ? Vec3(r.grasp_point_m + Vec3(0.0, 0.0, r_link * (1.0 - std::sin(angle)) + s.config.reach_clearance_m))
                   : r.grasp_point_m;
      // Integral action on what remains (slow horizontal trunk tracking, the
      // arm PD's steady-state error): the target given to the pose
      // optimisation moves by the accumulated error, bounded.
      const double period_s = static_cast<double>(s.config.planning_period_ticks) * tick_s;
      reach_correction_m += s.config.reach_integral_gain_per_s * period_s * (target - obs.gripper_position_m);
      const double n = reach_correction_m.norm();
      if (n > s.config.reach_correction_max_m) reach_correction_m *= s.config.reach_correction_max_m / n;
      job.has_task = false;
      job.static_target_m = target + reach_correction_m;
      if (s.config.reach_com_shift_max_m >= 0.0 && pi.has_support) limitComShift(s.config.reach_com_shift_max_m, pi);
      break;
    }
    case ArmMode::kLift:
    case ArmMode::kPlace: {
      job.has_task = true;
      job.task.kind = ObjectTaskKind::kLift;
      LiftTask& t = job.task.lift;
      t.mass_kg = mass > 0.0 ? mass : 0.1;
      t.start_position_world_m = motion.gripper_m;
      t.command = LiftCommand::kTime;
      if (r.arm == ArmMode::kLift && r.lift_by_arm_angle) {
        t.target_height_m = gripperAt(s.model, ctx.base, r.lift_arm_angle_rad).z();
        t.lift_time_s = std::max(static_cast<double>(r.lift_ticks) * tick_s, tick_s);
        t.elapsed_s = static_cast<double>(tick - motion.tick) * tick_s;
      } else {
        const ObjectMotion& m = r.object_motion;
        t.target_height_m = motion.gripper_m.z() + (m.target_z_m - m.start_z_m);
        t.lift_time_s = std::max(static_cast<double>(m.duration_ticks) * tick_s, tick_s);
        t.elapsed_s = tick >= m.start_tick ? static_cast<double>(tick - m.start_tick) * tick_s : 0.0;
      }
      // x_0 of eq:obj_dyn at the gripper (the held object is fixed to it), like the reference.
      t.height_m = held >= 0 ? obs.gripper_position_m.z() : grasp.z();
      t.velocity_mps = obj_vel.z();
      t.vertical_force_limit_n = armLiftCapacity(s, ctx, held);
      break;
    }
    case ArmMode::kCarry: {
      job.has_task = true;
      job.task.kind = ObjectTaskKind::kCarry;
      CarryTask& t = job.task.carry;
      t.mass_kg = mass > 0.0 ? mass : 0.1;
      t.position_world_m = grasp;
      t.velocity_world_mps = obj_vel;
      t.vertical_force_limit_n = armLiftCapacity(s, ctx, held);
      // The gripper rides with the trunk: its planned path follows the base's velocity.
      const Vec3 v(ctx.base.velocity_mps.x(), ctx.base.velocity_mps.y(), 0.0);
      // Static balance: when the CoM of robot and object is outside the support
      // region, robot and object shift together (the arm keeps its angle) until
      // it is inside, ramped over the horizon.
      const Vec3 robot_com = ctx.base.position_m + rotationFromEuler(ctx.base.rpy_rad) *
                                                       s.legs.centerOfMassInBody(ctx.leg_q_rad, arm_q);
      const double M = s.model.totalMass(), m = pi.held_mass_kg;
      const Vec3 com_now = (M * robot_com + m * (grasp + pi.held_com_offset_m)) / (M + m);
      // Carried at the height it was lifted to (the height at the carry's start).
      for (int k = 0; k < s.horizon; ++k) {
        const double tk = (k + 1) * s.mpc_dt_s;
        Vec3 target = grasp + v * tk;
        if (pi.has_support) {
          const PoseKnotInput& kn = pi.knots[static_cast<std::size_t>(k)];
          const Vec3 c = com_now + v * tk;
          const double ramp = static_cast<double>(k + 1) / s.horizon;
          target.x() += ramp * (std::clamp(c.x(), kn.support_min_x_m, kn.support_max_x_m) - c.x());
          target.y() += ramp * (std::clamp(c.y(), kn.support_min_y_m, kn.support_max_y_m) - c.y());
        }
        target.z() = motion.gripper_m.z();
        t.gripper_target_world_m[static_cast<std::size_t>(k)] = target;
      }
      break;
    }
    case ArmMode::kHandle:
    case ArmMode::kPushDoor:
      fillDoorPlanningJob(s.door_model, s.mission.phases[static_cast<std::size_t>(r.phase)].door, r, door, tick,
                          tick_s, obs, ctx.door.rate_radps, job);
      break;
    default:
      job.has_task = false;
      job.static_target_m = obs.gripper_position_m;
      break;
  }
  if (r.phase_kind == PhaseKind::kOpenDoor) addDoorFrameObstacles(s.mission.belief.door, pi);
}

}  // namespace locoman
