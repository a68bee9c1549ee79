#include "sim/sensors/sensor_model.hpp"

#include <algorithm>
#include <cmath>

#include "locoman/core/hash.hpp"
#include "locoman/core/tick.hpp"
#include "sim/door_geometry.hpp"

namespace locoman::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Stream numbers of the generators (one per sensor group).
enum Stream : std::uint64_t { kImuStream = 1, kJointStream = 2, kFootStream = 3, kPerceptionStream = 4 };

// x plus sigma times a fresh normal draw; exactly x when sigma is 0 (the draw still happens).
inline double noisy(double x, double sigma, Rng& rng) {
  const double n = rng.normal();
  return sigma == 0.0 ? x : x + sigma * n;
}

inline Vec3 noisy(const Vec3& x, double sigma, Rng& rng) {
  return Vec3(noisy(x.x(), sigma, rng), noisy(x.y(), sigma, rng), noisy(x.z(), sigma, rng));
}

// A rotation of `sigma` per axis (rotation vector, small angles) applied in the body frame of q.
Quat perturbed(const Quat& q, double sigma, Rng& rng) {
  const Vec3 v = noisy(Vec3::Zero(), sigma, rng);
  if (sigma == 0.0) return q;
  const double angle = v.norm();
  if (angle < 1e-300) return q;
  return (q * Quat(Eigen::AngleAxisd(angle, v / angle))).normalized();
}

// x + b, exactly x where b is 0 (keeps a -0.0 of the truth: the ideal profile is bit-exact).
inline Vec3 plusBias(const Vec3& x, const Vec3& b) {
  return Vec3(b.x() == 0.0 ? x.x() : x.x() + b.x(), b.y() == 0.0 ? x.y() : x.y() + b.y(),
              b.z() == 0.0 ? x.z() : x.z() + b.z());
}

inline double saturate(double x, double range) { return range > 0.0 ? std::clamp(x, -range, range) : x; }

inline Vec3 saturate(const Vec3& v, double range) {
  return Vec3(saturate(v.x(), range), saturate(v.y(), range), saturate(v.z(), range));
}

inline bool atRange(const Vec3& v, double range) { return range > 0.0 && v.cwiseAbs().maxCoeff() >= range; }

// Folds every visited scalar into an FNV-1a 64 hash (bools as one byte).
class HashVisitor final : public FieldVisitor {
 public:
  FieldHasher hasher;
  void field(FieldName, bool& x) override { hasher.flag(x); }
  void field(FieldName, std::uint8_t& x) override { hasher.u8(x); }
  void field(FieldName, std::int32_t& x) override { hasher.i64(x); }
  void field(FieldName, std::uint32_t& x) override { hasher.u64(x); }
  void field(FieldName, std::uint64_t& x) override { hasher.u64(x); }
  void field(FieldName, double& x) override { hasher.f64(x); }
  std::size_t listSize(FieldName, std::size_t size, std::size_t) override { return size; }
};

}  // namespace

void visit(FieldVisitor& v, ProprioceptiveSample& r) {
  visitQuat(v, "imu_orientation", r.imu_orientation);
  visitVec3(v, "imu_gyro_radps", r.imu_gyro_radps);
  visitVec3(v, "imu_accel_mps2", r.imu_accel_mps2);
  v.field({"imu_valid"}, r.imu_valid);
  v.field({"imu_saturated"}, r.imu_saturated);
  visitArray(v, "q_rad", r.q_rad);
  visitArray(v, "qd_radps", r.qd_radps);
  visitArray(v, "tau_est_nm", r.tau_est_nm);
  visitArray(v, "foot_force_n", r.foot_force_n);
  visitArray(v, "foot_contact", r.foot_contact);
  v.field({"gripper_holding"}, r.gripper_holding);
}

void visit(FieldVisitor& v, PerceptionCapture& r) {
  v.field({"tick"}, r.tick);
  visitStructArray(v, "boxes", r.boxes);
  visitStruct(v, "door", r.door);
}

