#pragma once
/// @file
/// What the mission controller's pieces read each tick, as plain values: the
/// base state, the leg joints, the arm angle, the object and door
/// observations, the locomotion status and the operator's flags
/// (ManipulationContext), and what is fixed once the controller is built
/// (ManipulationSetup). The controller gathers the context from its cycle
/// input in one place (MissionController::context); every function of this
/// folder takes the values it needs from these, never a CycleInput, so they
/// are tested on hand-built inputs (tests/unit/manipulation_*_test.cpp).

#include <array>
#include <cstdint>

#include "locoman/core/robot_state.hpp"
#include "locoman/core/types.hpp"
#include "locoman/locomotion/leg_controller.hpp"
#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/manipulation/mission_controller_config.hpp"
#include "locoman/mission/mission.hpp"
#include "locoman/mission/mission_state_machine.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/planner/door_kinematics.hpp"

namespace locoman {

/// The locomotion core's status, an explicit input of the mission (LocomotionCore::State).
struct LocomotionStatus {
  bool pose_reached = false;            ///< the walk-to-pose goal is reached and the base settled
  int consecutive_solver_failures = 0;  ///< MPC solves failed in a row
  double ground_z_m = 0.0;              ///< the ground height the core estimated
  /// The core's integrated path reference (xy, yaw): the body references' offsets are relative to it.
  Vec3 p_des_m = Vec3::Zero();
  double yaw_des_rad = 0.0;
};

struct ManipulationContext {
  std::uint64_t tick = 0;
  BaseStateEstimate base;
  LegJointArray leg_q_rad{};
  double arm_q_rad = 0.0;               ///< measured; the start pose's angle while the joint is unknown
  bool arm_joint_known = true;          ///< false: an arm driver without a valid joint reading yet
  bool arm_fault = false;
  Vec3 gripper_m = Vec3::Zero();        ///< gripper point at arm_q_rad from the base, world
  std::array<ObjectObservation, kMaxObservedObjects> objects{};
  DoorObservation door;
  LocomotionStatus locomotion;
  int planning_consecutive_failures = 0;  ///< planner / pose failures in a row (PlanningPipeline)
  bool operator_pause = false;
  bool operator_abort = false;
};

/// Fixed at construction. `model`, `legs`, `mission` and `loco` outlive it.
struct ManipulationSetup {
  const RobotModel& model;
  const LegController& legs;
  const Mission& mission;
  const LocomotionConfig& loco;
  MissionControllerConfig config;
  VariantPolicy policy;
  int horizon = 0;           ///< MPC steps
  double mpc_dt_s = 0.0;
  double tick_s = 0.0;
  DoorModelParams door_model;  ///< the door the controller believes (Mission::belief, planner model)
};

/// The mission's observation (mission_state_machine.hpp) from the context.
MissionObservation missionObservation(const ManipulationContext& ctx, const Mission& mission, bool gripper_closed);

/// The gripper point at arm angle `arm_q_rad` from the context's base.
Vec3 gripperAt(const RobotModel& model, const BaseStateEstimate& base, double arm_q_rad);

/// Valid index of a box of the mission (else false).
inline bool isBox(const Mission& mission, int index) {
  return index >= 0 && index < static_cast<int>(mission.belief.boxes.size());
}

/// The believed mass of the held object, else of the request's tracked one (0: none).
double heldMass(const Mission& mission, int held_object, const PhaseRequest& request);

/// The share of the held object's believed weight the controller plans and feeds forward at `tick`:
/// 1 while it holds the object, and in a release a smooth ramp (zero slope at both ends) from 1 at
/// the release's start (the place set the object down) to 0 after the release's open_ticks (the
/// least time the gripper opens: the object rests on the surface, the gripper lets go). So the
/// planned force, the MPC's manipulation force and the arm's feed-forward hand the weight over to
/// the surface without a step, and nothing of it is left when the mission ends.
double heldWeightFraction(const Mission& mission, const PhaseRequest& request, std::uint64_t tick);

/// True while the request's pose optimisation runs (PhaseRequest::pose_optimization_active: the arm
/// reaches, lifts, carries, places, turns the handle or pushes), not paused or stopped.
bool manipulating(const PhaseRequest& r);

}  // namespace locoman
