#pragma once
/// @file
/// What the two filters share: one tick's prepared input (IMU checked, leg
/// kinematics computed, contact decided), the innovation gate's verdict per
/// leg and the estimate a filter reports.

#include <array>

#include "locoman/core/types.hpp"
#include "locoman/estimation/contact_estimator.hpp"

namespace locoman {

/// Forward kinematics of the four legs at this tick's encoders.
struct LegKinematics {
  std::array<Vec3, kNumLegs> foot_body_m{};            ///< foot centre, body frame
  std::array<Vec3, kNumLegs> foot_velocity_body_mps{};  ///< J(q) qd: foot velocity relative to the trunk, body frame
  std::array<Mat3, kNumLegs> jacobian{};                ///< d foot / d q, body frame
  std::array<Vec3, kNumLegs> calf_omega_body_radps{};   ///< the calf's (foot's) angular velocity, trunk's included, body frame
  double foot_radius_m = 0.0;
};

/// World velocity of a foot centre that rolls without slipping on flat
/// ground: omega_calf x (r e_z). A stance foot's centre is not at rest: with
/// the calf turning at ~1.4 rad/s in a 0.5 m/s trot, a 2.65 cm foot's centre
/// moves at ~0.04 m/s, which would read as a 7 % velocity error.
inline Vec3 rollingVelocity(const Mat3& R, const LegKinematics& legs, int leg) {
  return (R * legs.calf_omega_body_radps[leg]).cross(Vec3(0.0, 0.0, legs.foot_radius_m));
}

struct FilterStepInput {
  double dt_s = 0.001;
  Mat3 imu_rotation = Mat3::Identity();  ///< the IMU's attitude, body-to-world
  Vec3 gyro_radps = Vec3::Zero();
  Vec3 accel_mps2 = Vec3::Zero();
  bool imu_usable = true;                ///< valid, finite, not saturated
  LegKinematics legs;
  ContactState contact;
};

/// The innovation gate's verdict on each leg's measurement this tick.
struct LegGate {
  std::array<bool, kNumLegs> rejected{};      ///< a contact leg whose measurement failed the gate
  std::array<double, kNumLegs> mahalanobis{};  ///< squared Mahalanobis distance, the larger of the tests (0: not tested)
  bool all_failed = false;                     ///< every contact leg failed the gate
};

/// Fills `gate` from each contact leg's squared Mahalanobis distance: a leg
/// above `chi2` is rejected. When every contact leg fails, all are rejected
/// and all_failed is set: the prior disagrees with every foot, which the
/// health check turns into a fault if it lasts (health.max_rejected_ticks).
inline void decideGate(LegGate& gate, const ContactState& contact, const std::array<double, kNumLegs>& m, double chi2) {
  int in_contact = 0, failed = 0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    gate.mahalanobis[leg] = contact.contact[leg] ? m[leg] : 0.0;
    gate.rejected[leg] = contact.contact[leg] && !(m[leg] <= chi2);
    in_contact += contact.contact[leg] ? 1 : 0;
    failed += gate.rejected[leg] ? 1 : 0;
  }
  gate.all_failed = in_contact > 0 && failed == in_contact;
}

/// Slip velocity of a foot if the trunk moves at `v_world`: v + R (omega x fk +
/// J qd) less its rolling velocity; a stance foot's is zero unless it slips.
inline Vec3 footGroundVelocity(const Vec3& v_world, const Mat3& R, const Vec3& omega_body, const LegKinematics& legs,
                               int leg) {
  return v_world + R * (omega_body.cross(legs.foot_body_m[leg]) + legs.foot_velocity_body_mps[leg]) -
         rollingVelocity(R, legs, leg);
}

/// A filter's estimate and its uncertainty.
struct FilterEstimate {
  Mat3 rotation = Mat3::Identity();  ///< body-to-world
  Vec3 position_m = Vec3::Zero();
  Vec3 velocity_mps = Vec3::Zero();
  Vec3 omega_world_radps = Vec3::Zero();
  Vec3 position_sigma_m = Vec3::Zero();
  Vec3 velocity_sigma_mps = Vec3::Zero();
  Vec3 attitude_sigma_rad = Vec3::Zero();  ///< 0: attitude not estimated (taken from the IMU)
  Vec3 gyro_bias_radps = Vec3::Zero();
  Vec3 accel_bias_mps2 = Vec3::Zero();
};

}  // namespace locoman
