#pragma once
/// @file
/// The mission file model (config/missions/*.yaml, docs/missions.md) and its
/// validating loader.
///
/// A mission names the configuration files of the run (robot, controller
/// files), the world (inline `world:` section in the schema of
/// config/world/*.yaml, or a path to such a file), what the controller
/// believes of its objects and door where that differs from the world
/// (optional `belief:` section, mission/belief.hpp), optional CAN faults of the
/// arm bus, and an ordered list of phases. Every phase parameter that the
/// mission does not set comes from the phase defaults file
/// (config/missions/phase_defaults.yaml, or the file the mission's
/// `phase_defaults:` key names), so no limit or tolerance lives in code.
///
/// Loading validates everything before anything runs and collects every
/// problem (unknown phase type or key, missing key, wrong type, value out of
/// range, unknown object, door angle past the hinge limit, a phase order that
/// cannot work) into one MissionError, one line per problem naming file,
/// line and key. Durations are given in seconds and converted once to ticks
/// with the controller's tick period (`*_ticks` fields; rounded to the
/// nearest tick, at least 1 where a duration must be positive).

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "locoman/can/virtual_can_bus.hpp"
#include "locoman/config/config_node.hpp"
#include "locoman/config/world_config.hpp"
#include "locoman/core/enum_names.hpp"
#include "locoman/core/error.hpp"
#include "locoman/core/types.hpp"
#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/mission/belief.hpp"

