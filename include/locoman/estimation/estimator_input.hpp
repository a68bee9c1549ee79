#pragma once
/// @file
/// What the state estimator reads each tick (what an Aliengo delivers): the
/// IMU, the leg joint encoders, one force reading per foot, and the gait
/// scheduler's plan of the previous tick.

#include <array>
#include <cstdint>

#include "locoman/core/field_visitor.hpp"
#include "locoman/core/types.hpp"

namespace locoman {

struct EstimatorInput {
  std::uint64_t tick = 0;
  double dt_s = 0.001;                       ///< time since the previous update
  Quat imu_orientation = Quat::Identity();   ///< the IMU's own attitude estimate, body-to-world
  Vec3 gyro_radps = Vec3::Zero();            ///< body frame
  Vec3 accel_mps2 = Vec3::Zero();            ///< specific force, body frame
  bool imu_valid = true;
  LegJointArray q_rad{};                     ///< leg-major: FR hip, thigh, calf, FL ...
  LegJointArray qd_radps{};
  std::array<double, kNumLegs> foot_force_n{};      ///< one scalar reading per foot
  std::array<bool, kNumLegs> scheduled_contact{};   ///< gait scheduler, previous tick
  std::array<double, kNumLegs> stance_phase{};      ///< phase within stance in [0, 1) (0 in swing)
};

inline void visit(FieldVisitor& v, EstimatorInput& r) {
  v.field(FieldName{"tick"}, r.tick);
  v.field(FieldName{"dt_s"}, r.dt_s);
  visitQuat(v, "imu_orientation", r.imu_orientation);
  visitVec3(v, "gyro_radps", r.gyro_radps);
  visitVec3(v, "accel_mps2", r.accel_mps2);
  v.field(FieldName{"imu_valid"}, r.imu_valid);
  visitArray(v, "q_rad", r.q_rad);
  visitArray(v, "qd_radps", r.qd_radps);
  visitArray(v, "foot_force_n", r.foot_force_n);
  visitArray(v, "scheduled_contact", r.scheduled_contact);
  visitArray(v, "stance_phase", r.stance_phase);
}

/// A fixed-size Eigen matrix as "name[k]" fields, column-major k.
template <typename Derived>
void visitMatrix(FieldVisitor& v, const char* name, Eigen::MatrixBase<Derived>& m) {
  for (Eigen::Index k = 0; k < m.size(); ++k) v.field(FieldName{name, static_cast<int>(k)}, m.derived().data()[k]);
}

}  // namespace locoman
