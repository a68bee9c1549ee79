#include "object_model.hpp"

#include "locoman/planner/door_kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace locoman {
namespace {

bool finite(double v) { return std::isfinite(v); }

/// Peak speed of the minimum-jerk profile per (distance / duration).
constexpr double kMinJerkPeakSpeedFactor = 1.875;

/// exp(M) of a 3x3 matrix: scaling and squaring with a Taylor series (no
/// heap; the lift's M is nilpotent, so the series is exact there).
Eigen::Matrix3d expm3(const Eigen::Matrix3d& m) {
  const double norm = m.cwiseAbs().rowwise().sum().maxCoeff();
  int squarings = 0;
  if (norm > 0.5) squarings = static_cast<int>(std::ceil(std::log2(norm / 0.5)));
  const Eigen::Matrix3d a = m / std::ldexp(1.0, squarings);
  Eigen::Matrix3d term = Eigen::Matrix3d::Identity(), sum = Eigen::Matrix3d::Identity();
  for (int i = 1; i <= 18; ++i) {
    term = term * a / static_cast<double>(i);
    sum += term;
  }
  for (int i = 0; i < squarings; ++i) sum = sum * sum;
  return sum;
}

}  // namespace

DoorModelParams doorModelFromWorld(const DoorConfig& d) {
  DoorModelParams p;
  p.enabled = d.enabled;
  p.hinge_position_m = d.hinge_position_m;
  p.hinge_axis = d.hinge_axis;
  p.closed_direction = d.closed_direction;
  p.width_m = d.width_m;
  p.thickness_m = d.thickness_m;
  p.mass_kg = d.mass_kg;
  p.bottom_clearance_m = d.bottom_clearance_m;
  p.open_limit_rad = d.open_limit_rad;
  p.damping_nms_per_rad = d.damping_nms_per_rad;
  p.spring_nm_per_rad = d.spring_nm_per_rad;
  p.coulomb_friction_nm = d.coulomb_friction_nm;
  p.handle_position_on_door_m = d.handle.position_on_door_m;
  p.handle_length_m = d.handle.length_m;
  p.handle_mass_kg = d.handle.mass_kg;
  p.handle_spring_nm_per_rad = d.handle.spring_nm_per_rad;
  p.handle_spring_preload_nm = d.handle.spring_preload_nm;
  p.handle_damping_nms_per_rad = d.handle.damping_nms_per_rad;
  p.handle_min_rad = d.handle.min_rad;
  p.handle_max_rad = d.handle.max_rad;
  p.latch_angle_rad = d.handle.latch_angle_rad;
  return p;
}

void minimumJerkProfile(double start, double target, double duration_s, double t_s, double& value, double& rate) {
  const double tau = std::clamp(t_s / duration_s, 0.0, 1.0);
  const double tau2 = tau * tau, tau3 = tau2 * tau;
  const double s = tau3 * (10.0 - 15.0 * tau + 6.0 * tau2);
  const double ds = 30.0 * tau2 * (1.0 - 2.0 * tau + tau2);  // ds/dtau
  value = start + (target - start) * s;
  rate = (t_s >= duration_s || t_s <= 0.0) ? 0.0 : (target - start) * ds / duration_s;
}

namespace {
const char* const kObjectTaskKindNames[] = {"lift", "carry", "door"};
}  // namespace

EnumNames enumNames(ObjectTaskKind) { return enumNamesOf<ObjectTaskKind::kDoor>(kObjectTaskKindNames); }

const char* objectTaskKindName(ObjectTaskKind kind) {
  return enumNames(kind).nameOr(static_cast<int>(kind), "unknown");
}

ObjectModel::ObjectModel(int horizon_in, double dt_in, double gravity_in, const DoorModelParams& door_in)
    : horizon(horizon_in), dt_s(dt_in), gravity(gravity_in), door(door_in) {}

void ObjectModel::discretize(DofModel& d) const {
  if (d.frozen) {
    d.ad.setIdentity();
    d.bd.setZero();
    return;
  }
  // [q, q_dot, u]: q_dot' = (-K q - D q_dot + u) / M, u held over the step (ZOH)
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  m(0, 1) = 1.0;
  m(1, 0) = -d.stiffness / d.inertia;
  m(1, 1) = -d.damping / d.inertia;
  m(1, 2) = 1.0 / d.inertia;
  const Eigen::Matrix3d e = expm3(m * dt_s);
  d.ad = e.topLeftCorner<2, 2>();
  d.bd = e.block<2, 1>(0, 2);
}

