#pragma once
/// @file
/// Where the door's parts are, as boxes in the world, from its configuration
/// and its two hinge angles. World::buildDoor places the ODE bodies with these
/// (angles 0), and the view recorder draws the door with them, so the picture
/// and the simulated door cannot drift apart.
///
/// Door coordinates: u = closed_direction (hinge -> free edge), a = hinge_axis
/// (up), n = a x u (the side the door opens toward). The panel turns about a
/// through hinge_position_m by the door angle; the handle lever turns about -n
/// (rotating with the panel) through its pivot by the handle angle, so a
/// positive handle angle moves the lever tip (which points toward the hinge) down.

#include <array>

#include "locoman/core/types.hpp"
#include "locoman/config/world_config.hpp"

namespace locoman::sim {

/// Square cross-section of the handle lever.
constexpr double kDoorHandleSection_m = 0.025;

/// A box in the world: centre, orientation (box to world) and full edge lengths.
struct PlacedBox {
  Vec3 centre_m = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
  Vec3 size_m = Vec3::Zero();
};

/// Columns u, n, a (the panel's and the lever's orientation when closed and at rest).
Mat3 doorClosedRotation(const DoorConfig& door);
/// The door panel at `door_angle_rad` (0 = closed).
PlacedBox doorPanel(const DoorConfig& door, double door_angle_rad);
/// The handle's hinge point (pivot) at `door_angle_rad`.
Vec3 doorHandlePivot(const DoorConfig& door, double door_angle_rad);
/// The handle lever at the two angles.
PlacedBox doorHandle(const DoorConfig& door, double door_angle_rad, double handle_angle_rad);
/// The static frame: the post on the hinge side, the post on the free side, the lintel.
std::array<PlacedBox, 3> doorFrame(const DoorConfig& door);

}  // namespace locoman::sim
