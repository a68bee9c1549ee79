#include "locoman/locomotion/swing_trajectory.hpp"

#include <algorithm>
#include <cmath>

namespace locoman {

void quinticStep(double s, double& value, double& d1, double& d2) {
  const double s2 = s * s, s3 = s2 * s;
  value = s3 * (10.0 - 15.0 * s + 6.0 * s2);
  d1 = 30.0 * s2 * (1.0 - s) * (1.0 - s);
  d2 = 60.0 * s * (1.0 - s) * (1.0 - 2.0 * s);
}

void SwingTrajectory::start(const Vec3& liftoff_m, double apex_height_m, double duration_s) {
  liftoff_ = liftoff_m;
  touchdown_ = liftoff_m;
  apex_height_m_ = apex_height_m;
  duration_s_ = std::max(duration_s, 1e-3);
}

FootReference SwingTrajectory::evaluate(double s) const {
  s = std::min(1.0, std::max(0.0, s));
  const double T = duration_s_;
  FootReference r;
  // Horizontal: cubic Bezier with control points (p0, p0, pf, pf).
  const double b = s * s * (3.0 - 2.0 * s);
  const double db = 6.0 * s * (1.0 - s);
  const double ddb = 6.0 - 12.0 * s;
  const Vec3 d = touchdown_ - liftoff_;
  for (int i = 0; i < 2; ++i) {
    r.position_m[i] = liftoff_[i] + d[i] * b;
    r.velocity_mps[i] = d[i] * db / T;
    r.acceleration_mps2[i] = d[i] * ddb / (T * T);
  }
  // Vertical: quintic up to the apex, quintic down; each half lasts T / 2.
  const double apex = std::max(liftoff_.z(), touchdown_.z()) + apex_height_m_;
  double v = 0.0, d1 = 0.0, d2 = 0.0;
  const double half = 0.5 * T;
  if (s < 0.5) {
    quinticStep(2.0 * s, v, d1, d2);
    const double dz = apex - liftoff_.z();
    r.position_m.z() = liftoff_.z() + dz * v;
    r.velocity_mps.z() = dz * d1 / half;
    r.acceleration_mps2.z() = dz * d2 / (half * half);
  } else {
    quinticStep(2.0 * s - 1.0, v, d1, d2);
    const double dz = touchdown_.z() - apex;
    r.position_m.z() = apex + dz * v;
    r.velocity_mps.z() = dz * d1 / half;
    r.acceleration_mps2.z() = dz * d2 / (half * half);
  }
  return r;
}

Vec3 raibertFoothold(const FootholdInput& in, const SwingConfig& config) {
  const double t = std::max(0.0, in.swing_time_left_s);
  // Shoulder at touch-down: translate with the command, rotate about the base with the commanded yaw rate.
  const Vec3 rel = in.shoulder_m - in.base_position_m;
  const double yaw = in.command_yaw_rate_radps * (t + 0.5 * in.stance_duration_s);
  const double c = std::cos(yaw), s = std::sin(yaw);
  const Vec3 rel_rot(c * rel.x() - s * rel.y(), s * rel.x() + c * rel.y(), rel.z());
  const Vec3 shoulder_td = in.base_position_m + rel_rot + in.command_velocity_mps * t;

  Vec3 offset = 0.5 * in.stance_duration_s * in.base_velocity_mps +
                config.velocity_gain_s * (in.base_velocity_mps - in.command_velocity_mps);
  if (config.centrifugal_term) {
    const Vec3 omega_cmd(0.0, 0.0, in.command_yaw_rate_radps);
    offset += 0.5 * in.height_m / in.gravity_mps2 * in.base_velocity_mps.cross(omega_cmd);
  }
  offset.z() = 0.0;
  const double n = offset.norm();
  if (n > config.max_step_offset_m && n > 0.0) offset *= config.max_step_offset_m / n;
  Vec3 p = shoulder_td + offset;
  p.z() = in.ground_z_m - config.touchdown_depth_m;
  return p;
}

}  // namespace locoman