void visit(FieldVisitor& v, SensorModelState& r) {
  visitStruct(v, "imu_rng", r.imu_rng);
  visitStruct(v, "joint_rng", r.joint_rng);
  visitStruct(v, "foot_rng", r.foot_rng);
  visitStruct(v, "perception_rng", r.perception_rng);
  visitVec3(v, "gyro_bias_radps", r.gyro_bias_radps);
  visitVec3(v, "accel_bias_mps2", r.accel_bias_mps2);
  v.field({"yaw_error_rad"}, r.yaw_error_rad);
  visitArray(v, "foot_bias_n", r.foot_bias_n);
  visitArray(v, "foot_threshold_n", r.foot_threshold_n);
  visitQuat(v, "held_orientation", r.held_orientation);
  visitVec3(v, "held_gyro_radps", r.held_gyro_radps);
  visitVec3(v, "held_accel_mps2", r.held_accel_mps2);
  v.field({"held_saturated"}, r.held_saturated);
  visitStructArray(v, "delay", r.delay);
  v.field({"samples"}, r.samples);
  visitStructArray(v, "pending", r.pending);
  field(v, {"pending_head"}, r.pending_head);
  field(v, {"pending_count"}, r.pending_count);
  visitStructArray(v, "delivered_boxes", r.delivered_boxes);
  visitStruct(v, "delivered_door", r.delivered_door);
  std::uint64_t last = static_cast<std::uint64_t>(r.last_capture_index);
  v.field({"last_capture_index"}, last);
  r.last_capture_index = static_cast<std::int64_t>(last);
  v.field({"burst_end_tick"}, r.burst_end_tick);
}

std::uint64_t SensorModel::stateHash() const {
  HashVisitor h;
  visit(h, asMutable(state_));
  return h.hasher.h;
}

SensorModel::SensorModel(const SensorProfile& profile, std::uint64_t seed, const DoorConfig& door)
    : profile_(profile), door_(door) {
  const double fs = 1.0 / kTickSeconds;
  // Discrete white noise of one-sided density N sampled at fs: sigma = N sqrt(fs);
  // a random walk of density K: each step adds K sqrt(dt) (docs/sensors.md).
  gyro_sigma_ = profile_.imu.gyro.noise_density * std::sqrt(fs);
  accel_sigma_ = profile_.imu.accel.noise_density * std::sqrt(fs);
  gyro_walk_sigma_ = profile_.imu.gyro.bias_random_walk * std::sqrt(kTickSeconds);
  accel_walk_sigma_ = profile_.imu.accel.bias_random_walk * std::sqrt(kTickSeconds);
  encoder_step_rad_ = profile_.joints.counts_per_rev > 0.0 ? 2.0 * kPi / profile_.joints.counts_per_rev : 0.0;
  cos_half_angle_ = profile_.perception.fov_half_angle_rad >= kPi ? -2.0 : std::cos(profile_.perception.fov_half_angle_rad);
  exact_contact_ = profile_.foot_force.contact_threshold_n == 0.0 && profile_.foot_force.contact_threshold_sigma_n == 0.0;

  state_.imu_rng = Rng::stream(seed, kImuStream);
  state_.joint_rng = Rng::stream(seed, kJointStream);
  state_.foot_rng = Rng::stream(seed, kFootStream);
  state_.perception_rng = Rng::stream(seed, kPerceptionStream);
  state_.gyro_bias_radps = noisy(Vec3::Zero(), profile_.imu.gyro.initial_bias_sigma, state_.imu_rng);
  state_.accel_bias_mps2 = noisy(Vec3::Zero(), profile_.imu.accel.initial_bias_sigma, state_.imu_rng);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    state_.foot_bias_n[leg] = noisy(profile_.foot_force.bias_n, profile_.foot_force.bias_sigma_n, state_.foot_rng);
    state_.foot_threshold_n[leg] = noisy(profile_.foot_force.contact_threshold_n,
                                         profile_.foot_force.contact_threshold_sigma_n, state_.foot_rng);
  }
}

