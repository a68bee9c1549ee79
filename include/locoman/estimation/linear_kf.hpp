#pragma once
/// @file
/// The linear Kalman filter of MIT Cheetah-Software
/// (LinearKFPositionVelocityEstimator), the reference point: state = trunk
/// position, trunk velocity and the four foot positions (world, 18 values);
/// the IMU's world acceleration drives the process; the measurements are each
/// leg's foot position relative to the trunk (p_foot - p_base), the trunk
/// velocity its kinematics implies, and the foot height (flat ground). A leg
/// of low trust (swing, touch-down, lift-off, rejected by the gate) has its
/// noise inflated by (1 + (1 - trust) k). The attitude is the IMU's own.

#include <Eigen/Dense>

#include "locoman/core/field_visitor.hpp"
#include "locoman/estimation/estimation_config.hpp"
#include "locoman/estimation/filter_step.hpp"

namespace locoman {

struct LinearKfState {
  Eigen::Matrix<double, 18, 1> x = Eigen::Matrix<double, 18, 1>::Zero();  ///< p, v, foot 0..3 (world)
  Eigen::Matrix<double, 18, 18> P = Eigen::Matrix<double, 18, 18>::Zero();
  Mat3 rotation = Mat3::Identity();  ///< the last usable IMU attitude
  Vec3 omega_body_radps = Vec3::Zero();  ///< the last usable gyro reading
};
void visit(FieldVisitor& v, LinearKfState& s);

class LinearKf {
 public:
  /// `gravity_mps2` from the robot model; `stance_foot_z_m`: the foot centre's height on the ground.
  LinearKf(const EstimationConfig& config, double gravity_mps2, double stance_foot_z_m);
  void reset(LinearKfState& s, const FilterStepInput& in, const Vec3& position_m) const;
  void update(LinearKfState& s, const FilterStepInput& in, LegGate& gate) const;
  FilterEstimate estimate(const LinearKfState& s) const;

 private:
  LinearKfConfig config_;
  LegMeasurementConfig legs_;
  double gate_chi2_;
  double foot_velocity_sigma_mps_;
  double gravity_mps2_;
  double stance_foot_z_m_;
};

}  // namespace locoman
