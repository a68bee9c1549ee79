#include "sim/door_geometry.hpp"

#include <Eigen/Geometry>

namespace locoman::sim {

Mat3 doorClosedRotation(const DoorConfig& d) {
  Mat3 R;
  R.col(0) = d.closed_direction;
  R.col(1) = d.hinge_axis.cross(d.closed_direction);
  R.col(2) = d.hinge_axis;
  return R;
}

namespace {

Mat3 swing(const DoorConfig& d, double door_angle_rad) {
  return Eigen::AngleAxisd(door_angle_rad, d.hinge_axis).toRotationMatrix();
}

Vec3 closedPivot(const DoorConfig& d) {
  const Vec3 a = d.hinge_axis, u = d.closed_direction, n = a.cross(u);
  const DoorHandleConfig& h = d.handle;
  return d.hinge_position_m + u * h.position_on_door_m.x() + a * (d.bottom_clearance_m + h.position_on_door_m.y()) -
         n * (0.5 * d.thickness_m + h.position_on_door_m.z());
}

}  // namespace

PlacedBox doorPanel(const DoorConfig& d, double door_angle_rad) {
  const Mat3 S = swing(d, door_angle_rad);
  const Vec3 closed_centre =
      d.hinge_position_m + d.closed_direction * (0.5 * d.width_m) + d.hinge_axis * (d.bottom_clearance_m + 0.5 * d.height_m);
  PlacedBox b;
  b.centre_m = d.hinge_position_m + S * (closed_centre - d.hinge_position_m);
  b.rotation = S * doorClosedRotation(d);
  b.size_m = Vec3(d.width_m, d.thickness_m, d.height_m);
  return b;
}

Vec3 doorHandlePivot(const DoorConfig& d, double door_angle_rad) {
  return d.hinge_position_m + swing(d, door_angle_rad) * (closedPivot(d) - d.hinge_position_m);
}

PlacedBox doorHandle(const DoorConfig& d, double door_angle_rad, double handle_angle_rad) {
  const Mat3 S = swing(d, door_angle_rad);
  const Vec3 n = d.hinge_axis.cross(d.closed_direction);
  const Mat3 T = Eigen::AngleAxisd(handle_angle_rad, S * (-n)).toRotationMatrix();
  const Vec3 pivot = doorHandlePivot(d, door_angle_rad);
  PlacedBox b;
  // The lever's centre sits half a length from the pivot toward the hinge.
  b.centre_m = pivot + T * (S * (-d.closed_direction * (0.5 * d.handle.length_m)));
  b.rotation = T * S * doorClosedRotation(d);
  b.size_m = Vec3(d.handle.length_m, kDoorHandleSection_m, kDoorHandleSection_m);
  return b;
}

std::array<PlacedBox, 3> doorFrame(const DoorConfig& d) {
  const DoorFrameConfig& f = d.frame;
  const Vec3 base = d.hinge_position_m, u = d.closed_direction, a = d.hinge_axis;
  const Mat3 R = doorClosedRotation(d);
  const double total_h = d.bottom_clearance_m + d.height_m + f.gap_m + f.lintel_height_m;
  std::array<PlacedBox, 3> p;
  p[0].centre_m = base + u * (-f.gap_m - 0.5 * f.post_width_m) + a * (0.5 * total_h);
  p[0].size_m = Vec3(f.post_width_m, f.depth_m, total_h);
  p[1].centre_m = base + u * (d.width_m + f.gap_m + 0.5 * f.post_width_m) + a * (0.5 * total_h);
  p[1].size_m = Vec3(f.post_width_m, f.depth_m, total_h);
  p[2].centre_m = base + u * (0.5 * d.width_m) + a * (total_h - 0.5 * f.lintel_height_m);
  p[2].size_m = Vec3(d.width_m + 2.0 * (f.gap_m + f.post_width_m), f.depth_m, f.lintel_height_m);
  for (auto& b : p) b.rotation = R;
  return p;
}

}  // namespace locoman::sim