Vec3 ObjectModel::doorWidthDir(double theta) const { return doorWidthDirection(door, theta); }

Vec3 ObjectModel::doorNormal(double theta) const { return doorNormalDirection(door, theta); }

Vec3 ObjectModel::handleTip(double phi, double theta) const {
  return doorLeverPoint(door, phi, theta, door.handle_length_m, 0.0);
}

double ObjectModel::handleGravityTorque(double phi, double theta) const {
  const Vec3 u = doorWidthDir(theta), a = door.hinge_axis, axis = -doorNormal(theta);
  const Vec3 centre = 0.5 * door.handle_length_m * (-std::cos(phi) * u - std::sin(phi) * a);
  return centre.cross(Vec3(0.0, 0.0, -door.handle_mass_kg * gravity)).dot(axis);
}

Vec3 ObjectModel::pushPoint(double theta) const {
  const DoorTask& t = task.door;
  return doorPushPoint(door, theta, t.push_distance_from_hinge_m, t.push_height_m, t.push_depth_m);
}

Vec3 ObjectModel::graspPosition(const std::array<double, kObjectMaxDofs>& q) const {
  switch (task.kind) {
    case ObjectTaskKind::kLift: {
      const Vec3& s = task.lift.start_position_world_m;
      return Vec3(s.x(), s.y(), q[0]);
    }
    case ObjectTaskKind::kCarry: return Vec3(q[0], q[1], q[2]);
    case ObjectTaskKind::kDoor:
      if (task.door.grasp_on_lever)
        return doorLeverPoint(door, q[0], q[1], task.door.lever_grasp_along_m, task.door.lever_grasp_standoff_m);
      return task.door.phase == DoorPhase::kTurnHandle ? handleTip(q[0], q[1]) : pushPoint(q[1]);
  }
  return Vec3::Zero();
}

const char* ObjectModel::setup(const ObjectTask& t, const PlannerConfig* cfg) {
  task = t;
  for (auto& d : dof) d = DofModel{};
  for (auto& row : jac)
    for (auto& j : row) j.setZero();
  for (auto& row : bias_step) row.fill(0.0);
  has_direction_row = false;
  num_equalities = 0;
  box_lo.setConstant(-kQpInfinity);
  box_hi.setConstant(kQpInfinity);
  const char* why = "unknown object task";
  switch (t.kind) {
    case ObjectTaskKind::kLift: why = setupLift(t.lift, cfg); break;
    case ObjectTaskKind::kCarry: why = setupCarry(t.carry, cfg); break;
    case ObjectTaskKind::kDoor: why = setupDoor(t.door, cfg); break;
  }
  if (why) return why;
  for (int i = 0; i < ndof; ++i) discretize(dof[i]);
  return nullptr;
}

const char* ObjectModel::setupLift(const LiftTask& t, const PlannerConfig* cfg) {
  if (!finite(t.mass_kg) || !(t.mass_kg > 0.0)) return "lift: mass_kg must be finite and > 0";
  if (!t.start_position_world_m.allFinite() || !finite(t.target_height_m) || !finite(t.height_m) ||
      !finite(t.velocity_mps))
    return "lift: positions, heights and velocity must be finite";
  if (!finite(t.elapsed_s) || t.elapsed_s < 0.0) return "lift: elapsed_s must be finite and >= 0";
  const double dz = t.target_height_m - t.start_position_world_m.z();
  double duration = 0.0;
  if (t.command == LiftCommand::kTime) {
    if (!finite(t.lift_time_s) || !(t.lift_time_s > 0.0)) return "lift: lift_time_s must be finite and > 0";
    duration = t.lift_time_s;
  } else {
    if (!finite(t.lift_velocity_mps) || !(t.lift_velocity_mps > 0.0))
      return "lift: lift_velocity_mps must be finite and > 0";
    duration = std::max(kMinJerkPeakSpeedFactor * std::abs(dz) / t.lift_velocity_mps, dt_s);
  }
  ndof = 1;
  DofModel& z = dof[0];
  z.inertia = t.mass_kg;
  z.bias = -t.mass_kg * gravity;  // f_mu: gravity on the declared mass
  q0[0] = t.height_m;
  qd0[0] = t.velocity_mps;
  for (int k = 0; k < horizon; ++k) {
    minimumJerkProfile(t.start_position_world_m.z(), t.target_height_m, duration, t.elapsed_s + (k + 1) * dt_s,
                       q_ref[k][0], qd_ref[k][0]);
    jac[k][0] = Vec3::UnitZ();
    f_qs[k] = Vec3(0.0, 0.0, t.mass_kg * gravity);
  }
  if (cfg) {
    weights = cfg->lift;
    box_lo = Vec3(-cfg->lift_lateral_force_max_n, -cfg->lift_lateral_force_max_n, cfg->lift_vertical_force_min_n);
    box_hi = Vec3(cfg->lift_lateral_force_max_n, cfg->lift_lateral_force_max_n, cfg->lift_vertical_force_max_n);
  }
  if (!finite(t.vertical_force_limit_n) || t.vertical_force_limit_n < 0.0)
    return "lift: vertical_force_limit_n must be finite and >= 0";
  if (t.vertical_force_limit_n > 0.0) box_hi.z() = std::max(box_lo.z(), std::min(box_hi.z(), t.vertical_force_limit_n));
  return nullptr;
}

