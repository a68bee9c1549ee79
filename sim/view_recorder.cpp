#include "sim/view_recorder.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "locoman/arm/arm_driver.hpp"
#include "locoman/core/error.hpp"
#include "locoman/core/json_writer.hpp"
#include "locoman/core/rotation.hpp"
#include "sim/door_geometry.hpp"

namespace locoman::sim {
namespace {

constexpr std::uint32_t kHandleHeldBit = 1u << 31;
constexpr int kFormatVersion = 1;

// Display precision: 0.1 mm for positions, 1e-4 for angles and quaternions, 0.01 N for forces.
constexpr int kPositionDecimals = 4;
constexpr int kAngleDecimals = 4;
constexpr int kForceDecimals = 2;

// A number with at most `decimals` decimals, trailing zeros dropped; null when not finite.
void number(std::string& o, double v, int decimals) {
  if (!std::isfinite(v)) {
    o += "null";
    return;
  }
  char buf[48];
  int n = std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  if (n < 0 || n >= static_cast<int>(sizeof buf)) n = std::snprintf(buf, sizeof buf, "%.6e", v);  // too long for fixed
  else if (decimals > 0) {
    while (n > 0 && buf[n - 1] == '0') --n;
    if (n > 0 && buf[n - 1] == '.') --n;
  }
  if (n == 2 && buf[0] == '-' && buf[1] == '0') {  // "-0"
    buf[0] = '0';
    n = 1;
  }
  o.append(buf, static_cast<std::size_t>(n));
}

// Every string goes through the one JSON string writer (core/json_writer.hpp).
void jsonString(std::string& o, const std::string& s) { appendJsonString(o, s); }

void vec(std::string& o, const Vec3& v, int decimals) {
  o += '[';
  for (int i = 0; i < 3; ++i) {
    if (i) o += ',';
    number(o, v[i], decimals);
  }
  o += ']';
}

// Quaternion as [x, y, z, w] (the order of THREE.Quaternion.set).
void quat(std::string& o, const Quat& q) {
  o += '[';
  number(o, q.x(), kAngleDecimals);
  o += ',';
  number(o, q.y(), kAngleDecimals);
  o += ',';
  number(o, q.z(), kAngleDecimals);
  o += ',';
  number(o, q.w(), kAngleDecimals);
  o += ']';
}

void placedBox(std::string& o, const PlacedBox& b) {
  o += "{\"centre_m\":";
  vec(o, b.centre_m, kPositionDecimals);
  o += ",\"quat_xyzw\":";
  quat(o, Quat(b.rotation).normalized());
  o += ",\"size_m\":";
  vec(o, b.size_m, kPositionDecimals);
  o += '}';
}

}  // namespace

ViewRecorder::ViewRecorder(const World& world, ViewRecorderOptions options)
    : world_(world), options_(std::move(options)), mass_model_(world.model(), LegControlConfig{}) {
  if (options_.sample_every_ticks == 0) throw Error("view recorder: sample_every_ticks must be >= 1");
  if (!(options_.tick_s > 0.0)) throw Error("view recorder: tick_s must be positive");
}

void ViewRecorder::setPlan(const MpcInput* input, const MpcOutput* plan, int horizon, double dt_s) {
  if (horizon < 0 || horizon > kMpcMaxHorizon) throw Error("view recorder: plan horizon out of range");
  plan_input_ = input;
  plan_ = plan;
  plan_horizon_ = horizon;
  plan_dt_s_ = dt_s;
}

void ViewRecorder::setTrunkHeightReference(double height_m) {
  trunk_height_ref_m_ = height_m;
  has_trunk_height_ref_ = true;
}

void ViewRecorder::reserve(std::uint64_t ticks) {
  if (!samples_.empty()) throw Error("view recorder: reserve() after the run started");
  const std::uint64_t cap = options_.max_periodic_samples > 0 ? options_.max_periodic_samples : 1;
  if (ticks / options_.sample_every_ticks > cap) options_.sample_every_ticks = (ticks + cap - 1) / cap;
  // Room for the periodic samples and as many event samples again.
  samples_.reserve(static_cast<std::size_t>(2 * (ticks / options_.sample_every_ticks) + 16));
}

bool ViewRecorder::wantSample(const CycleInput& in, const CycleOutput& out, std::uint32_t attached_mask) const {
  if (!have_last_ || in.tick % options_.sample_every_ticks == 0 || out.diag.events != 0) return true;
  return out.phase != last_phase_ || out.diag.arm.state != last_arm_state_ ||
         out.diag.arm.fault_flags != last_arm_faults_ || out.diag.mpc.failures != last_mpc_failures_ ||
         attached_mask != last_attached_;
}

void ViewRecorder::onCycle(const CycleInput& in, const SimTruth& truth, const CycleOutput& out) {
  const Sensors& s = world_.sensors();
  std::uint32_t attached_mask = 0;
  for (int i = 0; i < s.num_boxes; ++i)
    if (s.boxes[i].attached) attached_mask |= 1u << i;
  if (s.door.handle_attached) attached_mask |= kHandleHeldBit;
  if (!wantSample(in, out, attached_mask)) {
    // Not a sample tick, but maybe the run's last: kept aside so view.json
    // ends with the final state, not up to a sample period before it.
    record(in, truth, out, attached_mask, tail_);
    has_tail_ = true;
    return;
  }
  have_last_ = true;
  has_tail_ = false;
  last_phase_ = out.phase;
  last_arm_state_ = out.diag.arm.state;
  last_arm_faults_ = out.diag.arm.fault_flags;
  last_mpc_failures_ = out.diag.mpc.failures;
  last_attached_ = attached_mask;
  samples_.emplace_back();
  record(in, truth, out, attached_mask, samples_.back());
}

void ViewRecorder::record(const CycleInput& in, const SimTruth& truth, const CycleOutput& out,
                          std::uint32_t attached_mask, Sample& x) const {
  const Sensors& s = world_.sensors();
  const RobotModel& model = world_.model();
  x = Sample();
  x.tick = in.tick;
  x.phase = out.phase;
  x.events = out.diag.events;
  x.base_p = s.base.position_m;
  x.base_q = s.base.orientation;
  x.rpy = s.base_rpy_rad;
  const Mat3 R = s.base.orientation.toRotationMatrix();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 q(s.q_rad[leg * 3], s.q_rad[leg * 3 + 1], s.q_rad[leg * 3 + 2]);
    const auto chain = model.legChainInBody(leg, q);
    for (int j = 0; j < 4; ++j) x.legs[leg * 4 + j] = x.base_p + R * chain[j];
    if (s.foot_contact[leg]) x.contact_mask |= 1u << leg;  // the world itself (truth)
    x.foot_force[leg] = s.foot_force_world_n[leg];
  }
  x.arm_hinge = x.base_p + R * model.armMount();
  x.gripper = x.base_p + R * model.gripperPositionInBody(s.arm_q_rad);
  x.com_z = (x.base_p + R * mass_model_.centerOfMassInBody(s.q_rad, s.arm_q_rad)).z();
  x.com_z_ref = NAN;
  x.pitch_ref = NAN;
  if (plan_ && plan_input_ && plan_->horizon > 0) {
    x.has_plan = true;
    x.plan_force = plan_->foot_force_world_n;
    x.plan_n = std::min(plan_->horizon, plan_horizon_);
    for (int k = 0; k < x.plan_n; ++k) x.plan_com[k] = plan_->predicted[k].position_m;
    x.com_z_ref = plan_input_->reference[0].position_m.z();
    x.pitch_ref = plan_input_->reference[0].rpy_rad.y();
    if (plan_input_->has_manipulation_force) x.fm = plan_input_->manipulation_force_world_n[0];
  }
  x.object_z = NAN;
  int object = -1;
  for (int i = 0; i < s.num_boxes; ++i) {
    x.box_p[i] = s.boxes[i].state.position_m;
    x.box_q[i] = s.boxes[i].state.orientation;
    if (s.boxes[i].attached && object < 0) object = i;
  }
  if (object < 0 && s.num_boxes > 0) object = 0;
  if (object >= 0) x.object_z = x.box_p[object].z();
  x.attached_mask = attached_mask;
  if (s.door.present) {
    const DoorConfig& d = world_.worldConfig().door;
    const PlacedBox panel = doorPanel(d, s.door.angle_rad);
    const PlacedBox lever = doorHandle(d, s.door.angle_rad, s.door.handle_angle_rad);
    x.door_p = panel.centre_m;
    x.door_q = Quat(panel.rotation).normalized();
    x.handle_p = lever.centre_m;
    x.handle_q = Quat(lever.rotation).normalized();
    x.door_angle = s.door.angle_rad;
    x.handle_angle = s.door.handle_angle_rad;
    x.latched = s.door.latched;
  }
  x.arm_q = out.diag.arm.q_rad;
  x.arm_tau = out.diag.arm.tau_nm;
  x.arm_q_sim = s.arm_q_rad;
  x.arm_tau_sim = s.arm_tau_nm;
  x.mpc_status = out.diag.mpc.last_status;
  x.mpc_solves = out.diag.mpc.solves;
  x.mpc_failures = out.diag.mpc.failures;
  x.arm_state = out.diag.arm.state;
  x.arm_faults = out.diag.arm.fault_flags;
  x.arm_replies_missed = out.diag.arm.replies_missed;
}

