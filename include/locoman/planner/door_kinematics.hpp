#pragma once
/// @file
/// Where the door's points are, from the planner's door model
/// (DoorModelParams, the simulator's door) and its two angles: the geometry
/// the object planner's door task, the mission's door sub-phases and the
/// mission controller share, so that all three aim at the same points.
///
/// Door coordinates (as sim/door_geometry.hpp builds the ODE door): u = the
/// closed direction (hinge -> free edge), a = the hinge axis, n = a x u (the
/// side the door opens toward, away from the robot). At door angle theta:
///   u(theta) = cos(theta) u + sin(theta) n,   n(theta) = cos(theta) n - sin(theta) u.
/// The handle lever turns about -n(theta) through its pivot; its tip points
/// toward the hinge and a positive handle angle phi moves it down:
///   r(phi) = -cos(phi) u(theta) - sin(phi) a   (pivot -> tip, unit).
/// Pure functions of their arguments; no state, no allocation.

#include "locoman/core/types.hpp"
#include "locoman/planner/object_task.hpp"

namespace locoman {

/// u(theta): the door's width direction (hinge -> free edge), world, unit.
Vec3 doorWidthDirection(const DoorModelParams& door, double door_rad);
/// n(theta): the door's normal toward the opening side (away from the robot), world, unit.
Vec3 doorNormalDirection(const DoorModelParams& door, double door_rad);
/// The handle lever's hinge point at door angle theta, world.
Vec3 doorHandlePivotPoint(const DoorModelParams& door, double door_rad);
/// A point fixed on the lever: `along_m` from the pivot toward the tip along
/// r(phi), `standoff_m` from the lever's axis toward the robot (-n(theta)).
/// along = handle_length_m, standoff = 0 is the lever tip.
Vec3 doorLeverPoint(const DoorModelParams& door, double handle_rad, double door_rad, double along_m,
                    double standoff_m);
/// Distance from the hinge axis, along u(theta), of a lever point (the lever
/// arm of a push perpendicular to the door through it).
double doorLeverPointDistanceFromHinge(const DoorModelParams& door, double handle_rad, double along_m);
/// A point of the robot-side surface: `distance_m` from the hinge axis along
/// u(theta), `height_m` above the hinge base point along a, moved `depth_m`
/// along n(theta) (> 0: behind the surface, into the panel).
Vec3 doorPushPoint(const DoorModelParams& door, double door_rad, double distance_m, double height_m,
                   double depth_m);

}  // namespace locoman
