#include "hil/arm_bench_replay.hpp"

#include <algorithm>

namespace locoman::hil {

ArmBenchSetup armBenchSetupFromHeader(const replay::LogHeader& h) {
  ArmBenchSetup s;
  const replay::LogConfigFile& m = h.file("motor");
  s.motor = loadMotorModelFromString(m.text, m.name());
  const replay::LogConfigFile& d = h.file("arm_driver");
  s.driver = loadArmDriverConfigFromString(d.text, d.name());
  // The driver's reply length must match the motor firmware's (a mismatch is bad input, never overridden).
  checkReplyLengthMatches(s.driver.reply_format, d.name(), s.motor, m.name());
  // The motor's silent period after set-zero is a lower bound for the driver's wait.
  s.driver.zero_silent_ticks = std::max(s.driver.zero_silent_ticks, s.motor.firmware.zero_silent_ms);
  const replay::LogConfigFile& t = h.file("trajectory");
  // Against the motor model's limits (position, velocity, kp / kd ranges), before any bus is opened.
  s.trajectory = loadArmTrajectoryFromString(t.text, t.name(), s.motor.actuator);
  return s;
}

std::unique_ptr<ArmBenchController> buildArmBench(const ArmBenchSetup& s) {
  return std::make_unique<ArmBenchController>(s.motor.actuator, s.driver, s.trajectory);
}

void addArmBenchController(replay::ControllerRegistry& registry) {
  replay::ControllerKind k;
  k.name = "arm-bench";
  k.build = [](const replay::LogHeader& h) {
    replay::BuiltController b;
    auto c = buildArmBench(armBenchSetupFromHeader(h));
    b.snapshotable = c.get();
    b.controller = std::move(c);
    return b;
  };
  for (int p = 0; p <= static_cast<int>(BenchPhase::kDone); ++p) k.phase_names.push_back(to_string(static_cast<BenchPhase>(p)));
  registry.add(std::move(k));
}

}  // namespace locoman::hil
