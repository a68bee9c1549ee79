#include "locoman/arm/motor_model.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <vector>

#include "locoman/config/config_node.hpp"
#include "locoman/core/error.hpp"

namespace locoman {
namespace {

MotorModel parse(const ConfigNode& root) {
  MotorModel m;
  m.actuator = parseActuatorConfig(root.child("actuator"));
  try {
    mit::validateActuator(m.actuator);
  } catch (const Error& e) {
    root.fail("actuator", e.what());
  }
  const ConfigNode fw = root.child("firmware");
  const int dlc = fw.getInt("reply_length", 6, 8);
  mit::replyFormatFromDlc(dlc, m.firmware.reply_format);
  m.firmware.watchdog_ms = fw.getInt("watchdog_ms", 1, 10000);
  m.firmware.zero_silent_ms = fw.getInt("zero_silent_ms", 0, 10000);
  m.firmware.zero_only_outside_motor_mode = fw.getBool("zero_only_outside_motor_mode");
  const ConfigNode ph = root.child("physics");
  MotorPhysicsConfig& p = m.physics;
  p.peak_torque_nm = ph.getDouble("peak_torque_nm", 0.01, 1000.0);
  if (p.peak_torque_nm > m.actuator.t_max_nm || -p.peak_torque_nm < m.actuator.t_min_nm)
    ph.fail("peak_torque_nm", "exceeds the torque range of the CAN protocol");
  p.rotor_inertia_kgm2 = ph.getDouble("rotor_inertia_kgm2", 0.0, 10.0);
  p.viscous_friction_nms = ph.getDouble("viscous_friction_nms", 0.0, 100.0);
  p.ambient_c = ph.getDouble("ambient_c", -40.0, 80.0);
  p.heating_c_per_nm2s = ph.getDouble("heating_c_per_nm2s", 0.0, 10.0);
  p.cooling_time_constant_s = ph.getDouble("cooling_time_constant_s", 0.1, 1e5);
  p.over_temperature_c = ph.getDouble("over_temperature_c", 0.0, 250.0);
  if (p.over_temperature_c <= p.ambient_c) ph.fail("over_temperature_c", "must be above ambient_c");
  p.bus_voltage_v = ph.getDouble("bus_voltage_v", 0.0, mit::kVoltageMaxV);
  root.finish();
  return m;
}

}  // namespace

MotorModel loadMotorModel(const std::string& path) { return parse(ConfigNode::loadFile(path)); }

MotorModel loadMotorModelFromString(const std::string& text, const std::string& source_name) {
  return parse(ConfigNode::loadString(text, source_name));
}

std::string motorModelPath(const std::string& dir, const std::string& model_name) {
  if (model_name.empty()) throw Error("motor model name is empty");
  std::string file;
  for (char c : model_name) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (!(std::isalnum(u) || c == '-' || c == '_'))
      throw Error("motor model name '" + model_name + "' may only hold letters, digits, '-' and '_'");
    file += static_cast<char>(std::tolower(u));
  }
  return dir + "/" + file + ".yaml";
}

MotorModel loadMotorModelByName(const std::string& dir, const std::string& name) {
  const std::string path = motorModelPath(dir, name);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    std::vector<std::string> known;
    for (const auto& e : std::filesystem::directory_iterator(dir, ec))
      if (e.path().extension() == ".yaml") known.push_back(e.path().stem().string());
    std::sort(known.begin(), known.end());
    std::string list;
    for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
    throw Error("unknown motor model '" + name + "': no " + path + " (models in " + dir + ": " +
                (list.empty() ? "none" : list) + ")");
  }
  return loadMotorModel(path);
}

void checkReplyLengthMatches(mit::ReplyFormat driver_reply, const std::string& driver_source, const MotorModel& motor,
                             const std::string& motor_source) {
  const int d = static_cast<int>(driver_reply), m = static_cast<int>(motor.firmware.reply_format);
  if (d != m)
    throw Error(driver_source + ": key 'reply_length': " + std::to_string(d) + " bytes, but the motor model " +
                motor_source + " has firmware.reply_length " + std::to_string(m) +
                " (the driver would reject every reply)");
}

}  // namespace locoman
