#include "sim/scenario.hpp"

#include <cmath>
#include <cstdio>

#include "locoman/arm/arm_driver.hpp"
#include "locoman/config/robot_config.hpp"
#include "locoman/core/error.hpp"

namespace locoman::sim {

SimPlant::SimPlant(const ScenarioFiles& files) : model_(loadRobotConfig(files.robot)) {
  world_ = std::make_unique<World>(model_.config(), loadWorldConfig(files.world));
  const ActuatorConfig& actuator = model_.config().arm.actuator;
  const std::string motor_path = motorModelPath(files.motor_dir, actuator.model);
  const MotorModel motor = loadMotorModel(motor_path);
  checkReplyLengthMatches(loadArmDriverConfig(files.arm_driver).reply_format, files.arm_driver, motor, motor_path);
  arm_ = std::make_unique<CanArmPlant>(motor, actuator, kStepSeconds);
  backend_ = std::make_unique<SimBackend>(*world_, *arm_);
}

PlantSnapshot SimPlant::snapshot() const {
  PlantSnapshot s;
  s.world = world_->snapshot();
  s.arm = arm_->saveState();
  s.command = backend_->operatorCommand();
  return s;
}

void SimPlant::restore(const PlantSnapshot& s) {
  // Arm first: it validates fully before changing anything; undo it if the world refuses.
  const CanArmPlant::State arm_before = arm_->saveState();
  arm_->restoreState(s.arm);
  try {
    world_->restore(s.world);
  } catch (...) {
    arm_->restoreState(arm_before);
    throw;
  }
  backend_->setOperatorCommand(s.command);
}

std::string SimPlant::stateHash() const {
  const std::vector<std::uint8_t> bytes = encodeSnapshot(world_->snapshot());
  std::uint64_t h = kFnvOffsetBasis;
  fnv1a64(h, bytes.data(), bytes.size());
  const std::uint64_t arm = arm_->stateHash();
  fnv1a64(h, &arm, sizeof arm);
  const OperatorCommand& cmd = backend_->operatorCommand();
  for (double v : {cmd.vx_mps, cmd.vy_mps, cmd.yaw_rate_radps, cmd.height_m})
    fnv1a64(h, &v, sizeof v);
  const std::uint8_t stop = cmd.stop ? 1 : 0;
  fnv1a64(h, &stop, 1);
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

void SimPlant::logCanTraffic(const std::string& path) {
  can_log_ = std::make_unique<CandumpWriter>(path, kCanLogInterface);
  // The arm's bus runs kBusTicksPerTick bus ticks per 1 ms simulator tick.
  can_logger_ = std::make_unique<CandumpBusLogger>(
      *can_log_, static_cast<std::uint64_t>(std::llround(kStepSeconds * 1e6)) / CanArmPlant::kBusTicksPerTick);
  arm_->bus().setObserver(can_logger_.get());
}

void SimPlant::closeCanLog() {
  if (!can_log_) return;
  arm_->bus().setObserver(nullptr);
  try {
    can_log_->flush();
  } catch (const Error& e) {
    throw RunFailure(e.what());
  }
  can_logger_.reset();
  can_log_.reset();
}

void MotionMetrics::onCycle(const CycleInput& in, const CycleOutput& out) {
  max_roll_ = std::max(max_roll_, std::abs(in.base.rpy_rad.x()));
  max_pitch_ = std::max(max_pitch_, std::abs(in.base.rpy_rad.y()));
  final_height_ = in.base.position_m.z();
  if (in.tick >= from_tick_)
    max_height_error_ = std::max(max_height_error_, std::abs(in.base.position_m.z() - target_m_));
  arm_faults_ |= out.diag.arm.fault_flags;
  mpc_failures_ = out.diag.mpc.failures;
}

}  // namespace locoman::sim
