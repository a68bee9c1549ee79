#pragma once
// Private to the planner layer: a task turned into the linear object model of
// eq:obj_dyn (per generalized coordinate: inertia, f_mu terms, exact ZOH),
// its reference over the horizon, the force maps j_{i,k}, the quasi-static
// force, the bounds and equality directions, and the grasp-point geometry.
// Shared by ObjectPlanner (the QP) and FixedForcePlanner (no QP).

#include <array>

#include "locoman/planner/object_planner.hpp"

namespace locoman {

struct DofModel {
  double inertia = 1.0;     ///< M_i (diagonal of A_m)
  double stiffness = 0.0;   ///< K_i
  double damping = 0.0;     ///< D_i
  double bias = 0.0;        ///< b_i (constant part of f_mu)
  bool frozen = false;      ///< held (latched door, released handle): x_{k+1} = x_k
  bool has_upper = false;   ///< q_i <= upper at every step
  double upper = 0.0;
  Eigen::Matrix2d ad = Eigen::Matrix2d::Identity();  ///< ZOH of [q, q_dot]
  Eigen::Vector2d bd = Eigen::Vector2d::Zero();      ///< ZOH input column (generalized force)
};

struct ObjectModel {
  ObjectModel(int horizon, double dt_s, double gravity_mps2, const DoorModelParams& door);

  /// Fills everything from `task`; `cfg` gives weights and bounds (nullptr:
  /// model and reference only, for the fixed force). Returns nullptr when the
  /// task is valid, else a static description of what is wrong.
  const char* setup(const ObjectTask& task, const PlannerConfig* cfg);

  /// Grasp point (gripper target) for coordinates q.
  Vec3 graspPosition(const std::array<double, kObjectMaxDofs>& q) const;

  int horizon = 0;
  double dt_s = 0.0;
  double gravity = 0.0;
  DoorModelParams door;
  ObjectTask task;  ///< copy of the latest task (fixed size)

  int ndof = 0;
  std::array<DofModel, kObjectMaxDofs> dof{};
  std::array<double, kObjectMaxDofs> q0{}, qd0{};
  std::array<std::array<double, kObjectMaxDofs>, kPlannerMaxHorizon> q_ref{}, qd_ref{};
  /// j_{i,k}: generalized force of coordinate i per unit world force at step k.
  std::array<std::array<Vec3, kObjectMaxDofs>, kPlannerMaxHorizon> jac{};
  std::array<Vec3, kPlannerMaxHorizon> f_qs{};   ///< quasi-static force on the object
  /// Per-step part of b (f_mu evaluated along the reference: the handle lever's weight).
  std::array<std::array<double, kObjectMaxDofs>, kPlannerMaxHorizon> bias_step{};
  PlannerTrackingWeights weights;
  Vec3 box_lo = Vec3::Zero(), box_hi = Vec3::Zero();
  bool has_direction_row = false;
  std::array<Vec3, kPlannerMaxHorizon> direction{};
  double direction_lo = 0.0, direction_hi = 0.0;
  int num_equalities = 0;
  std::array<std::array<Vec3, 2>, kPlannerMaxHorizon> equality{};

 private:
  const char* setupLift(const LiftTask& t, const PlannerConfig* cfg);
  const char* setupCarry(const CarryTask& t, const PlannerConfig* cfg);
  const char* setupDoor(const DoorTask& t, const PlannerConfig* cfg);
  Vec3 doorWidthDir(double theta) const;
  Vec3 doorNormal(double theta) const;
  Vec3 handleTip(double phi, double theta) const;
  Vec3 pushPoint(double theta) const;
  /// Torque of the lever's weight about the handle hinge (> 0 turns it).
  double handleGravityTorque(double phi, double theta) const;
  void discretize(DofModel& d) const;
};

}  // namespace locoman
