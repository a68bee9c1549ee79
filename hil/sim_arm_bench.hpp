#pragma once
/// @file
/// The arm bench in simulated time: the bench controller's frames go over the
/// virtual bus to the simulated motor (CanArmPlant), whose torque drives the
/// ODE arm rig (sim/arm_rig.hpp). A CycleLoop with SimArmBenchBackend runs it
/// like any other run, so its run log is written by the same RunLogWriter.

#include <memory>
#include <string>

#include "hil/arm_bench_replay.hpp"
#include "locoman/replay/run_log_writer.hpp"
#include "locoman/runtime/controller.hpp"
#include "sim/arm_rig.hpp"
#include "sim/can_arm_plant.hpp"

namespace locoman::hil {

/// read(t): the motor's replies to tick t - 1; write(out): the frames to the
/// motor, then one 1 ms step of the rig under the motor's torque.
class SimArmBenchBackend final : public IoBackend {
 public:
  SimArmBenchBackend(const MotorModel& motor, const sim::ArmRigConfig& rig);
  bool read(std::uint64_t tick, CycleInput& in) override;
  void write(const CycleOutput& out) override;
  sim::CanArmPlant& plant() { return plant_; }
  sim::ArmRig& rig() { return rig_; }

 private:
  sim::CanArmPlant plant_;
  sim::ArmRig rig_;
  std::uint64_t tick_ = 0;
};

struct SimArmBenchOptions {
  std::string motor = "config/arm/motors/ak10-9.yaml";
  std::string driver = "config/arm/driver.yaml";
  std::string trajectory = "config/arm/trajectory.yaml";
  std::string robot = "config/robot/aliengo.yaml";  ///< arm link geometry of the rig
  double payload_kg = 0.0;
  std::string run_log_path;  ///< empty: no run log
  std::string command_line;
};

struct SimArmBenchResult {
  bool succeeded = false;
  std::uint64_t ticks = 0;
  double rms_rad = 0.0;
  double final_q_rad = 0.0;
};

/// The header of a simulated bench run: controller "arm-bench", files motor,
/// arm_driver, trajectory (the controller's), robot (the rig's), parameter payload_kg.
replay::LogHeader simArmBenchHeader(const SimArmBenchOptions& options);
SimArmBenchResult runSimArmBench(const SimArmBenchOptions& options);

}  // namespace locoman::hil
