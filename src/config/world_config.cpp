#include "locoman/config/world_config.hpp"

#include <cmath>
#include <set>

#include "locoman/config/config_node.hpp"
#include "locoman/core/error.hpp"

namespace locoman {
namespace {

constexpr double kBig = 1e6;  // generous bound for positions and sizes

Vec3 unitVector(const ConfigNode& node, const std::string& key) {
  const Vec3 v = node.getVec3(key, -kBig, kBig);
  if (v.norm() < 1e-9) node.fail(key, "must be a non-zero vector");
  return v.normalized();
}

ContactConfig parseContact(const ConfigNode& n) {
  ContactConfig c;
  c.ground_friction = n.getDouble("ground_friction", 0.0, 10.0);
  c.robot_friction = n.getDouble("robot_friction", 0.0, 10.0);
  c.soft_erp = n.getDouble("soft_erp", 0.0, 1.0);
  c.soft_cfm = n.getDouble("soft_cfm", 0.0, 1.0);
  c.max_correcting_vel_mps = n.getDouble("max_correcting_vel_mps", 0.0, 100.0);
  c.surface_layer_m = n.getDouble("surface_layer_m", 0.0, 0.05);
  c.max_contacts_per_pair = n.getInt("max_contacts_per_pair", 1, 8);
  return c;
}

std::vector<GroundPatch> parseGround(const ConfigNode& n) {
  std::vector<GroundPatch> patches;
  if (!n.has("patches")) return patches;
  const ConfigNode list = n.child("patches");
  if (!list.isSequence()) list.fail("", "expected a list of patches");
  std::set<std::string> names;
  for (const ConfigNode& e : list.elements()) {
    if (static_cast<int>(patches.size()) >= kMaxGroundPatches)
      e.fail("", "at most " + std::to_string(kMaxGroundPatches) + " ground patches are supported");
    GroundPatch g;
    g.name = e.getString("name");
    if (!names.insert(g.name).second) e.fail("name", "duplicate ground patch name '" + g.name + "'");
    g.x_min_m = e.getDouble("x_min_m", -kBig, kBig);
    g.x_max_m = e.getDouble("x_max_m", -kBig, kBig);
    if (!(g.x_max_m > g.x_min_m)) e.fail("x_max_m", "must be greater than x_min_m");
    g.y_min_m = e.getDouble("y_min_m", -kBig, kBig);
    g.y_max_m = e.getDouble("y_max_m", -kBig, kBig);
    if (!(g.y_max_m > g.y_min_m)) e.fail("y_max_m", "must be greater than y_min_m");
    g.friction = e.getDouble("friction", 0.0, 10.0);
    patches.push_back(g);
  }
  return patches;
}

SolverConfig parseSolver(const ConfigNode& n) {
  SolverConfig s;
  s.stepper = n.getEnum("stepper", {"world_step", "quick_step"}) == "quick_step" ? Stepper::kQuickStep
                                                                                 : Stepper::kWorldStep;
  s.quick_step_iterations = n.getInt("quick_step_iterations", 1, 10000);
  s.quick_step_sor_w = n.getDouble("quick_step_sor_w", 0.1, 1.99);
  s.erp = n.getDouble("erp", 0.0, 1.0);
  s.cfm = n.getDouble("cfm", 0.0, 1.0);
  s.seed = static_cast<std::uint32_t>(n.getInt("seed", 0, 2147483647));
  return s;
}

BoxConfig parseBox(const ConfigNode& n) {
  BoxConfig b;
  b.name = n.getString("name");
  if (b.name.empty()) n.fail("name", "must not be empty");
  b.mass_kg = n.getDouble("mass_kg", 1e-3, 1000.0);
  b.size_m = n.getVec3("size_m", 1e-3, 10.0);
  b.position_m = n.getVec3("position_m", -kBig, kBig);
  b.rpy_rad = n.getVec3("rpy_rad", -M_PI, M_PI);
  b.friction = n.getDouble("friction", 0.0, 10.0);
  b.grasp_point_m = Vec3(0.0, 0.0, 0.5 * b.size_m.z());
  if (n.has("grasp_point_m")) {
    b.grasp_point_m = n.getVec3("grasp_point_m", -10.0, 10.0);
    // The grasp point must lie on or in the box (a small tolerance for a point on a face).
    for (int i = 0; i < 3; ++i)
      if (std::abs(b.grasp_point_m[i]) > 0.5 * b.size_m[i] + 1e-9)
        n.fail("grasp_point_m", "must lie within the box (|offset| <= size_m / 2 on every axis)");
  }
  return b;
}

DoorHandleConfig parseHandle(const ConfigNode& n, const DoorConfig& door) {
  DoorHandleConfig h;
  h.position_on_door_m = n.getVec3("position_on_door_m", -kBig, kBig);
  if (h.position_on_door_m.x() <= 0.0 || h.position_on_door_m.x() > door.width_m)
    n.fail("position_on_door_m", "distance from the hinge must lie in (0, width_m]");
  if (h.position_on_door_m.y() <= 0.0 || h.position_on_door_m.y() > door.height_m)
    n.fail("position_on_door_m", "height must lie in (0, height_m]");
  if (h.position_on_door_m.z() <= 0.0)
    n.fail("position_on_door_m", "standoff from the door surface must be > 0");
  h.length_m = n.getDouble("length_m", 0.01, 1.0);
  if (h.length_m >= h.position_on_door_m.x())
    n.fail("length_m", "the lever (pointing toward the hinge) would cross the hinge axis");
  h.mass_kg = n.getDouble("mass_kg", 1e-3, 10.0);
  h.spring_nm_per_rad = n.getDouble("spring_nm_per_rad", 0.0, 1000.0);
  h.spring_preload_nm = n.getDouble("spring_preload_nm", 0.0, 1000.0);
  h.damping_nms_per_rad = n.getDouble("damping_nms_per_rad", 0.0, 100.0);
  const auto lim = n.getDoubleList("limits_rad", 2, -M_PI + 0.01, M_PI - 0.01);
  h.min_rad = lim[0];
  h.max_rad = lim[1];
  if (h.min_rad >= h.max_rad) n.fail("limits_rad", "min must be below max");
  h.latch_angle_rad = n.getDouble("latch_angle_rad", h.min_rad, h.max_rad);
  if (h.latch_angle_rad <= h.min_rad)
    n.fail("latch_angle_rad", "must be above the handle's rest stop (limits_rad[0])");
  h.relatch = n.getBool("relatch");
  h.relatch_door_angle_rad = n.getDouble("relatch_door_angle_rad", 0.0, 0.5);
  return h;
}

DoorConfig parseDoor(const ConfigNode& n) {
  DoorConfig d;
  d.enabled = true;
  d.name = n.getString("name", d.name);
  if (d.name.empty()) n.fail("name", "must not be empty");
  d.hinge_position_m = n.getVec3("hinge_position_m", -kBig, kBig);
  d.hinge_axis = unitVector(n, "hinge_axis");
  d.closed_direction = unitVector(n, "closed_direction");
  if (std::abs(d.hinge_axis.dot(d.closed_direction)) > 1e-6)
    n.fail("closed_direction", "must be perpendicular to hinge_axis");
  d.width_m = n.getDouble("width_m", 0.1, 5.0);
  d.height_m = n.getDouble("height_m", 0.1, 5.0);
  d.thickness_m = n.getDouble("thickness_m", 0.005, 0.5);
  d.mass_kg = n.getDouble("mass_kg", 0.1, 500.0);
  d.bottom_clearance_m = n.getDouble("bottom_clearance_m", 0.0, 1.0);
  d.open_limit_rad = n.getDouble("open_limit_rad", 0.05, M_PI - 0.01);
  d.damping_nms_per_rad = n.getDouble("damping_nms_per_rad", 0.0, 1e4);
  d.spring_nm_per_rad = n.getDouble("spring_nm_per_rad", 0.0, 1e4);
  d.coulomb_friction_nm = n.getDouble("coulomb_friction_nm", 0.0, 1e4);
  d.friction = n.getDouble("friction", 0.0, 10.0);
  d.start_latched = n.getBool("start_latched");
  const ConfigNode f = n.child("frame");
  d.frame.post_width_m = f.getDouble("post_width_m", 0.005, 2.0);
  d.frame.depth_m = f.getDouble("depth_m", 0.005, 2.0);
  d.frame.gap_m = f.getDouble("gap_m", 0.0, 0.5);
  d.frame.lintel_height_m = f.getDouble("lintel_height_m", 0.005, 2.0);
  d.handle = parseHandle(n.child("handle"), d);
  return d;
}

}  // namespace

WorldConfig parseWorldConfig(const ConfigNode& root) {
  WorldConfig w;
  w.source = root.file();
  w.contact = parseContact(root.child("contact"));
  if (root.has("ground")) w.ground_patches = parseGround(root.child("ground"));
  w.solver = parseSolver(root.child("solver"));
  if (root.has("gripper")) {
    const ConfigNode g = root.child("gripper");
    w.gripper.attach_max_distance_m = g.getDouble("attach_max_distance_m", 0.0, 1.0);
  }
  if (root.has("held_arm")) {
    const ConfigNode h = root.child("held_arm");
    w.held_arm.q_rad = h.getDouble("q_rad", -M_PI, M_PI);
    w.held_arm.kp_nm_per_rad = h.getDouble("kp_nm_per_rad", 0.0, 1e4);
    w.held_arm.kd_nms_per_rad = h.getDouble("kd_nms_per_rad", 0.0, 1e3);
  }
  if (root.has("boxes")) {
    const ConfigNode list = root.child("boxes");
    if (!list.isSequence()) list.fail("", "expected a list of boxes");
    std::set<std::string> names;
    for (const ConfigNode& e : list.elements()) {
      if (static_cast<int>(w.boxes.size()) >= kMaxBoxes)
        e.fail("", "at most " + std::to_string(kMaxBoxes) + " boxes are supported");
      BoxConfig b = parseBox(e);
      if (!names.insert(b.name).second) e.fail("name", "duplicate box name '" + b.name + "'");
      w.boxes.push_back(b);
    }
  }
  if (root.has("door")) w.door = parseDoor(root.child("door"));
  if (root.has("robot_start")) {
    const ConfigNode r = root.child("robot_start");
    const auto xy = r.getDoubleList("position_xy_m", 2, -kBig, kBig);
    w.robot_start.position_m = Vec3(xy[0], xy[1], 0.0);
    w.robot_start.yaw_rad = r.getDouble("yaw_rad", -M_PI, M_PI, 0.0);
  }
  return w;
}

namespace {

WorldConfig parse(const ConfigNode& root) {
  WorldConfig w = parseWorldConfig(root);
  root.finish();
  return w;
}

}  // namespace

WorldConfig loadWorldConfig(const std::string& path) { return parse(ConfigNode::loadFile(path)); }

WorldConfig loadWorldConfig(const std::string& path, const std::vector<ConfigOverride>& overrides) {
  return parse(ConfigNode::loadFile(path, overrides));
}

WorldConfig loadWorldConfigFromString(const std::string& text, const std::string& source_name) {
  return parse(ConfigNode::loadString(text, source_name));
}

double groundFrictionAt(const WorldConfig& w, double x_m, double y_m) {
  for (const GroundPatch& g : w.ground_patches)
    if (x_m >= g.x_min_m && x_m <= g.x_max_m && y_m >= g.y_min_m && y_m <= g.y_max_m) return g.friction;
  return w.contact.ground_friction;
}

Vec3 graspPointWorld(const BoxConfig& box, const Vec3& centre_m, const Mat3& rotation) {
  return graspPointWorld(box.grasp_point_m, centre_m, rotation);
}

Vec3 graspPointWorld(const Vec3& grasp_point_box_m, const Vec3& centre_m, const Mat3& rotation) {
  return centre_m + rotation * grasp_point_box_m;
}

}  // namespace locoman
