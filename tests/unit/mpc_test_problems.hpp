#pragma once
// Seeded MPC problems shared by the qp/mpc tests and the MPC benchmark:
// standing and trotting (two swing feet) robots with disturbed states, walking
// and turning commands, and optionally a heavy load at the gripper.

#include <random>

#include "locoman/core/rotation.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/mpc/convex_mpc.hpp"

namespace locoman::test {

struct MpcScenarioOptions {
  int stance_feet = 4;         ///< 4: all feet down; 2: trot (diagonal pairs alternate)
  bool heavy_load = false;     ///< f_m = 80 N down at the gripper (loco-manipulation MPC)
  double severity = 1.0;       ///< scales the state disturbance (0: at the reference)
};

/// A reproducible MPC input for `seed`.
inline MpcInput makeMpcScenario(const RobotModel& model, const MpcConfig& cfg, unsigned seed,
                                const MpcScenarioOptions& opt) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double s = opt.severity;
  MpcInput in;
  const double height = 0.38;
  in.state.position_m = Vec3(0.05 * s * u(rng), 0.05 * s * u(rng), height + 0.04 * s * u(rng));
  in.state.rpy_rad = Vec3(0.15 * s * u(rng), 0.15 * s * u(rng), 3.0 * u(rng));
  in.state.omega_world_radps = Vec3(0.8 * s * u(rng), 0.8 * s * u(rng), 0.8 * s * u(rng));
  in.state.velocity_world_mps = Vec3(0.8 * s * u(rng), 0.8 * s * u(rng), 0.6 * s * u(rng));
  const Vec3 v_cmd_body(0.6 * u(rng), 0.3 * u(rng), 0.0);
  const double yaw_rate = 0.6 * u(rng);
  const double yaw0 = in.state.rpy_rad.z();
  const Vec3 v_cmd = rotZ(yaw0) * v_cmd_body;
  // Feet under the hips (nominal stance), with some spread.
  BasePose pose;
  pose.position_m = Vec3(0.0, 0.0, height);
  pose.rpy_rad = Vec3(0.0, 0.0, yaw0);
  const auto hips = model.hipPositionsWorld(pose);
  std::array<Vec3, kNumLegs> feet;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 side = rotZ(yaw0) * Vec3(0.0, legSideSign(leg) * 0.08, 0.0);
    feet[leg] = hips[leg] + side + Vec3(0.04 * u(rng), 0.04 * u(rng), 0.0);
    feet[leg].z() = 0.01 * u(rng);
  }
  in.setFeetConstant(feet);
  const int phase = static_cast<int>(rng() % 5);
  for (int k = 0; k < cfg.horizon; ++k) {
    const double t = (k + 1) * cfg.dt_s;
    MpcState& r = in.reference[k];
    r.position_m = Vec3(0.0, 0.0, height) + v_cmd * t;
    r.position_m.z() = height;
    r.rpy_rad = Vec3(0.0, 0.0, yaw0 + yaw_rate * t);
    r.velocity_world_mps = v_cmd;
    r.omega_world_radps = Vec3(0.0, 0.0, yaw_rate);
    if (opt.stance_feet == 4) {
      in.contact[k] = {true, true, true, true};
    } else {
      const bool pair_a = ((k + phase) / 5) % 2 == 0;  // FR+RL, then FL+RR, 5 steps each
      in.contact[k] = {pair_a, !pair_a, !pair_a, pair_a};
    }
    if (opt.heavy_load) {
      in.has_manipulation_force = true;
      in.manipulation_force_world_n[k] = Vec3(0.0, 0.0, -80.0);
      BasePose p;
      p.position_m = r.position_m;
      p.rpy_rad = r.rpy_rad;
      in.gripper_position_world_m[k] = model.gripperPositionWorld(p, 0.3);
    }
  }
  return in;
}

}  // namespace locoman::test
