#include "locoman/estimation/state_estimator.hpp"

#include <algorithm>
#include <cmath>

#include "locoman/core/rotation.hpp"
#include "locoman/model/robot_model.hpp"

namespace locoman {
namespace {

constexpr const char* kFaultNames[] = {"none", "not_initialised", "legs_rejected", "imu_lost", "covariance_bound",
                                       "non_finite"};

double stanceFootZ(const EstimationConfig& c, const RobotModel& m) {
  return c.legs.ground_height_m + m.config().legs.foot_radius_m;
}

bool finite(const Vec3& x) { return x.allFinite(); }

}  // namespace

EnumNames enumNames(EstimatorFault) { return enumNamesOf<EstimatorFault::kNonFinite>(kFaultNames); }

void visit(FieldVisitor& v, EstimatorHealth& h) {
  visitEnum(v, "fault", h.fault);
  v.field(FieldName{"imu_usable"}, h.imu_usable);
  v.field(FieldName{"imu_invalid_ticks"}, h.imu_invalid_ticks);
  v.field(FieldName{"rejected_ticks"}, h.rejected_ticks);
  v.field(FieldName{"rejected_measurements"}, h.rejected_measurements);
  visitArray(v, "leg_rejected", h.gate.rejected);
  visitArray(v, "leg_mahalanobis", h.gate.mahalanobis);
  v.field(FieldName{"all_legs_failed"}, h.gate.all_failed);
}

void visit(FieldVisitor& v, EstimatorOutput& o) {
  v.beginGroup(FieldName{"base"});
  visitVec3(v, "position_m", o.base.position_m);
  visitVec3(v, "rpy_rad", o.base.rpy_rad);
  visitVec3(v, "velocity_mps", o.base.velocity_mps);
  visitVec3(v, "omega_radps", o.base.omega_radps);
  v.field(FieldName{"valid"}, o.base.valid);
  v.endGroup();
  visitVec3(v, "position_sigma_m", o.position_sigma_m);
  visitVec3(v, "velocity_sigma_mps", o.velocity_sigma_mps);
  visitVec3(v, "attitude_sigma_rad", o.attitude_sigma_rad);
  visitVec3(v, "gyro_bias_radps", o.gyro_bias_radps);
  visitVec3(v, "accel_bias_mps2", o.accel_bias_mps2);
}

void visit(FieldVisitor& v, EstimatorState& s) {
  v.field(FieldName{"initialised"}, s.initialised);
  v.field(FieldName{"tick"}, s.tick);
  visitStruct(v, "contact", s.contact);
  visitStruct(v, "linear_kf", s.linear_kf);
  visitStruct(v, "invariant_ekf", s.invariant_ekf);
  visitStruct(v, "health", s.health);
  visitStruct(v, "output", s.output);
}

StateEstimator::StateEstimator(const EstimationConfig& config, const RobotModel& model)
    : config_(config),
      model_(&model),
      contact_(config.contact),
      linear_kf_(config, model.gravity(), stanceFootZ(config, model)),
      invariant_ekf_(config, model.gravity(), stanceFootZ(config, model)) {}

void StateEstimator::prepare(const EstimatorInput& in, FilterStepInput& step) const {
  step.dt_s = std::clamp(std::isfinite(in.dt_s) ? in.dt_s : 0.0, 0.0, config_.health.max_dt_s);
  const EstimatorHealthConfig& h = config_.health;
  const bool finite_imu = finite(in.gyro_radps) && finite(in.accel_mps2) && in.imu_orientation.coeffs().allFinite() &&
                          in.imu_orientation.norm() > 0.5;
  step.imu_usable = in.imu_valid && finite_imu && in.gyro_radps.cwiseAbs().maxCoeff() < h.gyro_saturation_radps &&
                    in.accel_mps2.cwiseAbs().maxCoeff() < h.accel_saturation_mps2;
  if (finite_imu) step.imu_rotation = in.imu_orientation.normalized().toRotationMatrix();
  step.gyro_radps = in.gyro_radps;
  step.accel_mps2 = in.accel_mps2;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 q(in.q_rad[3 * leg], in.q_rad[3 * leg + 1], in.q_rad[3 * leg + 2]);
    const Vec3 qd(in.qd_radps[3 * leg], in.qd_radps[3 * leg + 1], in.qd_radps[3 * leg + 2]);
    step.legs.foot_body_m[leg] = model_->footPositionInBody(leg, q);
    step.legs.jacobian[leg] = model_->footJacobian(leg, q);
    step.legs.foot_velocity_body_mps[leg] = step.legs.jacobian[leg] * qd;
    // Hip about body x; thigh and calf about the hip-turned y axis.
    const Vec3 y_axis(0.0, std::cos(q[0]), std::sin(q[0]));
    step.legs.calf_omega_body_radps[leg] =
        (step.imu_usable ? in.gyro_radps : Vec3::Zero()) + Vec3(qd[0], 0.0, 0.0) + y_axis * (qd[1] + qd[2]);
  }
  step.legs.foot_radius_m = model_->config().legs.foot_radius_m;
}