void SensorModel::measureProprioception(const Sensors& truth, std::uint64_t tick, ProprioceptiveSample& s) {
  SensorModelState& st = state_;
  const ImuProfile& ip = profile_.imu;
  // IMU: the bias walks first, then this sample's white noise on top.
  st.gyro_bias_radps = noisy(st.gyro_bias_radps, gyro_walk_sigma_, st.imu_rng);
  st.accel_bias_mps2 = noisy(st.accel_bias_mps2, accel_walk_sigma_, st.imu_rng);
  const Vec3 gyro =
      saturate(noisy(plusBias(truth.imu.gyro_radps, st.gyro_bias_radps), gyro_sigma_, st.imu_rng), ip.gyro.range);
  const Vec3 accel =
      saturate(noisy(plusBias(truth.imu.accel_mps2, st.accel_bias_mps2), accel_sigma_, st.imu_rng), ip.accel.range);
  // The device's attitude: yaw drifts (no magnetometer), plus white error; the world z axis is REP-103 up.
  st.yaw_error_rad += ip.yaw_drift_radps * kTickSeconds;
  Quat orientation = perturbed(truth.imu.orientation, ip.orientation_noise_rad, st.imu_rng);
  if (st.yaw_error_rad != 0.0)
    orientation = (Quat(Eigen::AngleAxisd(st.yaw_error_rad, Vec3::UnitZ())) * orientation).normalized();
  if (profile_.faults.imu_dropout.active(tick)) {
    s.imu_valid = false;  // the driver repeats its last sample
  } else {
    s.imu_valid = true;
    st.held_orientation = orientation;
    st.held_gyro_radps = gyro;
    st.held_accel_mps2 = accel;
    st.held_saturated = atRange(gyro, ip.gyro.range) || atRange(accel, ip.accel.range);
  }
  s.imu_saturated = st.held_saturated;
  s.imu_orientation = st.held_orientation;
  s.imu_gyro_radps = st.held_gyro_radps;
  s.imu_accel_mps2 = st.held_accel_mps2;

  // Joints.
  const JointSensorProfile& jp = profile_.joints;
  for (int i = 0; i < kNumLegJoints; ++i) {
    s.q_rad[i] = encoder_step_rad_ > 0.0 ? std::round(truth.q_rad[i] / encoder_step_rad_) * encoder_step_rad_
                                         : truth.q_rad[i];
    s.qd_radps[i] = noisy(truth.qd_radps[i], jp.velocity_noise_radps, st.joint_rng);
    s.tau_est_nm[i] = noisy(jp.torque_scale == 1.0 ? truth.tau_nm[i] : jp.torque_scale * truth.tau_nm[i],
                            jp.torque_noise_nm, st.joint_rng);
  }

  // Feet: the sensor measures the contact force's normal (world z: the ground is level) component.
  const FootForceProfile& fp = profile_.foot_force;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const double f = truth.foot_force_world_n[leg].z();
    const double gained = fp.scale == 1.0 ? f : fp.scale * f;
    const double biased = st.foot_bias_n[leg] == 0.0 ? gained : gained + st.foot_bias_n[leg];
    s.foot_force_n[leg] = noisy(biased, fp.noise_n, st.foot_rng);
    s.foot_contact[leg] = exact_contact_ ? truth.foot_contact[leg] : s.foot_force_n[leg] > st.foot_threshold_n[leg];
  }

  bool holding = truth.door.handle_attached;
  for (int b = 0; b < truth.num_boxes && b < kMaxBoxes; ++b) holding = holding || truth.boxes[b].attached;
  s.gripper_holding = holding;
}

bool SensorModel::inView(const Sensors& truth, const Vec3& point_world_m) const {
  const Vec3 d = truth.base.orientation.conjugate() * (point_world_m - truth.base.position_m);
  const double dist = d.norm();
  if (dist > profile_.perception.range_m) return false;
  if (cos_half_angle_ < -1.0 || dist == 0.0) return true;
  return d.x() >= dist * cos_half_angle_;
}

