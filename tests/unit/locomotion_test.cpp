// Locomotion layer: config loading, gait schedule, swing trajectory and
// foothold, stance/swing torque mapping.

#include <gtest/gtest.h>

#include <cmath>

#include "locoman/config/robot_config.hpp"
#include "locoman/core/error.hpp"
#include "locoman/core/rotation.hpp"
#include "locoman/locomotion/gait_scheduler.hpp"
#include "locoman/locomotion/leg_controller.hpp"
#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/locomotion/swing_trajectory.hpp"
#include "locoman/model/robot_model.hpp"

namespace locoman {
namespace {

const LocomotionConfig& config() {
  static const LocomotionConfig c = loadLocomotionConfig("config/controller/locomotion.yaml");
  return c;
}

const RobotModel& model() {
  static const RobotModel m(loadRobotConfig("config/robot/aliengo.yaml"));
  return m;
}

// ---------------------------------------------------------------- config

TEST(LocomotionConfig, LoadsShippedFile) {
  const LocomotionConfig& c = config();
  const GaitPattern& trot = c.gaits[static_cast<int>(GaitType::kTrot)];
  EXPECT_EQ(trot.period_ticks, 400);
  EXPECT_EQ(trot.stance_ticks, 200);
  EXPECT_EQ(trot.offset_ticks[0], 0);
  EXPECT_EQ(trot.offset_ticks[1], 200);
  EXPECT_EQ(c.walking_gait, GaitType::kTrot);
  const GaitPattern& stand = c.gaits[static_cast<int>(GaitType::kStand)];
  EXPECT_EQ(stand.stance_ticks, stand.period_ticks);
}

std::string replaceOnce(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

std::string shippedText() {
  FILE* f = std::fopen("config/controller/locomotion.yaml", "rb");
  EXPECT_NE(f, nullptr);
  std::string s;
  if (!f) return s;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) s.append(buf, n);
  std::fclose(f);
  return s;
}

void expectError(const std::string& text, const std::string& needle) {
  try {
    loadLocomotionConfigFromString(text, "loco.yaml");
    FAIL() << "expected an error containing '" << needle << "'";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("loco.yaml:"), std::string::npos) << e.what();
  }
}

TEST(LocomotionConfig, StrictErrorsNameFileLineKey) {
  const std::string base = shippedText();
  expectError(base + "\nbogus_key: 1\n", "bogus_key");
  expectError(replaceOnce(base, "period_s: 0.4", "period_s: 0.4005"), "whole number of ticks");
  expectError(replaceOnce(base, "duty_factor: 1.0", "duty_factor: 0.5"), "gaits.stand.duty_factor");
  expectError(replaceOnce(base, "walking_gait: trot", "walking_gait: gallop"), "walking_gait");
  expectError(replaceOnce(base, "height_m: 0.08", "height_m: -0.1"), "swing.height_m");
  expectError(replaceOnce(base, "phase_offsets: [0.0, 0.5, 0.5, 0.0]", "phase_offsets: [0.0, 0.5]"),
              "gaits.trot.phase_offsets");
}

TEST(LocomotionConfig, GoalAndArmSections) {
  const LocomotionConfig& c = config();
  EXPECT_DOUBLE_EQ(c.goal.min_height_m, 0.15);
  EXPECT_DOUBLE_EQ(c.goal.max_height_m, 0.6);
  EXPECT_DOUBLE_EQ(c.goal.position_gain_per_s, 1.0);
  EXPECT_TRUE(c.arm.gravity_feedforward);
  const std::string base = shippedText();
  expectError(replaceOnce(base, "max_height_m: 0.6", "max_height_m: 0.1"), "goal.max_height_m");
  expectError(replaceOnce(base, "min_height_m: 0.15", "min_height_m: 0.4"), "goal.min_height_m");
  expectError(replaceOnce(base, "position_gain_per_s: 1.0", "position_gain_per_s: 0"),
              "goal.walk_to_pose.position_gain_per_s");
  expectError(replaceOnce(base, "  gravity_feedforward: true", "  gravity_feedforward: 3"), "arm.gravity_feedforward");
}

TEST(LocomotionConfig, GaitNames) {
  EXPECT_EQ(gaitFromName("pace"), GaitType::kPace);
  EXPECT_STREQ(gaitName(GaitType::kWalk), "walk");
  EXPECT_THROW(gaitFromName("gallop"), Error);
}

// ---------------------------------------------------------------- gait

TEST(GaitScheduler, TrotAlternatesDiagonalPairs) {
  GaitScheduler g(config().gaits);
  g.reset(GaitType::kTrot, 1000);
  int stance_count[kNumLegs] = {0, 0, 0, 0};
  for (std::uint64_t t = 1000; t < 1400; ++t) {
    g.update(t);
    // Diagonal pairs move together, the pairs are in anti-phase.
    EXPECT_EQ(g.inStance(0), g.inStance(3));
    EXPECT_EQ(g.inStance(1), g.inStance(2));
    EXPECT_NE(g.inStance(0), g.inStance(1));
    for (int leg = 0; leg < kNumLegs; ++leg) stance_count[leg] += g.inStance(leg);
  }
  for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_EQ(stance_count[leg], 200) << leg;  // duty 0.5 of 400
  g.update(1000 + 400 * 7 + 50);
  EXPECT_TRUE(g.inStance(0));
  EXPECT_NEAR(g.leg(0).phase, 50.0 / 200.0, 1e-12);
  EXPECT_FALSE(g.inStance(1));
  EXPECT_NEAR(g.swingPhase(1), 50.0 / 200.0, 1e-12);
  EXPECT_EQ(g.leg(1).ticks_left, 150);
}

TEST(GaitScheduler, SwingPhaseRisesMonotonicallyAndFlagsEvents) {
  GaitScheduler g(config().gaits);
  g.reset(GaitType::kTrot, 0);
  double last = -1.0;
  int liftoffs = 0, touchdowns = 0;
  for (std::uint64_t t = 0; t < 800; ++t) {
    g.update(t);
    if (g.liftedOff(1)) ++liftoffs;
    if (g.touchedDown(1)) ++touchdowns;
    if (!g.inStance(1)) {
      const double s = g.swingPhase(1);
      EXPECT_GE(s, 0.0);
      EXPECT_LT(s, 1.0);
      if (!g.liftedOff(1)) {
        EXPECT_GT(s, last);
      }
      last = s;
    }
  }
  EXPECT_EQ(liftoffs, 2);    // starts in swing at t = 0 and lifts again at 400
  EXPECT_EQ(touchdowns, 2);  // at 200 and 600
}

TEST(GaitScheduler, StandKeepsAllFeetDown) {
  GaitScheduler g(config().gaits);
  g.reset(GaitType::kStand, 0);
  for (std::uint64_t t = 0; t < 2000; t += 7) {
    g.update(t);
    for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_TRUE(g.inStance(leg));
  }
}

TEST(GaitScheduler, WalkHasOneFootInTheAir) {
  GaitScheduler g(config().gaits);
  g.reset(GaitType::kWalk, 0);
  for (std::uint64_t t = 0; t < 800; ++t) {
    g.update(t);
    int swing = 0;
    for (int leg = 0; leg < kNumLegs; ++leg) swing += !g.inStance(leg);
    EXPECT_EQ(swing, 1) << t;
  }
}

TEST(GaitScheduler, ContactScheduleMatchesLaterUpdates) {
  GaitScheduler g(config().gaits);
  g.reset(GaitType::kTrot, 0);
  g.update(123);
  std::array<bool, kNumLegs> plan[10];
  g.contactSchedule(123, 10, 50, plan);
  GaitScheduler h(config().gaits);
  h.reset(GaitType::kTrot, 0);
  for (int k = 0; k < 10; ++k) {
    h.update(123 + 50 * k);
    for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_EQ(plan[k][leg], h.inStance(leg)) << k << " " << leg;
  }
}

TEST(GaitScheduler, SwitchWaitsUntilNoLegIsMidSwingAndIsPredicted) {
  GaitScheduler g(config().gaits);
  g.reset(GaitType::kTrot, 0);
  g.update(250);  // FR and RL are mid-swing (their swing runs over ticks 200-400)
  EXPECT_FALSE(g.inStance(0));
  g.requestGait(GaitType::kStand);
  std::array<bool, kNumLegs> plan[4];
  g.contactSchedule(250, 4, 50, plan);
  // Ticks 250, 300, 350: FR and RL still swinging; at 400 the switch to stand has happened.
  EXPECT_FALSE(plan[2][0]);
  EXPECT_FALSE(plan[2][3]);
  for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_TRUE(plan[3][leg]);
  for (std::uint64_t t = 251; t < 400; ++t) {
    g.update(t);
    EXPECT_EQ(g.gait(), GaitType::kTrot);
    EXPECT_TRUE(g.switchPending());
  }
  g.update(400);
  EXPECT_EQ(g.gait(), GaitType::kStand);
  for (int leg = 0; leg < kNumLegs; ++leg) EXPECT_TRUE(g.inStance(leg));
  // From stand, a switch is immediate and the new gait starts at phase 0.
  g.requestGait(GaitType::kTrot);
  g.update(401);
  EXPECT_EQ(g.gait(), GaitType::kTrot);
  EXPECT_TRUE(g.inStance(0));
  EXPECT_FALSE(g.inStance(1));
  EXPECT_TRUE(g.liftedOff(1));
  EXPECT_NEAR(g.leg(0).phase, 0.0, 1e-12);
}

TEST(GaitScheduler, RejectsGaitThatCanNeverBeLeft) {
  auto gaits = config().gaits;
  GaitPattern& g = gaits[static_cast<int>(GaitType::kPace)];
  g.period_ticks = 400;
  g.stance_ticks = 100;  // duty 0.25 with offsets spread: always someone mid-swing
  g.offset_ticks = {0, 100, 200, 300};
  EXPECT_THROW(GaitScheduler{gaits}, Error);
}

// ---------------------------------------------------------------- swing

TEST(SwingTrajectory, EndpointsApexAndZeroEndVelocities) {
  SwingTrajectory s;
  const Vec3 p0(0.1, -0.2, 0.02), pf(0.25, -0.15, 0.03);
  s.start(p0, 0.08, 0.2);
  s.setTouchdown(pf);
  const FootReference a = s.evaluate(0.0), b = s.evaluate(1.0), m = s.evaluate(0.5);
  EXPECT_LT((a.position_m - p0).norm(), 1e-12);
  EXPECT_LT((b.position_m - pf).norm(), 1e-12);
  EXPECT_LT(a.velocity_mps.norm(), 1e-12);
  EXPECT_LT(b.velocity_mps.norm(), 1e-12);
  EXPECT_NEAR(m.position_m.z(), 0.03 + 0.08, 1e-12);
  EXPECT_NEAR(m.velocity_mps.z(), 0.0, 1e-12);
  EXPECT_NEAR(a.acceleration_mps2.z(), 0.0, 1e-12);
  EXPECT_NEAR(b.acceleration_mps2.z(), 0.0, 1e-12);
  // Beyond the ends it clamps.
  EXPECT_LT((s.evaluate(1.5).position_m - pf).norm(), 1e-12);
}

TEST(SwingTrajectory, VelocityAndAccelerationMatchFiniteDifferences) {
  SwingTrajectory s;
  s.start(Vec3(0.0, 0.0, 0.0), 0.1, 0.25);
  s.setTouchdown(Vec3(0.2, 0.05, -0.01));
  const double T = 0.25, h = 1e-6;
  for (double x : {0.1, 0.3, 0.49, 0.51, 0.7, 0.9}) {
    const FootReference r = s.evaluate(x);
    const Vec3 dp = (s.evaluate(x + h).position_m - s.evaluate(x - h).position_m) / (2 * h * T);
    const Vec3 dv = (s.evaluate(x + h).velocity_mps - s.evaluate(x - h).velocity_mps) / (2 * h * T);
    EXPECT_LT((dp - r.velocity_mps).norm(), 1e-6) << x;
    EXPECT_LT((dv - r.acceleration_mps2).norm(), 1e-4) << x;
  }
  // Height is continuous across the apex and never below the lower end point.
  for (double x = 0.0; x <= 1.0; x += 0.01) EXPECT_GE(s.evaluate(x).position_m.z(), -0.01 - 1e-12);
}

TEST(Foothold, RaibertTerms) {
  SwingConfig c = config().swing;
  c.touchdown_depth_m = 0.0;
  c.centrifugal_term = false;
  FootholdInput in;
  in.base_position_m = Vec3(1.0, 2.0, 0.38);
  in.shoulder_m = in.base_position_m + Vec3(0.24, -0.14, 0.0);
  in.stance_duration_s = 0.2;
  in.swing_time_left_s = 0.1;
  in.ground_z_m = 0.02;
  // At rest: straight under the shoulder, on the ground.
  Vec3 p = raibertFoothold(in, c);
  EXPECT_LT((p - Vec3(1.24, 1.86, 0.02)).norm(), 1e-12);
  // Moving at the commanded speed: shoulder moves v t, plus v T/2.
  in.base_velocity_mps = in.command_velocity_mps = Vec3(0.5, 0.0, 0.0);
  p = raibertFoothold(in, c);
  EXPECT_NEAR(p.x(), 1.24 + 0.5 * 0.1 + 0.5 * 0.2 * 0.5, 1e-12);
  // Faster than commanded: the velocity feedback steps further ahead.
  in.base_velocity_mps = Vec3(0.7, 0.0, 0.0);
  const Vec3 q = raibertFoothold(in, c);
  EXPECT_NEAR(q.x() - p.x(), 0.5 * 0.2 * 0.2 + c.velocity_gain_s * 0.2, 1e-12);
  // Clamp.
  in.base_velocity_mps = Vec3(10.0, 0.0, 0.0);
  const Vec3 r = raibertFoothold(in, c);
  EXPECT_NEAR(r.x() - (1.24 + 0.05), c.max_step_offset_m, 1e-12);
  // Yaw command rotates the shoulder about the base.
  in.base_velocity_mps = in.command_velocity_mps = Vec3::Zero();
  in.command_yaw_rate_radps = 1.0;
  const Vec3 y = raibertFoothold(in, c);
  const double ang = 0.1 + 0.1;
  EXPECT_NEAR(y.x(), 1.0 + std::cos(ang) * 0.24 + std::sin(ang) * 0.14, 1e-12);
  EXPECT_NEAR(y.y(), 2.0 + std::sin(ang) * 0.24 - std::cos(ang) * 0.14, 1e-12);
  // Centrifugal term: forward speed while turning left puts the foot further right (v x w points -y).
  c.centrifugal_term = true;
  in.base_velocity_mps = in.command_velocity_mps = Vec3(0.5, 0.0, 0.0);
  const Vec3 with = raibertFoothold(in, c);
  c.centrifugal_term = false;
  const Vec3 without = raibertFoothold(in, c);
  EXPECT_NEAR(with.y() - without.y(), -0.5 * 0.38 / 9.81 * 0.5, 1e-12);
}

// ---------------------------------------------------------------- leg control

TEST(LegController, StanceTorqueIsVirtualWorkOfFootForce) {
  LegController lc(model(), config().leg);
  const Vec3 rpy(0.05, -0.1, 0.7);
  const Mat3 R = rotationFromEuler(rpy);
  const Vec3 q(0.1, 0.8, -1.6);
  const Vec3 f(5.0, -3.0, 60.0);  // ground reaction on the robot, world frame
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 tau = lc.stanceTorque(leg, q, R, f);
    // tau_j = (-f) . d p_foot_world / d q_j, by central differences of the world foot position.
    const double h = 1e-6;
    for (int j = 0; j < 3; ++j) {
      Vec3 qp = q, qm = q;
      qp[j] += h;
      qm[j] -= h;
      const Vec3 dp = R * (model().footPositionInBody(leg, qp) - model().footPositionInBody(leg, qm)) / (2 * h);
      EXPECT_NEAR(tau[j], (-f).dot(dp), 1e-6) << leg << " " << j;
    }
  }
}

