#pragma once
// A hand-built robot for the estimator's unit tests: a trunk moving at a
// constant world velocity (or standing), trotting with its stance feet fixed
// on flat ground, and the readings an ideal IMU, the encoders and the foot
// force sensors would give (analytic: no simulator).

#include <array>
#include <cmath>
#include <cstdint>

#include "locoman/config/robot_config.hpp"
#include "locoman/core/rotation.hpp"
#include "locoman/estimation/estimation_config.hpp"
#include "locoman/estimation/estimator_input.hpp"
#include "locoman/model/robot_model.hpp"

namespace locoman::test {

struct SyntheticRobot {
  RobotModel model{loadRobotConfig("config/robot/aliengo.yaml")};
  double height_m = 0.38;
  double dt_s = 0.001;
  Vec3 velocity_mps = Vec3::Zero();      // world, constant
  Vec3 rpy_rad = Vec3::Zero();           // constant attitude
  bool trot = false;                     // false: all four feet stand
  std::int64_t half_period_ticks = 250;  // trot: stance = swing = this
  Vec3 gyro_bias_radps = Vec3::Zero();
  Vec3 accel_bias_mps2 = Vec3::Zero();
  double stance_force_n = 100.0;

  // State of the synthetic world.
  std::uint64_t tick = 0;
  Vec3 position_m = Vec3::Zero();
  std::array<Vec3, kNumLegs> foot_world{};  // stance feet (foot centres)
  std::array<Vec3, kNumLegs> nominal_body{};
  std::array<Vec3, kNumLegs> slip_mps{};    // a stance foot sliding at this world velocity
  std::array<Vec3, kNumLegs> liftoff_world{};   // swing: from here ...
  std::array<Vec3, kNumLegs> touchdown_world{};  // ... to here, in a straight line with a 5 cm bump
  double swing_height_m = 0.05;

  SyntheticRobot() {
    for (int leg = 0; leg < kNumLegs; ++leg) {
      Vec3 q;
      model.standJoints(leg, height_m, 0.0, q);
      nominal_body[leg] = model.footPositionInBody(leg, q);
    }
  }
  Mat3 rotation() const { return rotationFromEuler(rpy_rad); }
  /// Places the trunk at (0, 0, height) with every foot under its hip.
  void start() {
    tick = 0;
    position_m = Vec3(0.0, 0.0, height_m);
    const double half_s = static_cast<double>(half_period_ticks) * dt_s;
    for (int leg = 0; leg < kNumLegs; ++leg) {
      foot_world[leg] = onGround(position_m + rotation() * nominal_body[leg]);
      liftoff_world[leg] = foot_world[leg];  // the legs that start in swing
      touchdown_world[leg] = onGround(foot_world[leg] + velocity_mps * (1.5 * half_s));
    }
  }
  /// The foot centre one foot radius above the ground (z = 0).
  Vec3 onGround(Vec3 foot) const {
    foot.z() = model.config().legs.foot_radius_m;
    return foot;
  }
  bool stance(int leg, std::uint64_t t) const {
    if (!trot) return true;
    const bool first_pair = leg == 0 || leg == 3;  // FR + RL, then FL + RR
    const bool first_half = (t / static_cast<std::uint64_t>(half_period_ticks)) % 2 == 0;
    return first_pair == first_half;
  }
  double stancePhase(int leg, std::uint64_t t) const {
    if (!stance(leg, t)) return 0.0;
    if (!trot) return 0.5;
    return static_cast<double>(t % static_cast<std::uint64_t>(half_period_ticks)) / static_cast<double>(half_period_ticks);
  }
  /// Advances the world by one tick (the trunk moves, touch-downs place feet) and returns the readings.
  EstimatorInput step() {
    ++tick;
    position_m += velocity_mps * dt_s;
    const Mat3 R = rotation();
    const double half_s = static_cast<double>(half_period_ticks) * dt_s;
    for (int leg = 0; leg < kNumLegs; ++leg) {
      if (!stance(leg, tick) && stance(leg, tick - 1)) {  // lift-off: aim ahead by half the stance travel
        liftoff_world[leg] = foot_world[leg];
        touchdown_world[leg] =
            onGround(position_m + velocity_mps * half_s + R * nominal_body[leg] + velocity_mps * (0.5 * half_s));
      }
      if (stance(leg, tick) && !stance(leg, tick - 1)) foot_world[leg] = touchdown_world[leg];
      if (stance(leg, tick)) foot_world[leg] += (slip_mps[leg] + rollingVelocity(leg)) * dt_s;
    }
    return readings();
  }
  /// A stance foot's centre rolls: omega_calf x (r e_z) (the calf's rate from the joints of a foot at rest).
  Vec3 rollingVelocity(int leg) const {
    const Mat3 R = rotation();
    const Vec3 body = R.transpose() * (foot_world[leg] - position_m);
    Vec3 q;
    model.inverseKinematics(leg, body - model.hipOffset(leg), q);
    const Vec3 qd = model.footJacobian(leg, q).lu().solve(R.transpose() * (slip_mps[leg] - velocity_mps));
    const Vec3 omega_calf = Vec3(qd[0], 0.0, 0.0) + Vec3(0.0, std::cos(q[0]), std::sin(q[0])) * (qd[1] + qd[2]);
    return (R * omega_calf).cross(Vec3(0.0, 0.0, model.config().legs.foot_radius_m));
  }
  EstimatorInput readings() const {
    EstimatorInput in;
    in.tick = tick;
    in.dt_s = dt_s;
    const Mat3 R = rotation();
    in.imu_orientation = Quat(R);
    in.gyro_radps = gyro_bias_radps;
    in.accel_mps2 = R.transpose() * Vec3(0.0, 0.0, model.gravity()) + accel_bias_mps2;
    in.imu_valid = true;
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const bool st = stance(leg, tick);
      Vec3 body, body_rate;
      if (!st) {  // swing: a straight line from lift-off to touch-down with a bump
        const double T = static_cast<double>(half_period_ticks) * dt_s;
        const double u = static_cast<double>(tick % static_cast<std::uint64_t>(half_period_ticks)) * dt_s / T;
        const Vec3 f = liftoff_world[leg] + u * (touchdown_world[leg] - liftoff_world[leg]) +
                       Vec3(0.0, 0.0, 4.0 * swing_height_m * u * (1.0 - u));
        const Vec3 fd = (touchdown_world[leg] - liftoff_world[leg]) / T +
                        Vec3(0.0, 0.0, 4.0 * swing_height_m * (1.0 - 2.0 * u) / T);
        body = R.transpose() * (f - position_m);
        body_rate = R.transpose() * (fd - velocity_mps);
      } else {
        body = R.transpose() * (foot_world[leg] - position_m);
        body_rate = R.transpose() * (slip_mps[leg] + rollingVelocity(leg) - velocity_mps);
      }
      Vec3 q;
      model.inverseKinematics(leg, body - model.hipOffset(leg), q);
      const Vec3 qd = model.footJacobian(leg, q).lu().solve(body_rate);
      for (int j = 0; j < kJointsPerLeg; ++j) {
        in.q_rad[3 * leg + j] = q[j];
        in.qd_radps[3 * leg + j] = qd[j];
      }
      in.foot_force_n[leg] = st ? stance_force_n : 0.0;
      in.scheduled_contact[leg] = st;
      in.stance_phase[leg] = stancePhase(leg, tick);
    }
    return in;
  }
};

inline EstimationConfig estimationConfig(EstimatorFilter filter) {
  EstimationConfig c = loadEstimationConfig("config/controller/estimation.yaml");
  c.filter = filter;
  return c;
}

}  // namespace locoman::test