namespace locoman {

/// Most phases one mission may hold (fixed-size outcome log of MissionState).
constexpr int kMaxMissionPhases = 64;

enum class PhaseKind : std::uint8_t {
  kStand,     ///< stand still at a height
  kApproach,  ///< walk (trot) to the pre-grasp pose of an object, or to a pose
  kGrasp,     ///< reach the gripper to the grasp point (arm + body pose), close
  kLift,      ///< raise the held object by a height, or the arm to an angle, in a lift time
  kCarry,     ///< walk to a goal pose with the held object
  kPlace,     ///< lower the held object onto a surface
  kRelease,   ///< open the gripper
  kOpenDoor,  ///< turn the handle (sub-phase), then push the door to an angle (sub-phase)
  kWalk,      ///< walk at a velocity for a duration
  kWait,      ///< stand still for a duration
};
constexpr int kNumPhaseKinds = 10;
/// "stand", "approach", ... (the `type:` value in a mission file).
const char* phaseKindName(PhaseKind kind);
/// The names phaseKindName gives (core/enum_names.hpp).
EnumNames enumNames(PhaseKind);

/// Fall detection of a phase: abort (safe stop) when the base leaves these.
struct AbortLimits {
  double min_base_height_m = 0.0;   ///< trunk centre above the ground
  double max_abs_roll_rad = 0.0;
  double max_abs_pitch_rad = 0.0;
};

/// A pose on the ground plane, world frame.
struct PlanarPose {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

struct StandParams {
  double height_m = 0.0;            ///< trunk centre above the ground
  double height_tolerance_m = 0.0;  ///< success: |z - height_m| within this ...
  double settle_speed_mps = 0.0;    ///< ... and |base velocity| below this ...
  double settle_time_s = 0.0;       ///< ... for this long without a break
  std::uint64_t settle_ticks = 0;
};

/// Where a walk-to phase (approach, carry) goes.
enum class GoalKind : std::uint8_t {
  kObject,    ///< approach: stand-off pose in front of an object's grasp point
  kPose,      ///< an absolute pose (world)
  kDistance,  ///< carry: straight ahead of the pose at phase entry
};

struct WalkToParams {
  GoalKind goal = GoalKind::kPose;
  int object = -1;                  ///< kObject: index into Mission::belief.boxes (= world.boxes)
  PlanarPose pose;                  ///< kPose
  bool pose_has_yaw = false;        ///< kPose without yaw: keep the heading toward the goal
  double distance_m = 0.0;          ///< kDistance
  double standoff_m = 0.0;          ///< kObject: horizontal trunk-centre -> grasp-point distance
  double speed_mps = 0.0;           ///< walking speed limit
  double position_tolerance_m = 0.0;  ///< success: within this of the goal position ...
  double yaw_tolerance_rad = 0.0;     ///< ... and the goal yaw, and locomotion reports pose_reached
};

struct GraspParams {
  int object = -1;                  ///< index into Mission::belief.boxes (= world.boxes)
  double reach_tolerance_m = 0.0;   ///< reach sub-phase done: gripper within this of the grasp point
  double close_time_s = 0.0;        ///< close sub-phase: least time the gripper closes before success
  std::uint64_t close_ticks = 0;
};

struct LiftParams {
  bool by_arm_angle = false;        ///< true: arm_angle_rad is the target, else height_m
  double height_m = 0.0;            ///< rise of the object above its height at phase entry
  double arm_angle_rad = 0.0;       ///< arm joint target (q > 0 lowers the link)
  double lift_time_s = 0.0;         ///< time over which the object / arm moves to its target
  std::uint64_t lift_ticks = 0;
  double height_tolerance_m = 0.0;  ///< success: object rise >= height_m - this
  double arm_angle_tolerance_rad = 0.0;  ///< success (by_arm_angle): |q - target| <= this
};

struct PlaceParams {
  double surface_height_m = 0.0;    ///< the surface the object is set on (0: the ground)
  double lower_time_s = 0.0;        ///< time over which the object is lowered
  std::uint64_t lower_ticks = 0;
  double height_tolerance_m = 0.0;  ///< success: object centre <= resting height + this
};

struct ReleaseParams {
  double open_time_s = 0.0;         ///< least time the gripper opens before success
  std::uint64_t open_ticks = 0;
};

/// open_door: reach the handle, close on it, turn it by rolling the trunk,
/// crack the door open through the held handle, let go, reach the push point,
/// push the door to the target angle (docs/missions.md, "open_door").
struct OpenDoorParams {
  double target_angle_rad = 0.0;    ///< door angle to push to (<= the world's open_limit_rad)
  double handle_angle_rad = 0.0;    ///< turn target (above the latch angle, <= the handle's stop)
  double angle_tolerance_rad = 0.0; ///< push success: door angle >= target - this
  double handle_tolerance_rad = 0.0;  ///< turn success: handle angle >= handle_angle_rad - this
  double reach_tolerance_m = 0.0;   ///< gripper point -> handle grasp point / push point to go on
  double close_time_s = 0.0;        ///< the gripper closes on the lever at least this long
  std::uint64_t close_ticks = 0;
  double lever_grasp_along_m = 0.0;     ///< grasp point: from the lever's pivot toward its tip
  double lever_grasp_standoff_m = 0.0;  ///< grasp point: from the lever's axis toward the robot
  double turn_time_s = 0.0;         ///< handle profile duration (minimum jerk)
  double crack_angle_rad = 0.0;     ///< door angle pushed through the held handle before letting go (> relatch angle)
  double crack_time_s = 0.0;
  double release_time_s = 0.0;      ///< the gripper opens at least this long
  std::uint64_t release_ticks = 0;
  double push_distance_from_hinge_m = 0.0;  ///< push point on the door surface (from the hinge axis)
  double push_height_m = 0.0;       ///< push point height above the hinge base point
  double push_standoff_m = 0.0;     ///< the gripper reaches this far in front of the push point before pushing
  double push_depth_m = 0.0;        ///< pushing, the gripper target lies this far behind the surface
  double push_time_s = 0.0;         ///< door profile duration (minimum jerk)
};

struct TimedParams {                ///< walk and wait
  Vec3 velocity = Vec3::Zero();     ///< walk: vx (m/s), vy (m/s), yaw rate (rad/s), yaw-aligned frame
  double duration_s = 0.0;
  std::uint64_t duration_ticks = 0;
};

/// One phase. Only the parameter block of `kind` is meaningful.
struct Phase {
  PhaseKind kind = PhaseKind::kWait;
  std::string name;                 ///< `name:` label, default the kind's name
  int line = 0;                     ///< line of the phase in the mission file (messages)
  double timeout_s = 0.0;           ///< the phase fails when its success condition is not met by then
  std::uint64_t timeout_ticks = 0;  ///< counts unpaused ticks only
  /// approach (to an object), grasp, open_door: the phase pauses while the observation it needs (the
  /// object's, the door's) is older than this, and fails (observation_lost) when a pause reaches
  /// timeout_s; 0: never pauses. Other kinds: 0 (a held object's pose is the arm's, never old).
  double max_observation_age_s = 0.0;
  std::uint64_t max_observation_age_ticks = 0;
  AbortLimits abort;
  StandParams stand;
  WalkToParams walk_to;             ///< approach, carry
  GraspParams grasp;
  LiftParams lift;
  PlaceParams place;
  ReleaseParams release;
  OpenDoorParams door;
  TimedParams timed;                ///< walk, wait
};

/// The configuration files a mission runs with (paths; `configs:` section).
struct MissionConfigFiles {
  std::string robot;
  std::string locomotion;
  std::string mpc;
  std::string stand;
  std::string arm_driver;
  std::string motor_dir;
};

/// Names of the `configs:` keys; an override "robot.trunk_mass_kg=12" whose
/// first component is one of these is meant for that file (see config_overrides).
const std::vector<std::string>& missionConfigFileKeys();

/// Optional `faults:` section: virtual CAN faults of the arm bus (schema of
/// include/locoman/can/can_fault_config.hpp), validated and stored.
struct MissionFaults {
  bool arm_controller_set = false;  ///< `faults.arm_bus.controller` present
  bool arm_motor_set = false;       ///< `faults.arm_bus.motor` present
  CanEndpointFaults arm_controller; ///< the controller's endpoint of the arm bus
  CanEndpointFaults arm_motor;      ///< the simulated motor's endpoint
};

/// Optional `sensors:` section: the simulator's sensor profile
/// (config/sensors/NAME.yaml, or a path) and the seed of its random streams.
/// `--sensors NAME` and `--set sensors.seed=N` override them.
struct MissionSensors {
  std::string profile = "realistic";
  int seed = 1;
};

/// Mission-wide safe-stop rules (phase defaults file, `safety:` section).
struct MissionSafety {
  int max_consecutive_solver_failures = 0;  ///< a streak of this many -> safe stop
};

/// One file a mission was loaded from, with the overrides that went into it
/// applied (ConfigNode::textWithOverrides): what a run log's header stores so
/// that a replay rebuilds the same mission without reading the disk.
struct MissionSourceText {
  std::string role;  ///< "mission", "world" (when `world:` names a file), "phase_defaults"
  std::string path;  ///< the name the mission used for it
  std::string text;
};

/// The text of a file a mission names, and what messages call it.
struct MissionFileText {
  std::string text;
  /// The name in the loader's messages: empty for the path itself (a file on
  /// disk); a replay gives "the world config stored in LOG (from PATH)".
  std::string name;
  MissionFileText(std::string text_in, std::string name_in = "")  // NOLINT: a text alone is named by its path
      : text(std::move(text_in)), name(std::move(name_in)) {}
};

/// Gives the text of a file a mission names (world file, phase defaults).
/// The default reads the disk (readInputFile); a replay serves the texts of
/// its log header, named as stored there. Throws Error when there is no such file.
using MissionFileReader = std::function<MissionFileText(const std::string& path)>;

struct Mission {
  std::string source;               ///< mission file
  std::string name;
  std::string description;
  std::string world_source;         ///< file the world came from (the mission file when inline)
  std::string phase_defaults_source;
  double tick_s = 0.0;              ///< tick period the *_ticks fields were converted with
  MissionConfigFiles configs;
  /// Overrides meant for the referenced configuration files, by `configs:`
  /// key ("robot" -> [{trunk_mass_kg, 12}]), prefix removed; apply them with
  /// ConfigNode::loadFile(path, overrides) in that file's loader.
  std::vector<std::pair<std::string, std::vector<ConfigOverride>>> config_overrides;
  /// The world the simulator plays (sim/ and the observers read it; the controller never does).
  WorldConfig world;
  /// What the controller believes of the objects and the door: the world's
  /// numbers unless the `belief:` section (or `--set belief.*`) says otherwise.
  MissionBelief belief;
  MissionFaults faults;
  MissionSensors sensors;
  MissionSafety safety;
  double default_stand_height_m = 0.0;  ///< phase defaults' stand height (before any stand phase)
  std::vector<Phase> phases;
  /// Overrides applied to the mission tree (and to the world file when `world:` is a path).
  std::vector<ConfigOverride> applied_overrides;
  /// The mission file, the world file (if any) and the phase defaults, after the overrides.
  std::vector<MissionSourceText> sources;
};

/// All problems of a mission file, one per line of what().
class MissionError : public Error {
 public:
  explicit MissionError(std::vector<std::string> problems);
  const std::vector<std::string>& problems() const { return problems_; }

