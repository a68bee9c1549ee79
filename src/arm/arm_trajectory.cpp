#include "locoman/arm/arm_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "locoman/config/config_node.hpp"

namespace locoman {
namespace {

/// Peak speed of a minimum-jerk segment, midway: ds/dtau = 30 tau^2 (1 - tau)^2 is 1.875 at tau = 1/2.
constexpr double kMinJerkPeakSpeedFactor = 1.875;

std::string num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

/// `motor`: null for the loader's own bounds only.
ArmTrajectory parse(const ConfigNode& root, double q_min, double q_max, const ActuatorConfig* motor) {
  ArmTrajectory t;
  const ConfigNode gains = root.child("gains");
  const std::string range_of = motor ? " of the motor model " + motor->model + " (its MIT protocol range)" : "";
  t.kp_nm_per_rad = gains.getDouble("kp_nm_per_rad", 0.0, 5000.0);
  t.kd_nms_per_rad = gains.getDouble("kd_nms_per_rad", 0.0, 500.0);
  if (motor) {
    const auto within = [&](const char* key, double v, double lo, double hi, const char* name) {
      if (!(v >= lo && v <= hi))
        gains.fail(key, num(v) + " is outside the " + name + " range [" + num(lo) + ", " + num(hi) + "]" + range_of);
    };
    within("kp_nm_per_rad", t.kp_nm_per_rad, motor->kp_min, motor->kp_max, "kp");
    within("kd_nms_per_rad", t.kd_nms_per_rad, motor->kd_min, motor->kd_max, "kd");
  }
  t.settle_s = root.getDouble("settle_s", 0.0, 60.0);
  t.hold_s = root.getDouble("hold_s", 0.0, 60.0);
  t.zero_first = root.getBool("zero_first");
  const ConfigNode wps = root.child("waypoints");
  if (!wps.isSequence()) root.fail("waypoints", "must be a list of [time_s, q_rad] pairs");
  for (const ConfigNode& w : wps.elements()) {
    const std::vector<ConfigNode> pair = w.elements();
    if (pair.size() != 2) root.fail("waypoints", "each waypoint is [time_s, q_rad] (line " + std::to_string(w.line()) + ")");
    ArmTrajectoryPoint p;
    p.time_s = pair[0].asDouble(0.0, 3600.0);
    p.q_rad = pair[1].asDouble(q_min, q_max);
    if (t.points.empty() && p.time_s != 0.0)
      root.fail("waypoints", "the first waypoint must be at time 0 (line " + std::to_string(w.line()) + ")");
    if (!t.points.empty() && !(p.time_s > t.points.back().time_s))
      root.fail("waypoints", "times must increase strictly (line " + std::to_string(w.line()) + ")");
    if (motor && !t.points.empty()) {
      const ArmTrajectoryPoint& a = t.points.back();
      const double peak = kMinJerkPeakSpeedFactor * std::abs(p.q_rad - a.q_rad) / (p.time_s - a.time_s);
      const double v_max = std::min(std::abs(motor->v_min_radps), std::abs(motor->v_max_radps));
      if (!(peak <= v_max))
        root.fail("waypoints", "the segment to line " + std::to_string(w.line()) + " (" + num(p.q_rad - a.q_rad) +
                                   " rad in " + num(p.time_s - a.time_s) + " s) needs " + num(peak) +
                                   " rad/s, beyond the velocity range [" + num(motor->v_min_radps) + ", " +
                                   num(motor->v_max_radps) + "] rad/s" + range_of + "; give it more time");
    }
    t.points.push_back(p);
  }
  if (t.points.size() < 2) root.fail("waypoints", "needs at least two waypoints");
  root.finish();
  return t;
}

}  // namespace

void ArmTrajectory::evaluate(double t_s, double& q_rad, double& qd_radps) const {
  qd_radps = 0.0;
  if (points.empty()) {
    q_rad = 0.0;
    return;
  }
  if (!(t_s > points.front().time_s)) {
    q_rad = points.front().q_rad;
    return;
  }
  if (t_s >= points.back().time_s) {
    q_rad = points.back().q_rad;
    return;
  }
  std::size_t i = 1;
  while (points[i].time_s <= t_s) ++i;
  const ArmTrajectoryPoint& a = points[i - 1];
  const ArmTrajectoryPoint& b = points[i];
  const double T = b.time_s - a.time_s;
  const double tau = (t_s - a.time_s) / T;
  const double s = tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
  const double ds = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau);
  q_rad = a.q_rad + (b.q_rad - a.q_rad) * s;
  qd_radps = (b.q_rad - a.q_rad) * ds / T;
}

ArmTrajectory loadArmTrajectory(const std::string& path, const ActuatorConfig& motor) {
  return parse(ConfigNode::loadFile(path), motor.p_min_rad, motor.p_max_rad, &motor);
}

ArmTrajectory loadArmTrajectoryFromString(const std::string& text, const std::string& source_name,
                                          const ActuatorConfig& motor) {
  return parse(ConfigNode::loadString(text, source_name), motor.p_min_rad, motor.p_max_rad, &motor);
}

ArmTrajectory loadArmTrajectory(const std::string& path, double q_min_rad, double q_max_rad) {
  return parse(ConfigNode::loadFile(path), q_min_rad, q_max_rad, nullptr);
}

ArmTrajectory loadArmTrajectoryFromString(const std::string& text, const std::string& source_name, double q_min_rad,
                                          double q_max_rad) {
  return parse(ConfigNode::loadString(text, source_name), q_min_rad, q_max_rad, nullptr);
}

}  // namespace locoman