void StateEstimator::reset(const EstimatorInput& in, const Vec3& start_position_m) {
  state_ = EstimatorState{};
  FilterStepInput step;
  prepare(in, step);
  if (!step.imu_usable && !in.imu_orientation.coeffs().allFinite()) step.imu_rotation.setIdentity();
  contact_.reset(state_.contact, in);
  step.contact = state_.contact;
  // The height that puts the lowest foot on the ground (feet never below it).
  const double foot_z = stanceFootZ(config_, *model_);
  double z = config_.legs.lying_height_m;
  for (int leg = 0; leg < kNumLegs; ++leg)
    z = std::max(z, foot_z - (step.imu_rotation * step.legs.foot_body_m[leg]).z());
  const Vec3 p0(start_position_m.x(), start_position_m.y(), z);
  linear_kf_.reset(state_.linear_kf, step, p0);
  invariant_ekf_.reset(state_.invariant_ekf, step, p0);
  state_.initialised = true;
  state_.tick = in.tick;
  state_.health.fault = EstimatorFault::kNone;
  state_.health.imu_usable = step.imu_usable;
  report(config_.filter == EstimatorFilter::kLinearKf ? linear_kf_.estimate(state_.linear_kf)
                                                      : invariant_ekf_.estimate(state_.invariant_ekf));
}

void StateEstimator::update(const EstimatorInput& in) {
  if (!state_.initialised) {
    reset(in);
    return;
  }
  FilterStepInput step;
  prepare(in, step);
  contact_.update(state_.contact, in);
  step.contact = state_.contact;
  EstimatorHealth& h = state_.health;
  // A non-finite encoder reading would poison the filter's state: not used, and a fault.
  bool legs_finite = true;
  for (int j = 0; j < kNumLegJoints; ++j)
    legs_finite = legs_finite && std::isfinite(in.q_rad[j]) && std::isfinite(in.qd_radps[j]);
  if (!legs_finite) {
    if (h.fault == EstimatorFault::kNone) h.fault = EstimatorFault::kNonFinite;
    state_.output.base.valid = false;
    state_.tick = in.tick;
    return;
  }
  h.imu_usable = step.imu_usable;
  h.imu_invalid_ticks = step.imu_usable ? 0 : h.imu_invalid_ticks + 1;
  FilterEstimate e;
  if (config_.filter == EstimatorFilter::kLinearKf) {
    linear_kf_.update(state_.linear_kf, step, h.gate);
    e = linear_kf_.estimate(state_.linear_kf);
  } else {
    invariant_ekf_.update(state_.invariant_ekf, step, h.gate);
    e = invariant_ekf_.estimate(state_.invariant_ekf);
  }
  for (int leg = 0; leg < kNumLegs; ++leg) h.rejected_measurements += h.gate.rejected[leg] ? 1u : 0u;
  h.rejected_ticks = h.gate.all_failed ? h.rejected_ticks + 1 : 0;
  state_.tick = in.tick;
  report(e);
}

void StateEstimator::report(const FilterEstimate& e) {
  EstimatorOutput& o = state_.output;
  EstimatorHealth& h = state_.health;
  const EstimatorHealthConfig& c = config_.health;
  o.base.position_m = e.position_m;
  o.base.rpy_rad = eulerFromRotation(e.rotation);
  o.base.velocity_mps = e.velocity_mps;
  o.base.omega_radps = e.omega_world_radps;
  o.position_sigma_m = e.position_sigma_m;
  o.velocity_sigma_mps = e.velocity_sigma_mps;
  o.attitude_sigma_rad = e.attitude_sigma_rad;
  o.gyro_bias_radps = e.gyro_bias_radps;
  o.accel_bias_mps2 = e.accel_bias_mps2;
  if (h.fault == EstimatorFault::kNone) {
    // Only observable quantities have bounds: horizontal position and yaw drift by design.
    if (!(e.position_m.allFinite() && e.velocity_mps.allFinite() && e.rotation.allFinite() &&
          e.omega_world_radps.allFinite() && e.position_sigma_m.allFinite() && e.velocity_sigma_mps.allFinite() &&
          e.attitude_sigma_rad.allFinite()))
      h.fault = EstimatorFault::kNonFinite;
    else if (!(e.position_sigma_m.z() <= c.max_position_sigma_m) ||
             !(e.velocity_sigma_mps.maxCoeff() <= c.max_velocity_sigma_mps) ||
             !(e.attitude_sigma_rad.head<2>().maxCoeff() <= c.max_attitude_sigma_rad))
      h.fault = EstimatorFault::kCovarianceBound;
    else if (h.rejected_ticks >= c.max_rejected_ticks)
      h.fault = EstimatorFault::kLegsRejected;
    else if (h.imu_invalid_ticks >= c.max_imu_invalid_ticks)
      h.fault = EstimatorFault::kImuLost;
  }
  o.base.valid = h.fault == EstimatorFault::kNone;
}

}  // namespace locoman
