#include "locoman/manipulation/mission_controller_config.hpp"

#include <utility>

#include "locoman/core/error.hpp"

namespace locoman {
namespace {

MissionControllerConfig parseRoot(const ConfigNode& root) {
  MissionControllerConfig c;
  const ConfigNode p = root.child("planning");
  c.planning_period_ticks = p.getInt("period_ticks", 1, 1000);
  c.planning_latency_ticks = p.getInt("latency_ticks", 2, 1000);
  c.planning_hooks_per_slice = p.getInt("hooks_per_slice", 1, 100);
  const ConfigNode y = p.child("yield_at");
  c.planning_yield_points = 0;
  const std::pair<const char*, PoseHookPoint> kinds[] = {{"iteration_end", PoseHookPoint::kIterationEnd},
                                                         {"hessian", PoseHookPoint::kHessian},
                                                         {"trial_point", PoseHookPoint::kTrialPoint},
                                                         {"between_solves", PoseHookPoint::kBetweenSolves}};
  for (const auto& k : kinds)
    if (y.getBool(k.first)) c.planning_yield_points |= poseHookBit(k.second);
  if (c.planning_yield_points == 0) y.fail("hessian", "at least one hook point must end a slice");
  c.plan_blend_ticks = p.getInt("blend_ticks", 0, 1000);
  const ConfigNode a = root.child("arm");
  c.arm_kp_nm_per_rad = a.getDouble("kp_nm_per_rad", 0.0, 500.0);
  c.arm_kd_nms_per_rad = a.getDouble("kd_nms_per_rad", 0.0, 5.0);
  c.damped_hold_kd_nms_per_rad = a.getDouble("damped_hold_kd_nms_per_rad", 0.0, 5.0);
  c.arm_stow_q_rad = a.getDouble("stow_q_rad", -1.2, 1.9);
  c.arm_stow_speed_radps = a.getDouble("stow_speed_radps", 0.05, 10.0);
  const ConfigNode re = root.child("reach");
  c.reach_integral_gain_per_s = re.getDouble("integral_gain_per_s", 0.0, 20.0);
  c.reach_correction_max_m = re.getDouble("correction_max_m", 0.0, 0.2);
  c.reach_clearance_m = re.getDouble("clearance_m", 0.0, 0.05);
  c.reach_com_shift_max_m = re.getDouble("com_shift_max_m", -1.0, 0.3);
  c.arm_capacity_fraction = a.getDouble("capacity_fraction", 0.0, 1.0);
  c.arm_capacity_min_lever_m = a.getDouble("capacity_min_lever_m", 0.01, 1.0);
  const ConfigNode s = root.child("safe_stop");
  c.sit_height_m = s.getDouble("sit_height_m", 0.05, 0.6);
  c.abort_arm_disable_ticks = static_cast<int>(std::lround(s.getDouble("abort_arm_disable_s", 0.0, 10.0) / kTickSeconds));
  const ConfigNode po = root.child("pose");
  c.com_height_ref_m = po.getDouble("com_height_ref_m", 0.0, 1.0);
  c.support_margin_m = po.getDouble("support_margin_m", -1.0, 0.5);
  c.support_weight = po.getDouble("support_weight_per_m2", 0.0, 1.0e9);
  c.foothold_shift_max_m = root.child("carry").getDouble("foothold_shift_max_m", 0.0, 0.3);
  c.post_mission_hold_s = root.child("run").getDouble("post_mission_hold_s", 0.0, 60.0);
  root.finish();
  return c;
}

}  // namespace

const char* missionVariantName(MissionVariant v) {
  switch (v) {
    case MissionVariant::kBaseline: return "baseline";
    case MissionVariant::kLocoManip: return "locomanip";
    case MissionVariant::kFixedForce: return "fixed_force";
  }
  return "?";
}

MissionVariant missionVariantFromName(const std::string& name) {
  if (name == "baseline") return MissionVariant::kBaseline;
  if (name == "locomanip") return MissionVariant::kLocoManip;
  if (name == "fixed_force") return MissionVariant::kFixedForce;
  throw Error("unknown controller '" + name + "' (expected locomanip, baseline or fixed_force)");
}

MissionControllerConfig loadMissionControllerConfig(const std::string& path) {
  return parseRoot(ConfigNode::loadFile(path));
}

MissionControllerConfig loadMissionControllerConfig(const std::string& path, const std::vector<ConfigOverride>& overrides) {
  return parseRoot(ConfigNode::loadFile(path, overrides));
}

MissionControllerConfig loadMissionControllerConfigFromString(const std::string& text, const std::string& source) {
  return parseRoot(ConfigNode::loadString(text, source));
}

VariantPolicy variantPolicy(MissionVariant v) {
  VariantPolicy p;
  p.force_to_mpc = v != MissionVariant::kBaseline;
  p.force_to_pose = v != MissionVariant::kBaseline;
  p.arm_ff_from_plan = v != MissionVariant::kBaseline;
  p.fixed_force_planner = v == MissionVariant::kFixedForce;
  return p;
}

}  // namespace locoman