 private:
  std::vector<std::string> problems_;
};

/// Loads and validates a mission file with `--set` overrides applied first
/// (paths into the mission tree, e.g. "phases.2.lift_time_s", "world.boxes.0.mass_kg";
/// "robot.<key>" etc. are kept in config_overrides). `tick_s` (> 0) converts
/// durations to ticks. Throws MissionError listing every problem.
Mission loadMission(const std::string& path, const std::vector<ConfigOverride>& overrides, double tick_s);
/// Same from YAML text; `source_name` stands in for the file in messages.
/// Relative paths inside (world, phase defaults) are taken as given.
Mission loadMissionFromString(const std::string& text, const std::string& source_name,
                              const std::vector<ConfigOverride>& overrides, double tick_s);
/// Same with the world and phase defaults files read through `read` (a replay: from the log header).
Mission loadMissionFromString(const std::string& text, const std::string& source_name,
                              const std::vector<ConfigOverride>& overrides, double tick_s,
                              const MissionFileReader& read);
/// What a mission is checked against besides its own files: the
/// configuration it runs with.
struct MissionChecks {
  /// Its tick period, and the velocity command range (velocityCommandLimit,
  /// the one `walk --vx` has) every walk phase must lie in.
  const LocomotionConfig* loco = nullptr;
  std::string loco_source;   ///< names the locomotion file in messages ("": the mission's configs.locomotion)
  /// The trunk heights the robot's legs reach (RobotModel::standHeightRange):
  /// every stand height (stand phases, the phase defaults) must lie in it.
  bool has_stand_reach = false;
  double stand_min_height_m = 0.0;
  double stand_max_height_m = 0.0;
  std::string robot_source;  ///< names the robot file in messages
};
/// Same, checked against `checks` (checks.loco must be set: its tick period
/// converts durations).
Mission loadMission(const std::string& path, const std::vector<ConfigOverride>& overrides,
                    const MissionChecks& checks);
Mission loadMissionFromString(const std::string& text, const std::string& source_name,
                              const std::vector<ConfigOverride>& overrides, const MissionChecks& checks,
                              const MissionFileReader& read);
/// Only the `configs:` section (with the overrides applied), for a caller
/// that needs the controller files (and so the tick period) before
/// loadMission. With `files_must_exist` (a run reading them from the disk)
/// every file the section names must be a readable configuration file (and
/// motor_dir a folder), also one the run does not read itself (stand): each
/// problem is named at the mission's key. Throws MissionError.
MissionConfigFiles loadMissionConfigFiles(const std::string& path, const std::vector<ConfigOverride>& overrides,
                                          bool files_must_exist = false);

}  // namespace locoman
