#include "sim/world.hpp"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <type_traits>

#include "locoman/core/error.hpp"
#include "locoman/core/rotation.hpp"
#include "sim/door_geometry.hpp"

namespace locoman::sim {
namespace {

static_assert(sizeof(dReal) == sizeof(double), "locoman needs ODE built in double precision");

constexpr int kMaxContactsPerCall = 8;
constexpr double kStopMargin_rad = 0.01;       // ODE hinge stops must lie inside (-pi, pi)
constexpr double kLimitTolerance_rad = 1e-6;

std::once_flag g_ode_init;

void initOde() {
  std::call_once(g_ode_init, [] {
    if (!dInitODE2(0)) throw Error("sim: dInitODE2 failed");
  });
  // Per-thread ODE data; cheap when already allocated for this thread.
  if (!dAllocateODEDataForThread(dAllocateMaskAll)) throw Error("sim: dAllocateODEDataForThread failed");
}

void toOde(const Mat3& m, dMatrix3 r) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r[4 * i + j] = m(i, j);
    r[4 * i + 3] = 0.0;
  }
}

Mat3 fromOde(const dReal* r) {
  Mat3 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = r[4 * i + j];
  return m;
}

Vec3 vec(const dReal* v) { return Vec3(v[0], v[1], v[2]); }

Mat3 parallelAxis(double mass, const Vec3& d) {
  return mass * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
}

void setMass(dBodyID body, double mass, const Mat3& inertia) {
  dMass m;
  dMassSetZero(&m);
  dMassSetParameters(&m, mass, 0.0, 0.0, 0.0, inertia(0, 0), inertia(1, 1), inertia(2, 2), inertia(0, 1),
                     inertia(0, 2), inertia(1, 2));
  if (!dMassCheck(&m)) throw Error("sim: invalid mass/inertia for a body");
  dBodySetMass(body, &m);
}

void setPose(dBodyID body, const Vec3& p, const Mat3& R) {
  dMatrix3 r;
  toOde(R, r);
  dBodySetPosition(body, p.x(), p.y(), p.z());
  dBodySetRotation(body, r);
  dBodySetLinearVel(body, 0.0, 0.0, 0.0);
  dBodySetAngularVel(body, 0.0, 0.0, 0.0);
}

double clampStop(double v) { return std::clamp(v, -M_PI + kStopMargin_rad, M_PI - kStopMargin_rad); }

void fnv(std::uint64_t& h, const void* data, std::size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 1099511628211ULL;
  }
}

}  // namespace

/// ODE handles. Bodies are stored in creation order, which is also the
/// snapshot order.
struct World::Ode {
  dWorldID world = nullptr;
  dJointGroupID contact_group = nullptr;
  dGeomID ground = nullptr;
  std::vector<dBodyID> bodies;
  std::vector<dGeomID> geoms;  // every geom, for clean-up
  int trunk = -1;
  std::array<int, kNumLegJoints> leg_body{};
  int arm = -1;
  std::vector<int> box_body;
  int door = -1;
  int handle = -1;
  std::array<dJointID, kNumLegJoints> leg_joint{};
  dJointID arm_joint = nullptr;
  dJointID door_joint = nullptr;
  dJointID handle_joint = nullptr;
  dJointID attach_joint = nullptr;
  dGeomID trunk_geom = nullptr;
  dGeomID arm_geom = nullptr;
  std::array<dGeomID, kNumLegs> foot_geom{};
  std::vector<dGeomID> box_geom;
  dGeomID door_geom = nullptr;
  dGeomID handle_geom = nullptr;
  std::vector<dGeomID> frame_geom;
  /// Centre of mass of each leg body in its joint frame (hip, thigh, calf).
  std::array<Vec3, kJointsPerLeg> leg_com{};

  struct Pair {
    dGeomID a, b;
    double mu;
    int max_contacts;
    int foot;      // foot index if `a` is a foot, else -1
    int arm_box;   // box index if this is the arm-vs-box pair, else -1
    bool arm_handle;
    bool robot_frame;  // a robot part against the door frame
  };
  std::vector<Pair> pairs;
  std::vector<dJointFeedback> feedback;  // one per possible foot contact
  std::vector<int> feedback_foot;
  int feedback_used = 0;
  dContactGeom buffer[kMaxContactsPerCall];

  ~Ode() {
    if (contact_group) dJointGroupDestroy(contact_group);
    for (dGeomID g : geoms) dGeomDestroy(g);
    if (world) dWorldDestroy(world);  // destroys bodies and joints
  }
};

World::World(const RobotConfig& robot, const WorldConfig& world)
    : model_(robot), config_(world), ode_(std::make_unique<Ode>()) {
  initOde();
  if (static_cast<int>(config_.boxes.size()) > kMaxBoxes)
    throw Error("sim: at most " + std::to_string(kMaxBoxes) + " boxes are supported");
  const SolverConfig& s = config_.solver;
  ode_->world = dWorldCreate();
  dWorldSetGravity(ode_->world, 0.0, 0.0, -robot.gravity_mps2);
  dWorldSetERP(ode_->world, s.erp);
  dWorldSetCFM(ode_->world, s.cfm);
  dWorldSetQuickStepNumIterations(ode_->world, s.quick_step_iterations);
  dWorldSetQuickStepW(ode_->world, s.quick_step_sor_w);
  dWorldSetContactMaxCorrectingVel(ode_->world, config_.contact.max_correcting_vel_mps);
  dWorldSetContactSurfaceLayer(ode_->world, config_.contact.surface_layer_m);
  dWorldSetAutoDisableFlag(ode_->world, 0);
  ode_->contact_group = dJointGroupCreate(0);
  ode_->ground = dCreatePlane(nullptr, 0.0, 0.0, 1.0, 0.0);
  ode_->geoms.push_back(ode_->ground);
  rng_seed_ = s.seed;

  buildRobot();
  buildBoxes();
  buildDoor();
  buildContactPairs();
  latched_ = config_.door.enabled && config_.door.start_latched;
  const LegJointArray zero{};
  BasePose start;
  start.position_m = Vec3(0.0, 0.0, groundTouchHeight(zero));
  placeRobot(start, zero, 0.0);
  prev_base_velocity_ = Vec3::Zero();
  updateSensors();
}