const char* ObjectModel::setupCarry(const CarryTask& t, const PlannerConfig* cfg) {
  if (!finite(t.mass_kg) || !(t.mass_kg > 0.0)) return "carry: mass_kg must be finite and > 0";
  if (!t.position_world_m.allFinite() || !t.velocity_world_mps.allFinite())
    return "carry: position and velocity must be finite";
  for (int k = 0; k < horizon; ++k)
    if (!t.gripper_target_world_m[k].allFinite()) return "carry: gripper targets must be finite";
  ndof = 3;
  for (int i = 0; i < 3; ++i) {
    dof[i].inertia = t.mass_kg;
    q0[i] = t.position_world_m[i];
    qd0[i] = t.velocity_world_mps[i];
  }
  dof[2].bias = -t.mass_kg * gravity;
  for (int k = 0; k < horizon; ++k) {
    const Vec3& p = t.gripper_target_world_m[k];
    const Vec3& prev = k == 0 ? t.position_world_m : t.gripper_target_world_m[k - 1];
    const Vec3 v = (p - prev) / dt_s;
    for (int i = 0; i < 3; ++i) {
      q_ref[k][i] = p[i];
      qd_ref[k][i] = v[i];
      jac[k][i] = Vec3::Unit(i);
    }
    f_qs[k] = Vec3(0.0, 0.0, t.mass_kg * gravity);
  }
  if (cfg) {
    weights = cfg->carry;
    box_lo = Vec3(-cfg->carry_lateral_force_max_n, -cfg->carry_lateral_force_max_n, cfg->carry_vertical_force_min_n);
    box_hi = Vec3(cfg->carry_lateral_force_max_n, cfg->carry_lateral_force_max_n, cfg->carry_vertical_force_max_n);
  }
  if (!finite(t.vertical_force_limit_n) || t.vertical_force_limit_n < 0.0)
    return "carry: vertical_force_limit_n must be finite and >= 0";
  if (t.vertical_force_limit_n > 0.0) box_hi.z() = std::max(box_lo.z(), std::min(box_hi.z(), t.vertical_force_limit_n));
  return nullptr;
}