TEST(LegController, StandingForcesHoldRobotWeight) {
  // Four vertical forces of m g / 4: the knee torques have the sign that extends the leg.
  LegController lc(model(), config().leg);
  const Vec3 q(0.0, 0.75, -1.5);
  const Vec3 f(0.0, 0.0, model().totalMass() * model().gravity() / 4);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 tau = lc.stanceTorque(leg, q, Mat3::Identity(), f);
    EXPECT_GT(tau[2], 0.0);  // calf pushes the foot down: positive knee torque straightens a bent knee
    // Hip abduction: only the lateral hip link gives the vertical force a lever arm.
    EXPECT_NEAR(tau[0], -legSideSign(leg) * model().config().legs.hip_link_m * f.z(), 1e-9);
  }
}

TEST(LegController, SwingPdPullsFootTowardsTarget) {
  LegController lc(model(), config().leg);
  BaseKinematics base;
  base.position_m = Vec3(0.0, 0.0, 0.38);
  base.R = rotationFromEuler(Vec3(0.0, 0.0, 0.3));
  const int leg = 1;
  const Vec3 q(0.0, 0.8, -1.6), qd = Vec3::Zero();
  const Vec3 foot = lc.footPositionWorld(leg, q, base);
  FootReference ref;
  ref.position_m = foot + Vec3(0.01, 0.0, 0.02);
  const Vec3 tau = lc.swingTorque(leg, q, qd, base, ref);
  // The torque does positive work towards the target: tau . dq where J dq = direction.
  const Mat3 J = model().footJacobian(leg, q);
  const Vec3 dir_body = base.R.transpose() * Vec3(0.01, 0.0, 0.02);
  const Vec3 dq = J.inverse() * dir_body;
  EXPECT_GT(tau.dot(dq), 0.0);
  // At the target, at rest, without feed-forward: zero torque.
  LegControlConfig no_ff = config().leg;
  no_ff.swing_feedforward_mass_kg = 0.0;
  no_ff.gravity_compensation = false;
  LegController lc0(model(), no_ff);
  ref.position_m = foot;
  EXPECT_LT(lc0.swingTorque(leg, q, qd, base, ref).norm(), 1e-9);
  // A moving base with the foot fixed to it: the reference moving along gives zero damping force.
  base.velocity_mps = Vec3(0.3, 0.1, 0.0);
  base.omega_radps = Vec3(0.0, 0.0, 0.5);
  ref.velocity_mps = lc0.footVelocityWorld(leg, q, qd, base);
  EXPECT_LT(lc0.swingTorque(leg, q, qd, base, ref).norm(), 1e-9);
}

