#pragma once
/// @file
/// What the controller believes of a mission's objects and door: the
/// operator's numbers (docs/missions.md, "belief"), as opposed to the world
/// the simulator plays (WorldConfig). The controller reads only this value
/// (Mission::belief); the world reaches it only through its sensors
/// (CycleInput). A layering test keeps WorldConfig out of the controller's code.
///
/// By default the belief is the world's own numbers (beliefFromWorld), so a
/// mission without a `belief:` section runs exactly as before; the section
/// (or `--set belief.*`) makes them differ: `belief.boxes.box.mass_kg=3`
/// (absolute), `belief.boxes.box.mass_scale=0.8` (relative to the world's),
/// `belief.door.damping_nms_per_rad=8`, ...
///
/// Perception refines only where an object is (its pose, from the
/// observations in CycleInput: the observation tracker and the held object's
/// kinematics). What it is (mass, size, grasp point, the door's geometry and
/// dynamics: hinge damping, closer spring, dry friction, handle spring) comes
/// from this belief alone, for the whole run: nothing in the controller
/// estimates it.

#include <string>
#include <vector>

#include "locoman/config/world_config.hpp"
#include "locoman/core/types.hpp"
#include "locoman/planner/object_task.hpp"

namespace locoman {

class ConfigNode;

/// One box as the controller believes it (same order and names as the world's boxes).
struct BoxBelief {
  std::string name;
  double mass_kg = 1.0;
  Vec3 size_m = Vec3::Constant(0.1);       ///< full edge lengths x, y, z
  Vec3 grasp_point_m = Vec3(0.0, 0.0, 0.05);  ///< where the gripper holds it, box frame
};

/// The door as the controller believes it.
struct DoorBelief {
  bool enabled = false;
  std::string name = "door";
  DoorModelParams model;          ///< geometry, hinge and handle dynamics (the planner's door model)
  double height_m = 2.0;
  double frame_post_width_m = 0.08;  ///< the frame's posts (pose obstacles)
  double frame_depth_m = 0.12;
  double frame_gap_m = 0.01;
};

struct MissionBelief {
  std::vector<BoxBelief> boxes;
  DoorBelief door;
};

/// The belief that equals the world: every model number copied from `world`.
MissionBelief beliefFromWorld(const WorldConfig& world);

/// Applies a mission's `belief:` section (`node`) to `belief` (built from
/// `world`): `boxes: {NAME: {mass_kg | mass_scale, size_m, grasp_point_m}}`
/// and `door: {...}` with the world schema's door keys that are model numbers
/// (docs/missions.md). A key not given keeps the world's value. Throws Error
/// (file:line:key) on a bad value or an unknown box; the caller reports
/// unknown keys.
void applyBeliefSection(const ConfigNode& node, const WorldConfig& world, MissionBelief& belief);

/// World position of a believed box's grasp point: centre + R grasp_point_m (graspPointWorld).
Vec3 graspPointWorld(const BoxBelief& box, const Vec3& centre_m, const Mat3& rotation);

}  // namespace locoman
