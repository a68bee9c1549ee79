#include "locoman/locomotion/locomotion_config.hpp"

#include <cmath>
#include <cstdio>

#include "locoman/config/config_node.hpp"
#include "locoman/core/error.hpp"
#include "locoman/model/robot_model.hpp"

namespace locoman {
namespace {

constexpr const char* kGaitNames[kNumGaitTypes] = {"stand", "trot", "walk", "pace"};

// A duration in seconds that must be a whole, positive number of ticks.
std::int64_t wholeTicks(const ConfigNode& n, const std::string& key, double seconds, double tick_s) {
  const double ticks = seconds / tick_s;
  const double rounded = std::round(ticks);
  if (std::abs(ticks - rounded) > 1e-6) n.fail(key, "must be a whole number of ticks of " + std::to_string(tick_s) + " s");
  return static_cast<std::int64_t>(rounded);
}

GaitPattern parseGait(const ConfigNode& n, double tick_s, bool stand) {
  GaitPattern g;
  g.period_ticks = wholeTicks(n, "period_s", n.getDouble("period_s", 0.05, 5.0), tick_s);
  const double duty = n.getDouble("duty_factor", 0.2, 1.0);
  if (stand && duty != 1.0) n.fail("duty_factor", "the stand gait must have duty factor 1");
  if (!stand && duty >= 1.0) n.fail("duty_factor", "a stepping gait needs a duty factor below 1");
  g.stance_ticks = static_cast<std::int64_t>(std::llround(duty * static_cast<double>(g.period_ticks)));
  if (!stand && g.period_ticks - g.stance_ticks < 20)
    n.fail("duty_factor", "leaves fewer than 20 ticks of swing");
  const auto offsets = n.getDoubleList("phase_offsets", kNumLegs, 0.0, 1.0);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const double o = offsets[leg] >= 1.0 ? 0.0 : offsets[leg];
    g.offset_ticks[leg] = static_cast<std::int64_t>(std::llround(o * static_cast<double>(g.period_ticks))) % g.period_ticks;
  }
  return g;
}

Vec3 positiveVec3(const ConfigNode& n, const std::string& key, double max) { return n.getVec3(key, 0.0, max); }

std::int64_t ticksOf(const ConfigNode& n, const std::string& key, double tick_s, double max_s) {
  return wholeTicks(n, key, n.getDouble(key, 0.0, max_s), tick_s);
}

LocomotionConfig parse(const ConfigNode& root) {
  LocomotionConfig c;
  c.tick_s = root.getFixed("tick_s", kTickSeconds, kTickWhy);

  const ConfigNode gaits = root.child("gaits");
  for (int i = 0; i < kNumGaitTypes; ++i)
    c.gaits[i] = parseGait(gaits.child(kGaitNames[i]), c.tick_s, i == static_cast<int>(GaitType::kStand));
  const std::string walking = root.getEnum("walking_gait", {"stand", "trot", "walk", "pace"});
  c.walking_gait = gaitFromName(walking);

  const ConfigNode s = root.child("swing");
  c.swing.height_m = s.getDouble("height_m", 0.0, 0.3);
  c.swing.velocity_gain_s = s.getDouble("velocity_gain_s", 0.0, 1.0);
  c.swing.centrifugal_term = s.getBool("centrifugal_term");
  c.swing.max_step_offset_m = s.getDouble("max_step_offset_m", 0.0, 1.0);
  c.swing.touchdown_depth_m = s.getDouble("touchdown_depth_m", 0.0, 0.05);

  const ConfigNode l = root.child("leg_control");
  c.leg.swing_kp_npm = positiveVec3(l, "swing_kp_npm", 1e5);
  c.leg.swing_kd_nspm = positiveVec3(l, "swing_kd_nspm", 1e4);
  c.leg.swing_feedforward_mass_kg = l.getDouble("swing_feedforward_mass_kg", 0.0, 10.0);
  c.leg.gravity_compensation = l.getBool("gravity_compensation");
  c.leg.stance_kd_nspm = positiveVec3(l, "stance_kd_nspm", 1e4);
  c.leg.joint_kd_nms = l.getDouble("joint_kd_nms", 0.0, 20.0);

  const ConfigNode w = root.child("start");
  c.start.default_height_m = w.getDouble("default_height_m", 0.15, 0.6);
  c.start.default_height_where = w.where("default_height_m");
  c.start.stand_up_ticks = ticksOf(w, "stand_up_s", c.tick_s, 20.0);
  c.start.stand_up_kp_nm_per_rad = w.getDouble("stand_up_kp_nm_per_rad", 0.0, 1000.0);
  c.start.stand_up_kd_nms_per_rad = w.getDouble("stand_up_kd_nms_per_rad", 0.0, 100.0);
  c.start.balance_ticks = ticksOf(w, "balance_s", c.tick_s, 20.0);
  c.start.height_ramp_ticks = ticksOf(w, "height_ramp_s", c.tick_s, 20.0);
  c.start.nominal_foot_x_m = w.getDouble("nominal_foot_x_m", -0.2, 0.2);
  c.start.max_speed_mps = w.getDouble("max_speed_mps", 0.0, 5.0);
  c.start.max_yaw_rate_radps = w.getDouble("max_yaw_rate_radps", 0.0, 10.0);
  c.start.max_accel_mps2 = w.getDouble("max_accel_mps2", 0.01, 20.0);
  c.start.max_yaw_accel_radps2 = w.getDouble("max_yaw_accel_radps2", 0.01, 50.0);
  c.start.max_position_lag_m = w.getDouble("max_position_lag_m", 0.0, 1.0);
  c.start.max_yaw_lag_rad = w.getDouble("max_yaw_lag_rad", 0.0, 1.0);
  c.start.height_integral_gain_per_s = w.getDouble("height_integral_gain_per_s", 0.0, 100.0);
  c.start.height_integral_limit_m = w.getDouble("height_integral_limit_m", 0.0, 0.1);
  c.start.com_offset = w.getBool("com_offset");
  c.start.com_arm_q_rad = w.getDouble("com_arm_q_rad", -3.2, 3.2);

  const ConfigNode g = root.child("goal");
  c.goal.min_height_m = g.getDouble("min_height_m", 0.05, 1.0);
  c.goal.max_height_m = g.getDouble("max_height_m", 0.05, 1.0);
  if (!(c.goal.max_height_m > c.goal.min_height_m)) g.fail("max_height_m", "must be greater than min_height_m");
  if (c.start.default_height_m < c.goal.min_height_m || c.start.default_height_m > c.goal.max_height_m)
    g.fail("min_height_m", "start.default_height_m lies outside [min_height_m, max_height_m]");
  c.goal.max_body_angle_rad = g.getDouble("max_body_angle_rad", 0.0, 1.0);
  c.goal.max_body_offset_m = g.getDouble("max_body_offset_m", 0.0, 0.5);
  const ConfigNode p = g.child("walk_to_pose");
  c.goal.position_gain_per_s = p.getDouble("position_gain_per_s", 0.01, 20.0);
  c.goal.yaw_gain_per_s = p.getDouble("yaw_gain_per_s", 0.01, 20.0);
  if (g.has("follow_plan"))
    c.goal.plan_tracking_gain_per_s = g.child("follow_plan").getDouble("tracking_gain_per_s", 0.0, 20.0);

  const ConfigNode a = root.child("arm");
  c.arm.kp_nm_per_rad = a.getDouble("kp_nm_per_rad", 0.0, 500.0);
  c.arm.kd_nms_per_rad = a.getDouble("kd_nms_per_rad", 0.0, 5.0);
  c.arm.gravity_feedforward = a.getBool("gravity_feedforward");
  root.finish();
  return c;
}

}  // namespace