TEST(LegController, GravityTorqueIsGradientOfLegPotentialEnergy) {
  LegController lc(model(), config().leg);
  const LegConfig& l = model().config().legs;
  const Mat3 R = rotationFromEuler(Vec3(0.1, -0.2, 0.4));
  // Potential energy of the thigh (mid-thigh), calf (mid-calf) and foot point masses, world z.
  auto energy = [&](int leg, const Vec3& q) {
    const double g = model().gravity();
    LegConfig half_thigh = l;
    half_thigh.thigh_length_m = 0.5 * l.thigh_length_m;
    half_thigh.calf_length_m = 0.0;
    LegConfig half_calf = l;
    half_calf.calf_length_m = 0.5 * l.calf_length_m;
    RobotConfig a = model().config(), b = model().config();
    a.legs = half_thigh;
    b.legs = half_calf;
    const RobotModel ma(a), mb(b);
    const double zt = (R * ma.footPositionInBody(leg, q)).z();
    const double zc = (R * mb.footPositionInBody(leg, q)).z();
    const double zf = (R * model().footPositionInBody(leg, q)).z();
    return g * (l.thigh.mass_kg * zt + l.calf.mass_kg * zc + l.foot_mass_kg * zf);
  };
  const Vec3 q(0.15, 0.9, -1.7);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 tau = lc.gravityTorque(leg, q, R);
    for (int j = 0; j < 3; ++j) {
      Vec3 qp = q, qm = q;
      qp[j] += 1e-6;
      qm[j] -= 1e-6;
      EXPECT_NEAR(tau[j], (energy(leg, qp) - energy(leg, qm)) / 2e-6, 1e-6) << leg << " " << j;
    }
  }
}

