#include "sim/arm_rig.hpp"

#include <ode/ode.h>

#include <cmath>

#include "locoman/core/error.hpp"

namespace locoman::sim {

struct ArmRig::Ode {
  dWorldID world = nullptr;
  dBodyID link = nullptr;
  dJointID hinge = nullptr;
  ~Ode() {
    if (hinge) dJointDestroy(hinge);
    if (link) dBodyDestroy(link);
    if (world) dWorldDestroy(world);
  }
};

ArmRigConfig armRigConfigFromRobot(const RobotConfig& robot, double payload_kg, double rotor_inertia_kgm2) {
  ArmRigConfig c;
  c.link_length_m = robot.arm.link_length_m;
  c.link_mass_kg = robot.arm.link_mass_kg;
  c.link_radius_m = robot.arm.link_radius_m;
  c.joint_damping_nms = robot.arm.joint_damping_nms;
  c.gravity_mps2 = robot.gravity_mps2;
  c.payload_kg = payload_kg;
  c.rotor_inertia_kgm2 = rotor_inertia_kgm2;
  return c;
}

ArmRig::ArmRig(const ArmRigConfig& c) : config_(c), ode_(std::make_unique<Ode>()) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!positive(c.link_length_m) || !positive(c.link_mass_kg) || !positive(c.link_radius_m))
    throw Error("arm rig: link length, mass and radius must be positive");
  if (!nonneg(c.payload_kg) || c.payload_kg > 100.0) throw Error("arm rig: payload_kg must be in [0, 100]");
  if (!nonneg(c.joint_damping_nms) || !nonneg(c.rotor_inertia_kgm2) || !nonneg(c.gravity_mps2) ||
      !std::isfinite(c.initial_q_rad))
    throw Error("arm rig: damping, rotor inertia and gravity must be >= 0, the initial angle finite");
  dInitODE2(0);
  const double L = c.link_length_m, ml = c.link_mass_kg, mp = c.payload_kg;
  total_mass_kg_ = ml + mp;
  com_from_hinge_m_ = (ml * 0.5 * L + mp * L) / total_mass_kg_;
  const double cc = com_from_hinge_m_;
  // Pitch inertia about the combined CoM: rod about its centre, shifted; point payload; rotor.
  const double iyy = ml * L * L / 12.0 + ml * (0.5 * L - cc) * (0.5 * L - cc) + mp * (L - cc) * (L - cc) +
                     c.rotor_inertia_kgm2;
  const double iax = 0.5 * ml * c.link_radius_m * c.link_radius_m + 1e-6;  // about the rod axis
  hinge_inertia_ = iyy + total_mass_kg_ * cc * cc;

  ode_->world = dWorldCreate();
  dWorldSetGravity(ode_->world, 0, 0, -c.gravity_mps2);
  ode_->link = dBodyCreate(ode_->world);
  dMass m;
  dMassSetZero(&m);
  // Body frame: x along the link (hinge -> tip); the link is built at q = 0 and rotated.
  dMassSetParameters(&m, total_mass_kg_, 0, 0, 0, iax, iyy, iyy, 0, 0, 0);
  dBodySetMass(ode_->link, &m);
  // Rotation about +y by q takes +x towards -z (q > 0 lowers the tip).
  const double q0 = c.initial_q_rad;
  dMatrix3 R;
  dRFromAxisAndAngle(R, 0, 1, 0, q0);
  dBodySetRotation(ode_->link, R);
  dBodySetPosition(ode_->link, cc * std::cos(q0), 0, -cc * std::sin(q0));
  ode_->hinge = dJointCreateHinge(ode_->world, nullptr);
  dJointAttach(ode_->hinge, ode_->link, nullptr);
  dJointSetHingeAnchor(ode_->hinge, 0, 0, 0);
  dJointSetHingeAxis(ode_->hinge, 0, 1, 0);
}

ArmRig::~ArmRig() = default;

double ArmRig::q() const { return config_.initial_q_rad + dJointGetHingeAngle(ode_->hinge); }
double ArmRig::qd() const { return dJointGetHingeAngleRate(ode_->hinge); }

double ArmRig::gravityTorque(double q_rad) const {
  return total_mass_kg_ * config_.gravity_mps2 * com_from_hinge_m_ * std::cos(q_rad);
}

void ArmRig::step(double tau_nm, double dt_s) {
  if (!(dt_s > 0.0) || !std::isfinite(tau_nm)) throw Error("arm rig: step needs dt > 0 and a finite torque");
  dJointAddHingeTorque(ode_->hinge, tau_nm - config_.joint_damping_nms * qd());
  dWorldStep(ode_->world, dt_s);
}

}  // namespace locoman::sim
