#include "locoman/manipulation/plan_sample.hpp"

#include <cmath>

#include "locoman/core/lerp.hpp"

namespace locoman {

void samplePlan(const ManipulationPlan& p, const PlanSampleFrame& f, PlanSample& out) {
  const Vec3& p_des = f.p_des_m;
  const double yaw = f.yaw_rad;
  for (int k = 0; k < f.horizon; ++k) {
    const PlanKnots at = p.knotsAt(f.tau_s + (k + 1) * f.mpc_dt_s);
    const int j = at.j, j1 = at.j1;
    const double w = at.w;
    const PoseReference& a = p.pose.knots[static_cast<std::size_t>(j)];
    const PoseReference& b = p.pose.knots[static_cast<std::size_t>(j1)];
    BodyReference& br = out.body[static_cast<std::size_t>(k)];
    br.height_m = lerp(a.trunk_position_m.z(), b.trunk_position_m.z(), w) - f.ground_z_m;
    br.roll_rad = lerp(a.rpy_rad.x(), b.rpy_rad.x(), w);
    br.pitch_rad = lerp(a.rpy_rad.y(), b.rpy_rad.y(), w);
    br.yaw_offset_rad = 0.0;
    // Horizontal trunk offset from the path reference, in the yaw-aligned frame.
    const double dx = lerp(a.trunk_position_m.x(), b.trunk_position_m.x(), w) - p_des.x();
    const double dy = lerp(a.trunk_position_m.y(), b.trunk_position_m.y(), w) - p_des.y();
    br.offset_x_m = std::cos(yaw) * dx + std::sin(yaw) * dy;
    br.offset_y_m = -std::sin(yaw) * dx + std::cos(yaw) * dy;
    // (1 - w) * a + w * b, not lerp(): lerp differs in the last bit, and the shipped runs then differ from
    // the first plan sample on (check_same_runs.py: default mission from cycle 5050, open_door from 3466).
    out.force_on_robot_n[static_cast<std::size_t>(k)] =
        w * p.force_on_robot_world_n[static_cast<std::size_t>(j1)] +
        (1.0 - w) * p.force_on_robot_world_n[static_cast<std::size_t>(j)];
    out.gripper_m[static_cast<std::size_t>(k)] = (1.0 - w) * a.gripper_m + w * b.gripper_m;
  }
  const PlanKnots at = p.knotsAt(f.tau_s);
  const int j = at.j, j1 = at.j1;
  const double w = at.w;
  const PoseReference& a = p.pose.knots[static_cast<std::size_t>(j)];
  const PoseReference& b = p.pose.knots[static_cast<std::size_t>(j1)];
  out.arm_q_rad = lerp(a.arm_q_rad, b.arm_q_rad, w);
  out.arm_qd_radps = j == j1 ? 0.0 : (b.arm_q_rad - a.arm_q_rad) / p.dt_s;
  out.gripper_now_m = (1.0 - w) * a.gripper_m + w * b.gripper_m;  // not lerp(): as above
  out.gripper_velocity_mps = j == j1 ? Vec3(Vec3::Zero()) : Vec3((b.gripper_m - a.gripper_m) / p.dt_s);
  out.force_on_robot_now_n = w * p.force_on_robot_world_n[static_cast<std::size_t>(j1)] +
                             (1.0 - w) * p.force_on_robot_world_n[static_cast<std::size_t>(j)];
}

void blendSample(const PlanSample& from, double w, int horizon, PlanSample& to) {
  auto mix = [w](double a, double b) { return lerp(a, b, w); };
  for (std::size_t k = 0; k < static_cast<std::size_t>(horizon); ++k) {
    BodyReference& b = to.body[k];
    const BodyReference& a = from.body[k];
    b.height_m = mix(a.height_m, b.height_m);
    b.roll_rad = mix(a.roll_rad, b.roll_rad);
    b.pitch_rad = mix(a.pitch_rad, b.pitch_rad);
    b.yaw_offset_rad = mix(a.yaw_offset_rad, b.yaw_offset_rad);
    b.offset_x_m = mix(a.offset_x_m, b.offset_x_m);
    b.offset_y_m = mix(a.offset_y_m, b.offset_y_m);
    to.force_on_robot_n[k] = lerp(from.force_on_robot_n[k], to.force_on_robot_n[k], w);
    to.gripper_m[k] = lerp(from.gripper_m[k], to.gripper_m[k], w);
  }
  to.arm_q_rad = mix(from.arm_q_rad, to.arm_q_rad);
  to.arm_qd_radps = mix(from.arm_qd_radps, to.arm_qd_radps);
  to.gripper_now_m = lerp(from.gripper_now_m, to.gripper_now_m, w);
  to.gripper_velocity_mps = lerp(from.gripper_velocity_mps, to.gripper_velocity_mps, w);
  to.force_on_robot_now_n = lerp(from.force_on_robot_now_n, to.force_on_robot_now_n, w);
}

}  // namespace locoman