World::~World() = default;

void World::buildRobot() {
  const LegConfig& L = model_.config().legs;
  const ArmConfig& A = model_.config().arm;
  Ode& o = *ode_;
  auto newBody = [&]() {
    o.bodies.push_back(dBodyCreate(o.world));
    return static_cast<int>(o.bodies.size()) - 1;
  };

  // Trunk, centred on the base frame.
  o.trunk = newBody();
  setMass(o.bodies[o.trunk], model_.config().trunk_mass_kg, model_.config().trunk_inertia_kgm2.asDiagonal());
  const Vec3& ts = model_.config().trunk_size_m;
  o.trunk_geom = dCreateBox(nullptr, ts.x(), ts.y(), ts.z());
  o.geoms.push_back(o.trunk_geom);
  dGeomSetBody(o.trunk_geom, o.bodies[o.trunk]);

  // Leg link centres of mass in their joint frames. The calf carries the foot mass.
  const double mc = L.calf.mass_kg, mf = L.foot_mass_kg;
  const Vec3 rc(0.0, 0.0, -0.5 * L.calf_length_m), rf(0.0, 0.0, -L.calf_length_m);
  const Vec3 calf_com = (mc * rc + mf * rf) / (mc + mf);
  const Mat3 calf_inertia = Mat3(L.calf.inertia_kgm2.asDiagonal()) + parallelAxis(mc, rc - calf_com) +
                            parallelAxis(mf, rf - calf_com);
  o.leg_com = {Vec3::Zero(), Vec3(0.0, 0.0, -0.5 * L.thigh_length_m), calf_com};
  const std::array<const LinkConfig*, 3> links = {&L.hip, &L.thigh, &L.calf};

  for (int leg = 0; leg < kNumLegs; ++leg) {
    for (int j = 0; j < kJointsPerLeg; ++j) {
      const int b = newBody();
      o.leg_body[leg * 3 + j] = b;
      const Mat3 inertia = j == 2 ? calf_inertia : Mat3(links[j]->inertia_kgm2.asDiagonal());
      setMass(o.bodies[b], j == 2 ? mc + mf : links[j]->mass_kg, inertia);
    }
    dGeomID foot = dCreateSphere(nullptr, L.foot_radius_m);
    o.geoms.push_back(foot);
    dGeomSetBody(foot, o.bodies[o.leg_body[leg * 3 + 2]]);
    const Vec3 off = rf - calf_com;
    dGeomSetOffsetPosition(foot, off.x(), off.y(), off.z());
    o.foot_geom[leg] = foot;
  }

  // Arm link: a solid cylinder along the link's x axis, centre at mid-link.
  o.arm = newBody();
  {
    const double m = A.link_mass_kg, r = A.link_radius_m, len = A.link_length_m;
    Mat3 I = Mat3::Zero();
    I(0, 0) = 0.5 * m * r * r;
    I(1, 1) = I(2, 2) = m * (3.0 * r * r + len * len) / 12.0;
    setMass(o.bodies[o.arm], m, I);
    const double cyl = std::max(len - 2.0 * r, 1e-3);
    o.arm_geom = dCreateCapsule(nullptr, r, cyl);
    o.geoms.push_back(o.arm_geom);
    dGeomSetBody(o.arm_geom, o.bodies[o.arm]);
    dMatrix3 rz_to_x;
    toOde(rotY(0.5 * M_PI), rz_to_x);  // capsules lie along local z
    dGeomSetOffsetRotation(o.arm_geom, rz_to_x);
  }

  // Place the bodies at the reference configuration (level trunk, q = 0)
  // and create the hinges there, so ODE's zero angle is RobotModel's q = 0.
  BasePose ref;
  ref.position_m = Vec3(0.0, 0.0, 1.0);
  const LegJointArray zero{};
  placeRobot(ref, zero, 0.0);
  const Vec3 axes[3] = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitY()};
  const Vec3 lo = model_.jointMin(), hi = model_.jointMax();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 hip = ref.position_m + model_.hipOffset(leg);
    const Vec3 thigh = hip + Vec3(0.0, legSideSign(leg) * L.hip_link_m, 0.0);
    const Vec3 knee = thigh + Vec3(0.0, 0.0, -L.thigh_length_m);
    const Vec3 anchors[3] = {hip, thigh, knee};
    for (int j = 0; j < kJointsPerLeg; ++j) {
      dJointID h = dJointCreateHinge(o.world, nullptr);
      const int child = o.leg_body[leg * 3 + j];
      const int parent = j == 0 ? o.trunk : o.leg_body[leg * 3 + j - 1];
      // body1 = child, body2 = parent: angle and torque act on the child.
      dJointAttach(h, o.bodies[child], o.bodies[parent]);
      dJointSetHingeAnchor(h, anchors[j].x(), anchors[j].y(), anchors[j].z());
      dJointSetHingeAxis(h, axes[j].x(), axes[j].y(), axes[j].z());
      dJointSetHingeParam(h, dParamLoStop, clampStop(lo[j]));
      dJointSetHingeParam(h, dParamHiStop, clampStop(hi[j]));
      o.leg_joint[leg * 3 + j] = h;
    }
  }
  {
    const Vec3 mount = ref.position_m + A.mount_m;
    dJointID h = dJointCreateHinge(o.world, nullptr);
    dJointAttach(h, o.bodies[o.arm], o.bodies[o.trunk]);
    dJointSetHingeAnchor(h, mount.x(), mount.y(), mount.z());
    dJointSetHingeAxis(h, 0.0, 1.0, 0.0);
    dJointSetHingeParam(h, dParamLoStop, clampStop(A.joint_min_rad));
    dJointSetHingeParam(h, dParamHiStop, clampStop(A.joint_max_rad));
    o.arm_joint = h;
  }
}

