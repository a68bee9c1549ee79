#pragma once
/// @file
/// The arm bench built from a run-log header, the one way `locoman arm`, the
/// simulated bench and `locoman replay` build it: files "motor" (the motor
/// model: its firmware's reply length and silent period override the driver
/// file's), "arm_driver" and "trajectory" (checked against the motor's range).

#include <memory>

#include "hil/arm_bench_controller.hpp"
#include "locoman/arm/motor_model.hpp"
#include "locoman/replay/controller_registry.hpp"

namespace locoman::hil {

struct ArmBenchSetup {
  MotorModel motor;
  ArmDriverConfig driver;
  ArmTrajectory trajectory;
};

/// Throws Error (naming file:line:key) if a config does not load.
ArmBenchSetup armBenchSetupFromHeader(const replay::LogHeader& header);
std::unique_ptr<ArmBenchController> buildArmBench(const ArmBenchSetup& setup);

/// Registers the kind "arm-bench" (phases enable ... done).
void addArmBenchController(replay::ControllerRegistry& registry);

}  // namespace locoman::hil
