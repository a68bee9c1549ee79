#include "sim/scenario.hpp"

#include <cmath>

#include "locoman/config/robot_config.hpp"

namespace locoman::sim {

SimPlant::SimPlant(const ScenarioFiles& files) : model_(loadRobotConfig(files.robot)) {
  world_ = std::make_unique<World>(model_.config(), loadWorldConfig(files.world));
  const ActuatorConfig& actuator = model_.config().arm.actuator;
  arm_ = std::make_unique<CanArmPlant>(loadMotorModel(motorModelPath(files.motor_dir, actuator.model)), actuator,
                                       kStepSeconds);
  backend_ = std::make_unique<SimBackend>(*world_, *arm_);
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
