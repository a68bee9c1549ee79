#include "locoman/replay/mcap_scene.hpp"

#include <cmath>
#include <cstdio>

#include "locoman/core/json_writer.hpp"
#include "locoman/core/rotation.hpp"

namespace locoman::replay {

namespace {

const char* const kLegName[kNumLegs] = {"FR", "FL", "RR", "RL"};
const char* const kLinkName[4] = {"hip", "thigh", "calf", "foot"};

// Display only: the links' cross-section and colours (not physics).
constexpr double kLinkSection_m = 0.035;
constexpr std::array<double, 4> kRobotRgba{0.55, 0.6, 0.65, 1.0};
constexpr std::array<double, 4> kLegRgba{0.3, 0.33, 0.36, 1.0};

std::string vector3(const Vec3& v) {
  return R"({"x":)" + mcapNumber(v.x()) + R"(,"y":)" + mcapNumber(v.y()) + R"(,"z":)" + mcapNumber(v.z()) + "}";
}
std::string quaternion(const Quat& q) {
  return R"({"x":)" + mcapNumber(q.x()) + R"(,"y":)" + mcapNumber(q.y()) + R"(,"z":)" + mcapNumber(q.z()) +
         R"(,"w":)" + mcapNumber(q.w()) + "}";
}

std::string frameTransform(const std::string& time, const std::string& parent, const std::string& child, const Vec3& t,
                      const Quat& q) {
  return R"({"timestamp":)" + time + R"(,"parent_frame_id":)" + jsonString(parent) + R"(,"child_frame_id":)" +
         jsonString(child) + R"(,"translation":)" + vector3(t) + R"(,"rotation":)" + quaternion(q) + "}";
}

std::string cube(const Vec3& centre, const Quat& q, const Vec3& size, const std::array<double, 4>& rgba) {
  return R"({"pose":{"position":)" + vector3(centre) + R"(,"orientation":)" + quaternion(q) + R"(},"size":)" +
         vector3(size) + R"(,"color":{"r":)" + mcapNumber(rgba[0]) + R"(,"g":)" + mcapNumber(rgba[1]) + R"(,"b":)" +
         mcapNumber(rgba[2]) + R"(,"a":)" + mcapNumber(rgba[3]) + "}}";
}

/// A SceneEntity with one cube; `frame_locked`: it moves with its frame's later transforms.
std::string entity(const std::string& time, const std::string& frame, const std::string& id, bool frame_locked,
                   const std::string& cube_json) {
  return R"({"timestamp":)" + time + R"(,"frame_id":)" + jsonString(frame) + R"(,"id":)" + jsonString(id) +
         R"(,"lifetime":{"sec":0,"nsec":0},"frame_locked":)" + (frame_locked ? "true" : "false") +
         R"(,"metadata":[],"arrows":[],"cubes":[)" + cube_json +
         R"(],"spheres":[],"cylinders":[],"lines":[],"triangles":[],"texts":[],"models":[]})";
}

/// The leg's frames in the body frame: positions (hip joint, thigh joint, knee, foot) and rotations.
struct LegFrames {
  std::array<Vec3, 4> p;
  std::array<Mat3, 4> r;
};
LegFrames legFrames(const RobotModel& m, int leg, const Vec3& q) {
  LegFrames f;
  f.p = m.legChainInBody(leg, q);
  const Mat3 hip = Eigen::AngleAxisd(q[0], Vec3::UnitX()).toRotationMatrix();
  const Mat3 thigh = hip * Eigen::AngleAxisd(q[1], Vec3::UnitY()).toRotationMatrix();
  const Mat3 calf = thigh * Eigen::AngleAxisd(q[2], Vec3::UnitY()).toRotationMatrix();
  f.r = {hip, thigh, calf, calf};
  return f;
}

Vec3 legJoints(const LegJointArray& q, int leg) {
  const std::size_t i = static_cast<std::size_t>(kJointsPerLeg * leg);
  return Vec3(q[i], q[i + 1], q[i + 2]);
}

const char* const kTimeSchema =
    R"({"type":"object","title":"time","properties":{"sec":{"type":"integer","minimum":0},)"
    R"("nsec":{"type":"integer","minimum":0,"maximum":999999999}}})";
const char* const kDurationSchema =
    R"({"type":"object","title":"duration","properties":{"sec":{"type":"integer"},)"
    R"("nsec":{"type":"integer","minimum":0,"maximum":999999999}}})";
std::string numbers(const char* title, const char* names) {
  std::string s = std::string(R"({"title":")") + title + R"(","type":"object","properties":{)";
  for (const char* c = names; *c; ++c) s += std::string(c == names ? "" : ",") + "\"" + *c + R"(":{"type":"number"})";
  return s + "}}";
}

}  // namespace

std::string mcapTime(std::uint64_t ns) {
  return R"({"sec":)" + std::to_string(ns / 1000000000u) + R"(,"nsec":)" + std::to_string(ns % 1000000000u) + "}";
}

std::string mcapNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return std::isfinite(v) ? buf : "null";
}

std::vector<std::string> mcapFrameIds() {
  std::vector<std::string> ids{"base"};
  for (const char* leg : kLegName)
    for (const char* link : kLinkName) ids.push_back(std::string(leg) + "_" + link);
  return ids;
}

