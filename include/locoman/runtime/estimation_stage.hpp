#pragma once
/// @file
/// The first stage of a controller's step: from the sensors of a CycleInput
/// to the EstimatedInput the goal logic reads (runtime/estimated_input.hpp):
/// the base state and the foot contacts (state and contact estimators), the
/// objects and the door with their ages (ObservationTracker). The state
/// estimator (estimation/state_estimator.hpp: invariant EKF or Cheetah-style
/// linear KF, config/controller/estimation.yaml) starts at the first tick
/// from the IMU and the legs, at the start position the controller is told
/// (a mission's robot_start; the origin otherwise). Deterministic,
/// allocation-free; its whole state is State (the controller's snapshots,
/// goto and --verify cover it).

#include "locoman/core/field_visitor.hpp"
#include "locoman/estimation/state_estimator.hpp"
#include "locoman/locomotion/gait_scheduler.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/runtime/estimated_input.hpp"
#include "locoman/runtime/estimation_diagnostics.hpp"
#include "locoman/runtime/observation_tracker.hpp"

namespace locoman {

class EstimationStage {
 public:
  struct State {
    EstimatorState estimator;
    ObservationTracker::State observations;
  };

  /// `model` must outlive the stage.
  EstimationStage(const RobotModel& model, double tick_s);

  /// The estimator's configuration and where the robot starts (x, y; z from
  /// the legs). Call before the first update (it restarts the estimator).
  void configureEstimator(const EstimationConfig& config, const Vec3& start_position_m);
  const StateEstimator& estimator() const { return estimator_; }
  /// The objects and door the mission tracks (default: none).
  void configureObservations(const ObservationTrackerConfig& config);
  const ObservationTrackerConfig& observationConfig() const { return tracker_.config(); }

  /// One tick. `arm_q_rad`: the arm angle the arm driver measured last (or
  /// the nominal one without a measurement), for the gripper's kinematics.
  /// `gait`: the controller's gait scheduler as of the previous tick (the
  /// contact schedule); null: every foot scheduled in stance (standing).
  void update(const CycleInput& in, double arm_q_rad, const GaitScheduler* gait, EstimatedInput& out,
              EstimationDiagnostics& diag);

  State saveState() const;
  void restoreState(const State& s);
  void visitState(FieldVisitor& v);

 private:
  const RobotModel& model_;
  double tick_s_;
  Vec3 start_position_m_ = Vec3::Zero();
  StateEstimator estimator_;
  ObservationTracker tracker_;
};

}  // namespace locoman
