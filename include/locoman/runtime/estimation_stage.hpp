#pragma once
/// @file
/// The first stage of a controller's step: from the sensors of a CycleInput
/// to the EstimatedInput the goal logic reads (runtime/estimated_input.hpp):
/// the base state and the foot contacts (state and contact estimators), the
/// objects and the door with their ages (ObservationTracker). Deterministic,
/// allocation-free; its whole state is State (the controller's snapshots,
/// goto and --verify cover it).

#include "locoman/core/field_visitor.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/runtime/estimated_input.hpp"
#include "locoman/runtime/estimation_diagnostics.hpp"
#include "locoman/runtime/observation_tracker.hpp"

namespace locoman {

class EstimationStage {
 public:
  struct State {
    ObservationTracker::State observations;
  };

  /// `model` must outlive the stage.
  EstimationStage(const RobotModel& model, double tick_s);

  /// The objects and door the mission tracks (default: none).
  void configureObservations(const ObservationTrackerConfig& config);
  const ObservationTrackerConfig& observationConfig() const { return tracker_.config(); }

  /// One tick. `arm_q_rad`: the arm angle the arm driver measured last (or
  /// the nominal one without a measurement), for the gripper's kinematics.
  void update(const CycleInput& in, double arm_q_rad, EstimatedInput& out, EstimationDiagnostics& diag);

  State saveState() const;
  void restoreState(const State& s);
  void visitState(FieldVisitor& v);

 private:
  const RobotModel& model_;
  double tick_s_;
  ObservationTracker tracker_;
};

}  // namespace locoman
