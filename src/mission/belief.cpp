#include "locoman/mission/belief.hpp"

#include <cmath>

#include "locoman/config/config_node.hpp"
#include "locoman/core/error.hpp"

namespace locoman {
namespace {

constexpr double kBig = 1e6;  // generous bound for positions (as the world schema)

std::string boxNames(const MissionBelief& b) {
  std::string s;
  for (const auto& box : b.boxes) s += (s.empty() ? "" : ", ") + box.name;
  return s.empty() ? "none" : s;
}

void readBox(const ConfigNode& n, const BoxConfig& world, BoxBelief& b) {
  if (n.has("mass_kg") && n.has("mass_scale"))
    n.fail("mass_scale", "give either 'mass_kg' (what the controller believes) or 'mass_scale' (x the world's), not both");
  b.mass_kg = n.getDouble("mass_kg", 1e-3, 1000.0, b.mass_kg);
  if (n.has("mass_scale")) b.mass_kg = world.mass_kg * n.getDouble("mass_scale", 0.01, 100.0);
  b.size_m = n.has("size_m") ? n.getVec3("size_m", 1e-3, 10.0) : b.size_m;
  if (n.has("grasp_point_m")) {
    b.grasp_point_m = n.getVec3("grasp_point_m", -10.0, 10.0);
  } else if (n.has("size_m") && world.grasp_point_m == Vec3(0.0, 0.0, 0.5 * world.size_m.z())) {
    b.grasp_point_m = Vec3(0.0, 0.0, 0.5 * b.size_m.z());  // the default grasp point: the top-face centre
  }
  for (int i = 0; i < 3; ++i)
    if (std::abs(b.grasp_point_m[i]) > 0.5 * b.size_m[i] + 1e-9)
      n.fail(n.has("grasp_point_m") ? "grasp_point_m" : "size_m",
             "the believed grasp point must lie within the believed box (|offset| <= size_m / 2 on every axis)");
}

Vec3 unitOr(const ConfigNode& n, const std::string& key, const Vec3& fallback) {
  if (!n.has(key)) return fallback;
  const Vec3 v = n.getVec3(key, -kBig, kBig);
  if (v.norm() < 1e-9) n.fail(key, "must be a non-zero vector");
  return v.normalized();
}

/// The door's keys, named and bounded as in the world schema (world_config.cpp).
void readDoor(const ConfigNode& n, DoorBelief& d) {
  DoorModelParams& m = d.model;
  m.hinge_position_m = n.has("hinge_position_m") ? n.getVec3("hinge_position_m", -kBig, kBig) : m.hinge_position_m;
  m.hinge_axis = unitOr(n, "hinge_axis", m.hinge_axis);
  m.closed_direction = unitOr(n, "closed_direction", m.closed_direction);
  if (std::abs(m.hinge_axis.dot(m.closed_direction)) > 1e-6)
    n.fail(n.has("closed_direction") ? "closed_direction" : "hinge_axis", "must be perpendicular to each other");
  m.width_m = n.getDouble("width_m", 0.1, 5.0, m.width_m);
  d.height_m = n.getDouble("height_m", 0.1, 5.0, d.height_m);
  m.thickness_m = n.getDouble("thickness_m", 0.005, 0.5, m.thickness_m);
  m.mass_kg = n.getDouble("mass_kg", 0.1, 500.0, m.mass_kg);
  m.bottom_clearance_m = n.getDouble("bottom_clearance_m", 0.0, 1.0, m.bottom_clearance_m);
  m.open_limit_rad = n.getDouble("open_limit_rad", 0.05, M_PI - 0.01, m.open_limit_rad);
  m.damping_nms_per_rad = n.getDouble("damping_nms_per_rad", 0.0, 1e4, m.damping_nms_per_rad);
  m.spring_nm_per_rad = n.getDouble("spring_nm_per_rad", 0.0, 1e4, m.spring_nm_per_rad);
  m.coulomb_friction_nm = n.getDouble("coulomb_friction_nm", 0.0, 1e4, m.coulomb_friction_nm);
  if (n.has("frame")) {
    const ConfigNode f = n.child("frame");
    d.frame_post_width_m = f.getDouble("post_width_m", 0.005, 2.0, d.frame_post_width_m);
    d.frame_depth_m = f.getDouble("depth_m", 0.005, 2.0, d.frame_depth_m);
    d.frame_gap_m = f.getDouble("gap_m", 0.0, 0.5, d.frame_gap_m);
  }
  if (n.has("handle")) {
    const ConfigNode h = n.child("handle");
    if (h.has("position_on_door_m")) m.handle_position_on_door_m = h.getVec3("position_on_door_m", -kBig, kBig);
    m.handle_length_m = h.getDouble("length_m", 0.01, 1.0, m.handle_length_m);
    m.handle_mass_kg = h.getDouble("mass_kg", 1e-3, 10.0, m.handle_mass_kg);
    m.handle_spring_nm_per_rad = h.getDouble("spring_nm_per_rad", 0.0, 1000.0, m.handle_spring_nm_per_rad);
    m.handle_spring_preload_nm = h.getDouble("spring_preload_nm", 0.0, 1000.0, m.handle_spring_preload_nm);
    m.handle_damping_nms_per_rad = h.getDouble("damping_nms_per_rad", 0.0, 100.0, m.handle_damping_nms_per_rad);
    if (h.has("limits_rad")) {
      const auto lim = h.getDoubleList("limits_rad", 2, -M_PI + 0.01, M_PI - 0.01);
      if (lim[0] >= lim[1]) h.fail("limits_rad", "min must be below max");
      m.handle_min_rad = lim[0];
      m.handle_max_rad = lim[1];
    }
    m.latch_angle_rad = h.getDouble("latch_angle_rad", -M_PI, M_PI, m.latch_angle_rad);
    if (m.latch_angle_rad <= m.handle_min_rad || m.latch_angle_rad > m.handle_max_rad)
      h.fail(h.has("latch_angle_rad") ? "latch_angle_rad" : "limits_rad",
             "the believed latch angle must lie above the rest stop and at most the fully turned stop");
    const Vec3& p = m.handle_position_on_door_m;
    if (p.x() <= 0.0 || p.x() > m.width_m || p.y() <= 0.0 || p.y() > d.height_m || p.z() <= 0.0)
      h.fail("position_on_door_m", "must lie on the believed door (distance in (0, width_m], height in (0, height_m], "
                                   "standoff > 0)");
    if (m.handle_length_m >= p.x())
      h.fail("length_m", "the lever (pointing toward the hinge) would cross the hinge axis");
  }
}

}  // namespace

MissionBelief beliefFromWorld(const WorldConfig& world) {
  MissionBelief b;
  for (const BoxConfig& w : world.boxes) b.boxes.push_back(BoxBelief{w.name, w.mass_kg, w.size_m, w.grasp_point_m});
  const DoorConfig& d = world.door;
  b.door.enabled = d.enabled;
  b.door.name = d.name;
  b.door.model = doorModelFromWorld(d);
  b.door.height_m = d.height_m;
  b.door.frame_post_width_m = d.frame.post_width_m;
  b.door.frame_depth_m = d.frame.depth_m;
  b.door.frame_gap_m = d.frame.gap_m;
  return b;
}

void applyBeliefSection(const ConfigNode& node, const WorldConfig& world, MissionBelief& belief) {
  if (!node.isMap()) node.fail("", "expected a mapping with 'boxes' and / or 'door'");
  if (node.has("boxes")) {
    const ConfigNode boxes = node.child("boxes");
    if (!boxes.isMap()) boxes.fail("", "expected a mapping from box names to their believed numbers (boxes: {box: {mass_kg: 3}})");
    for (const std::string& name : boxes.keys()) {
      std::size_t i = 0;
      while (i < belief.boxes.size() && belief.boxes[i].name != name) ++i;
      if (i == belief.boxes.size())
        boxes.fail(name, "no object named '" + name + "' in the world (objects: " + boxNames(belief) + ")");
      const ConfigNode b = boxes.child(name);
      if (!b.isMap()) b.fail("", "expected a mapping (mass_kg | mass_scale, size_m, grasp_point_m)");
      readBox(b, world.boxes[i], belief.boxes[i]);
    }
  }
  if (node.has("door")) {
    const ConfigNode door = node.child("door");
    if (!belief.door.enabled) door.fail("", "the world has no door");
    if (!door.isMap()) door.fail("", "expected a mapping with the world schema's door keys");
    readDoor(door, belief.door);
  }
}

Vec3 graspPointWorld(const BoxBelief& box, const Vec3& centre_m, const Mat3& rotation) {
  return graspPointWorld(box.grasp_point_m, centre_m, rotation);
}

}  // namespace locoman