void World::buildBoxes() {
  Ode& o = *ode_;
  for (const BoxConfig& b : config_.boxes) {
    dBodyID body = dBodyCreate(o.world);
    o.bodies.push_back(body);
    o.box_body.push_back(static_cast<int>(o.bodies.size()) - 1);
    dMass m;
    dMassSetBoxTotal(&m, b.mass_kg, b.size_m.x(), b.size_m.y(), b.size_m.z());
    dBodySetMass(body, &m);
    setPose(body, b.position_m, rotationFromEuler(b.rpy_rad));
    dGeomID g = dCreateBox(nullptr, b.size_m.x(), b.size_m.y(), b.size_m.z());
    o.geoms.push_back(g);
    dGeomSetBody(g, body);
    o.box_geom.push_back(g);
  }
}

void World::buildDoor() {
  const DoorConfig& d = config_.door;
  if (!d.enabled) return;
  Ode& o = *ode_;
  // Door frame: u along the width (hinge -> free edge, closed), a up the
  // hinge axis, n = a x u the side the door opens toward (away from the robot).
  const Vec3 a = d.hinge_axis, n = a.cross(d.closed_direction);
  const Vec3 base = d.hinge_position_m;

  dBodyID door = dBodyCreate(o.world);
  o.bodies.push_back(door);
  o.door = static_cast<int>(o.bodies.size()) - 1;
  dMass m;
  dMassSetBoxTotal(&m, d.mass_kg, d.width_m, d.thickness_m, d.height_m);
  dBodySetMass(door, &m);
  const PlacedBox panel = doorPanel(d, 0.0);
  setPose(door, panel.centre_m, panel.rotation);
  o.door_geom = dCreateBox(nullptr, panel.size_m.x(), panel.size_m.y(), panel.size_m.z());
  o.geoms.push_back(o.door_geom);
  dGeomSetBody(o.door_geom, door);

  const DoorHandleConfig& h = d.handle;
  const Vec3 pivot = doorHandlePivot(d, 0.0);
  const PlacedBox lever = doorHandle(d, 0.0, 0.0);  // the lever points toward the hinge
  dBodyID handle = dBodyCreate(o.world);
  o.bodies.push_back(handle);
  o.handle = static_cast<int>(o.bodies.size()) - 1;
  dMassSetBoxTotal(&m, h.mass_kg, lever.size_m.x(), lever.size_m.y(), lever.size_m.z());
  dBodySetMass(handle, &m);
  setPose(handle, lever.centre_m, lever.rotation);
  o.handle_geom = dCreateBox(nullptr, lever.size_m.x(), lever.size_m.y(), lever.size_m.z());
  o.geoms.push_back(o.handle_geom);
  dGeomSetBody(o.handle_geom, handle);

  o.door_joint = dJointCreateHinge(o.world, nullptr);
  dJointAttach(o.door_joint, door, nullptr);
  dJointSetHingeAnchor(o.door_joint, base.x(), base.y(), base.z());
  dJointSetHingeAxis(o.door_joint, a.x(), a.y(), a.z());
  dJointSetHingeParam(o.door_joint, dParamLoStop, 0.0);
  dJointSetHingeParam(o.door_joint, dParamHiStop, d.open_limit_rad);
  // Dry friction as a zero-velocity motor with bounded torque: implicit and
  // exact (no chatter), unlike an explicit sign(velocity) torque.
  dJointSetHingeParam(o.door_joint, dParamVel, 0.0);
  dJointSetHingeParam(o.door_joint, dParamFMax, d.coulomb_friction_nm);

  // Handle hinge about -n (toward the robot): positive angle moves the lever tip down.
  o.handle_joint = dJointCreateHinge(o.world, nullptr);
  dJointAttach(o.handle_joint, handle, door);
  dJointSetHingeAnchor(o.handle_joint, pivot.x(), pivot.y(), pivot.z());
  dJointSetHingeAxis(o.handle_joint, -n.x(), -n.y(), -n.z());
  dJointSetHingeParam(o.handle_joint, dParamLoStop, h.min_rad);
  dJointSetHingeParam(o.handle_joint, dParamHiStop, h.max_rad);

  // Frame: two posts and a lintel, static geometry.
  for (const PlacedBox& p : doorFrame(d)) {
    dMatrix3 r;
    toOde(p.rotation, r);
    dGeomID g = dCreateBox(nullptr, p.size_m.x(), p.size_m.y(), p.size_m.z());
    o.geoms.push_back(g);
    dGeomSetPosition(g, p.centre_m.x(), p.centre_m.y(), p.centre_m.z());
    dGeomSetRotation(g, r);
    o.frame_geom.push_back(g);
  }
}

void World::buildContactPairs() {
  Ode& o = *ode_;
  const ContactConfig& c = config_.contact;
  const double mr = c.robot_friction, mg = c.ground_friction;
  const double md = config_.door.friction;
  const int mx = c.max_contacts_per_pair;
  const int nb = numBoxes();
  auto add = [&](dGeomID a, dGeomID b, double mu, int foot, int arm_box, bool arm_handle, bool robot_frame = false) {
    o.pairs.push_back({a, b, mu, mx, foot, arm_box, arm_handle, robot_frame});
  };
  // Robot parts against the environment, in a fixed order.
  auto robotPart = [&](dGeomID g, int foot, bool is_arm) {
    add(g, o.ground, std::min(mr, mg), foot, -1, false);
    for (int i = 0; i < nb; ++i) add(g, o.box_geom[i], std::min(mr, config_.boxes[i].friction), foot, is_arm ? i : -1, false);
    if (config_.door.enabled) {
      add(g, o.door_geom, std::min(mr, md), foot, -1, false);
      if (foot < 0) add(g, o.handle_geom, std::min(mr, md), foot, -1, is_arm);
      for (dGeomID fg : o.frame_geom) add(g, fg, std::min(mr, md), foot, -1, false, true);
    }
  };
  for (int leg = 0; leg < kNumLegs; ++leg) robotPart(o.foot_geom[leg], leg, false);
  robotPart(o.trunk_geom, -1, false);
  robotPart(o.arm_geom, -1, true);
  for (int i = 0; i < nb; ++i) {
    const double mb = config_.boxes[i].friction;
    add(o.box_geom[i], o.ground, std::min(mb, mg), -1, -1, false);
    for (int j = i + 1; j < nb; ++j) add(o.box_geom[i], o.box_geom[j], std::min(mb, config_.boxes[j].friction), -1, -1, false);
    if (config_.door.enabled) {
      add(o.box_geom[i], o.door_geom, std::min(mb, md), -1, -1, false);
      for (dGeomID fg : o.frame_geom) add(o.box_geom[i], fg, std::min(mb, md), -1, -1, false);
    }
  }
  int foot_slots = 0;
  for (const auto& p : o.pairs)
    if (p.foot >= 0) foot_slots += p.max_contacts;
  o.feedback.assign(foot_slots, dJointFeedback{});
  o.feedback_foot.assign(foot_slots, -1);
}

