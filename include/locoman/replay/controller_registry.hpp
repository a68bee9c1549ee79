#pragma once
/// @file
/// Builds a controller from a log header (its controller kind, parameters
/// and config texts). The run commands build their controller through the
/// same function as `replay`, so a replay rebuilds exactly what ran.
///
/// Kinds in the runtime layer (addRuntimeControllers):
///  - "stand": files robot, stand, arm_driver;
///  - "walk": files robot, locomotion, mpc, arm_driver; parameter gait (optional);
///  - "mission": files mission, robot, locomotion, mpc, arm_driver, planner,
///    pose, mission_controller, phase_defaults, world (when the mission names
///    a world file); parameter controller (the variant). `run` writes them.
/// Kinds beside the core register themselves (hil: "arm-bench").

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "locoman/replay/run_log_writer.hpp"
#include "locoman/runtime/controller.hpp"

namespace locoman::replay {

/// A controller and whatever it refers to (robot model, configs).
struct BuiltController {
  std::shared_ptr<void> owned;                    ///< kept alive as long as the controller
  std::unique_ptr<Controller> controller;
  SnapshotableController* snapshotable = nullptr; ///< the same object, when it supports snapshots
  /// CycleOutput::phase names of this controller when they depend on its
  /// configs (a mission's phases); empty: the kind's.
  std::vector<std::string> phase_names;

  BuiltController() = default;
  BuiltController(BuiltController&&) = default;
  /// The old controller goes before what it refers to. (The default
  /// assignment replaces `owned` first: the old controller's destructor, which
  /// may finish a planning cycle in progress on its coroutine, then read a
  /// freed robot model; found by AddressSanitizer in a reverse-continue.)
  BuiltController& operator=(BuiltController&& other) noexcept {
    controller.reset();
    snapshotable = nullptr;
    owned = std::move(other.owned);
    controller = std::move(other.controller);
    snapshotable = other.snapshotable;
    phase_names = std::move(other.phase_names);
    return *this;
  }
  // Destruction is in reverse declaration order: the controller before `owned`.
};

struct ControllerKind {
  std::string name;
  std::function<BuiltController(const LogHeader&)> build;
  std::vector<std::string> phase_names;  ///< CycleOutput::phase values in order
  /// The phase's name, or its number when unknown.
  std::string phaseName(int phase) const;
  /// The phase number of `name`; -1 if unknown.
  int phaseNumber(const std::string& name) const;
};

class ControllerRegistry {
 public:
  void add(ControllerKind kind);
  /// Throws Error naming the known kinds if `name` is not one.
  const ControllerKind& get(const std::string& name) const;
  std::vector<std::string> names() const;

 private:
  std::vector<ControllerKind> kinds_;
};

/// Registers "stand", "walk" and "mission".
void addRuntimeControllers(ControllerRegistry& registry);

}  // namespace locoman::replay
