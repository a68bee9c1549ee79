#pragma once
/// @file
/// Typed configuration of the state estimator (config/controller/estimation.yaml):
/// which filter runs, the contact estimator's thresholds, each filter's noise
/// densities and the health checks (innovation gate, covariance bounds, IMU
/// limits). Loaded strictly: every error names file:line:key.

#include <cstdint>
#include <string>
#include <vector>

#include "locoman/config/config_node.hpp"
#include "locoman/core/enum_names.hpp"

namespace locoman {

/// The two filters (docs/estimation.md compares them).
enum class EstimatorFilter : std::int32_t {
  kInvariantEkf = 0,  ///< contact-aided invariant EKF with IMU biases (Hartley et al., IJRR 2020)
  kLinearKf = 1,      ///< Cheetah-Software's linear KF: position, velocity, four feet; attitude from the IMU
};
/// "invariant_ekf", "linear_kf" (core/enum_names.hpp).
EnumNames enumNames(EstimatorFilter);

/// Contact from the gait schedule and one force reading per foot.
struct ContactEstimatorConfig {
  bool use_foot_force = true;       ///< false: the schedule alone (no force sensors)
  double force_on_n = 30.0;         ///< hysteresis: a foot touches above this force ...
  double force_off_n = 15.0;        ///< ... and leaves below this one
  bool require_schedule = true;     ///< a foot counts only while the schedule has it in stance
  double phase_trust_window = 0.2;  ///< trust ramps over this fraction of stance at both ends
  double min_trust = 0.1;           ///< trust of a contact foot at the very ends of its stance
};

/// Parameters both filters use.
struct LegMeasurementConfig {
  double ground_height_m = 0.0;         ///< flat ground under the stance feet (world z)
  double lying_height_m = 0.1;          ///< lowest trunk-centre height at reset (trunk on the ground)
  double untrusted_noise_factor = 100.0;  ///< noise x (1 + (1 - trust) * this), as Cheetah-Software's "high suspect number"
};

/// Cheetah-Software's LinearKFPositionVelocityEstimator, noise as densities
/// (the defaults are its variances: Q = dt/20 x 0.02, dt x 9.8/20 x 0.02, dt x 0.002; R = 0.001, 0.1, 0.001).
struct LinearKfConfig {
  double position_process_sigma_m = 0.0316;     ///< per sqrt(s), trunk position random walk
  double accel_sigma_mps2 = 0.099;             ///< per sqrt(s), velocity random walk (IMU acceleration)
  double foot_process_sigma_m = 0.0447;         ///< per sqrt(s), stance foot random walk
  double leg_position_sigma_m = 0.0316;         ///< foot position relative to the trunk (kinematics)
  double leg_velocity_sigma_mps = 0.316;        ///< trunk velocity from a stance leg
  double foot_height_sigma_m = 0.0316;         ///< stance foot height = the ground
  double initial_position_sigma_m = 0.01;
  double initial_velocity_sigma_mps = 0.1;
};

/// Contact-aided invariant EKF (right-invariant error on SE_{2+4}(3) plus IMU biases).
struct InvariantEkfConfig {
  double gyro_noise_radps = 0.01;           ///< per sqrt(Hz)
  double accel_noise_mps2 = 0.1;            ///< per sqrt(Hz)
  double gyro_bias_walk_radps = 1e-4;       ///< per sqrt(s)
  double accel_bias_walk_mps2 = 1e-3;       ///< per sqrt(s)
  double contact_velocity_sigma_mps = 0.01; ///< per sqrt(Hz): a stance foot's slow drift
  double kinematics_sigma_m = 0.005;        ///< forward kinematics error (model, foot rolling)
  double encoder_sigma_rad = 0.002;         ///< joint angle noise mapped through the leg Jacobian
  bool foot_height_measurement = true;      ///< stance feet lie on flat ground (as the linear KF)
  double foot_height_sigma_m = 0.01;
  double initial_attitude_sigma_rad = 0.02;
  double initial_yaw_sigma_rad = 0.001;     ///< yaw is unobservable: start near-certain (it defines the frame)
  double initial_velocity_sigma_mps = 0.1;
  double initial_position_sigma_m = 0.01;
  double initial_gyro_bias_sigma_radps = 0.01;
  double initial_accel_bias_sigma_mps2 = 0.1;
};

/// Health: what makes a leg measurement rejected and the estimate invalid.
struct EstimatorHealthConfig {
  double gate_chi2 = 16.27;                 ///< Mahalanobis gate of one leg's 3-D measurement (chi^2, 3 dof, p = 0.001)
  double foot_velocity_sigma_mps = 0.1;     ///< scatter of a stance foot's measured ground velocity (the slip test)
  int max_rejected_ticks = 200;             ///< every contact leg rejected this many ticks in a row: diverged
  int max_imu_invalid_ticks = 50;           ///< IMU invalid or saturated this many ticks in a row: diverged
  double gyro_saturation_radps = 34.9;      ///< |component| at or above: saturated (2000 deg/s range)
  double accel_saturation_mps2 = 156.0;     ///< |component| at or above: saturated (16 g range)
  double max_position_sigma_m = 0.5;        ///< covariance bounds: any sigma above: diverged
  double max_velocity_sigma_mps = 0.5;
  double max_attitude_sigma_rad = 0.2;
  double max_dt_s = 0.02;                   ///< a longer step is clamped to this
};

struct EstimationConfig {
  EstimatorFilter filter = EstimatorFilter::kInvariantEkf;
  ContactEstimatorConfig contact;
  LegMeasurementConfig legs;
  LinearKfConfig linear_kf;
  InvariantEkfConfig invariant_ekf;
  EstimatorHealthConfig health;
};

/// Loads and validates an estimation file; errors name file, line and key.
EstimationConfig loadEstimationConfig(const std::string& path);
/// Same with `--set` overrides applied to the file's tree first (ConfigNode::loadFile).
EstimationConfig loadEstimationConfig(const std::string& path, const std::vector<ConfigOverride>& overrides);
/// Same from YAML text (tests); `source_name` stands in for the file name.
EstimationConfig loadEstimationConfigFromString(const std::string& text, const std::string& source_name);

}  // namespace locoman