void World::placeRobot(const BasePose& base, const LegJointArray& q, double arm_q) {
  Ode& o = *ode_;
  const LegConfig& L = model_.config().legs;
  const Mat3 Rb = rotationFromEuler(base.rpy_rad);
  const Vec3& pb = base.position_m;
  setPose(o.bodies[o.trunk], pb, Rb);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 hip_o = pb + Rb * model_.hipOffset(leg);
    const Mat3 Rh = Rb * rotX(q[leg * 3 + 0]);
    const Vec3 thigh_o = hip_o + Rh * Vec3(0.0, legSideSign(leg) * L.hip_link_m, 0.0);
    const Mat3 Rt = Rh * rotY(q[leg * 3 + 1]);
    const Vec3 knee_o = thigh_o + Rt * Vec3(0.0, 0.0, -L.thigh_length_m);
    const Mat3 Rc = Rt * rotY(q[leg * 3 + 2]);
    setPose(o.bodies[o.leg_body[leg * 3 + 0]], hip_o + Rh * o.leg_com[0], Rh);
    setPose(o.bodies[o.leg_body[leg * 3 + 1]], thigh_o + Rt * o.leg_com[1], Rt);
    setPose(o.bodies[o.leg_body[leg * 3 + 2]], knee_o + Rc * o.leg_com[2], Rc);
  }
  const ArmConfig& A = model_.config().arm;
  const Mat3 Ra = Rb * rotY(arm_q);
  setPose(o.bodies[o.arm], pb + Rb * A.mount_m + Ra * Vec3(0.5 * A.link_length_m, 0.0, 0.0), Ra);
}

double World::groundTouchHeight(const LegJointArray& q) const {
  double lowest = 0.0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 qa(q[leg * 3], q[leg * 3 + 1], q[leg * 3 + 2]);
    lowest = std::min(lowest, model_.footPositionInBody(leg, qa).z());
  }
  return -lowest + model_.config().legs.foot_radius_m;
}

void World::setInitialPose(const BasePose& base, const LegJointArray& q, double arm_q) {
  const Vec3 lo = model_.jointMin(), hi = model_.jointMax();
  for (int i = 0; i < kNumLegJoints; ++i) {
    if (!std::isfinite(q[i]) || q[i] < lo[i % 3] - kLimitTolerance_rad || q[i] > hi[i % 3] + kLimitTolerance_rad)
      throw Error("sim: initial leg joint " + std::to_string(i) + " = " + std::to_string(q[i]) +
                  " rad is outside its limits");
  }
  const ArmConfig& A = model_.config().arm;
  if (!std::isfinite(arm_q) || arm_q < A.joint_min_rad - kLimitTolerance_rad ||
      arm_q > A.joint_max_rad + kLimitTolerance_rad)
    throw Error("sim: initial arm angle " + std::to_string(arm_q) + " rad is outside its limits");
  if (!base.position_m.allFinite() || !base.rpy_rad.allFinite()) throw Error("sim: initial base pose is not finite");
  release();
  placeRobot(base, q, arm_q);
  prev_base_velocity_ = Vec3::Zero();
  base_acceleration_ = Vec3::Zero();
  updateSensors();
}

void World::setLegTorques(const LegJointArray& tau) {
  const Vec3 lim = model_.jointTorqueLimit();
  for (int i = 0; i < kNumLegJoints; ++i) {
    if (!std::isfinite(tau[i])) throw Error("sim: leg torque " + std::to_string(i) + " is not finite");
    leg_tau_[i] = std::clamp(tau[i], -lim[i % 3], lim[i % 3]);
  }
}

void World::setArmTorque(double tau) {
  if (!std::isfinite(tau)) throw Error("sim: arm torque is not finite");
  const double lim = model_.config().arm.actuator.torque_limit_nm;
  arm_tau_ = std::clamp(tau, -lim, lim);
}

void World::applyExternalForce(const Vec3& f, int steps) { applyExternalWrench(f, Vec3::Zero(), steps); }

void World::applyExternalWrench(const Vec3& f, const Vec3& t, int steps) {
  if (!f.allFinite() || !t.allFinite() || steps < 0)
    throw Error("sim: external wrench must be finite with steps >= 0");
  external_force_ = f;
  external_torque_ = t;
  external_force_steps_ = steps;
}

void World::applyDoorTorque(double tau, int steps) {
  if (!config_.door.enabled) throw Error("sim: applyDoorTorque: this world has no door");
  if (!std::isfinite(tau) || steps < 0) throw Error("sim: door torque must be finite with steps >= 0");
  door_tau_ = tau;
  door_tau_steps_ = steps;
}

void World::applyHandleTorque(double tau, int steps) {
  if (!config_.door.enabled) throw Error("sim: applyHandleTorque: this world has no door");
  if (!std::isfinite(tau) || steps < 0) throw Error("sim: handle torque must be finite with steps >= 0");
  handle_tau_ = tau;
  handle_tau_steps_ = steps;
}

