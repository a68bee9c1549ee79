#pragma once
/// @file
/// ZYX Euler angles (roll phi about x, pitch theta about y, yaw psi about z;
/// R = Rz(psi) Ry(theta) Rx(phi)), rotation helpers and the Euler-rate maps.

#include "locoman/core/types.hpp"

namespace locoman {

/// Skew-symmetric matrix [v]x such that [v]x w = v x w.
Mat3 skew(const Vec3& v);

Mat3 rotX(double angle_rad);
Mat3 rotY(double angle_rad);
Mat3 rotZ(double angle_rad);

/// Body-to-world rotation from ZYX Euler angles [roll, pitch, yaw].
Mat3 rotationFromEuler(const Vec3& rpy);
/// ZYX Euler angles [roll, pitch, yaw] of a body-to-world rotation; pitch in [-pi/2, pi/2].
Vec3 eulerFromRotation(const Mat3& R);
Vec3 eulerFromQuaternion(const Quat& q);
Quat quaternionFromEuler(const Vec3& rpy);

/// World angular velocity from Euler rates: omega_world = E(rpy) * rpy_dot.
Mat3 eulerRateToWorldOmega(const Vec3& rpy);
/// Inverse map: rpy_dot = E(rpy)^-1 * omega_world (singular at pitch = +-pi/2).
Mat3 worldOmegaToEulerRate(const Vec3& rpy);

/// Wraps an angle to (-pi, pi].
double wrapAngle(double angle_rad);

}  // namespace locoman