void SensorModel::capturePerception(const Sensors& truth, std::uint64_t tick) {
  SensorModelState& st = state_;
  const PerceptionProfile& pp = profile_.perception;
  Rng& rng = st.perception_rng;
  // A burst of lost captures may start at any capture outside one.
  const bool burst_draw = rng.uniform() < pp.burst_probability;
  if (tick >= st.burst_end_tick && burst_draw && pp.burst_ticks > 0)
    st.burst_end_tick = tick + static_cast<std::uint64_t>(pp.burst_ticks);
  const bool lost = tick < st.burst_end_tick || profile_.faults.perception_lost.active(tick);
  const bool biased = profile_.faults.perception_bias.active(tick);

  if (st.pending_count == kMaxPendingCaptures) {  // cannot happen with a loaded profile; keep the newest
    st.pending_head = (st.pending_head + 1) % kMaxPendingCaptures;
    --st.pending_count;
  }
  PerceptionCapture& c = st.pending[(st.pending_head + st.pending_count) % kMaxPendingCaptures];
  ++st.pending_count;
  c.tick = tick;
  const int n = std::min(truth.num_boxes, kMaxBoxes);
  for (int b = 0; b < kMaxBoxes; ++b) {
    BoxObservationMeasurement& o = c.boxes[b];
    o = BoxObservationMeasurement{};
    if (b >= n) continue;
    const BoxSensor& box = truth.boxes[b];
    // Every draw of a box happens whether or not it is seen (the stream keeps its shape).
    const bool dropped = rng.uniform() < pp.dropout_probability;
    o.position_m = noisy(box.state.position_m, pp.position_sigma_m, rng);
    o.orientation = perturbed(box.state.orientation, pp.angle_sigma_rad, rng);
    if (biased) o.position_m += profile_.faults.perception_bias_m;
    const bool hidden = (pp.occlude_held && box.attached) || !inView(truth, box.state.position_m);
    o.valid = !lost && !dropped && !hidden;
    o.capture_tick = tick;
    o.position_sigma_m = pp.position_sigma_m;
    o.angle_sigma_rad = pp.angle_sigma_rad;
  }
  DoorObservationMeasurement& d = c.door;
  d = DoorObservationMeasurement{};
  const bool door_dropped = rng.uniform() < pp.dropout_probability;
  d.angle_rad = noisy(truth.door.angle_rad, pp.door_angle_sigma_rad, rng);
  d.rate_radps = noisy(truth.door.velocity_radps, pp.door_rate_sigma_radps, rng);
  d.handle_angle_rad = noisy(truth.door.handle_angle_rad, pp.door_angle_sigma_rad, rng);
  const bool door_seen = truth.door.present && door_.enabled && inView(truth, doorPanel(door_, truth.door.angle_rad).centre_m);
  d.valid = !lost && !door_dropped && door_seen;
  d.capture_tick = tick;
  d.angle_sigma_rad = pp.door_angle_sigma_rad;
}

void SensorModel::deliverPerception(std::uint64_t tick) {
  SensorModelState& st = state_;
  const auto latency = static_cast<std::uint64_t>(profile_.perception.latency_ticks);
  for (BoxObservationMeasurement& b : st.delivered_boxes) b.fresh = false;
  st.delivered_door.fresh = false;
  while (st.pending_count > 0) {
    const PerceptionCapture& c = st.pending[st.pending_head];
    if (c.tick + latency > tick) break;
    for (int b = 0; b < kMaxBoxes; ++b) {
      if (!c.boxes[b].valid) continue;
      st.delivered_boxes[b] = c.boxes[b];
      st.delivered_boxes[b].fresh = true;
    }
    if (c.door.valid) {
      st.delivered_door = c.door;
      st.delivered_door.fresh = true;
    }
    st.pending_head = (st.pending_head + 1) % kMaxPendingCaptures;
    --st.pending_count;
  }
}

void SensorModel::measure(const Sensors& truth, std::uint64_t tick, SensorFrame& out) {
  SensorModelState& st = state_;
  constexpr std::uint64_t kRing = kMaxSensorLatencyTicks + 1;
  measureProprioception(truth, tick, st.delay[st.samples % kRing]);
  ++st.samples;
  // The sample of `latency` ticks ago (the first one until there is such a sample).
  const std::uint64_t latency = std::min<std::uint64_t>(static_cast<std::uint64_t>(profile_.latency_ticks), st.samples - 1);
  const ProprioceptiveSample& s = st.delay[(st.samples - 1 - latency) % kRing];

  // A capture whenever floor(tick * rate * tick_s) moves on (every tick at 1 kHz).
  const auto index = static_cast<std::int64_t>(
      std::floor(static_cast<double>(tick) * profile_.perception.capture_rate_hz * kTickSeconds + 1e-9));
  if (index != st.last_capture_index) {
    st.last_capture_index = index;
    capturePerception(truth, tick);
  }
  deliverPerception(tick);

  out.tick = tick;
  out.imu_orientation = s.imu_orientation;
  out.imu_gyro_radps = s.imu_gyro_radps;
  out.imu_accel_mps2 = s.imu_accel_mps2;
  out.imu_valid = s.imu_valid;
  out.imu_saturated = s.imu_saturated;
  out.q_rad = s.q_rad;
  out.qd_radps = s.qd_radps;
  out.tau_est_nm = s.tau_est_nm;
  out.foot_force_n = s.foot_force_n;
  out.foot_contact = s.foot_contact;
  out.gripper_holding = s.gripper_holding;
  out.boxes = st.delivered_boxes;
  out.door = st.delivered_door;
}

}  // namespace locoman::sim
