#pragma once
/// @file
/// A published plan resampled at a tick (the plans come every planning
/// period, each with its knots dt apart; the MPC steps and the arm need them
/// at this tick), and the blend of a new plan with the one it replaces.

#include <array>
#include <cstdint>

#include "locoman/locomotion/locomotion_goal.hpp"
#include "locoman/runtime/planning_pipeline.hpp"

namespace locoman {

/// One instant of a plan: MPC-step references and the arm's target now.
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

/// Where the samples are taken: MPC steps (k + 1) mpc_dt_s after `tau_s` (the time since the plan's base
/// tick); heights above `ground_z_m`; horizontal offsets from the path reference `p_des_m` in the frame of
/// `yaw_rad` (the trunk's measured yaw).
struct PlanSampleFrame {
  double tau_s = 0.0;
  int horizon = 0;
  double mpc_dt_s = 0.0;
  double ground_z_m = 0.0;
  Vec3 p_des_m = Vec3::Zero();
  double yaw_rad = 0.0;
};

/// `p` (valid, num_knots > 0) sampled in `f` (ManipulationPlan::knotsAt, linear between knots).
void samplePlan(const ManipulationPlan& p, const PlanSampleFrame& f, PlanSample& out);

/// to = from + w (to - from), field by field (MPC steps 0 .. horizon - 1).
void blendSample(const PlanSample& from, double w, int horizon, PlanSample& to);

}  // namespace locoman
