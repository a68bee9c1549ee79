// Object manipulation planner (eq:obj_dyn): a hand-derived one-step optimum,
// agreement with Ipopt on full horizons, the lift reaching its target at the
// lift time, door force perpendicularity, bounds, fallback, the fixed-force
// variant, strict config and no heap allocation in solve().

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "locoman/core/error.hpp"
#include "locoman/planner/object_planner.hpp"
#include "locoman/qp/ipopt_qp_solver.hpp"
#include "support/alloc_counter.hpp"

namespace locoman {
namespace {

constexpr double kG = 9.81;

// The shipped file with tight force tracking (force_weight 1e-4): these tests
// check the planner's dynamics and optimum, not the shipped regularisation.
PlannerConfig config() {
  PlannerConfig c = loadPlannerConfig("config/controller/planner.yaml");
  c.lift.force_weight = 1e-4;
  c.carry.force_weight = 1e-4;
  return c;
}

/// The door of config/world (defaults of the simulator's DoorConfig), hinge at
/// (1.5, -0.45, 0), closed along +y, opening toward +x.
DoorModelParams door() {
  DoorModelParams d;
  d.enabled = true;
  d.hinge_position_m = Vec3(1.5, -0.45, 0.0);
  d.hinge_axis = Vec3::UnitZ();
  d.closed_direction = Vec3::UnitY();
  d.damping_nms_per_rad = 5.0;
  d.spring_nm_per_rad = 2.0;
  d.coulomb_friction_nm = 1.5;
  return d;
}

ObjectTask liftTask(double mass, double z0, double target, double time_s, double elapsed, double z, double v) {
  ObjectTask t;
  t.kind = ObjectTaskKind::kLift;
  t.lift.mass_kg = mass;
  t.lift.start_position_world_m = Vec3(0.45, 0.0, z0);
  t.lift.target_height_m = target;
  t.lift.lift_time_s = time_s;
  t.lift.elapsed_s = elapsed;
  t.lift.height_m = z;
  t.lift.velocity_mps = v;
  return t;
}

ObjectTask pushTask(double angle, double rate, double target, double elapsed) {
  ObjectTask t;
  t.kind = ObjectTaskKind::kDoor;
  t.door.phase = DoorPhase::kPushDoor;
  t.door.handle_angle_rad = 0.6;
  t.door.door_angle_rad = angle;
  t.door.door_rate_radps = rate;
  t.door.start_angle_rad = 0.05;
  t.door.target_angle_rad = target;
  t.door.motion_time_s = 3.0;
  t.door.elapsed_s = elapsed;
  t.door.push_distance_from_hinge_m = 0.7;
  t.door.push_height_m = 0.6;
  return t;
}

ObjectTask handleTask(double angle, double rate, double elapsed) {
  ObjectTask t;
  t.kind = ObjectTaskKind::kDoor;
  t.door.phase = DoorPhase::kTurnHandle;
  t.door.handle_angle_rad = angle;
  t.door.handle_rate_radps = rate;
  t.door.start_angle_rad = 0.0;
  t.door.target_angle_rad = 0.65;
  t.door.motion_time_s = 1.0;
  t.door.elapsed_s = elapsed;
  return t;
}

ObjectTask carryTask(double mass, const Vec3& p0, const Vec3& v0, const Vec3& acc, int horizon, double dt) {
  ObjectTask t;
  t.kind = ObjectTaskKind::kCarry;
  t.carry.mass_kg = mass;
  t.carry.position_world_m = p0;
  t.carry.velocity_world_mps = v0;
  for (int k = 0; k < horizon; ++k) {
    const double tk = (k + 1) * dt;
    t.carry.gripper_target_world_m[k] = p0 + v0 * tk + 0.5 * acc * tk * tk;
  }
  return t;
}

// One step (N = 1) of a lift, derived on paper. State [z, v], m z'' = f - m g,
// f held over dt: with a = f / m - g, h = dt^2 / 2,
//   z1 = z0 + v0 dt + a h,   v1 = v0 + a dt.
// Cost wz (z1 - zr)^2 + wv (v1 - vr)^2 + wf (f - m g)^2 = wz (ez + a h)^2 +
// wv (ev + a dt)^2 + wf m^2 a^2 with ez = z0 + v0 dt - zr, ev = v0 - vr, so
//   a* = -(wz h ez + wv dt ev) / (wz h^2 + wv dt^2 + wf m^2),   f* = m (g + a*),
// the lateral forces are 0, and a bound f <= f_max clips the scalar optimum.
TEST(ObjectPlanner, OneStepLiftMatchesHandDerivedOptimum) {
  const double dt = 0.05, m = 5.0, z0 = 0.22, v0 = 0.1;
  PlannerConfig cfg = config();
  ObjectPlanner planner(cfg, 1, dt, kG);
  const ObjectTask task = liftTask(m, 0.2, 0.5, 1.0, 0.3, z0, v0);
  double zr = 0.0, vr = 0.0;
  minimumJerkProfile(0.2, 0.5, 1.0, 0.35, zr, vr);
  const double wz = cfg.lift.position_weight, wv = cfg.lift.velocity_weight, wf = cfg.lift.force_weight;
  const double h = 0.5 * dt * dt, ez = z0 + v0 * dt - zr, ev = v0 - vr;
  const double a = -(wz * h * ez + wv * dt * ev) / (wz * h * h + wv * dt * dt + wf * m * m);
  const double f_star = m * (kG + a);
  ObjectPlan plan;
  ASSERT_TRUE(planner.solve(task, plan)) << plan.error;
  EXPECT_NEAR(plan.force_on_object_world_n[0].z(), f_star, 1e-9 * f_star);
  EXPECT_NEAR(plan.force_on_object_world_n[0].x(), 0.0, 1e-12);
  EXPECT_NEAR(plan.force_on_object_world_n[0].y(), 0.0, 1e-12);
  EXPECT_EQ(plan.manipulation_force_world_n[0], -plan.force_on_object_world_n[0]);
  EXPECT_NEAR(plan.q[0][0], z0 + v0 * dt + a * h, 1e-12);
  EXPECT_NEAR(plan.q_dot[0][0], v0 + a * dt, 1e-12);
  const double cost = wz * std::pow(ez + a * h, 2) + wv * std::pow(ev + a * dt, 2) + wf * m * m * a * a;
  EXPECT_NEAR(plan.cost, cost, 1e-9 * std::max(1.0, cost));
  EXPECT_EQ(plan.object_position_world_m[0], Vec3(0.45, 0.0, plan.q[0][0]));
  ASSERT_GT(f_star, m * kG + 1.0);  // this step accelerates upward
  // a bound below the optimum clips it
  cfg.lift_vertical_force_max_n = 0.5 * (f_star + m * kG);
  ObjectPlanner clipped(cfg, 1, dt, kG);
  ASSERT_TRUE(clipped.solve(task, plan));
  EXPECT_NEAR(plan.force_on_object_world_n[0].z(), cfg.lift_vertical_force_max_n, 1e-9);
}

// Full horizons of every task: the own active set and Ipopt solve the same QP.
TEST(ObjectPlanner, FullHorizonAgreesWithIpopt) {
  const int N = 10;
  const double dt = 0.05;
  ObjectPlanner planner(config(), N, dt, kG, door());
  IpoptQpSolver ipopt(QpSettings{200, 1e-10}, 3 * N);
  const ObjectTask tasks[] = {
      liftTask(8.0, 0.10, 0.40, 1.0, 0.2, 0.11, 0.05),
      liftTask(10.0, 0.10, 0.40, 0.25, 0.0, 0.10, 0.0),  // bounds active
      carryTask(8.0, Vec3(0.4, 0.0, 0.3), Vec3(0.3, 0.0, 0.0), Vec3(0.8, -0.3, 0.5), N, dt),
      handleTask(0.1, 0.2, 0.2),
      pushTask(0.3, 0.2, 1.2, 0.8),
  };
  int index = 0;
  for (const ObjectTask& t : tasks) {
    ObjectPlan plan;
    ASSERT_TRUE(planner.solve(t, plan)) << index << " " << plan.error;
    const QpProblem& p = planner.lastProblem();
    VecX own = VecX::Zero(p.numVars()), ref = VecX::Zero(p.numVars());
    for (int k = 0; k < N; ++k) own.segment<3>(3 * k) = plan.force_on_object_world_n[k];
    const QpResult r = ipopt.solve(p, ref);
    ASSERT_EQ(r.status, QpStatus::kOptimal) << index;
    const double scale = std::max(1.0, own.cwiseAbs().maxCoeff());
    EXPECT_LT((own - ref).cwiseAbs().maxCoeff(), 1e-5 * scale) << "task " << index;
    EXPECT_LE(p.objective(own), r.objective + 1e-9 * std::max(1.0, std::abs(r.objective))) << index;
    ++index;
  }
}

// Closed loop on the model itself: plan, apply the first force for dt, repeat.
TEST(ObjectPlanner, LiftReachesTargetAtLiftTimeWithWeightAtRest) {
  const int N = 10;
  const double dt = 0.05, m = 10.0, z0 = 0.10, target = 0.40, T = 1.0;
  ObjectPlanner planner(config(), N, dt, kG);
  double z = z0, v = 0.0, f_max = 0.0, f_min = 1e9, z_at_T = 0.0;
  ObjectPlan plan;
  const int steps = static_cast<int>(std::lround((T + 0.5) / dt));
  for (int s = 0; s < steps; ++s) {
    const double t = s * dt;
    ASSERT_TRUE(planner.solve(liftTask(m, z0, target, T, t, z, v), plan)) << s << " " << plan.error;
    if (s == static_cast<int>(std::lround((T - N * dt) / dt))) {  // the horizon ends at the lift time
      EXPECT_NEAR(plan.q[N - 1][0], target, 1e-3);
    }
    const double f = plan.force_on_object_world_n[0].z();
    EXPECT_DOUBLE_EQ(plan.manipulation_force_world_n[0].z(), -f);
    if (t < T) {
      f_max = std::max(f_max, f);
      f_min = std::min(f_min, f);
    }
    const double a = f / m - kG;
    z += v * dt + 0.5 * a * dt * dt;
    v += a * dt;
    if (s + 1 == static_cast<int>(std::lround(T / dt))) z_at_T = z;
  }
  EXPECT_NEAR(z_at_T, target, 2e-3);
  EXPECT_NEAR(z, target, 1e-4);
  EXPECT_NEAR(v, 0.0, 1e-3);
  // at rest: the weight; accelerating: more; decelerating: less
  EXPECT_NEAR(plan.force_on_object_world_n[0].z(), m * kG, 1e-3 * m * kG);
  EXPECT_NEAR(plan.manipulation_force_world_n[N - 1].z(), -m * kG, 1e-3 * m * kG);
  const double peak_acc = 5.7735 * (target - z0) / (T * T);  // minimum jerk
  EXPECT_GT(f_max, m * (kG + 0.7 * peak_acc));
  EXPECT_LT(f_min, m * (kG - 0.7 * peak_acc));
  EXPECT_LT(f_max, m * (kG + 1.5 * peak_acc));
}

TEST(ObjectPlanner, LiftVelocityCommandSetsTheDuration) {
  const double dt = 0.05;
  ObjectPlanner planner(config(), 10, dt, kG);
  ObjectTask t = liftTask(5.0, 0.1, 0.4, 99.0, 0.0, 0.1, 0.0);
  t.lift.command = LiftCommand::kVelocity;
  t.lift.lift_velocity_mps = 0.5625;  // T = 1.875 * 0.3 / 0.5625 = 1 s
  ObjectPlan a, b;
  ASSERT_TRUE(planner.solve(t, a));
  ASSERT_TRUE(planner.solve(liftTask(5.0, 0.1, 0.4, 1.0, 0.0, 0.1, 0.0), b));
  for (int k = 0; k < 10; ++k) EXPECT_NEAR(a.q_ref[k][0], b.q_ref[k][0], 1e-12);
}

TEST(ObjectPlanner, CarryForceIsMassTimesAccelerationPlusGravity) {
  const int N = 10;
  const double dt = 0.05, m = 8.0;
  ObjectPlanner planner(config(), N, dt, kG);
  const Vec3 acc(0.8, -0.3, 0.5), v0(0.3, 0.1, 0.0);
  ObjectPlan plan;
  ASSERT_TRUE(planner.solve(carryTask(m, Vec3(0.4, 0.0, 0.3), v0, acc, N, dt), plan)) << plan.error;
  const Vec3 expect = m * (acc + Vec3(0.0, 0.0, kG));
  for (int k = 0; k < N - 1; ++k) {
    EXPECT_LT((plan.force_on_object_world_n[k] - expect).norm(), 0.05 * expect.norm()) << k;
    EXPECT_LT((plan.object_position_world_m[k] - carryTask(m, Vec3(0.4, 0.0, 0.3), v0, acc, N, dt)
                                                     .carry.gripper_target_world_m[k])
                  .norm(),
              2e-3)
        << k;
  }
}

Vec3 widthDir(const DoorModelParams& d, double th) {
  return std::cos(th) * d.closed_direction + std::sin(th) * d.hinge_axis.cross(d.closed_direction);
}
Vec3 normalDir(const DoorModelParams& d, double th) {
  return std::cos(th) * d.hinge_axis.cross(d.closed_direction) - std::sin(th) * d.closed_direction;
}

TEST(ObjectPlanner, DoorPushForceExactlyPerpendicularToTheDoor) {
  const int N = 10;
  const DoorModelParams d = door();
  ObjectPlanner planner(config(), N, 0.05, kG, d);
  ObjectPlan plan;
  const ObjectTask task = pushTask(0.3, 0.2, 1.2, 0.8);
  ASSERT_TRUE(planner.solve(task, plan)) << plan.error;
  double max_push = 0.0;
  for (int k = 0; k < N; ++k) {
    const double th = k == 0 ? task.door.door_angle_rad : plan.q_ref[k - 1][1];
    const Vec3& f = plan.force_on_object_world_n[k];
    EXPECT_LT(std::abs(f.dot(widthDir(d, th))), 1e-12 * std::max(1.0, f.norm())) << k;
    EXPECT_LT(std::abs(f.dot(d.hinge_axis)), 1e-12 * std::max(1.0, f.norm())) << k;
    EXPECT_GE(f.dot(normalDir(d, th)), -1e-9) << k;  // pushes the door away from the robot, never pulls
    max_push = std::max(max_push, f.dot(normalDir(d, th)));
    EXPECT_LE(f.norm(), config().door_push_force_max_n + 1e-9);
    // the push point lies on the robot-side surface of the planned door
    const Vec3 p = plan.object_position_world_m[k];
    const Vec3 rel = p - d.hinge_position_m;
    EXPECT_NEAR(rel.dot(normalDir(d, plan.q[k][1])), -0.5 * d.thickness_m, 1e-12);
    EXPECT_NEAR(plan.q[k][0], task.door.handle_angle_rad, 0.0);  // handle held
  }
  EXPECT_GT(plan.q[N - 1][1], task.door.door_angle_rad);
  EXPECT_GT(max_push, 1.0);
  // f_m on the gripper pulls it back toward the robot
  EXPECT_LT(plan.manipulation_force_world_n[0].dot(normalDir(d, 0.3)), 0.0);
}

TEST(ObjectPlanner, HandleForceAlongTheLeverTipCircleDoorHeld) {
  const int N = 10;
  const DoorModelParams d = door();
  ObjectPlanner planner(config(), N, 0.05, kG, d);
  ObjectPlan plan;
  const ObjectTask task = handleTask(0.1, 0.2, 0.2);
  ASSERT_TRUE(planner.solve(task, plan)) << plan.error;
  const Vec3 n = normalDir(d, 0.0), u = widthDir(d, 0.0), a = d.hinge_axis;
  for (int k = 0; k < N; ++k) {
    const double phi = k == 0 ? task.door.handle_angle_rad : plan.q_ref[k - 1][0];
    const Vec3& f = plan.force_on_object_world_n[k];
    const Vec3 radial = -std::cos(phi) * u - std::sin(phi) * a;
    EXPECT_LT(std::abs(f.dot(n)), 1e-12 * std::max(1.0, f.norm())) << k;
    EXPECT_LT(std::abs(f.dot(radial)), 1e-12 * std::max(1.0, f.norm())) << k;
    EXPECT_LT(f.z(), 0.0) << k;  // pushes the lever down
    EXPECT_LE(plan.q[k][0], d.handle_max_rad + 1e-9);
    EXPECT_EQ(plan.q[k][1], 0.0);  // latched door
  }
  // held at the target after the turn: the torque balances spring, preload and the lever's weight
  ObjectTask hold = handleTask(0.65, 0.0, 5.0);
  ASSERT_TRUE(planner.solve(hold, plan)) << plan.error;
  const double L = d.handle_length_m;
  const double tau_static = d.handle_spring_preload_nm + d.handle_spring_nm_per_rad * 0.65 -
                            d.handle_mass_kg * kG * 0.5 * L * std::cos(0.65);
  EXPECT_NEAR(plan.force_on_object_world_n[0].norm() * L, tau_static, 1e-6);
  EXPECT_NEAR(plan.q[N - 1][0], 0.65, 1e-9);
}

TEST(ObjectPlanner, BoundsRespectedOnADynamicLift) {
  PlannerConfig cfg = config();
  cfg.lift_vertical_force_max_n = 250.0;
  ObjectPlanner planner(cfg, 10, 0.05, kG);
  ObjectPlan plan;
  ASSERT_TRUE(planner.solve(liftTask(20.0, 0.1, 0.5, 0.25, 0.0, 0.1, 0.0), plan)) << plan.error;
  bool hit_max = false;
  for (int k = 0; k < 10; ++k) {
    const Vec3& f = plan.force_on_object_world_n[k];
    EXPECT_LE(f.z(), cfg.lift_vertical_force_max_n + 1e-9);
    EXPECT_GE(f.z(), cfg.lift_vertical_force_min_n - 1e-9);
    EXPECT_LE(std::abs(f.x()), cfg.lift_lateral_force_max_n + 1e-9);
    hit_max = hit_max || f.z() > cfg.lift_vertical_force_max_n - 1e-6;
  }
  EXPECT_TRUE(hit_max);  // a 0.25 s lift of 20 kg asks for more than the bound
}

// The mission's arm capacity (torque limit over the load's lever) tightens the
// vertical bound; a capacity below the lower bound leaves the lower bound; a
// negative one is an error.
TEST(ObjectPlanner, ArmCapacityBoundsTheVerticalForce) {
  PlannerConfig cfg = config();
  cfg.lift_vertical_force_max_n = 250.0;
  ObjectPlanner planner(cfg, 10, 0.05, kG);
  ObjectPlan plan;
  ObjectTask t = liftTask(10.0, 0.1, 0.5, 0.25, 0.0, 0.1, 0.0);
  t.lift.vertical_force_limit_n = 110.0;
  ASSERT_TRUE(planner.solve(t, plan)) << plan.error;
  bool hit = false;
  for (int k = 0; k < 10; ++k) {
    EXPECT_LE(plan.force_on_object_world_n[k].z(), 110.0 + 1e-9);
    hit = hit || plan.force_on_object_world_n[k].z() > 110.0 - 1e-6;
  }
  EXPECT_TRUE(hit);  // a 0.25 s lift of 10 kg needs more than 110 N
  t.lift.vertical_force_limit_n = cfg.lift_vertical_force_min_n - 5.0;
  if (t.lift.vertical_force_limit_n > 0.0) {
    ASSERT_TRUE(planner.solve(t, plan)) << plan.error;
    for (int k = 0; k < 10; ++k) EXPECT_NEAR(plan.force_on_object_world_n[k].z(), cfg.lift_vertical_force_min_n, 1e-6);
  }
  t.lift.vertical_force_limit_n = -1.0;
  EXPECT_FALSE(planner.solve(t, plan));
}

// A door swinging into its open limit faster than the push-only gripper can
// brake: infeasible. Before any plan the fallback is the quasi-static plan,
// afterwards the last good plan shifted by one step.
TEST(ObjectPlanner, InfeasibleFallsBackToShiftedLastPlan) {
  const int N = 10;
  ObjectPlanner planner(config(), N, 0.05, kG, door());
  ObjectPlan plan;
  const ObjectTask bad = pushTask(1.85, 3.0, 1.2, 0.8);
  EXPECT_FALSE(planner.solve(bad, plan));
  EXPECT_TRUE(plan.reused_previous);
  EXPECT_EQ(plan.status, QpStatus::kInfeasible);
  EXPECT_GT(std::string(plan.error).size(), 0u);
  EXPECT_GT(plan.force_on_object_world_n[0].norm(), 0.0);  // quasi-static, not zero
  ObjectPlan good;
  ASSERT_TRUE(planner.solve(pushTask(0.3, 0.2, 1.2, 0.8), good));
  EXPECT_FALSE(planner.solve(bad, plan));
  EXPECT_TRUE(plan.reused_previous);
  for (int k = 0; k + 1 < N; ++k) {
    EXPECT_EQ(plan.force_on_object_world_n[k], good.force_on_object_world_n[k + 1]);
    EXPECT_EQ(plan.q[k], good.q[k + 1]);
    EXPECT_EQ(plan.object_position_world_m[k], good.object_position_world_m[k + 1]);
  }
  EXPECT_EQ(planner.state().failures, 2u);
  EXPECT_EQ(planner.state().consecutive_failures, 1);
  // invalid input names what is wrong
  ObjectTask nan_mass = liftTask(std::nan(""), 0.1, 0.4, 1.0, 0.0, 0.1, 0.0);
  EXPECT_FALSE(planner.solve(nan_mass, plan));
  EXPECT_EQ(plan.status, QpStatus::kInvalidProblem);
  EXPECT_NE(std::string(plan.error).find("mass_kg"), std::string::npos);
  ObjectPlanner no_door(config(), N, 0.05, kG);
  EXPECT_FALSE(no_door.solve(pushTask(0.3, 0.2, 1.2, 0.8), plan));
  EXPECT_NE(std::string(plan.error).find("door"), std::string::npos);
  for (int k = 0; k < N; ++k) EXPECT_TRUE(plan.force_on_object_world_n[k].allFinite());
}

TEST(ObjectPlanner, SolveAllocatesNothingAndStateIsOneValue) {
  const int N = 10;
  ObjectPlanner planner(config(), N, 0.05, kG, door());
  const ObjectTask tasks[] = {liftTask(8.0, 0.1, 0.4, 1.0, 0.3, 0.15, 0.2),
                              carryTask(8.0, Vec3(0.4, 0.0, 0.3), Vec3(0.3, 0.0, 0.0), Vec3(0.5, 0, 0), N, 0.05),
                              handleTask(0.1, 0.2, 0.2), pushTask(0.3, 0.2, 1.2, 0.8), pushTask(1.85, 3.0, 1.2, 0.8),
                              liftTask(-1.0, 0.1, 0.4, 1.0, 0.0, 0.1, 0.0)};
  ObjectPlan plan;
  planner.solve(tasks[0], plan);  // warm-up
  const long before = test::allocationCount();
  for (int rep = 0; rep < 2; ++rep)
    for (const ObjectTask& t : tasks) planner.solve(t, plan);
  EXPECT_EQ(test::allocationCount() - before, 0);
  // snapshot = copy: restoring replays bit for bit
  const ObjectPlanner::State snap = planner.state();
  ObjectPlan a, b;
  planner.solve(tasks[4], a);
  planner.restoreState(snap);
  planner.solve(tasks[4], b);
  for (int k = 0; k < N; ++k) EXPECT_EQ(a.force_on_object_world_n[k], b.force_on_object_world_n[k]);
  EXPECT_EQ(planner.state().failures, snap.failures + 1);
}

TEST(FixedForcePlanner, ObjectWeightOverTheHorizonInThePlannersOutputType) {
  const int N = 10;
  FixedForcePlanner fixed(N, 0.05, kG, door());
  ObjectPlanner planner(config(), N, 0.05, kG, door());
  ObjectPlanSource* sources[] = {&fixed, &planner};
  const ObjectTask lift = liftTask(10.0, 0.1, 0.4, 0.5, 0.1, 0.12, 0.1);
  ObjectPlan f, p;
  ASSERT_TRUE(sources[0]->solve(lift, f));
  ASSERT_TRUE(sources[1]->solve(lift, p));
  for (int k = 0; k < N; ++k) {
    EXPECT_EQ(f.manipulation_force_world_n[k], Vec3(0.0, 0.0, -10.0 * kG));
    EXPECT_EQ(f.q[k][0], p.q_ref[k][0]);  // the object follows the same reference
    EXPECT_EQ(f.object_position_world_m[k], Vec3(0.45, 0.0, p.q_ref[k][0]));
  }
  // the dynamic lift needs more than the weight while accelerating
  EXPECT_GT(p.force_on_object_world_n[0].z(), 10.0 * kG + 5.0);
  // at rest both give the weight
  ASSERT_TRUE(planner.solve(liftTask(10.0, 0.1, 0.4, 0.5, 2.0, 0.4, 0.0), p));
  EXPECT_NEAR(p.manipulation_force_world_n[0].z(), -10.0 * kG, 1e-6);
  // the door: the static resistance along the push direction
  const DoorModelParams d = door();
  ASSERT_TRUE(fixed.solve(pushTask(0.3, 0.0, 1.2, 0.8), f));
  const double th0 = 0.3;
  EXPECT_NEAR(f.force_on_object_world_n[0].dot(normalDir(d, th0)) * 0.7, d.spring_nm_per_rad * th0 + d.coulomb_friction_nm,
              1e-12);
  EXPECT_FALSE(fixed.solve(liftTask(0.0, 0.1, 0.4, 0.5, 0.0, 0.1, 0.0), f));
  EXPECT_EQ(f.status, QpStatus::kInvalidProblem);
  EXPECT_EQ(f.manipulation_force_world_n[0], Vec3::Zero());
}

// ---------------- config ----------------

TEST(PlannerConfig, LoadsTheShippedFileStrictly) {
  const PlannerConfig c = config();
  EXPECT_EQ(c.solver, QpSolverKind::kOwnActiveSet);
  EXPECT_GT(c.lift.position_weight, 0.0);
  EXPECT_DOUBLE_EQ(c.lift_vertical_force_min_n, 0.0);
  const std::string ok =
      "planner:\n  solver: own_active_set\n  max_iterations: 100\n  tolerance: 1.0e-9\n"
      "  lift: {position_weight: 1, velocity_weight: 1, force_weight: 1, vertical_force_min_n: 0,"
      " vertical_force_max_n: 10, lateral_force_max_n: 1}\n"
      "  carry: {position_weight: 1, velocity_weight: 1, force_weight: 1, vertical_force_min_n: 0,"
      " vertical_force_max_n: 10, lateral_force_max_n: 1}\n"
      "  door: {position_weight: 1, velocity_weight: 1, force_weight: 1, handle_force_max_n: 5, push_force_max_n: 5}\n";
  EXPECT_NO_THROW(loadPlannerConfigFromString(ok, "planner_test.yaml"));
  auto expectError = [](const std::string& text, const std::string& needle) {
    try {
      loadPlannerConfigFromString(text, "planner_test.yaml");
      FAIL() << "no error for " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("planner_test.yaml:"), std::string::npos) << e.what();
    }
  };
  expectError(ok + "  extra_key: 1\n", "extra_key");
  std::string t = ok;
  t.replace(t.find("vertical_force_max_n: 10"), 24, "vertical_force_max_n: -1");
  expectError(t, "planner.lift.vertical_force_max_n");
  t = ok;
  t.replace(t.find("push_force_max_n: 5"), 19, "push_force_max_n: 0");
  expectError(t, "planner.door.push_force_max_n");
  EXPECT_THROW(ObjectPlanner(config(), 0, 0.05, kG), Error);
  EXPECT_THROW(ObjectPlanner(config(), 10, 0.0, kG), Error);
  DoorModelParams bad = door();
  bad.closed_direction = Vec3(1.0, 1.0, 0.0);
  EXPECT_THROW(ObjectPlanner(config(), 10, 0.05, kG, bad), Error);
}

}  // namespace
}  // namespace locoman