int World::boxIndex(const std::string& name) const {
  for (int i = 0; i < numBoxes(); ++i)
    if (config_.boxes[i].name == name) return i;
  throw Error("sim: no box named '" + name + "' in world " + config_.source);
}

bool World::gripperNear(int body_index, const Vec3& half) const {
  dBodyID b = ode_->bodies[body_index];
  const Vec3 p = vec(dBodyGetPosition(b));
  const Mat3 R = fromOde(dBodyGetRotation(b));
  const Vec3 local = R.transpose() * (sensors_.gripper_position_world_m - p);
  const Vec3 outside = (local.cwiseAbs() - half).cwiseMax(0.0);
  return outside.norm() <= config_.gripper.attach_max_distance_m;
}

void World::makeAttachment() {
  Ode& o = *ode_;
  const int target = attach_target_ == AttachTarget::kBox ? o.box_body[attach_box_] : o.handle;
  o.attach_joint = dJointCreateFixed(o.world, nullptr);
  dJointAttach(o.attach_joint, o.bodies[o.arm], o.bodies[target]);
  dJointSetFixed(o.attach_joint);
}

bool World::attach(int box_index) {
  if (box_index < 0 || box_index >= numBoxes())
    throw Error("sim: attach: box index " + std::to_string(box_index) + " out of range (world has " +
                std::to_string(numBoxes()) + " boxes)");
  if (attach_target_ != AttachTarget::kNone) return false;
  if (!gripperNear(ode_->box_body[box_index], 0.5 * config_.boxes[box_index].size_m)) return false;
  attach_target_ = AttachTarget::kBox;
  attach_box_ = box_index;
  attach_arm_pose_ = recordBody(ode_->arm);
  attach_target_pose_ = recordBody(ode_->box_body[box_index]);
  makeAttachment();
  updateSensors();
  return true;
}

bool World::attachHandle() {
  if (!config_.door.enabled) throw Error("sim: attachHandle: this world has no door");
  if (attach_target_ != AttachTarget::kNone) return false;
  const Vec3 half(0.5 * config_.door.handle.length_m, 0.5 * kDoorHandleSection_m, 0.5 * kDoorHandleSection_m);
  if (!gripperNear(ode_->handle, half)) return false;
  attach_target_ = AttachTarget::kHandle;
  attach_box_ = -1;
  attach_arm_pose_ = recordBody(ode_->arm);
  attach_target_pose_ = recordBody(ode_->handle);
  makeAttachment();
  updateSensors();
  return true;
}

void World::release() {
  if (ode_->attach_joint) dJointDestroy(ode_->attach_joint);
  ode_->attach_joint = nullptr;
  attach_target_ = AttachTarget::kNone;
  attach_box_ = -1;
  attach_arm_pose_ = BodyRecord{};
  attach_target_pose_ = BodyRecord{};
  updateSensors();
}

void World::updateLatch() {
  if (!config_.door.enabled) return;
  const DoorHandleConfig& h = config_.door.handle;
  const double handle = dJointGetHingeAngle(ode_->handle_joint);
  const double door = dJointGetHingeAngle(ode_->door_joint);
  if (latched_) {
    if (handle >= h.latch_angle_rad) latched_ = false;
  } else if (h.relatch && handle < h.latch_angle_rad && door <= h.relatch_door_angle_rad) {
    latched_ = true;
  }
  // Latched: both stops at 0 lock the hinge (ODE treats lo == hi as a lock).
  dJointSetHingeParam(ode_->door_joint, dParamHiStop, latched_ ? 0.0 : config_.door.open_limit_rad);
}

void World::collide() {
  Ode& o = *ode_;
  dJointGroupEmpty(o.contact_group);
  o.feedback_used = 0;
  last_contact_count_ = 0;
  frame_contact_ = false;
  const ContactConfig& cc = config_.contact;
  for (const auto& p : o.pairs) {
    if (p.arm_box >= 0 && attach_target_ == AttachTarget::kBox && attach_box_ == p.arm_box) continue;
    if (p.arm_handle && attach_target_ == AttachTarget::kHandle) continue;
    dReal aa[6], ab[6];
    dGeomGetAABB(p.a, aa);
    dGeomGetAABB(p.b, ab);
    if (aa[0] > ab[1] || ab[0] > aa[1] || aa[2] > ab[3] || ab[2] > aa[3] || aa[4] > ab[5] || ab[4] > aa[5]) continue;
    const int n = dCollide(p.a, p.b, std::min(p.max_contacts, kMaxContactsPerCall), o.buffer, sizeof(dContactGeom));
    if (n > 0 && p.robot_frame) frame_contact_ = true;
    for (int i = 0; i < n; ++i) {
      dContact c;
      std::memset(&c, 0, sizeof(c));
      c.geom = o.buffer[i];
      c.surface.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM;
      // A foot on a ground patch (world config `ground.patches`) slides on the patch's mu.
      c.surface.mu = p.foot >= 0 && p.b == o.ground && !config_.ground_patches.empty()
                         ? std::min(config_.contact.robot_friction, groundFrictionAt(config_, c.geom.pos[0], c.geom.pos[1]))
                         : p.mu;
      c.surface.soft_erp = cc.soft_erp;
      c.surface.soft_cfm = cc.soft_cfm;
      dJointID j = dJointCreateContact(o.world, o.contact_group, &c);
      dJointAttach(j, dGeomGetBody(p.a), dGeomGetBody(p.b));
      ++last_contact_count_;
      if (p.foot >= 0 && o.feedback_used < static_cast<int>(o.feedback.size())) {
        dJointSetFeedback(j, &o.feedback[o.feedback_used]);
        o.feedback_foot[o.feedback_used] = p.foot;
        ++o.feedback_used;
      }
    }
  }
}