TEST(LegController, StanceDampingActsOnBaseMotionError) {
  LegController lc(model(), config().leg);
  ASSERT_FALSE(config().leg.stance_kd_nspm.isZero());
  BaseKinematics base;
  base.position_m = Vec3(0.0, 0.0, 0.38);
  base.R = rotationFromEuler(Vec3(0.02, -0.03, 0.5));
  base.velocity_mps = Vec3(0.4, 0.1, 0.0);
  base.omega_radps = Vec3(0.0, 0.0, 0.3);
  const int leg = 2;
  const Vec3 q(0.05, 0.8, -1.6);
  const Mat3 J = model().footJacobian(leg, q);
  // Joint rates that keep the foot fixed in the world while the base moves.
  const Vec3 r_world = base.R * model().footPositionInBody(leg, q);
  const Vec3 v_rel_body = base.R.transpose() * (-(base.velocity_mps + base.omega_radps.cross(r_world)));
  const Vec3 qd = J.inverse() * v_rel_body;
  const Vec3 f(2.0, -1.0, 60.0);
  const Vec3 plain = lc.stanceTorque(leg, q, base.R, f) + lc.gravityTorque(leg, q, base.R);
  // Base moving exactly as referenced: no damping torque.
  const Vec3 same = lc.stanceTorqueDamped(leg, q, qd, base, base.velocity_mps, base.omega_radps, f);
  EXPECT_LT((same - plain).norm(), 1e-9);
  // Base faster forward than referenced: the foot pushes the ground forward (the ground brakes the robot).
  const Vec3 slower_ref = base.velocity_mps - base.R * Vec3(0.2, 0.0, 0.0);
  const Vec3 tau = lc.stanceTorqueDamped(leg, q, qd, base, slower_ref, base.omega_radps, f);
  const Vec3 extra_force_body = J.transpose().inverse() * (tau - plain);
  EXPECT_GT(extra_force_body.x(), 0.0);
  EXPECT_NEAR(extra_force_body.x(), config().leg.stance_kd_nspm.x() * 0.2, 1e-6);
}

