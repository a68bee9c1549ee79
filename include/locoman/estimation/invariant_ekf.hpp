#pragma once
/// @file
/// Contact-aided invariant EKF (Hartley, Ghaffari, Eustice, Grizzle, "Contact-
/// aided invariant extended Kalman filtering for robot state estimation",
/// IJRR 2020). The state X in SE_{2+4}(3) holds the trunk's rotation R,
/// velocity v and position p and the four contact points d_i (world), plus
/// the gyro and accelerometer biases; the error is right-invariant,
/// eta = X_hat X^-1 = exp(xi), with the biases' error b_hat - b beside it
/// ("imperfect" InEKF, the paper's section on IMU biases). Error order (27):
/// xi_R (0), xi_v (3), xi_p (6), xi_d_i (9 + 3 i), zeta_bg (21), zeta_ba (24).
///
/// Propagation: the IMU drives R, v, p; a contact point stays put (noise in
/// the body frame). Measurement: forward kinematics of a stance foot, which
/// in right-invariant form has the constant Jacobian H = [0 0 -I ... I ...].
/// The fixed-size treatment of contacts: a foot out of contact keeps its d_i
/// re-augmented every tick at p + R fk (its error then equals xi_p plus the
/// kinematics noise, the paper's augmentation), so the state never changes
/// size and the moment of touch-down needs nothing special.

#include <Eigen/Dense>
#include <array>

#include "locoman/core/field_visitor.hpp"
#include "locoman/estimation/estimation_config.hpp"
#include "locoman/estimation/filter_step.hpp"

namespace locoman {

constexpr int kInvariantEkfDim = 27;
using InvariantEkfCovariance = Eigen::Matrix<double, kInvariantEkfDim, kInvariantEkfDim>;

struct InvariantEkfState {
  Mat3 rotation = Mat3::Identity();  ///< body-to-world
  Vec3 velocity_mps = Vec3::Zero();
  Vec3 position_m = Vec3::Zero();
  std::array<Vec3, kNumLegs> contact_m{};  ///< contact points d_i, world
  Vec3 gyro_bias_radps = Vec3::Zero();
  Vec3 accel_bias_mps2 = Vec3::Zero();
  Vec3 omega_body_radps = Vec3::Zero();  ///< bias-corrected gyro of the last usable reading
  InvariantEkfCovariance P = InvariantEkfCovariance::Zero();
};
void visit(FieldVisitor& v, InvariantEkfState& s);

class InvariantEkf {
 public:
  InvariantEkf(const EstimationConfig& config, double gravity_mps2, double stance_foot_z_m);
  void reset(InvariantEkfState& s, const FilterStepInput& in, const Vec3& position_m) const;
  void update(InvariantEkfState& s, const FilterStepInput& in, LegGate& gate) const;
  FilterEstimate estimate(const InvariantEkfState& s) const;

 private:
  void propagate(InvariantEkfState& s, const FilterStepInput& in) const;
  /// d_i = p + R fk_i with the error of p plus the kinematics noise (the paper's augmentation).
  void augment(InvariantEkfState& s, int leg, const FilterStepInput& in) const;
  /// Flat ground: the height of each stance contact point used this tick is the ground's.
  void footHeightUpdate(InvariantEkfState& s, const FilterStepInput& in, const std::array<bool, kNumLegs>& used) const;
  /// Kinematics noise of a foot in the world frame.
  Mat3 kinematicsNoise(const InvariantEkfState& s, int leg, const FilterStepInput& in) const;
  /// X <- exp(delta) X, biases += their part (the correction of an update).
  static void retract(InvariantEkfState& s, const Eigen::Matrix<double, kInvariantEkfDim, 1>& delta);

  InvariantEkfConfig config_;
  LegMeasurementConfig legs_;
  double gate_chi2_;
  double foot_velocity_sigma_mps_;
  double gravity_mps2_;
  double stance_foot_z_m_;
};

}  // namespace locoman
