#pragma once
/// @file
/// The 3D part of `locoman export --mcap` (replay/mcap_export.hpp), as
/// Foxglove's published JSON schemas name it (docs.foxglove.dev, message
/// schemas: FrameTransforms, SceneUpdate; the fields used here, with their
/// names and nesting as published):
///  - foxglove.FrameTransforms: world -> base (the trunk), and per leg
///    (FR, FL, RR, RL) base -> LEG_hip -> LEG_thigh -> LEG_calf -> LEG_foot,
///    from the joint angles and the robot model's kinematics
///    (RobotModel::legChainInBody: the hip frame turns about body x by the hip
///    angle, the thigh and calf frames about their y by theirs; REP-103).
///  - foxglove.SceneUpdate: cubes. The robot's trunk and leg links, each in
///    its own frame (frame_locked: they follow /tf); the boxes and the door's
///    parts in the world frame.
/// Set-up and export time only (strings, allocation).

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "locoman/core/types.hpp"
#include "locoman/model/robot_model.hpp"

namespace locoman::replay {

/// A cube of the scene, world frame.
struct McapCube {
  std::string id;                          ///< the entity's id ("box.0", "door.panel")
  Vec3 centre_m = Vec3::Zero();
  Quat orientation = Quat::Identity();     ///< cube to world
  Vec3 size_m = Vec3::Zero();              ///< full edge lengths
  std::array<double, 4> rgba{0.5, 0.5, 0.5, 1.0};
};

/// What the scene needs beyond the records: the boxes' sizes (the world's
/// object index) and the door's parts at its two angles (the simulator's door
/// geometry; the program, which links the simulator, supplies it). Empty: boxes
/// drawn as 0.1 m cubes, no door.
struct McapSceneModel {
  std::vector<Vec3> box_size_m;
  std::vector<std::string> box_name;
  std::function<std::vector<McapCube>(double door_rad, double handle_rad)> door_parts;
};

/// The frames' child ids in the order frameTransformsJson writes them: "base", then per leg
/// LEG_hip, LEG_thigh, LEG_calf, LEG_foot.
std::vector<std::string> mcapFrameIds();

/// {"sec":S,"nsec":N} of a time in ns.
std::string mcapTime(std::uint64_t ns);
/// A number as JSON (17 digits; null when not finite).
std::string mcapNumber(double v);

/// The JSON schemas (jsonschema encoding) of the two message kinds.
const std::string& frameTransformsSchema();
const std::string& sceneUpdateSchema();

/// One foxglove.FrameTransforms message: world -> base at `base`, and the legs' frames when
/// `model` is given (joint angles `q`, leg-major).
std::string frameTransformsJson(std::uint64_t ns, const RobotModel* model, const BasePose& base, const LegJointArray& q);
/// One foxglove.SceneUpdate message: the robot's links (with a model), then `world_cubes`.
std::string sceneUpdateJson(std::uint64_t ns, const RobotModel* model, const std::vector<McapCube>& world_cubes);

}  // namespace locoman::replay