EnumNames enumNames(GaitType) { return enumNamesOf<GaitType::kPace>(kGaitNames); }

const char* gaitName(GaitType type) { return enumNames(type).nameOr(static_cast<int>(type), "unknown"); }

GaitType gaitFromName(const std::string& name) {
  for (int i = 0; i < kNumGaitTypes; ++i)
    if (name == kGaitNames[i]) return static_cast<GaitType>(i);
  throw Error("unknown gait '" + name + "' (expected one of: stand, trot, walk, pace)");
}

void checkStandHeightWithinReach(const LocomotionConfig& c, const RobotModel& model) {
  Vec3 q;
  bool all = true;
  for (int leg = 0; leg < kNumLegs && all; ++leg) all = model.standJoints(leg, c.start.default_height_m, 0.0, q);
  if (all) return;
  const RobotModel::HeightRange r = model.standHeightRange(0.0);
  char buf[160];
  std::snprintf(buf, sizeof buf, "%.4g m is out of the legs' reach (the robot stands at %.3f to %.3f m)",
                c.start.default_height_m, r.min_m, r.max_m);
  throw Error((c.start.default_height_where.empty() ? std::string("locomotion: start.default_height_m: ")
                                                    : c.start.default_height_where) + buf);
}

VelocityCommandLimit velocityCommandLimit(const LocomotionConfig& c, GaitType gait, int component,
                                          const std::string& source) {
  if (gait == GaitType::kStand)
    return {0.0, "the stand gait never steps: a velocity command needs a walking gait (trot, walk, pace)"};
  if (component == 2) return {c.start.max_yaw_rate_radps, "start.max_yaw_rate_radps in " + source};
  return {c.start.max_speed_mps, "start.max_speed_mps in " + source};
}

LocomotionConfig loadLocomotionConfig(const std::string& path) { return parse(ConfigNode::loadFile(path)); }

LocomotionConfig loadLocomotionConfig(const std::string& path, const std::vector<ConfigOverride>& overrides) {
  return parse(ConfigNode::loadFile(path, overrides));
}

LocomotionConfig loadLocomotionConfigFromString(const std::string& text, const std::string& source_name) {
  return parse(ConfigNode::loadString(text, source_name));
}

}  // namespace locoman