TEST(LegController, CenterOfMassIncludesArmAndLegs) {
  LegController lc(model(), config().leg);
  LegJointArray q{};
  for (int leg = 0; leg < kNumLegs; ++leg) {
    q[leg * 3 + 1] = 0.8;
    q[leg * 3 + 2] = -1.6;
  }
  const Vec3 c = lc.centerOfMassInBody(q, 0.0);
  // Independent sum over the point masses, link points from RobotModel with shortened links.
  const RobotConfig& rc = model().config();
  RobotConfig thigh_cfg = rc, calf_cfg = rc;
  thigh_cfg.legs.thigh_length_m *= 0.5;
  thigh_cfg.legs.calf_length_m = 0.0;
  calf_cfg.legs.calf_length_m *= 0.5;
  const RobotModel thigh_model(thigh_cfg), calf_model(calf_cfg);
  Vec3 sum = Vec3::Zero();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 ql(q[leg * 3], q[leg * 3 + 1], q[leg * 3 + 2]);
    sum += rc.legs.hip.mass_kg * model().hipOffset(leg);
    sum += rc.legs.thigh.mass_kg * thigh_model.footPositionInBody(leg, ql);
    sum += rc.legs.calf.mass_kg * calf_model.footPositionInBody(leg, ql);
    sum += rc.legs.foot_mass_kg * model().footPositionInBody(leg, ql);
  }
  sum += rc.arm.link_mass_kg * (rc.arm.mount_m + Vec3(0.5 * rc.arm.link_length_m, 0.0, 0.0));
  EXPECT_LT((c - sum / model().totalMass()).norm(), 1e-12);
  EXPECT_NEAR(c.y(), 0.0, 1e-12);  // symmetric legs
  EXPECT_LT(c.z(), 0.0);           // the legs hang below the trunk centre
  // Lowering the arm moves the CoM down and back.
  const Vec3 lowered = lc.centerOfMassInBody(q, 1.2);
  EXPECT_LT(lowered.x(), c.x());
  EXPECT_LT(lowered.z(), c.z());
}

TEST(LegController, ClampsToLimitsAndZeroesNan) {
  LegController lc(model(), config().leg);
  Vec3 tau(100.0, -100.0, 10.0);
  EXPECT_TRUE(lc.clampTorque(tau));
  EXPECT_DOUBLE_EQ(tau[0], model().jointTorqueLimit()[0]);
  EXPECT_DOUBLE_EQ(tau[1], -model().jointTorqueLimit()[1]);
  EXPECT_DOUBLE_EQ(tau[2], 10.0);
  Vec3 bad(std::nan(""), 1.0, 2.0);
  EXPECT_TRUE(lc.clampTorque(bad));
  EXPECT_EQ(bad[0], 0.0);
  Vec3 ok(1.0, 2.0, 3.0);
  EXPECT_FALSE(lc.clampTorque(ok));
}

}  // namespace
}  // namespace locoman
