#include "sim/sim_backend.hpp"

#include <algorithm>
#include <cmath>

namespace locoman::sim {

double jointTorqueFromCommand(const JointCommand& c, double q, double qd, double limit) {
  const double tau = c.tau_ff_nm + c.kp_nm_per_rad * (c.q_des_rad - q) + c.kd_nms_per_rad * (c.qd_des_radps - qd);
  // A non-finite command must not poison the physics; the drive outputs nothing.
  if (!std::isfinite(tau)) return 0.0;
  return std::clamp(tau, -limit, limit);
}

// The world description's grasp point (default: the top-face centre), the one the mission targets.
Vec3 graspPointInBox(const BoxConfig& box) { return box.grasp_point_m; }

Vec3 graspPointWorld(const BoxConfig& box, const BodyState& state) {
  return graspPointWorld(box, state.position_m, state.orientation.toRotationMatrix());
}

SimBackend::SimBackend(World& world, ArmPlant& arm) : world_(world), arm_(arm) {}

bool SimBackend::read(std::uint64_t tick, CycleInput& in) {
  tick_ = tick;
  const Sensors& s = world_.sensors();
  // What the robot's sensors deliver. Ideal readings derived from the truth
  // (exact encoders, the noise-free IMU, each foot's normal contact force,
  // every object seen every tick): the sensor models replace them.
  in.tick = tick;
  in.q_rad = s.q_rad;
  in.qd_radps = s.qd_radps;
  in.tau_est_nm = s.tau_nm;
  in.imu = s.imu;
  in.imu.valid = true;
  for (int leg = 0; leg < kNumLegs; ++leg)
    in.foot_force_n[static_cast<std::size_t>(leg)] = std::max(0.0, s.foot_force_world_n[static_cast<std::size_t>(leg)].z());
  in.can_rx.clear();
  arm_.collectReplies(tick, in.can_rx);
  in.command = command_;
  in.gripper.holding = world_.attachTarget() != AttachTarget::kNone;
  if (sensor_model_) {
    readSensorFrame(tick, in);
    if (estimator_) estimator_->estimate(in);
    return true;
  }
  for (int i = 0; i < kMaxObservedObjects; ++i) {
    ObjectMeasurement& o = in.objects[static_cast<std::size_t>(i)];
    o = ObjectMeasurement{};
    if (i >= s.num_boxes) continue;
    const BoxSensor& b = s.boxes[static_cast<std::size_t>(i)];
    o.valid = true;
    o.source = ObservationSource::kGroundTruth;
    o.index = i;
    o.capture_tick = tick;
    o.position_m = b.state.position_m;
    o.orientation = b.state.orientation;
  }
  in.door = DoorMeasurement{};
  if (s.door.present) {
    in.door.valid = true;
    in.door.source = ObservationSource::kGroundTruth;
    in.door.capture_tick = tick;
    in.door.angle_rad = s.door.angle_rad;
    in.door.handle_angle_rad = s.door.handle_angle_rad;
  }
  if (estimator_) estimator_->estimate(in);
  return true;
}

void SimBackend::readSensorFrame(std::uint64_t tick, CycleInput& in) {
  // The sensor models' frame (noise, bias, quantisation, latency, perception) mapped into the record.
  sensor_model_->measure(world_.sensors(), tick, frame_);
  const SensorFrame& f = frame_;
  in.q_rad = f.q_rad;
  in.qd_radps = f.qd_radps;
  in.tau_est_nm = f.tau_est_nm;
  in.imu.orientation = f.imu_orientation;
  in.imu.gyro_radps = f.imu_gyro_radps;
  in.imu.accel_mps2 = f.imu_accel_mps2;
  in.imu.valid = f.imu_valid;
  in.imu.saturated = f.imu_saturated;
  in.foot_force_n = f.foot_force_n;
  in.gripper.holding = f.gripper_holding;
  const int boxes = std::min(world_.sensors().num_boxes, kMaxObservedObjects);
  for (int i = 0; i < kMaxObservedObjects; ++i) {
    ObjectMeasurement& o = in.objects[static_cast<std::size_t>(i)];
    o = ObjectMeasurement{};
    const BoxObservationMeasurement& m = f.boxes[static_cast<std::size_t>(i)];
    if (i >= boxes || !m.valid) continue;
    o.valid = true;
    o.source = ObservationSource::kPerception;
    o.index = i;
    o.capture_tick = m.capture_tick;
    o.position_m = m.position_m;
    o.orientation = m.orientation;
    o.sigma_position_m = m.position_sigma_m;
    o.sigma_angle_rad = m.angle_sigma_rad;
  }
  in.door = DoorMeasurement{};
  if (f.door.valid) {
    in.door.valid = true;
    in.door.source = ObservationSource::kPerception;
    in.door.capture_tick = f.door.capture_tick;
    in.door.angle_rad = f.door.angle_rad;
    in.door.handle_angle_rad = f.door.handle_angle_rad;
    in.door.sigma_angle_rad = f.door.angle_sigma_rad;
  }
}

void SimBackend::readTruth(SimTruth& t) {
  const Sensors& s = world_.sensors();
  t = SimTruth{};
  t.valid = true;
  t.base.position_m = s.base.position_m;
  t.base.rpy_rad = s.base_rpy_rad;
  t.base.velocity_mps = s.base.velocity_mps;
  t.base.omega_radps = s.base.omega_radps;
  t.base.valid = true;
  t.foot_contact = s.foot_contact;
  t.foot_force_world_n = s.foot_force_world_n;
  for (int i = 0; i < kMaxObservedObjects && i < s.num_boxes; ++i) {
    ObjectObservation& o = t.objects[static_cast<std::size_t>(i)];
    const BoxSensor& b = s.boxes[static_cast<std::size_t>(i)];
    o.valid = true;
    o.source = ObservationSource::kGroundTruth;
    o.index = i;
    o.position_m = b.state.position_m;
    o.orientation = b.state.orientation;
    o.velocity_mps = b.state.velocity_mps;
    o.omega_radps = b.state.omega_radps;
    o.attached = b.attached;
  }
  if (s.door.present) {
    t.door.valid = true;
    t.door.source = ObservationSource::kGroundTruth;
    t.door.angle_rad = s.door.angle_rad;
    t.door.rate_radps = s.door.velocity_radps;
    t.door.handle_angle_rad = s.door.handle_angle_rad;
    t.door.latched = s.door.latched;
    t.door.handle_attached = s.door.handle_attached;
    t.door_frame_contact_ticks = s.door.robot_frame_contact_ticks;
  }
}

void SimBackend::write(const CycleOutput& out) {
  const Sensors& s = world_.sensors();
  const Vec3 lim = world_.model().jointTorqueLimit();
  for (int i = 0; i < kNumLegJoints; ++i)
    tau_[i] = jointTorqueFromCommand(out.joints[i], s.q_rad[i], s.qd_radps[i], lim[i % 3]);
  world_.setLegTorques(tau_);
  arm_.onControllerFrames(tick_, out.can_tx);
  const double arm_tau = arm_.jointTorque(tick_, s.arm_q_rad, s.arm_qd_radps);
  world_.setArmTorque(std::isfinite(arm_tau) ? arm_tau : 0.0);
  applyGripper(out.gripper);
  world_.step();
}

void SimBackend::applyGripper(GripperCommand command) {
  if (command == GripperCommand::kOpen) {
    world_.release();
    return;
  }
  if (command != GripperCommand::kClose || world_.attachTarget() != AttachTarget::kNone) return;
  const Sensors& s = world_.sensors();
  const WorldConfig& wc = world_.worldConfig();
  int best = -1;
  double best_d = world_.robotConfig().gripper.grasp_distance_m;
  for (int i = 0; i < s.num_boxes; ++i) {
    const double d = (graspPointWorld(wc.boxes[i], s.boxes[i].state) - s.gripper_position_world_m).norm();
    if (d <= best_d) {
      best_d = d;
      best = i;
    }
  }
  if (best >= 0) {
    world_.attach(best);
  } else if (wc.door.enabled) {
    world_.attachHandle();
  }
}

}  // namespace locoman::sim