void World::step() {
  Ode& o = *ode_;
  const double leg_d = model_.config().legs.joint_damping_nms;
  for (int i = 0; i < kNumLegJoints; ++i)
    dJointAddHingeTorque(o.leg_joint[i], leg_tau_[i] - leg_d * dJointGetHingeAngleRate(o.leg_joint[i]));
  dJointAddHingeTorque(o.arm_joint,
                       arm_tau_ - model_.config().arm.joint_damping_nms * dJointGetHingeAngleRate(o.arm_joint));
  if (external_force_steps_ > 0) {
    dBodyAddForce(o.bodies[o.trunk], external_force_.x(), external_force_.y(), external_force_.z());
    dBodyAddTorque(o.bodies[o.trunk], external_torque_.x(), external_torque_.y(), external_torque_.z());
    --external_force_steps_;
  }
  if (config_.door.enabled) {
    const DoorConfig& d = config_.door;
    double door_tau = -d.spring_nm_per_rad * dJointGetHingeAngle(o.door_joint) -
                      d.damping_nms_per_rad * dJointGetHingeAngleRate(o.door_joint);
    if (door_tau_steps_ > 0) {
      door_tau += door_tau_;
      --door_tau_steps_;
    }
    dJointAddHingeTorque(o.door_joint, door_tau);
    // Return spring: preload plus stiffness from the rest stop, pushing toward it.
    const double handle_q = dJointGetHingeAngle(o.handle_joint);
    double handle_tau = -(d.handle.spring_preload_nm + d.handle.spring_nm_per_rad * (handle_q - d.handle.min_rad)) -
                        d.handle.damping_nms_per_rad * dJointGetHingeAngleRate(o.handle_joint);
    if (handle_tau_steps_ > 0) {
      handle_tau += handle_tau_;
      --handle_tau_steps_;
    }
    dJointAddHingeTorque(o.handle_joint, handle_tau);
    updateLatch();
  }
  collide();
  // Each world carries its own generator stream through ODE's global one.
  dRandSetSeed(rng_seed_);
  const int ok = config_.solver.stepper == Stepper::kQuickStep ? dWorldQuickStep(o.world, kStepSeconds)
                                                               : dWorldStep(o.world, kStepSeconds);
  rng_seed_ = static_cast<std::uint32_t>(dRandGetSeed());
  if (!ok) throw Error("sim: ODE step failed (out of memory) at tick " + std::to_string(tick_));

  for (auto& f : sensors_.foot_force_world_n) f.setZero();
  sensors_.foot_contact.fill(false);
  for (int i = 0; i < o.feedback_used; ++i) {
    const int foot = o.feedback_foot[i];
    sensors_.foot_contact[foot] = true;
    sensors_.foot_force_world_n[foot] += vec(o.feedback[i].f1);
  }
  dJointGroupEmpty(o.contact_group);
  if (frame_contact_) ++frame_contact_ticks_;
  ++tick_;
  const Vec3 v = vec(dBodyGetLinearVel(o.bodies[o.trunk]));
  base_acceleration_ = (v - prev_base_velocity_) / kStepSeconds;
  prev_base_velocity_ = v;
  for (std::size_t b = 0; b < o.bodies.size(); ++b) {
    const dReal* p = dBodyGetPosition(o.bodies[b]);
    const dReal* w = dBodyGetAngularVel(o.bodies[b]);
    const dReal* lv = dBodyGetLinearVel(o.bodies[b]);
    if (!std::isfinite(p[0] + p[1] + p[2] + w[0] + w[1] + w[2] + lv[0] + lv[1] + lv[2]))
      throw Error("sim: simulator state became non-finite at tick " + std::to_string(tick_) + " (body " +
                  std::to_string(b) + ")");
  }
  updateSensors();
}

void World::updateSensors() {
  const Ode& o = *ode_;
  Sensors& s = sensors_;
  s.tick = tick_;
  s.time_s = static_cast<double>(tick_) * kStepSeconds;
  for (int i = 0; i < kNumLegJoints; ++i) {
    s.q_rad[i] = dJointGetHingeAngle(o.leg_joint[i]);
    s.qd_radps[i] = dJointGetHingeAngleRate(o.leg_joint[i]);
    s.tau_nm[i] = leg_tau_[i];
  }
  s.arm_q_rad = dJointGetHingeAngle(o.arm_joint);
  s.arm_qd_radps = dJointGetHingeAngleRate(o.arm_joint);
  s.arm_tau_nm = arm_tau_;

  auto state = [&](int index) {
    dBodyID b = o.bodies[index];
    BodyState st;
    st.position_m = vec(dBodyGetPosition(b));
    const dReal* q = dBodyGetQuaternion(b);
    st.orientation = Quat(q[0], q[1], q[2], q[3]);
    st.velocity_mps = vec(dBodyGetLinearVel(b));
    st.omega_radps = vec(dBodyGetAngularVel(b));
    return st;
  };
  s.base = state(o.trunk);
  const Mat3 R = fromOde(dBodyGetRotation(o.bodies[o.trunk]));
  s.base_rpy_rad = eulerFromRotation(R);
  s.imu.orientation = s.base.orientation;
  s.imu.gyro_radps = R.transpose() * s.base.omega_radps;
  s.imu.accel_mps2 = R.transpose() * (base_acceleration_ + Vec3(0.0, 0.0, model_.config().gravity_mps2));
  for (int leg = 0; leg < kNumLegs; ++leg) s.foot_position_world_m[leg] = vec(dGeomGetPosition(o.foot_geom[leg]));
  {
    dBodyID arm = o.bodies[o.arm];
    const Mat3 Ra = fromOde(dBodyGetRotation(arm));
    s.gripper_position_world_m =
        vec(dBodyGetPosition(arm)) + Ra * Vec3(0.5 * model_.config().arm.link_length_m, 0.0, 0.0);
  }
  s.num_boxes = numBoxes();
  for (int i = 0; i < s.num_boxes; ++i) {
    s.boxes[i].state = state(o.box_body[i]);
    s.boxes[i].attached = attach_target_ == AttachTarget::kBox && attach_box_ == i;
  }
  s.door.present = config_.door.enabled;
  if (s.door.present) {
    s.door.angle_rad = dJointGetHingeAngle(o.door_joint);
    s.door.velocity_radps = dJointGetHingeAngleRate(o.door_joint);
    s.door.handle_angle_rad = dJointGetHingeAngle(o.handle_joint);
    s.door.handle_velocity_radps = dJointGetHingeAngleRate(o.handle_joint);
    s.door.latched = latched_;
    s.door.handle_attached = attach_target_ == AttachTarget::kHandle;
    s.door.robot_frame_contact = frame_contact_;
    s.door.robot_frame_contact_ticks = frame_contact_ticks_;
  }
}

