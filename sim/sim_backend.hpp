#pragma once
/// @file
/// The simulation IO backend: turns the World's sensors into CycleInputs and
/// applies CycleOutputs to it. Leg joints get
///   tau = tau_ff + kp (q_des - q) + kd (qd_des - qd),
/// saturated at the configured torque limits (the joint-level PD runs here at
/// the 1 kHz step, as on the robot's motor drivers). The controller's CAN
/// frames go to the ArmPlant, which torques the arm joint and answers.
/// CycleInput = the robot's sensors: joint encoders and torques, the IMU,
/// foot forces (the normal component of each foot's contact force), the
/// gripper's holding state, object and door measurements (source
/// kGroundTruth, captured this tick; the first kMaxObservedObjects boxes of
/// the world; an ObservationEstimator may replace them). readTruth(): the
/// world's truth of the same tick (SimTruth), for observers only.
///
/// Gripper (CycleOutput::gripper, applied in write() before the world steps):
///  - kClose with nothing held: the box whose grasp point (graspPointInBox)
///    is nearest to the gripper point is attached with a fixed joint if it is
///    within robot.gripper.grasp_distance_m (World::attach); with no box in
///    reach, the door handle if the world's own check accepts it
///    (World::attachHandle); otherwise nothing (retried every tick while
///    close is commanded, as if the object came into the closing gripper);
///  - kOpen: releases whatever is held; kKeep: nothing.

#include <cstdint>

#include "locoman/runtime/controller.hpp"
#include "sim/arm_plant.hpp"
#include "sim/sensors/sensor_model.hpp"
#include "sim/world.hpp"

namespace locoman::sim {

class SimBackend final : public IoBackend {
 public:
  /// Neither is owned; both must outlive the backend.
  SimBackend(World& world, ArmPlant& arm);

  /// Fills `in` for `tick` from the world's current sensors and the arm
  /// plant's replies. Always true (the simulation does not end by itself).
  bool read(std::uint64_t tick, CycleInput& in) override;
  /// The world's truth at the last read() (base, contacts, foot forces, boxes, door).
  void readTruth(SimTruth& truth) override;
  /// Computes and applies the joint torques, passes out.can_tx to the arm
  /// plant, applies its torque, and steps the world 1 ms.
  void write(const CycleOutput& out) override;

  /// The sensor and perception models the readings pass through (not owned;
  /// null: ideal readings, the world's truth as it is).
  void setSensorModel(SensorModel* model) { sensor_model_ = model; }
  const SensorModel* sensorModel() const { return sensor_model_; }
  /// Replaces the object / door measurements (not owned; null: the world's).
  void setObservationEstimator(ObservationEstimator* estimator) { estimator_ = estimator; }

  /// Operator command copied into every CycleInput (default: all zero).
  void setOperatorCommand(const OperatorCommand& command) { command_ = command; }
  const OperatorCommand& operatorCommand() const { return command_; }

  World& world() { return world_; }
  const World& world() const { return world_; }
  ArmPlant& armPlant() { return arm_; }
  /// Tick of the last read() (the tick the next write() belongs to).
  std::uint64_t lastTick() const { return tick_; }
  /// Leg torques commanded in the last write(), after saturation.
  const LegJointArray& lastLegTorques() const { return tau_; }

 private:
  void applyGripper(GripperCommand command);
  void readSensorFrame(std::uint64_t tick, CycleInput& in);

  World& world_;
  ArmPlant& arm_;
  ObservationEstimator* estimator_ = nullptr;
  SensorModel* sensor_model_ = nullptr;
  SensorFrame frame_;  ///< the sensor models' output of the last read()
  OperatorCommand command_;
  std::uint64_t tick_ = 0;
  LegJointArray tau_{};
};

/// The grasp point of a box in its own frame: BoxConfig::grasp_point_m (the
/// world loader defaults it to the centre of the top face), as the mission uses.
Vec3 graspPointInBox(const BoxConfig& box);
/// The same point in the world for the box's current state.
Vec3 graspPointWorld(const BoxConfig& box, const BodyState& state);

/// Leg torque for one joint command at measured (q, qd): tau_ff + kp (q_des - q)
/// + kd (qd_des - qd), clamped to [-limit, limit]. Non-finite commands give 0.
double jointTorqueFromCommand(const JointCommand& cmd, double q_rad, double qd_radps, double limit_nm);

}  // namespace locoman::sim
