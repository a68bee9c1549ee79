#include "locoman/estimation/estimation_config.hpp"

#include "locoman/config/config_node.hpp"

namespace locoman {
namespace {

constexpr const char* kFilterNames[] = {"invariant_ekf", "linear_kf"};

EstimationConfig parse(const ConfigNode& root) {
  EstimationConfig c;
  const std::string filter = root.getEnum("filter", {"invariant_ekf", "linear_kf"});
  c.filter = filter == "linear_kf" ? EstimatorFilter::kLinearKf : EstimatorFilter::kInvariantEkf;

  const ConfigNode k = root.child("contact");
  c.contact.use_foot_force = k.getBool("use_foot_force");
  c.contact.force_on_n = k.getDouble("force_on_n", 0.0, 1000.0);
  c.contact.force_off_n = k.getDouble("force_off_n", 0.0, 1000.0);
  if (!(c.contact.force_off_n < c.contact.force_on_n)) k.fail("force_off_n", "must be below force_on_n (hysteresis)");
  c.contact.require_schedule = k.getBool("require_schedule");
  c.contact.phase_trust_window = k.getDouble("phase_trust_window", 0.0, 0.5);
  c.contact.min_trust = k.getDouble("min_trust", 0.0, 1.0);

  const ConfigNode l = root.child("legs");
  c.legs.ground_height_m = l.getDouble("ground_height_m", -10.0, 10.0);
  c.legs.lying_height_m = l.getDouble("lying_height_m", 0.0, 1.0);
  c.legs.untrusted_noise_factor = l.getDouble("untrusted_noise_factor", 0.0, 1e6);

  const ConfigNode f = root.child("linear_kf");
  LinearKfConfig& a = c.linear_kf;
  a.position_process_sigma_m = f.getDouble("position_process_sigma_m", 1e-9, 10.0);
  a.accel_sigma_mps2 = f.getDouble("accel_sigma_mps2", 1e-9, 100.0);
  a.foot_process_sigma_m = f.getDouble("foot_process_sigma_m", 1e-9, 10.0);
  a.leg_position_sigma_m = f.getDouble("leg_position_sigma_m", 1e-9, 10.0);
  a.leg_velocity_sigma_mps = f.getDouble("leg_velocity_sigma_mps", 1e-9, 10.0);
  a.foot_height_sigma_m = f.getDouble("foot_height_sigma_m", 1e-9, 10.0);
  a.initial_position_sigma_m = f.getDouble("initial_position_sigma_m", 1e-9, 10.0);
  a.initial_velocity_sigma_mps = f.getDouble("initial_velocity_sigma_mps", 1e-9, 10.0);

  const ConfigNode e = root.child("invariant_ekf");
  InvariantEkfConfig& b = c.invariant_ekf;
  b.gyro_noise_radps = e.getDouble("gyro_noise_radps", 1e-9, 10.0);
  b.accel_noise_mps2 = e.getDouble("accel_noise_mps2", 1e-9, 100.0);
  b.gyro_bias_walk_radps = e.getDouble("gyro_bias_walk_radps", 1e-12, 1.0);
  b.accel_bias_walk_mps2 = e.getDouble("accel_bias_walk_mps2", 1e-12, 10.0);
  b.contact_velocity_sigma_mps = e.getDouble("contact_velocity_sigma_mps", 1e-9, 10.0);
  b.kinematics_sigma_m = e.getDouble("kinematics_sigma_m", 1e-9, 1.0);
  b.encoder_sigma_rad = e.getDouble("encoder_sigma_rad", 0.0, 1.0);
  b.foot_height_measurement = e.getBool("foot_height_measurement");
  b.foot_height_sigma_m = e.getDouble("foot_height_sigma_m", 1e-9, 10.0);
  b.initial_attitude_sigma_rad = e.getDouble("initial_attitude_sigma_rad", 1e-9, 3.2);
  b.initial_yaw_sigma_rad = e.getDouble("initial_yaw_sigma_rad", 1e-9, 3.2);
  b.initial_velocity_sigma_mps = e.getDouble("initial_velocity_sigma_mps", 1e-9, 10.0);
  b.initial_position_sigma_m = e.getDouble("initial_position_sigma_m", 1e-9, 10.0);
  b.initial_gyro_bias_sigma_radps = e.getDouble("initial_gyro_bias_sigma_radps", 1e-12, 1.0);
  b.initial_accel_bias_sigma_mps2 = e.getDouble("initial_accel_bias_sigma_mps2", 1e-12, 10.0);

  const ConfigNode h = root.child("health");
  EstimatorHealthConfig& g = c.health;
  g.gate_chi2 = h.getDouble("gate_chi2", 0.1, 1e6);
  g.foot_velocity_sigma_mps = h.getDouble("foot_velocity_sigma_mps", 1e-6, 10.0);
  g.max_rejected_ticks = h.getInt("max_rejected_ticks", 1, 1000000);
  g.max_imu_invalid_ticks = h.getInt("max_imu_invalid_ticks", 1, 1000000);
  g.gyro_saturation_radps = h.getDouble("gyro_saturation_radps", 0.1, 1000.0);
  g.accel_saturation_mps2 = h.getDouble("accel_saturation_mps2", 1.0, 10000.0);
  g.max_position_sigma_m = h.getDouble("max_position_sigma_m", 1e-6, 1000.0);
  g.max_velocity_sigma_mps = h.getDouble("max_velocity_sigma_mps", 1e-6, 1000.0);
  g.max_attitude_sigma_rad = h.getDouble("max_attitude_sigma_rad", 1e-6, 10.0);
  g.max_dt_s = h.getDouble("max_dt_s", 1e-4, 1.0);
  root.finish();
  return c;
}

}  // namespace

EnumNames enumNames(EstimatorFilter) { return enumNamesOf<EstimatorFilter::kLinearKf>(kFilterNames); }

EstimationConfig loadEstimationConfig(const std::string& path) { return parse(ConfigNode::loadFile(path)); }

EstimationConfig loadEstimationConfig(const std::string& path, const std::vector<ConfigOverride>& overrides) {
  return parse(ConfigNode::loadFile(path, overrides));
}

EstimationConfig loadEstimationConfigFromString(const std::string& text, const std::string& source_name) {
  return parse(ConfigNode::loadString(text, source_name));
}

}  // namespace locoman
