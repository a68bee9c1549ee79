#include "locoman/runtime/estimation_stage.hpp"

#include <algorithm>
#include <climits>
#include <cstdint>

#include "locoman/core/error.hpp"

namespace locoman {

EstimationStage::EstimationStage(const RobotModel& model, double tick_s)
    : model_(model), tick_s_(tick_s), estimator_(EstimationConfig{}, model) {
  ObservationTrackerConfig c;
  c.tick_s = tick_s;
  c.grasp_distance_m = model.config().gripper.grasp_distance_m;
  tracker_ = ObservationTracker(c);
}

void EstimationStage::configureEstimator(const EstimationConfig& config, const Vec3& start_position_m) {
  estimator_ = StateEstimator(config, model_);
  start_position_m_ = start_position_m;
}

void EstimationStage::configureObservations(const ObservationTrackerConfig& config) {
  ObservationTrackerConfig c = config;
  c.tick_s = tick_s_;
  tracker_ = ObservationTracker(c);
}

void EstimationStage::update(const CycleInput& in, double arm_q_rad, const GaitScheduler* gait, EstimatedInput& out,
                             EstimationDiagnostics& d) {
  out.tick = in.tick;
  out.q_rad = in.q_rad;
  out.qd_radps = in.qd_radps;
  out.can_rx = in.can_rx;
  out.command = in.command;
  // The base state and the contacts from the sensors alone (IMU, encoders, foot forces, the schedule).
  EstimatorInput e;
  e.tick = in.tick;
  e.dt_s = tick_s_;
  e.imu_orientation = in.imu.orientation;
  e.gyro_radps = in.imu.gyro_radps;
  e.accel_mps2 = in.imu.accel_mps2;
  e.imu_valid = in.imu.valid && !in.imu.saturated;
  e.q_rad = in.q_rad;
  e.qd_radps = in.qd_radps;
  e.foot_force_n = in.foot_force_n;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const auto l = static_cast<std::size_t>(leg);
    e.scheduled_contact[l] = gait ? gait->inStance(leg) : true;
    e.stance_phase[l] = gait ? (gait->inStance(leg) ? gait->leg(leg).phase : 0.0) : 0.5;
  }
  if (!estimator_.state().initialised)
    estimator_.reset(e, start_position_m_);
  else
    estimator_.update(e);
  out.base = estimator_.estimate();
  out.foot_contact = estimator_.contact();

  BasePose pose;
  pose.position_m = out.base.position_m;
  pose.rpy_rad = out.base.rpy_rad;
  tracker_.update(in, out.base, arm_q_rad, model_.gripperPositionWorld(pose, arm_q_rad), out);

  d.position_m = out.base.position_m;
  d.rpy_rad = out.base.rpy_rad;
  d.velocity_mps = out.base.velocity_mps;
  d.omega_radps = out.base.omega_radps;
  d.valid = out.base.valid ? 1u : 0u;
  d.contact_mask = 0;
  for (int leg = 0; leg < kNumLegs; ++leg)
    if (out.foot_contact[static_cast<std::size_t>(leg)]) d.contact_mask |= 1u << leg;
  d.max_object_age_ticks = -1;
  for (const ObjectObservation& o : out.objects)
    if (o.valid) d.max_object_age_ticks = std::max(d.max_object_age_ticks, static_cast<std::int32_t>(std::min<std::uint64_t>(o.age_ticks, INT32_MAX)));
  d.door_age_ticks = out.door.valid ? static_cast<std::int32_t>(std::min<std::uint64_t>(out.door.age_ticks, INT32_MAX)) : -1;
  const std::int32_t held = tracker_.state().held;
  d.held = held >= 0 ? 1u : held == ObservationTracker::kHeldHandle ? 2u : 0u;
}

EstimationStage::State EstimationStage::saveState() const { return State{estimator_.state(), tracker_.state()}; }

void EstimationStage::restoreState(const State& s) {
  estimator_.setState(s.estimator);
  tracker_.setState(s.observations);
}

void EstimationStage::visitState(FieldVisitor& v) {
  v.beginGroup({"estimation"});
  EstimatorState es = estimator_.state();
  v.beginGroup({"estimator"});
  visit(v, es);
  v.endGroup();
  if (!v.failed()) estimator_.setState(es);
  tracker_.visitState(v);
  v.endGroup();
}

}  // namespace locoman