std::string ViewRecorder::json() const {
  const RobotConfig& rc = world_.robotConfig();
  const WorldConfig& wc = world_.worldConfig();
  const int nb = static_cast<int>(wc.boxes.size());
  std::string o;
  o.reserve(samples() * 1200 + 4096);
  o += "{\"format\":\"locoman-view\",\"version\":";
  o += std::to_string(kFormatVersion);
  o += ",\n\"scenario\":";
  jsonString(o, options_.scenario);
  o += ",\"tick_s\":";
  number(o, options_.tick_s, 9);
  o += ",\"sample_every_ticks\":" + std::to_string(options_.sample_every_ticks);
  const std::size_t count = samples();
  // The samples, then the run's last cycle if it was not one.
  auto sampleAt = [&](std::size_t i) -> const Sample& { return i < samples_.size() ? samples_[i] : tail_; };
  o += ",\"samples\":" + std::to_string(count);
  o += ",\n\"phase_names\":[";
  for (std::size_t i = 0; i < options_.phase_names.size(); ++i) {
    if (i) o += ',';
    jsonString(o, options_.phase_names[i]);
  }
  o += "],\"qp_status_names\":[";
  for (int i = 0; i <= static_cast<int>(QpStatus::kInvalidProblem); ++i) {
    if (i) o += ',';
    jsonString(o, qpStatusName(static_cast<QpStatus>(i)));
  }
  o += "],\"arm_state_names\":[";
  for (int i = 0; i <= static_cast<int>(ArmState::kFault); ++i) {
    if (i) o += ',';
    jsonString(o, to_string(static_cast<ArmState>(i)));
  }
  o += "],\"arm_fault_bits\":[\"comm_lost\",\"motor_error\",\"bus_off\"]";
  o += ",\n\"robot\":{\"name\":";
  jsonString(o, rc.name);
  o += ",\"trunk_size_m\":";
  vec(o, rc.trunk_size_m, kPositionDecimals);
  o += ",\"hip_link_m\":";
  number(o, rc.legs.hip_link_m, kPositionDecimals);
  o += ",\"thigh_length_m\":";
  number(o, rc.legs.thigh_length_m, kPositionDecimals);
  o += ",\"calf_length_m\":";
  number(o, rc.legs.calf_length_m, kPositionDecimals);
  o += ",\"foot_radius_m\":";
  number(o, rc.legs.foot_radius_m, kPositionDecimals);
  o += ",\"arm_link_length_m\":";
  number(o, rc.arm.link_length_m, kPositionDecimals);
  o += ",\"arm_link_radius_m\":";
  number(o, rc.arm.link_radius_m, kPositionDecimals);
  o += ",\"mass_kg\":";
  number(o, world_.model().totalMass(), 3);
  o += "},\n\"world\":";
  jsonString(o, wc.source);
  o += ",\"boxes\":[";
  for (int i = 0; i < nb; ++i) {
    if (i) o += ',';
    o += "{\"name\":";
    jsonString(o, wc.boxes[i].name);
    o += ",\"size_m\":";
    vec(o, wc.boxes[i].size_m, kPositionDecimals);
    o += ",\"mass_kg\":";
    number(o, wc.boxes[i].mass_kg, 3);
    o += '}';
  }
  o += "],\n\"door\":";
  if (wc.door.enabled) {
    const PlacedBox panel = doorPanel(wc.door, 0.0), lever = doorHandle(wc.door, 0.0, 0.0);
    o += "{\"panel_size_m\":";
    vec(o, panel.size_m, kPositionDecimals);
    o += ",\"handle_size_m\":";
    vec(o, lever.size_m, kPositionDecimals);
    o += ",\"hinge_position_m\":";
    vec(o, wc.door.hinge_position_m, kPositionDecimals);
    o += ",\"frame\":[";
    const auto frame = doorFrame(wc.door);
    for (std::size_t i = 0; i < frame.size(); ++i) {
      if (i) o += ',';
      placedBox(o, frame[i]);
    }
    o += "]}";
  } else {
    o += "null";
  }
  o += ",\n\"plan\":";
  if (plan_) {
    o += "{\"horizon\":" + std::to_string(plan_horizon_) + ",\"dt_s\":";
    number(o, plan_dt_s_, 6);
    o += '}';
  } else {
    o += "null";
  }
  o += ",\n\"series\":{";

  // One column: `name` with `width` values per sample produced by `put`.
  bool first_column = true;
  auto column = [&](const char* name, auto put) {
    o += first_column ? "\n\"" : ",\n\"";
    first_column = false;
    o += name;
    o += "\":[";
    for (std::size_t i = 0; i < count; ++i) {
      if (i) o += ',';
      put(sampleAt(i));
    }
    o += ']';
  };
  auto vec3s = [&](const Vec3* v, int n, int decimals) {
    std::string& out = o;
    for (int i = 0; i < n; ++i) {
      if (i) out += ',';
      for (int k = 0; k < 3; ++k) {
        if (k) out += ',';
        number(out, v[i][k], decimals);
      }
    }
  };
  auto quats = [&](const Quat* q, int n) {
    for (int i = 0; i < n; ++i) {
      if (i) o += ',';
      number(o, q[i].x(), kAngleDecimals);
      o += ',';
      number(o, q[i].y(), kAngleDecimals);
      o += ',';
      number(o, q[i].z(), kAngleDecimals);
      o += ',';
      number(o, q[i].w(), kAngleDecimals);
    }
  };
  auto integer = [&](std::int64_t v) { o += std::to_string(v); };
  const double dt = options_.tick_s;

  column("t_s", [&](const Sample& x) { number(o, static_cast<double>(x.tick) * dt, 3); });
  column("tick", [&](const Sample& x) { integer(static_cast<std::int64_t>(x.tick)); });
  column("phase", [&](const Sample& x) { integer(x.phase); });
  column("events", [&](const Sample& x) { integer(x.events); });
  column("base_p_m", [&](const Sample& x) { vec3s(&x.base_p, 1, kPositionDecimals); });
  column("base_q_xyzw", [&](const Sample& x) { quats(&x.base_q, 1); });
  column("rpy_rad", [&](const Sample& x) { vec3s(&x.rpy, 1, kAngleDecimals); });
  column("legs_m", [&](const Sample& x) { vec3s(x.legs.data(), kNumLegs * 4, kPositionDecimals); });
  column("arm_m", [&](const Sample& x) {
    vec3s(&x.arm_hinge, 1, kPositionDecimals);
    o += ',';
    vec3s(&x.gripper, 1, kPositionDecimals);
  });
  column("contact_mask", [&](const Sample& x) { integer(x.contact_mask); });
  column("foot_force_n", [&](const Sample& x) { vec3s(x.foot_force.data(), kNumLegs, kForceDecimals); });
  column("fm_n", [&](const Sample& x) { vec3s(&x.fm, 1, kForceDecimals); });
  column("com_z_m", [&](const Sample& x) { number(o, x.com_z, kPositionDecimals); });
  column("trunk_z_m", [&](const Sample& x) { number(o, x.base_p.z(), kPositionDecimals); });
  if (has_trunk_height_ref_)
    column("trunk_z_ref_m", [&](const Sample&) { number(o, trunk_height_ref_m_, kPositionDecimals); });
  if (plan_) {
    column("has_plan", [&](const Sample& x) { integer(x.has_plan ? 1 : 0); });
    column("plan_force_n", [&](const Sample& x) { vec3s(x.plan_force.data(), kNumLegs, kForceDecimals); });
    column("plan_com_m", [&](const Sample& x) {
      for (int k = 0; k < plan_horizon_; ++k) {
        if (k) o += ',';
        if (k < x.plan_n) {
          vec3s(&x.plan_com[k], 1, kPositionDecimals);
        } else {
          o += "null,null,null";
        }
      }
    });
    column("com_z_ref_m", [&](const Sample& x) { number(o, x.com_z_ref, kPositionDecimals); });
    column("pitch_ref_rad", [&](const Sample& x) { number(o, x.pitch_ref, kAngleDecimals); });
  }
  if (nb > 0) {
    column("box_p_m", [&](const Sample& x) { vec3s(x.box_p.data(), nb, kPositionDecimals); });
    column("box_q_xyzw", [&](const Sample& x) { quats(x.box_q.data(), nb); });
    column("object_z_m", [&](const Sample& x) { number(o, x.object_z, kPositionDecimals); });
  }
  column("attached_mask", [&](const Sample& x) { integer(x.attached_mask); });
  if (wc.door.enabled) {
    column("door_p_m", [&](const Sample& x) { vec3s(&x.door_p, 1, kPositionDecimals); });
    column("door_q_xyzw", [&](const Sample& x) { quats(&x.door_q, 1); });
    column("handle_p_m", [&](const Sample& x) { vec3s(&x.handle_p, 1, kPositionDecimals); });
    column("handle_q_xyzw", [&](const Sample& x) { quats(&x.handle_q, 1); });
    column("door_angle_rad", [&](const Sample& x) { number(o, x.door_angle, kAngleDecimals); });
    column("handle_angle_rad", [&](const Sample& x) { number(o, x.handle_angle, kAngleDecimals); });
    column("door_latched", [&](const Sample& x) { integer(x.latched ? 1 : 0); });
  }
  column("arm_q_rad", [&](const Sample& x) { number(o, x.arm_q, kAngleDecimals); });
  column("arm_tau_nm", [&](const Sample& x) { number(o, x.arm_tau, kForceDecimals); });
  column("arm_q_sim_rad", [&](const Sample& x) { number(o, x.arm_q_sim, kAngleDecimals); });
  column("arm_tau_sim_nm", [&](const Sample& x) { number(o, x.arm_tau_sim, kForceDecimals); });
  column("mpc_status", [&](const Sample& x) { integer(x.mpc_status); });
  column("mpc_solves", [&](const Sample& x) { integer(x.mpc_solves); });
  column("mpc_failures", [&](const Sample& x) { integer(x.mpc_failures); });
  column("arm_state", [&](const Sample& x) { integer(x.arm_state); });
  column("arm_fault_flags", [&](const Sample& x) { integer(x.arm_faults); });
  column("arm_replies_missed", [&](const Sample& x) { integer(x.arm_replies_missed); });
  o += "\n}}\n";
  return o;
}

void ViewRecorder::write(const std::string& path) const {
  std::ofstream f(path, std::ios::binary);
  if (!f) throw Error("cannot write " + path);
  f << json();
  if (!f) throw Error("error while writing " + path);
}

}  // namespace locoman::sim
