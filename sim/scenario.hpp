#pragma once
/// @file
/// What every simulated scenario shares: the files it loads, the plant
/// (ODE world + the arm's simulated motor behind the virtual CAN bus) and the
/// metrics observer. A scenario = a plant + a controller + a CycleLoop.

#include <memory>
#include <string>

#include "locoman/arm/motor_model.hpp"
#include "locoman/can/candump.hpp"
#include "locoman/can/candump_bus_logger.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/runtime/controller.hpp"
#include "sim/can_arm_plant.hpp"
#include "sim/sim_backend.hpp"
#include "sim/world.hpp"

namespace locoman::sim {

/// Files a simulated run reads (defaults are the shipped configs).
struct ScenarioFiles {
  std::string robot = "config/robot/aliengo.yaml";
  std::string world = "config/world/default.yaml";
  std::string arm_driver = "config/arm/driver.yaml";
  std::string motor_dir = "config/arm/motors";
};

/// The whole plant's state: restore() + continue is bit-identical to an
/// uninterrupted run (given the controller's state at the same tick, e.g. a
/// copy of a StandController).
struct PlantSnapshot {
  Snapshot world;              ///< ODE bodies, torques, contacts, ... (World::snapshot)
  CanArmPlant::State arm;      ///< virtual bus, simulated motor, plant counters
  OperatorCommand command;     ///< SimBackend::operatorCommand()
};

/// The simulated robot and world with the arm motor on the virtual CAN bus.
class SimPlant {
 public:
  explicit SimPlant(const ScenarioFiles& files);
  const RobotModel& model() const { return model_; }
  World& world() { return *world_; }
  CanArmPlant& arm() { return *arm_; }
  SimBackend& backend() { return *backend_; }

  /// Captures world, arm plant and the backend's operator command at a cycle
  /// boundary (between a write() and the next read()). The backend's other
  /// members (last tick, last leg torques) are rewritten by the next read() /
  /// write() before anything uses them, so they are not part of it. Allocates.
  PlantSnapshot snapshot() const;
  /// Restores a snapshot taken from a plant built from the same files; resume
  /// with a CycleLoop whose first_tick is snapshot.world.tick.
  void restore(const PlantSnapshot& snapshot);
  /// FNV-1a 64 over the world's snapshot bytes, the arm plant's state and the
  /// operator command, 16 hex digits (World::stateHash covers the world only).
  std::string stateHash() const;

  /// Writes every frame on the arm's virtual bus to a candump log at `path`
  /// (interface name kCanLogInterface, time stamps from the bus tick, so the
  /// same run writes the same bytes). Replay onto a real bus with
  /// `canplayer vcan0=simcan0 -I can.log`. Call before the run.
  void logCanTraffic(const std::string& path);
  static constexpr const char* kCanLogInterface = "simcan0";
  /// Flushes and closes the CAN log (before the output folder is committed);
  /// throws RunFailure if it could not be written. No-op without a log.
  void closeCanLog();

 private:
  RobotModel model_;
  std::unique_ptr<World> world_;
  std::unique_ptr<CanArmPlant> arm_;
  std::unique_ptr<SimBackend> backend_;
  std::unique_ptr<CandumpWriter> can_log_;
  std::unique_ptr<CandumpBusLogger> can_logger_;
};

/// Tracks attitude and height from the ground truth in the input records.
class MotionMetrics : public CycleObserver {
 public:
  /// Height error is tracked for ticks >= `track_from_tick` against `height_target_m`.
  MotionMetrics(std::uint64_t track_from_tick, double height_target_m)
      : from_tick_(track_from_tick), target_m_(height_target_m) {}
  void onCycle(const CycleInput& in, const CycleOutput& out) override;

  double maxAbsRoll() const { return max_roll_; }
  double maxAbsPitch() const { return max_pitch_; }
  double maxHeightError() const { return max_height_error_; }
  double finalHeight() const { return final_height_; }
  std::uint32_t armFaultFlags() const { return arm_faults_; }
  std::uint32_t mpcFailures() const { return mpc_failures_; }

 private:
  std::uint64_t from_tick_;
  double target_m_;
  double max_roll_ = 0.0, max_pitch_ = 0.0, max_height_error_ = 0.0, final_height_ = 0.0;
  std::uint32_t arm_faults_ = 0, mpc_failures_ = 0;
};

}  // namespace locoman::sim
