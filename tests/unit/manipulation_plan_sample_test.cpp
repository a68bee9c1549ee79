// The plan sampler (manipulation/plan_sample.hpp, ManipulationPlan::knotsAt) on hand-built plans.

#include <gtest/gtest.h>

#include <cmath>

#include "locoman/manipulation/plan_sample.hpp"
#include "locoman/runtime/door_motion.hpp"

namespace locoman {
namespace {

// Three knots 0.05 s apart: the trunk rises 1 cm and moves 2 cm forward per knot, the arm turns 0.1 rad,
// the force on the robot grows 10 N per knot.
ManipulationPlan rampPlan() {
  ManipulationPlan p;
  p.valid = true;
  p.base_tick = 100;
  p.num_knots = 3;
  p.dt_s = 0.05;
  for (int j = 0; j < 3; ++j) {
    PoseReference& k = p.pose.knots[static_cast<std::size_t>(j)];
    k.trunk_position_m = Vec3(0.02 * j, 0.0, 0.40 + 0.01 * j);
    k.rpy_rad = Vec3(0.0, 0.1 * j, 0.0);
    k.arm_q_rad = 0.1 * j;
    k.gripper_m = Vec3(0.6 + 0.02 * j, 0.0, 0.3);
    p.force_on_robot_world_n[static_cast<std::size_t>(j)] = Vec3(0.0, 0.0, -10.0 * j);
  }
  return p;
}

TEST(ManipulationPlanSample, KnotsAtClampsToTheFirstAndLastKnot) {
  const ManipulationPlan p = rampPlan();
  // Knot j is the pose at (j + 1) dt: before dt the first knot holds.
  PlanKnots k = p.knotsAt(0.0);
  EXPECT_EQ(k.j, 0);
  EXPECT_EQ(k.j1, 1);
  EXPECT_DOUBLE_EQ(k.w, 0.0);
  k = p.knotsAt(0.075);  // half way between knot 0 (0.05 s) and knot 1 (0.10 s)
  EXPECT_EQ(k.j, 0);
  EXPECT_EQ(k.j1, 1);
  EXPECT_NEAR(k.w, 0.5, 1e-12);
  k = p.knotsAt(1.0);  // past the last knot
  EXPECT_EQ(k.j, 2);
  EXPECT_EQ(k.j1, 2);
  EXPECT_DOUBLE_EQ(k.w, 0.0);
}

TEST(ManipulationPlanSample, BodyReferencesAreRelativeToGroundAndPathInTheYawFrame) {
  const ManipulationPlan p = rampPlan();
  PlanSampleFrame f;
  f.tau_s = 0.025;  // the first MPC step (0.025 + dt_mpc) falls between knots
  f.horizon = 2;
  f.mpc_dt_s = 0.05;
  f.ground_z_m = 0.01;
  f.p_des_m = Vec3(-0.1, 0.0, 0.0);
  f.yaw_rad = 0.5 * M_PI;  // facing +y: a world +x offset is a yaw-frame -y offset
  PlanSample s;
  samplePlan(p, f, s);
  // Step 0 at 0.075 s: half way between knots 0 and 1.
  EXPECT_NEAR(s.body[0].height_m, 0.405 - 0.01, 1e-12);
  EXPECT_NEAR(s.body[0].pitch_rad, 0.05, 1e-12);
  EXPECT_NEAR(s.body[0].offset_x_m, 0.0, 1e-12);
  EXPECT_NEAR(s.body[0].offset_y_m, -(0.01 + 0.1), 1e-12);
  EXPECT_NEAR(s.force_on_robot_n[0].z(), -5.0, 1e-12);
  // Now (0.025 s, before the first knot): knot 0 and its rates toward knot 1.
  EXPECT_NEAR(s.arm_q_rad, 0.0, 1e-12);
  EXPECT_NEAR(s.arm_qd_radps, 0.1 / 0.05, 1e-12);
  EXPECT_NEAR(s.gripper_velocity_mps.x(), 0.02 / 0.05, 1e-12);
  // After the last knot the plan holds: no rate.
  f.tau_s = 1.0;
  samplePlan(p, f, s);
  EXPECT_DOUBLE_EQ(s.arm_qd_radps, 0.0);
  EXPECT_DOUBLE_EQ(s.gripper_velocity_mps.norm(), 0.0);
  EXPECT_NEAR(s.arm_q_rad, 0.2, 1e-12);
}

TEST(ManipulationPlanSample, AgreesWithTheDoorsPoseSampler) {
  const ManipulationPlan p = rampPlan();
  PlanSampleFrame f;
  f.horizon = 3;
  f.mpc_dt_s = 0.03;
  f.tau_s = 0.011;
  PlanSample s;
  samplePlan(p, f, s);
  for (int k = 0; k < f.horizon; ++k) {
    const PoseReference r = samplePlanPose(p, f.tau_s + (k + 1) * f.mpc_dt_s);
    EXPECT_NEAR(s.body[static_cast<std::size_t>(k)].height_m, r.trunk_position_m.z(), 1e-12) << k;
    EXPECT_NEAR(s.body[static_cast<std::size_t>(k)].offset_x_m, r.trunk_position_m.x(), 1e-12) << k;
    EXPECT_NEAR((s.gripper_m[static_cast<std::size_t>(k)] - r.gripper_m).norm(), 0.0, 1e-12) << k;
  }
}

TEST(ManipulationPlanSample, BlendGoesFromTheOldSampleToTheNew) {
  PlanSample from, to;
  from.body[0].height_m = 0.30;
  to.body[0].height_m = 0.40;
  from.arm_q_rad = 0.0;
  to.arm_q_rad = 1.0;
  from.force_on_robot_now_n = Vec3(0.0, 0.0, -20.0);
  to.force_on_robot_now_n = Vec3::Zero();
  PlanSample mid = to;
  blendSample(from, 0.25, 1, mid);
  EXPECT_NEAR(mid.body[0].height_m, 0.325, 1e-12);
  EXPECT_NEAR(mid.arm_q_rad, 0.25, 1e-12);
  EXPECT_NEAR(mid.force_on_robot_now_n.z(), -15.0, 1e-12);
  PlanSample all = to;
  blendSample(from, 1.0, 1, all);
  EXPECT_DOUBLE_EQ(all.body[0].height_m, 0.40);
  PlanSample none = to;
  blendSample(from, 0.0, 1, none);
  EXPECT_DOUBLE_EQ(none.body[0].height_m, 0.30);
}

}  // namespace
}  // namespace locoman
