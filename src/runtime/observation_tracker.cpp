#include "locoman/runtime/observation_tracker.hpp"

#include <algorithm>
#include <cmath>

#include "locoman/core/rotation.hpp"

namespace locoman {

namespace {

/// The arm link's orientation in the world: the base's, turned by the arm
/// angle about the body y axis (the arm's one pitch joint, robot_model.hpp).
Mat3 armLinkRotation(const BaseStateEstimate& base, double arm_q_rad) {
  return rotationFromEuler(base.rpy_rad) * rotY(arm_q_rad);
}

}  // namespace

std::int32_t ObservationTracker::chooseHeld(const Vec3& gripper) const {
  std::int32_t best = -1;
  double best_d = config_.grasp_distance_m + config_.grasp_margin_m;
  for (int i = 0; i < config_.num_objects && i < kMaxObservedObjects; ++i) {
    const Object& o = state_.objects[static_cast<std::size_t>(i)];
    if (!o.seen) continue;
    const Vec3 g = o.position_m + o.orientation * config_.objects[static_cast<std::size_t>(i)].grasp_point_m;
    const double d = (g - gripper).norm();
    if (d <= best_d) {
      best_d = d;
      best = i;
    }
  }
  if (best < 0 && config_.door) return kHeldHandle;
  return best;
}

void ObservationTracker::update(const CycleInput& in, const BaseStateEstimate& base, double arm_q_rad,
                                const Vec3& gripper, EstimatedInput& out) {
  const double tick_s = config_.tick_s;
  const int n = std::min(config_.num_objects, kMaxObservedObjects);
  // Measurements first (a held object's are ignored below: its pose is the arm's).
  for (int i = 0; i < n; ++i) {
    const ObjectMeasurement& m = in.objects[static_cast<std::size_t>(i)];
    Object& o = state_.objects[static_cast<std::size_t>(i)];
    if (!m.valid || i == state_.held) continue;
    if (o.seen && m.capture_tick <= o.capture_tick) continue;  // not newer than what we have
    if (o.seen && o.source != ObservationSource::kKinematics)
      o.velocity_mps = (m.position_m - o.position_m) / (static_cast<double>(m.capture_tick - o.capture_tick) * tick_s);
    else
      o.velocity_mps = Vec3::Zero();
    o.seen = true;
    o.source = m.source;
    o.capture_tick = m.capture_tick;
    o.position_m = m.position_m;
    o.orientation = m.orientation;
  }
  // The gripper: what it closed on, and the grasp (relative pose) at that tick.
  const Mat3 R_link = armLinkRotation(base, arm_q_rad);
  if (in.gripper.holding && !state_.holding) {
    state_.held = chooseHeld(gripper);
    if (state_.held >= 0) {
      Object& o = state_.objects[static_cast<std::size_t>(state_.held)];
      o.grasp_offset_m = R_link.transpose() * (o.position_m - gripper);
      o.grasp_orientation = Quat(R_link.transpose() * o.orientation.toRotationMatrix());
    }
  } else if (!in.gripper.holding) {
    state_.held = -1;
  }
  state_.holding = in.gripper.holding;
  if (state_.held >= 0) {
    Object& o = state_.objects[static_cast<std::size_t>(state_.held)];
    const Vec3 p = gripper + R_link * o.grasp_offset_m;
    o.velocity_mps = o.capture_tick < in.tick
                         ? Vec3((p - o.position_m) / (static_cast<double>(in.tick - o.capture_tick) * tick_s))
                         : base.velocity_mps;
    o.position_m = p;
    o.orientation = Quat(R_link * o.grasp_orientation.toRotationMatrix()).normalized();
    o.source = ObservationSource::kKinematics;
    o.capture_tick = in.tick;
  }
  for (int i = 0; i < kMaxObservedObjects; ++i) {
    ObjectObservation& ob = out.objects[static_cast<std::size_t>(i)];
    const Object& o = state_.objects[static_cast<std::size_t>(i)];
    ob = ObjectObservation{};
    if (i >= n || !o.seen) continue;
    ob.valid = true;
    ob.source = o.source;
    ob.index = i;
    ob.position_m = o.position_m;
    ob.orientation = o.orientation;
    ob.velocity_mps = o.velocity_mps;
    ob.attached = i == state_.held;
    ob.age_ticks = in.tick >= o.capture_tick ? in.tick - o.capture_tick : 0;
  }
  // The door.
  Door& d = state_.door;
  if (in.door.valid && (!d.seen || in.door.capture_tick > d.capture_tick)) {
    d.rate_radps = d.seen ? (in.door.angle_rad - d.angle_rad) /
                                (static_cast<double>(in.door.capture_tick - d.capture_tick) * tick_s)
                          : 0.0;
    d.seen = true;
    d.source = in.door.source;
    d.capture_tick = in.door.capture_tick;
    d.angle_rad = in.door.angle_rad;
    d.handle_angle_rad = in.door.handle_angle_rad;
  }
  out.door = DoorObservation{};
  if (config_.door && d.seen) {
    out.door.valid = true;
    out.door.source = d.source;
    out.door.angle_rad = d.angle_rad;
    out.door.rate_radps = d.rate_radps;
    out.door.handle_angle_rad = d.handle_angle_rad;
    out.door.handle_attached = state_.held == kHeldHandle;
    out.door.age_ticks = in.tick >= d.capture_tick ? in.tick - d.capture_tick : 0;
  }
}

void ObservationTracker::visitState(FieldVisitor& v) {
  v.beginGroup({"observations"});
  for (int i = 0; i < kMaxObservedObjects; ++i) {
    Object& o = state_.objects[static_cast<std::size_t>(i)];
    v.beginGroup({"objects", i});
    v.field({"seen"}, o.seen);
    visitEnum(v, "source", o.source);
    v.field({"capture_tick"}, o.capture_tick);
    visitVec3(v, "position_m", o.position_m);
    visitQuat(v, "orientation", o.orientation);
    visitVec3(v, "velocity_mps", o.velocity_mps);
    visitVec3(v, "grasp_offset_m", o.grasp_offset_m);
    visitQuat(v, "grasp_orientation", o.grasp_orientation);
    v.endGroup();
  }
  v.beginGroup({"door"});
  v.field({"seen"}, state_.door.seen);
  visitEnum(v, "source", state_.door.source);
  v.field({"capture_tick"}, state_.door.capture_tick);
  v.field({"angle_rad"}, state_.door.angle_rad);
  v.field({"handle_angle_rad"}, state_.door.handle_angle_rad);
  v.field({"rate_radps"}, state_.door.rate_radps);
  v.endGroup();
  v.field({"holding"}, state_.holding);
  v.field({"held"}, state_.held);
  v.endGroup();
}

}  // namespace locoman
