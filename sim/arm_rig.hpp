#pragma once
/// @file
/// The arm bench rig for `locoman sim-motor`: its own small ODE world with
/// the arm link on one hinge fixed to the world (the full robot is not
/// needed). The hinge axis is the body y axis of the robot (pitch): q = 0
/// points the link forward (+x), q > 0 lowers it (REP-103, as on the robot);
/// gravity is -z. The link is a uniform rod (mass at mid-length) plus an
/// optional point payload at the tip; the motor's reflected rotor inertia is
/// added about the hinge. Stepped with dWorldStep (deterministic) at a fixed dt.

#include <memory>

#include "locoman/config/robot_config.hpp"

namespace locoman::sim {

struct ArmRigConfig {
  double link_length_m = 0.35;
  double link_mass_kg = 1.2;
  double link_radius_m = 0.025;
  double payload_kg = 0.0;           ///< point mass at the tip
  double joint_damping_nms = 0.1;    ///< viscous friction of the hinge bearing
  double rotor_inertia_kgm2 = 0.0;   ///< reflected motor inertia about the hinge
  double gravity_mps2 = 9.81;
  double initial_q_rad = 1.5707963267948966;  ///< hanging straight down, at rest
};

/// Rig geometry from the robot's arm (link, damping, gravity); payload and rotor inertia separate.
ArmRigConfig armRigConfigFromRobot(const RobotConfig& robot, double payload_kg, double rotor_inertia_kgm2);

class ArmRig {
 public:
  /// Throws Error on non-physical values.
  explicit ArmRig(const ArmRigConfig& config);
  ~ArmRig();
  ArmRig(const ArmRig&) = delete;
  ArmRig& operator=(const ArmRig&) = delete;

  /// Applies `tau_nm` (motor torque, + increases q) plus the hinge damping for one step of dt_s.
  void step(double tau_nm, double dt_s);
  double q() const;
  double qd() const;
  /// Gravity torque about the hinge at angle q (+ increases q): m g c cos(q).
  double gravityTorque(double q_rad) const;
  /// Moment of inertia about the hinge (link + payload + rotor).
  double hingeInertia() const { return hinge_inertia_; }
  const ArmRigConfig& config() const { return config_; }

 private:
  struct Ode;
  ArmRigConfig config_;
  std::unique_ptr<Ode> ode_;
  double com_from_hinge_m_ = 0.0;
  double total_mass_kg_ = 0.0;
  double hinge_inertia_ = 0.0;
};

}  // namespace locoman::sim
