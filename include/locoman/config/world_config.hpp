#pragma once
/// @file
/// The world around the robot (config/world/*.yaml, or the `world:` section
/// of a mission file): ground contact, solver, boxes to lift, an optional
/// hinged door with a latched handle, and where the robot starts. One
/// description read by both the simulator (sim/) and the mission layer.
/// Loaded strictly: every error names file:line:key, unknown keys are errors.
/// Gravity is not here; it comes from the robot configuration.

#include <cstdint>
#include <string>
#include <vector>

#include "locoman/core/types.hpp"

namespace locoman {

/// Which ODE stepper advances the world.
enum class Stepper {
  kWorldStep,  ///< dWorldStep: exact (Dantzig LCP), bit-identical run to run
  kQuickStep,  ///< dWorldQuickStep: iterative SOR; shuffles rows with ODE's seeded generator
};

/// Contact model shared by every contact pair.
struct ContactConfig {
  double ground_friction = 0.6;          ///< Coulomb mu of the ground plane
  double robot_friction = 1.0;           ///< mu of feet, trunk and arm; a pair uses the smaller mu
  double soft_erp = 0.2;                 ///< contact error reduction (0..1)
  double soft_cfm = 1e-5;                ///< contact constraint force mixing (softness)
  double max_correcting_vel_mps = 1.0;   ///< cap on the velocity ODE uses to resolve penetration
  double surface_layer_m = 0.001;        ///< penetration allowed before correction starts
  int max_contacts_per_pair = 4;         ///< contact points generated per geometry pair (feet: 1)
};

/// A rectangle of the ground with its own friction (a wet or icy patch):
/// `ground: {patches: [{name, x_min_m, x_max_m, y_min_m, y_max_m, friction}]}`.
/// A foot touching the ground inside it uses this mu (against the robot's: the smaller).
struct GroundPatch {
  std::string name;
  double x_min_m = 0.0, x_max_m = 0.0;   ///< world
  double y_min_m = 0.0, y_max_m = 0.0;
  double friction = 0.6;                 ///< Coulomb mu of the ground inside
};

/// Most ground patches one world may hold.
constexpr int kMaxGroundPatches = 8;

/// ODE solver settings.
struct SolverConfig {
  Stepper stepper = Stepper::kWorldStep;
  int quick_step_iterations = 50;        ///< SOR iterations (quick_step only)
  double quick_step_sor_w = 1.3;         ///< SOR over-relaxation (quick_step only)
  double erp = 0.2;                      ///< joint error reduction
  double cfm = 1e-7;                     ///< joint constraint force mixing
  std::uint32_t seed = 1;                ///< ODE generator seed (dRandSetSeed)
};

/// A rigid box lying in the world.
struct BoxConfig {
  std::string name;
  double mass_kg = 1.0;
  Vec3 size_m = Vec3::Constant(0.1);     ///< full edge lengths x, y, z
  Vec3 position_m = Vec3::Zero();        ///< centre, world
  Vec3 rpy_rad = Vec3::Zero();           ///< ZYX Euler angles
  double friction = 0.6;
  /// Where the gripper holds the box, box frame (default: top-face centre).
  Vec3 grasp_point_m = Vec3(0.0, 0.0, 0.05);
};

/// World position of a box's grasp point: centre + R grasp_point_m, with R the
/// box's orientation (box to world). The one formula the simulator's gripper
/// and the mission use.
Vec3 graspPointWorld(const BoxConfig& box, const Vec3& centre_m, const Mat3& rotation);
/// Same for a grasp point given in the box frame (the controller's believed box, mission/belief.hpp).
Vec3 graspPointWorld(const Vec3& grasp_point_box_m, const Vec3& centre_m, const Mat3& rotation);

/// The door frame: two posts and a lintel around the door opening.
struct DoorFrameConfig {
  double post_width_m = 0.08;            ///< along the door width
  double depth_m = 0.12;                 ///< along the door normal
  double gap_m = 0.01;                   ///< clearance between door edge and frame
  double lintel_height_m = 0.08;
};

/// The lever handle on the robot side of the door.
struct DoorHandleConfig {
  /// Pivot position in door coordinates: distance from the hinge axis along
  /// the door width, height above the door's bottom edge, and standoff from
  /// the door surface toward the robot side.
  Vec3 position_on_door_m = Vec3(0.8, 0.95, 0.05);
  double length_m = 0.12;                ///< pivot -> lever tip, the lever points toward the hinge
  double mass_kg = 0.3;
  double spring_nm_per_rad = 1.0;        ///< return spring toward angle 0
  double spring_preload_nm = 0.3;        ///< return torque already at the rest stop (holds the lever up)
  double damping_nms_per_rad = 0.02;
  double min_rad = 0.0;                  ///< rest stop
  double max_rad = 0.9;                  ///< fully turned stop
  double latch_angle_rad = 0.5;          ///< the door unlatches once the handle is past this
  bool relatch = true;                   ///< re-latch when closed again with the handle released
  double relatch_door_angle_rad = 0.02;  ///< door angle below which the latch can re-engage
};

/// A hinged door. Positive angle swings the door away from the robot side.
struct DoorConfig {
  bool enabled = false;
  std::string name = "door";             ///< optional `name:`; mission phases refer to the door by it
  Vec3 hinge_position_m = Vec3::Zero();  ///< point on the hinge axis at floor level, world
  Vec3 hinge_axis = Vec3::UnitZ();       ///< unit, world
  Vec3 closed_direction = Vec3::UnitY(); ///< unit, from the hinge to the free edge when closed
  double width_m = 0.9;
  double height_m = 2.0;
  double thickness_m = 0.04;
  double mass_kg = 15.0;
  double bottom_clearance_m = 0.01;
  double open_limit_rad = 1.9;
  double damping_nms_per_rad = 5.0;      ///< viscous hinge resistance
  double spring_nm_per_rad = 0.0;        ///< closing spring toward angle 0
  double coulomb_friction_nm = 0.0;      ///< dry hinge friction (implicit, ODE joint motor)
  double friction = 0.6;                 ///< surface mu of panel and frame
  bool start_latched = true;
  DoorFrameConfig frame;
  DoorHandleConfig handle;
};

/// Gripper attachment rules.
struct GripperConfig {
  double attach_max_distance_m = 0.05;   ///< gripper point -> object surface, for attach() to succeed
};

/// Fixture arm plant for tests without the CAN motor (HeldArmPlant).
struct HeldArmConfig {
  double q_rad = 0.0;
  double kp_nm_per_rad = 60.0;
  double kd_nms_per_rad = 2.0;
};

/// The robot's start pose on the ground (the height follows from the legs).
struct RobotStartConfig {
  Vec3 position_m = Vec3::Zero();        ///< x, y of the trunk centre, world; z ignored (0)
  double yaw_rad = 0.0;
};

struct WorldConfig {
  std::string source;                    ///< file the config came from (for messages)
  ContactConfig contact;
  std::vector<GroundPatch> ground_patches;  ///< optional `ground: {patches: [...]}` (none: the ground is uniform)
  SolverConfig solver;
  GripperConfig gripper;
  HeldArmConfig held_arm;
  std::vector<BoxConfig> boxes;
  DoorConfig door;
  RobotStartConfig robot_start;          ///< optional `robot_start:` section (default: origin, facing +x)
};

/// The ground's mu at (x, y): the first patch containing the point, else contact.ground_friction.
double groundFrictionAt(const WorldConfig& w, double x_m, double y_m);

/// Maximum number of boxes a world may hold (fixed-size sensor records).
constexpr int kMaxBoxes = 8;

/// Loads and validates a world file; errors name file, line and key.
WorldConfig loadWorldConfig(const std::string& path);
struct ConfigOverride;
/// Same with `--set` overrides applied first (config_node.hpp).
WorldConfig loadWorldConfig(const std::string& path, const std::vector<ConfigOverride>& overrides);
/// Same from YAML text; `source_name` stands in for the file in errors.
WorldConfig loadWorldConfigFromString(const std::string& text, const std::string& source_name);
class ConfigNode;
/// Parses a world mapping node (a world file's root, or a mission's `world:`
/// section); reads every key below `node` but does not call finish().
WorldConfig parseWorldConfig(const ConfigNode& node);

}  // namespace locoman