const char* ObjectModel::setupDoor(const DoorTask& t, const PlannerConfig* cfg) {
  if (!door.enabled) return "door: the planner has no door model (DoorModelParams.enabled = false)";
  if (!finite(t.handle_angle_rad) || !finite(t.handle_rate_radps) || !finite(t.door_angle_rad) ||
      !finite(t.door_rate_radps) || !finite(t.start_angle_rad) || !finite(t.target_angle_rad))
    return "door: angles and rates must be finite";
  if (!finite(t.motion_time_s) || !(t.motion_time_s > 0.0)) return "door: motion_time_s must be finite and > 0";
  if (!finite(t.elapsed_s) || t.elapsed_s < 0.0) return "door: elapsed_s must be finite and >= 0";
  const bool push = t.phase == DoorPhase::kPushDoor;
  if (t.grasp_on_lever && (!finite(t.lever_grasp_along_m) || t.lever_grasp_along_m < 0.0 ||
                           t.lever_grasp_along_m > door.handle_length_m || !finite(t.lever_grasp_standoff_m) ||
                           t.lever_grasp_standoff_m < 0.0))
    return "door: lever_grasp_along_m must lie in [0, handle_length_m] and lever_grasp_standoff_m be >= 0";
  if (push && !t.grasp_on_lever &&
      (!finite(t.push_distance_from_hinge_m) || !(t.push_distance_from_hinge_m > 0.0) ||
       t.push_distance_from_hinge_m > door.width_m || !finite(t.push_height_m)))
    return "door: push_distance_from_hinge_m must lie in (0, width]";
  if (push && !t.grasp_on_lever && (!finite(t.push_depth_m) || t.push_depth_m < 0.0))
    return "door: push_depth_m must be finite and >= 0";
  ndof = 2;
  // coordinate 0: handle, 1: door
  DofModel& h = dof[0];
  DofModel& d = dof[1];
  const double L = door.handle_length_m;
  h.inertia = door.handle_mass_kg * L * L / 3.0;
  h.stiffness = door.handle_spring_nm_per_rad;
  h.damping = door.handle_damping_nms_per_rad;
  h.bias = -door.handle_spring_preload_nm + door.handle_spring_nm_per_rad * door.handle_min_rad;
  h.has_upper = true;
  h.upper = door.handle_max_rad;

  const Vec3& hp = door.handle_position_on_door_m;
  const double r_u = hp.x() - 0.5 * L, r_n = 0.5 * door.thickness_m + hp.z();
  d.inertia = door.mass_kg * (door.width_m * door.width_m / 3.0 + door.thickness_m * door.thickness_m / 12.0) +
              door.handle_mass_kg * (r_u * r_u + r_n * r_n);
  d.stiffness = door.spring_nm_per_rad;
  d.damping = door.damping_nms_per_rad;
  d.bias = -door.coulomb_friction_nm;  // dry friction against opening (the planned direction)
  d.has_upper = true;
  d.upper = door.open_limit_rad;
  h.frozen = push;    // released handle: not the robot's concern while pushing
  d.frozen = !push;   // latched door
  if (h.frozen) h.has_upper = false;
  if (d.frozen) d.has_upper = false;
  q0 = {t.handle_angle_rad, t.door_angle_rad, 0.0};
  qd0 = {h.frozen ? 0.0 : t.handle_rate_radps, d.frozen ? 0.0 : t.door_rate_radps, 0.0};
  const int active = push ? 1 : 0;
  const Vec3 a = door.hinge_axis;
  for (int k = 0; k < horizon; ++k) {
    q_ref[k] = q0;
    qd_ref[k] = {0.0, 0.0, 0.0};
    minimumJerkProfile(t.start_angle_rad, t.target_angle_rad, t.motion_time_s, t.elapsed_s + (k + 1) * dt_s,
                       q_ref[k][active], qd_ref[k][active]);
    // the force directions of step k at the angle where the step starts
    const double ang = k == 0 ? q0[active] : q_ref[k - 1][active];
    if (push) {
      const Vec3 n = doorNormal(ang);
      // Through a held lever the push acts at the grasp point's distance from the hinge.
      const double lever = t.grasp_on_lever
                               ? doorLeverPointDistanceFromHinge(door, t.handle_angle_rad, t.lever_grasp_along_m)
                               : t.push_distance_from_hinge_m;
      jac[k][1] = lever * n;  // (lever u x f) . a = lever n . f
      direction[k] = n;
      equality[k] = {doorWidthDir(ang), a};  // f perpendicular to the door surface
      const double tau = std::max(0.0, door.spring_nm_per_rad * ang + door.coulomb_friction_nm);
      f_qs[k] = (tau / lever) * n;
    } else {
      const double theta = q0[1];
      const Vec3 u = doorWidthDir(theta);
      const Vec3 tangent = std::sin(ang) * u - std::cos(ang) * a;  // d tip / d phi, unit
      const Vec3 radial = -std::cos(ang) * u - std::sin(ang) * a;
      jac[k][0] = L * tangent;
      // the lever's weight about its hinge, tau_g = (L/2 r(phi) x (-m_h g e_z)) . (-n),
      // at the step's angle along the reference (a per-step f_mu term)
      bias_step[k][0] = handleGravityTorque(ang, theta);
      direction[k] = tangent;
      equality[k] = {doorNormal(theta), radial};  // f along the lever tip's circle
      const double tau = std::max(0.0, door.handle_spring_preload_nm +
                                           door.handle_spring_nm_per_rad * (ang - door.handle_min_rad) -
                                           handleGravityTorque(ang, theta));
      f_qs[k] = (tau / L) * tangent;
    }
  }
  if (cfg) {
    weights = cfg->door;
    has_direction_row = true;
    direction_lo = 0.0;  // the gripper pushes, it cannot pull
    direction_hi = push ? cfg->door_push_force_max_n : cfg->door_handle_force_max_n;
    box_lo.setConstant(-direction_hi);
    box_hi.setConstant(direction_hi);
    num_equalities = 2;
  }
  return nullptr;
}

}  // namespace locoman
