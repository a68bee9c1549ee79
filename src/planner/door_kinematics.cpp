#include "locoman/planner/door_kinematics.hpp"

#include <cmath>

namespace locoman {

Vec3 doorWidthDirection(const DoorModelParams& door, double theta) {
  const Vec3 u = door.closed_direction, n = door.hinge_axis.cross(door.closed_direction);
  return std::cos(theta) * u + std::sin(theta) * n;
}

Vec3 doorNormalDirection(const DoorModelParams& door, double theta) {
  const Vec3 u = door.closed_direction, n = door.hinge_axis.cross(door.closed_direction);
  return std::cos(theta) * n - std::sin(theta) * u;
}

Vec3 doorHandlePivotPoint(const DoorModelParams& door, double theta) {
  const Vec3& h = door.handle_position_on_door_m;
  return door.hinge_position_m + doorWidthDirection(door, theta) * h.x() +
         door.hinge_axis * (door.bottom_clearance_m + h.y()) -
         doorNormalDirection(door, theta) * (0.5 * door.thickness_m + h.z());
}

Vec3 doorLeverPoint(const DoorModelParams& door, double phi, double theta, double along_m, double standoff_m) {
  const Vec3 u = doorWidthDirection(door, theta), n = doorNormalDirection(door, theta);
  return doorHandlePivotPoint(door, theta) - along_m * (std::cos(phi) * u + std::sin(phi) * door.hinge_axis) -
         standoff_m * n;
}

double doorLeverPointDistanceFromHinge(const DoorModelParams& door, double phi, double along_m) {
  return door.handle_position_on_door_m.x() - along_m * std::cos(phi);
}

Vec3 doorPushPoint(const DoorModelParams& door, double theta, double distance_m, double height_m, double depth_m) {
  const Vec3 n = doorNormalDirection(door, theta);
  return door.hinge_position_m + door.hinge_axis * height_m + doorWidthDirection(door, theta) * distance_m -
         n * (0.5 * door.thickness_m) + n * depth_m;
}

}  // namespace locoman