BodyRecord World::recordBody(int index) const {
  dBodyID b = ode_->bodies[index];
  BodyRecord r;
  const dReal* p = dBodyGetPosition(b);
  const dReal* q = dBodyGetQuaternion(b);
  const dReal* R = dBodyGetRotation(b);
  const dReal* v = dBodyGetLinearVel(b);
  const dReal* w = dBodyGetAngularVel(b);
  for (int i = 0; i < 3; ++i) {
    r.position[i] = p[i];
    r.linear_velocity[i] = v[i];
    r.angular_velocity[i] = w[i];
  }
  for (int i = 0; i < 4; ++i) r.quaternion[i] = q[i];
  for (int i = 0; i < 12; ++i) r.rotation[i] = R[i];
  return r;
}

void World::writeBody(int index, const BodyRecord& r) {
  dBodyID b = ode_->bodies[index];
  dQuaternion q = {r.quaternion[0], r.quaternion[1], r.quaternion[2], r.quaternion[3]};
  dBodySetQuaternion(b, q);
  // dBodySetQuaternion re-normalises and re-derives R, which can change the
  // last bits. ODE documents that these getters return pointers to the
  // body's own arrays; write the saved bits back through them.
  std::memcpy(const_cast<dReal*>(dBodyGetQuaternion(b)), r.quaternion.data(), 4 * sizeof(dReal));
  std::memcpy(const_cast<dReal*>(dBodyGetRotation(b)), r.rotation.data(), 12 * sizeof(dReal));
  // Setting the position last marks the body's geoms as moved.
  dBodySetPosition(b, r.position[0], r.position[1], r.position[2]);
  dBodySetLinearVel(b, r.linear_velocity[0], r.linear_velocity[1], r.linear_velocity[2]);
  dBodySetAngularVel(b, r.angular_velocity[0], r.angular_velocity[1], r.angular_velocity[2]);
}

Snapshot World::snapshot() const {
  Snapshot s;
  s.tick = tick_;
  s.bodies.reserve(ode_->bodies.size());
  for (std::size_t i = 0; i < ode_->bodies.size(); ++i) s.bodies.push_back(recordBody(static_cast<int>(i)));
  s.leg_torque_nm = leg_tau_;
  s.arm_torque_nm = arm_tau_;
  s.external_force_n = external_force_;
  s.external_torque_nm = external_torque_;
  s.external_force_steps = external_force_steps_;
  s.door_torque_nm = door_tau_;
  s.door_torque_steps = door_tau_steps_;
  s.handle_torque_nm = handle_tau_;
  s.handle_torque_steps = handle_tau_steps_;
  s.latched = latched_;
  s.attach_target = attach_target_;
  s.attach_box = attach_box_;
  s.attach_arm_pose = attach_arm_pose_;
  s.attach_target_pose = attach_target_pose_;
  s.rng_seed = rng_seed_;
  for (int i = 0; i < 3; ++i) {
    s.previous_base_velocity[i] = prev_base_velocity_[i];
    s.base_acceleration[i] = base_acceleration_[i];
  }
  s.foot_contact = sensors_.foot_contact;
  s.foot_force_world_n = sensors_.foot_force_world_n;
  s.robot_frame_contact = frame_contact_;
  s.robot_frame_contact_ticks = frame_contact_ticks_;
  return s;
}

void World::restore(const Snapshot& s) {
  if (s.bodies.size() != ode_->bodies.size())
    throw Error("sim: restore: snapshot has " + std::to_string(s.bodies.size()) + " bodies, this world has " +
                std::to_string(ode_->bodies.size()) + " (built from different configs?)");
  if (s.attach_target == AttachTarget::kBox && (s.attach_box < 0 || s.attach_box >= numBoxes()))
    throw Error("sim: restore: snapshot holds box " + std::to_string(s.attach_box) + " which this world lacks");
  if (s.attach_target == AttachTarget::kHandle && !config_.door.enabled)
    throw Error("sim: restore: snapshot holds a door handle but this world has no door");
  release();
  if (s.attach_target != AttachTarget::kNone) {
    // Rebuild the fixed joint from the poses it was made at, so its stored
    // relative pose is bit-identical, then move everything to the snapshot.
    attach_target_ = s.attach_target;
    attach_box_ = s.attach_box;
    attach_arm_pose_ = s.attach_arm_pose;
    attach_target_pose_ = s.attach_target_pose;
    const int target = attach_target_ == AttachTarget::kBox ? ode_->box_body[attach_box_] : ode_->handle;
    writeBody(ode_->arm, attach_arm_pose_);
    writeBody(target, attach_target_pose_);
    makeAttachment();
  }
  for (std::size_t i = 0; i < s.bodies.size(); ++i) writeBody(static_cast<int>(i), s.bodies[i]);
  tick_ = s.tick;
  leg_tau_ = s.leg_torque_nm;
  arm_tau_ = s.arm_torque_nm;
  external_force_ = s.external_force_n;
  external_torque_ = s.external_torque_nm;
  external_force_steps_ = s.external_force_steps;
  door_tau_ = s.door_torque_nm;
  door_tau_steps_ = s.door_torque_steps;
  handle_tau_ = s.handle_torque_nm;
  handle_tau_steps_ = s.handle_torque_steps;
  latched_ = s.latched;
  if (config_.door.enabled)
    dJointSetHingeParam(ode_->door_joint, dParamHiStop, latched_ ? 0.0 : config_.door.open_limit_rad);
  rng_seed_ = s.rng_seed;
  frame_contact_ = s.robot_frame_contact;
  frame_contact_ticks_ = s.robot_frame_contact_ticks;
  for (int i = 0; i < 3; ++i) {
    prev_base_velocity_[i] = s.previous_base_velocity[i];
    base_acceleration_[i] = s.base_acceleration[i];
  }
  updateSensors();
  sensors_.foot_contact = s.foot_contact;
  sensors_.foot_force_world_n = s.foot_force_world_n;
}

