#include "locoman/config/robot_config.hpp"

#include "locoman/config/config_node.hpp"

namespace locoman {
namespace {

void readRange(const ConfigNode& n, const std::string& key, double lo, double hi, double& min_out,
               double& max_out) {
  const auto v = n.getDoubleList(key, 2, lo, hi);
  if (!(v[0] < v[1])) n.fail(key, "range must have min < max");
  min_out = v[0];
  max_out = v[1];
}

LinkConfig parseLink(const ConfigNode& n) {
  LinkConfig l;
  l.mass_kg = n.getDouble("mass_kg", 1e-4, 100.0);
  l.inertia_kgm2 = n.getVec3("inertia_kgm2", 1e-8, 10.0);
  readRange(n, "joint_limits_rad", -6.3, 6.3, l.joint_min_rad, l.joint_max_rad);
  l.torque_limit_nm = n.getDouble("torque_limit_nm", 0.1, 1000.0);
  return l;
}

RobotConfig parse(const ConfigNode& root) {
  RobotConfig c;
  c.name = root.getString("name");
  c.gravity_mps2 = root.getDouble("gravity_mps2", 0.0, 30.0);

  const ConfigNode trunk = root.child("trunk");
  c.trunk_mass_kg = trunk.getDouble("mass_kg", 0.1, 500.0);
  c.trunk_inertia_kgm2 = trunk.getVec3("inertia_kgm2", 1e-6, 100.0);
  c.trunk_size_m = trunk.getVec3("size_m", 0.01, 5.0);

  const ConfigNode legs = root.child("legs");
  LegConfig& l = c.legs;
  l.hip_offset_m = legs.getVec3("hip_offset_m", -2.0, 2.0);
  if (l.hip_offset_m.x() <= 0.0 || l.hip_offset_m.y() >= 0.0)
    legs.fail("hip_offset_m", "must be the front-right hip (x > 0, y < 0)");
  l.hip_link_m = legs.getDouble("hip_link_m", 0.0, 1.0);
  l.thigh_length_m = legs.getDouble("thigh_length_m", 0.01, 2.0);
  l.calf_length_m = legs.getDouble("calf_length_m", 0.01, 2.0);
  l.foot_radius_m = legs.getDouble("foot_radius_m", 0.001, 0.2);
  l.foot_mass_kg = legs.getDouble("foot_mass_kg", 0.0, 10.0);
  l.joint_damping_nms = legs.getDouble("joint_damping_nms", 0.0, 10.0);
  l.hip = parseLink(legs.child("hip"));
  l.thigh = parseLink(legs.child("thigh"));
  l.calf = parseLink(legs.child("calf"));

  const ConfigNode arm = root.child("arm");
  ArmConfig& a = c.arm;
  a.mount_m = arm.getVec3("mount_m", -2.0, 2.0);
  a.link_length_m = arm.getDouble("link_length_m", 0.01, 3.0);
  a.link_mass_kg = arm.getDouble("link_mass_kg", 0.01, 50.0);
  a.link_radius_m = arm.getDouble("link_radius_m", 0.001, 0.5);
  readRange(arm, "joint_limits_rad", -3.2, 3.2, a.joint_min_rad, a.joint_max_rad);
  a.joint_damping_nms = arm.getDouble("joint_damping_nms", 0.0, 10.0);
  a.actuator = parseActuatorConfig(arm.child("actuator"));

  const ConfigNode gripper = root.child("gripper");
  c.gripper.grasp_distance_m = gripper.getDouble("grasp_distance_m", 0.001, 0.5);
  root.finish();
  return c;
}

}  // namespace

ActuatorConfig parseActuatorConfig(const ConfigNode& n) {
  ActuatorConfig a;
  a.model = n.getString("model");
  a.can_id = n.getInt("can_id", 1, 0x7FF);
  a.master_id = n.getInt("master_id", 0, 0x7FF);
  if (a.master_id == a.can_id) n.fail("master_id", "must differ from can_id");
  readRange(n, "position_range_rad", -1000.0, 1000.0, a.p_min_rad, a.p_max_rad);
  readRange(n, "velocity_range_radps", -1000.0, 1000.0, a.v_min_radps, a.v_max_radps);
  readRange(n, "torque_range_nm", -1000.0, 1000.0, a.t_min_nm, a.t_max_nm);
  readRange(n, "kp_range", 0.0, 5000.0, a.kp_min, a.kp_max);
  readRange(n, "kd_range", 0.0, 500.0, a.kd_min, a.kd_max);
  a.torque_limit_nm = n.getDouble("torque_limit_nm", 0.0, 1000.0);
  if (a.torque_limit_nm > a.t_max_nm) n.fail("torque_limit_nm", "exceeds the torque range of the CAN protocol");
  return a;
}

RobotConfig loadRobotConfig(const std::string& path) { return parse(ConfigNode::loadFile(path)); }

RobotConfig loadRobotConfig(const std::string& path, const std::vector<ConfigOverride>& overrides) {
  return parse(ConfigNode::loadFile(path, overrides));
}

RobotConfig loadRobotConfigFromString(const std::string& text, const std::string& source_name) {
  return parse(ConfigNode::loadString(text, source_name));
}

}  // namespace locoman