const std::string& frameTransformsSchema() {
  static const std::string s =
      std::string(R"({"title":"foxglove.FrameTransforms","type":"object","properties":{"transforms":{"type":"array",)") +
      R"("items":{"title":"foxglove.FrameTransform","type":"object","properties":{"timestamp":)" + kTimeSchema +
      R"(,"parent_frame_id":{"type":"string"},"child_frame_id":{"type":"string"},"translation":)" +
      numbers("foxglove.Vector3", "xyz") + R"(,"rotation":)" + numbers("foxglove.Quaternion", "xyzw") + "}}}}}";
  return s;
}

const std::string& sceneUpdateSchema() {
  // The published schema's fields; the primitive kinds not written here are arrays of objects.
  static const std::string s = [] {
    const std::string pose = std::string(R"({"title":"foxglove.Pose","type":"object","properties":{"position":)") +
                             numbers("foxglove.Vector3", "xyz") + R"(,"orientation":)" +
                             numbers("foxglove.Quaternion", "xyzw") + "}}";
    const std::string cube_schema =
        std::string(R"({"title":"foxglove.CubePrimitive","type":"object","properties":{"pose":)") + pose +
        R"(,"size":)" + numbers("foxglove.Vector3", "xyz") + R"(,"color":)" + numbers("foxglove.Color", "rgba") + "}}";
    const std::string objects = R"({"type":"array","items":{"type":"object"}})";
    std::string e = std::string(R"({"title":"foxglove.SceneEntity","type":"object","properties":{"timestamp":)") +
                    kTimeSchema + R"(,"frame_id":{"type":"string"},"id":{"type":"string"},"lifetime":)" +
                    kDurationSchema + R"(,"frame_locked":{"type":"boolean"},"metadata":{"type":"array","items":)"
                    R"({"title":"foxglove.KeyValuePair","type":"object","properties":{"key":{"type":"string"},)"
                    R"("value":{"type":"string"}}}},"arrows":)" + objects + R"(,"cubes":{"type":"array","items":)" +
                    cube_schema + "}";
    for (const char* k : {"spheres", "cylinders", "lines", "triangles", "texts", "models"})
      e += std::string(",\"") + k + "\":" + objects;
    e += "}}";
    return std::string(R"({"title":"foxglove.SceneUpdate","type":"object","properties":{"deletions":)") + objects +
           R"(,"entities":{"type":"array","items":)" + e + "}}}";
  }();
  return s;
}

std::string frameTransformsJson(std::uint64_t ns, const RobotModel* model, const BasePose& base, const LegJointArray& q) {
  const std::string time = mcapTime(ns);
  std::string s = R"({"transforms":[)" + frameTransform(time, "world", "base", base.position_m, quaternionFromEuler(base.rpy_rad));
  if (model) {
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const LegFrames f = legFrames(*model, leg, legJoints(q, leg));
      // Each frame relative to its parent: t = R_parent^T (p - p_parent), R = R_parent^T R.
      std::string parent = "base";
      Vec3 pp = Vec3::Zero();
      Mat3 rp = Mat3::Identity();
      for (int k = 0; k < 4; ++k) {
        const std::string child = std::string(kLegName[leg]) + "_" + kLinkName[k];
        s += "," + frameTransform(time, parent, child, Vec3(rp.transpose() * (f.p[k] - pp)), Quat(Mat3(rp.transpose() * f.r[k])));
        parent = child;
        pp = f.p[k];
        rp = f.r[k];
      }
    }
  }
  return s + "]}";
}

std::string sceneUpdateJson(std::uint64_t ns, const RobotModel* model, const std::vector<McapCube>& world_cubes) {
  const std::string time = mcapTime(ns);
  std::string s = R"({"deletions":[],"entities":[)";
  bool first = true;
  const auto add = [&](const std::string& e) {
    s += (first ? "" : ",") + e;
    first = false;
  };
  if (model) {
    const RobotConfig& c = model->config();
    add(entity(time, "base", "robot.trunk", true, cube(Vec3::Zero(), Quat::Identity(), c.trunk_size_m, kRobotRgba)));
    const double l1 = c.legs.hip_link_m, l2 = c.legs.thigh_length_m, l3 = c.legs.calf_length_m;
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const std::string name = kLegName[leg];
      const double side = legSideSign(leg) * l1;
      // The hip link along the frame's y (outward), the thigh and the calf along -z.
      add(entity(time, name + "_hip", "robot." + name + "_hip", true,
                 cube(Vec3(0.0, side / 2, 0.0), Quat::Identity(), Vec3(kLinkSection_m, std::abs(side), kLinkSection_m),
                      kLegRgba)));
      add(entity(time, name + "_thigh", "robot." + name + "_thigh", true,
                 cube(Vec3(0.0, 0.0, -l2 / 2), Quat::Identity(), Vec3(kLinkSection_m, kLinkSection_m, l2), kLegRgba)));
      add(entity(time, name + "_calf", "robot." + name + "_calf", true,
                 cube(Vec3(0.0, 0.0, -l3 / 2), Quat::Identity(), Vec3(kLinkSection_m, kLinkSection_m, l3), kLegRgba)));
    }
  }
  for (const McapCube& c : world_cubes) add(entity(time, "world", c.id, false, cube(c.centre_m, c.orientation, c.size_m, c.rgba)));
  return s + "]}";
}

}  // namespace locoman::replay