namespace {

constexpr char kSnapshotMagic[8] = {'L', 'M', 'S', 'I', 'M', 'S', 'N', '1'};
constexpr std::uint64_t kMaxSnapshotBodies = 1024;

class Writer {
 public:
  template <typename T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable<T>::value, "raw bytes only");
    const auto* p = reinterpret_cast<const std::uint8_t*>(&v);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  void putVec(const Vec3& v) {
    for (int i = 0; i < 3; ++i) put(v[i]);
  }
  void putBool(bool b) { put(static_cast<std::uint8_t>(b ? 1 : 0)); }
  std::vector<std::uint8_t> bytes;
};

class Reader {
 public:
  explicit Reader(const std::vector<std::uint8_t>& b) : bytes_(b) {}
  template <typename T>
  T get() {
    if (bytes_.size() - pos_ < sizeof(T))
      throw Error("sim: snapshot data truncated at byte " + std::to_string(pos_) + " of " +
                  std::to_string(bytes_.size()));
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  Vec3 getVec() {
    Vec3 v;
    for (int i = 0; i < 3; ++i) v[i] = get<double>();
    return v;
  }
  bool getBool() {
    const auto b = get<std::uint8_t>();
    if (b > 1) throw Error("sim: snapshot data corrupt (flag byte " + std::to_string(b) + ") at byte " +
                           std::to_string(pos_ - 1));
    return b == 1;
  }
  std::size_t remaining() const { return bytes_.size() - pos_; }

 private:
  const std::vector<std::uint8_t>& bytes_;
  std::size_t pos_ = 0;
};

}  // namespace

std::vector<std::uint8_t> encodeSnapshot(const Snapshot& s) {
  Writer w;
  w.bytes.reserve(64 + s.bodies.size() * sizeof(BodyRecord) + 512);
  for (char c : kSnapshotMagic) w.put(c);
  w.put(s.tick);
  w.put(static_cast<std::uint64_t>(s.bodies.size()));
  for (const BodyRecord& b : s.bodies) w.put(b);
  w.put(s.leg_torque_nm);
  w.put(s.arm_torque_nm);
  w.putVec(s.external_force_n);
  w.putVec(s.external_torque_nm);
  w.put(s.external_force_steps);
  w.put(s.door_torque_nm);
  w.put(s.door_torque_steps);
  w.put(s.handle_torque_nm);
  w.put(s.handle_torque_steps);
  w.putBool(s.latched);
  w.put(static_cast<std::int32_t>(s.attach_target));
  w.put(s.attach_box);
  w.put(s.attach_arm_pose);
  w.put(s.attach_target_pose);
  w.put(s.rng_seed);
  w.put(s.previous_base_velocity);
  w.put(s.base_acceleration);
  for (int i = 0; i < kNumLegs; ++i) {
    w.putBool(s.foot_contact[i]);
    w.putVec(s.foot_force_world_n[i]);
  }
  w.putBool(s.robot_frame_contact);
  w.put(s.robot_frame_contact_ticks);
  return std::move(w.bytes);
}

Snapshot decodeSnapshot(const std::vector<std::uint8_t>& bytes) {
  Reader r(bytes);
  for (char c : kSnapshotMagic)
    if (r.get<char>() != c) throw Error("sim: not a locoman simulator snapshot (bad magic)");
  Snapshot s;
  s.tick = r.get<std::uint64_t>();
  const auto n = r.get<std::uint64_t>();
  if (n > kMaxSnapshotBodies || n * sizeof(BodyRecord) > r.remaining())
    throw Error("sim: snapshot data corrupt (body count " + std::to_string(n) + ")");
  s.bodies.resize(n);
  for (auto& b : s.bodies) b = r.get<BodyRecord>();
  s.leg_torque_nm = r.get<LegJointArray>();
  s.arm_torque_nm = r.get<double>();
  s.external_force_n = r.getVec();
  s.external_torque_nm = r.getVec();
  s.external_force_steps = r.get<std::int64_t>();
  s.door_torque_nm = r.get<double>();
  s.door_torque_steps = r.get<std::int64_t>();
  s.handle_torque_nm = r.get<double>();
  s.handle_torque_steps = r.get<std::int64_t>();
  s.latched = r.getBool();
  const auto target = r.get<std::int32_t>();
  if (target < 0 || target > 2) throw Error("sim: snapshot data corrupt (attach target " + std::to_string(target) + ")");
  s.attach_target = static_cast<AttachTarget>(target);
  s.attach_box = r.get<std::int32_t>();
  s.attach_arm_pose = r.get<BodyRecord>();
  s.attach_target_pose = r.get<BodyRecord>();
  s.rng_seed = r.get<std::uint32_t>();
  s.previous_base_velocity = r.get<std::array<double, 3>>();
  s.base_acceleration = r.get<std::array<double, 3>>();
  for (int i = 0; i < kNumLegs; ++i) {
    s.foot_contact[i] = r.getBool();
    s.foot_force_world_n[i] = r.getVec();
  }
  s.robot_frame_contact = r.getBool();
  s.robot_frame_contact_ticks = r.get<std::uint64_t>();
  if (r.remaining() != 0)
    throw Error("sim: snapshot data has " + std::to_string(r.remaining()) + " unexpected trailing bytes");
  return s;
}

std::string World::stateHash() const {
  const std::vector<std::uint8_t> bytes = encodeSnapshot(snapshot());
  std::uint64_t h = 14695981039346656037ULL;
  fnv(h, bytes.data(), bytes.size());
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace locoman::sim
