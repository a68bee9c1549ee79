#pragma once
/// @file
/// The controller's state estimator, the first stage of its step: contact
/// from the gait schedule and the foot forces (ContactEstimator), then the
/// selected filter (InvariantEkf or LinearKf), then the health checks that
/// make the estimate invalid: every contact leg failing the innovation gate
/// for too long, the IMU invalid or saturated for too long, a covariance
/// beyond its bound, a non-finite value. Invalid is latched until reset().
///
/// All mutable state is one copyable value (EstimatorState, with visit()),
/// so the controller's snapshots cover it; update() allocates nothing and
/// computes the same bits from the same inputs.

#include <array>
#include <cstdint>

#include "locoman/core/enum_names.hpp"
#include "locoman/core/field_visitor.hpp"
#include "locoman/core/robot_state.hpp"
#include "locoman/estimation/contact_estimator.hpp"
#include "locoman/estimation/estimation_config.hpp"
#include "locoman/estimation/estimator_input.hpp"
#include "locoman/estimation/invariant_ekf.hpp"
#include "locoman/estimation/linear_kf.hpp"

namespace locoman {

class RobotModel;

/// Why the estimate became invalid (the first reason, latched).
enum class EstimatorFault : std::int32_t {
  kNone = 0,
  kNotInitialised = 1,   ///< update() before any input
  kLegsRejected = 2,     ///< every contact leg failed the innovation gate for health.max_rejected_ticks
  kImuLost = 3,          ///< IMU invalid or saturated for health.max_imu_invalid_ticks
  kCovarianceBound = 4,  ///< a sigma beyond its health bound
  kNonFinite = 5,        ///< a NaN or infinity in the estimate
};
/// "none", "not_initialised", "legs_rejected", "imu_lost", "covariance_bound", "non_finite".
EnumNames enumNames(EstimatorFault);

struct EstimatorHealth {
  EstimatorFault fault = EstimatorFault::kNotInitialised;
  bool imu_usable = false;                      ///< this tick's IMU reading was used
  std::int32_t imu_invalid_ticks = 0;           ///< consecutive ticks without a usable IMU reading
  std::int32_t rejected_ticks = 0;              ///< consecutive ticks with every contact leg rejected
  std::uint64_t rejected_measurements = 0;      ///< leg measurements rejected since reset
  LegGate gate;                                 ///< this tick's verdicts
};

/// What the estimator reports after each update.
struct EstimatorOutput {
  BaseStateEstimate base;                       ///< valid = false once a fault is latched
  Vec3 position_sigma_m = Vec3::Zero();
  Vec3 velocity_sigma_mps = Vec3::Zero();
  Vec3 attitude_sigma_rad = Vec3::Zero();       ///< world axes; 0 for the linear KF (the IMU's attitude)
  Vec3 gyro_bias_radps = Vec3::Zero();          ///< 0 for the linear KF
  Vec3 accel_bias_mps2 = Vec3::Zero();
};

/// The estimator's whole mutable state.
struct EstimatorState {
  bool initialised = false;
  std::uint64_t tick = 0;                       ///< of the last update
  ContactState contact;
  LinearKfState linear_kf;
  InvariantEkfState invariant_ekf;
  EstimatorHealth health;
  EstimatorOutput output;
};

void visit(FieldVisitor& v, EstimatorHealth& h);
void visit(FieldVisitor& v, EstimatorOutput& o);
void visit(FieldVisitor& v, EstimatorState& s);

class StateEstimator {
 public:
  /// `model` must outlive the estimator (it gives the leg kinematics and gravity).
  StateEstimator(const EstimationConfig& config, const RobotModel& model);

  /// Starts from this input: attitude from the IMU, zero velocity, the trunk
  /// at `start_position_m` in x and y and, in z, at the height that puts the
  /// lowest foot on the ground (at least legs.lying_height_m: lying down).
  void reset(const EstimatorInput& in, const Vec3& start_position_m = Vec3::Zero());
  /// One tick; the first call without a reset() resets from its input.
  void update(const EstimatorInput& in);

  const EstimatorState& state() const { return state_; }
  /// For a snapshot's restore.
  void setState(const EstimatorState& s) { state_ = s; }
  const EstimatorOutput& output() const { return state_.output; }
  const BaseStateEstimate& estimate() const { return state_.output.base; }
  const std::array<bool, kNumLegs>& contact() const { return state_.contact.contact; }
  const EstimationConfig& config() const { return config_; }

 private:
  void prepare(const EstimatorInput& in, FilterStepInput& step) const;
  void report(const FilterEstimate& e);

  EstimationConfig config_;
  const RobotModel* model_;
  ContactEstimator contact_;
  LinearKf linear_kf_;
  InvariantEkf invariant_ekf_;
  EstimatorState state_;
};

}  // namespace locoman
