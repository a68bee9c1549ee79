#pragma once
/// @file
/// The mission state machine: a pure, tick-driven function (in the style of
/// PX4's failsafe framework: the rules apart from the machinery).
///
///     PhaseRequest update(const Mission&, tick, const MissionObservation&, MissionState&)
///
/// Inputs: the validated mission, the tick, what the layers below observe
/// this tick. State: one value (MissionState), so a snapshot is a copy.
/// Output: what the active phase wants from the layers below (locomotion
/// mode and targets, the tracked object, gripper, lift / place / door
/// targets, which planning layers are active, safe stop), plus the events of
/// this tick (fixed capacity; update() allocates nothing).
///
/// Machinery, per tick, in this order (the first rule that fires wins):
///  1. first call: enter phase 0 (entry action), event kMissionStarted + kPhaseStarted;
///  2. safe stop (terminal): stand still, escalate to sit down when standing
///     is no longer possible (fall limits of the failed phase, invalid base estimate);
///  3. operator abort -> safe stop, outcome aborted;
///  4. invalid base estimate -> safe stop (sit down);
///  5. fall (base height below, |roll| or |pitch| above the phase's abort
///     limits) -> safe stop (sit down);
///  6. arm fault -> safe stop (stand still);
///  7. solver failures >= safety.max_consecutive_solver_failures -> safe stop;
///  8. operator pause: the phase's timers hold, stand still (gripper kept);
///     event kPaused on the rising edge, kResumed on the falling edge;
///  8b. stale observation: a phase that needs an observation (approach to an
///     object and grasp: the object's until it is held; open_door: the
///     door's, except while closing on / letting go of the lever) that is
///     missing or older than the phase's max_observation_age_ticks pauses as
///     in 8 (events kPaused / kResumed with reasons kObservationStale /
///     kObservationFresh); an approach to an object re-aims at the fresh
///     observation on resuming; a pause reaching the phase's timeout_ticks
///     -> safe stop (stand still), reason kObservationLost;
///  9. the phase's own abort (held object no longer attached) -> safe stop;
/// 10. the phase's guard (success condition): sub-phase or phase exit
///     action, next phase's entry action in the same tick; after the last
///     phase the mission succeeded (stand still, final);
/// 11. timeout: the phase's unpaused ticks reach timeout_ticks -> safe stop.
/// Then the motion bookkeeping: a new phase or sub-phase (or the arm's task
/// changing at the mission's end) starts a new motion (PhaseRequest::motion).
///
/// Timers count unpaused ticks since the phase's entry tick (entry tick = 0;
/// each later update adds tick - previous tick unless paused), so without a
/// pause a phase entered at tick t0 times out at t0 + timeout_ticks.
///
/// open_door sub-phases (guards in order; docs/missions.md): reach (gripper
/// within reach_tolerance_m of the lever grasp point -> close), close (held
/// close_time_s and the handle attached -> turn_handle), turn_handle (handle
/// >= handle_angle_rad - handle_tolerance_rad -> crack_door), crack_door
/// (door >= crack_angle_rad -> open, release_handle), release_handle (open
/// release_time_s and the handle let go -> reach_push), reach_push (gripper
/// within reach_tolerance_m of the push point, push_standoff_m in front of the
/// door -> push), push (door >= target - angle_tolerance_rad: success). The
/// handle let go during turn_handle or crack_door aborts (object dropped).
///
/// Safe stop: the arm goes to a damped hold (no stiffness), the legs stand
/// still at the height where the stop began (MotionRequest::kStand), the
/// gripper keeps its last command (a held object is not dropped); when
/// standing is no longer possible (fall limits exceeded or no valid base
/// estimate) the legs sit down (MotionRequest::kSitDown, final).

#include <array>
#include <cstdint>

#include "locoman/core/enum_names.hpp"
#include "locoman/core/fixed_vector.hpp"
#include "locoman/core/types.hpp"
#include "locoman/mission/mission.hpp"

namespace locoman {

/// Sub-phases (kNone for single-step phases).
enum class SubPhase : std::uint8_t {
  kNone,
  kReach,       ///< grasp: gripper to the grasp point, open
  kClose,       ///< grasp: closing, waiting for the object to attach
  kTurnHandle,  ///< open_door: turn the held handle past the latch angle (by rolling the trunk)
  kPush,        ///< open_door: push the door to the target angle
  kCrackDoor,   ///< open_door: push the door to crack_angle_rad through the held handle
  kReleaseHandle,  ///< open_door: open the gripper, let the handle spring back
  kReachPush,   ///< open_door: gripper to the push point (push_standoff_m in front of the door)
};
const char* subPhaseName(SubPhase s);
EnumNames enumNames(SubPhase);  ///< the same names (core/enum_names.hpp)

enum class MissionStatus : std::uint8_t {
  kNotStarted,
  kRunning,
  kSucceeded,  ///< every phase succeeded (final: stand still)
  kFailed,     ///< a phase failed -> safe stop (final)
  kAborted,    ///< operator abort -> safe stop (final)
};
const char* missionStatusName(MissionStatus s);
EnumNames enumNames(MissionStatus);  ///< the same names (core/enum_names.hpp)

enum class SafeStopKind : std::uint8_t {
  kNone,
  kStandStill,  ///< arm damped hold, legs stand still
  kSitDown,     ///< arm damped hold, legs sit down (standing no longer possible)
};
const char* safeStopKindName(SafeStopKind k);
EnumNames enumNames(SafeStopKind);  ///< the same names (core/enum_names.hpp)

/// Why a transition happened.
enum class MissionReason : std::uint8_t {
  kNone,
  kStart,                ///< the mission's first tick
  kSuccess,              ///< the phase's success condition held
  kTimeout,
  kFallHeight,           ///< base below abort.min_base_height_m
  kFallRoll,             ///< |roll| above abort.max_abs_roll_rad
  kFallPitch,            ///< |pitch| above abort.max_abs_pitch_rad
  kBaseEstimateInvalid,
  kArmFault,
  kSolverFailures,       ///< consecutive solver failures reached the limit
  kObjectDropped,        ///< the held object is no longer attached
  kOperatorPause,
  kOperatorResume,
  kOperatorAbort,
  kObservationStale,     ///< the phase's observation is missing or older than its max_observation_age_s: paused
  kObservationFresh,     ///< ... fresh again: resumed
  kObservationLost,      ///< paused for a stale observation as long as the phase's timeout
};
const char* missionReasonName(MissionReason r);
EnumNames enumNames(MissionReason);  ///< the same names (core/enum_names.hpp)

enum class MissionEventKind : std::uint8_t {
  kMissionStarted,
  kPhaseStarted,
  kSubPhaseStarted,
  kPhaseSucceeded,
  kPhaseFailed,      ///< timeout, abort condition, fault (reason says which)
  kPhaseAborted,     ///< operator abort
  kPaused,
  kResumed,
  kSafeStop,         ///< safe stop entered (kind in safe_stop)
  kSafeStopEscalated,  ///< stand still -> sit down
  kMissionSucceeded,
};
const char* missionEventKindName(MissionEventKind k);
EnumNames enumNames(MissionEventKind);  ///< the same names (core/enum_names.hpp)

struct MissionEvent {
  std::uint64_t tick = 0;
  MissionEventKind kind = MissionEventKind::kMissionStarted;
  int phase = -1;                  ///< phase index (-1: none)
  SubPhase sub_phase = SubPhase::kNone;
  MissionReason reason = MissionReason::kNone;
  SafeStopKind safe_stop = SafeStopKind::kNone;
};

/// Events of one update() call (a tick sees at most a phase end, the next
/// phase's start and its first sub-phase, or a safe stop).
constexpr std::size_t kMaxMissionEventsPerTick = 8;
using MissionEvents = FixedVector<MissionEvent, kMaxMissionEventsPerTick>;

struct MissionObject {
  Vec3 position_m = Vec3::Zero();  ///< box centre, world
  Vec3 rpy_rad = Vec3::Zero();     ///< ZYX Euler angles
  bool attached = false;           ///< held by the gripper (in simulation: the fixed joint exists)
  bool seen = true;                ///< observed at least once (else the pose is meaningless)
  std::uint64_t age_ticks = 0;     ///< tick - the observation's capture tick (held: 0, the arm's kinematics)
};

/// What the mission sees each tick (filled by the mission controller from
/// the cycle input and the layers below). Objects are indexed as
/// Mission::belief.boxes.
struct MissionObservation {
  bool base_valid = true;                  ///< the base estimate is usable
  Vec3 base_position_m = Vec3::Zero();     ///< trunk centre, world
  Vec3 base_rpy_rad = Vec3::Zero();        ///< ZYX Euler angles
  Vec3 base_velocity_mps = Vec3::Zero();   ///< world
  std::array<MissionObject, kMaxBoxes> objects{};
  double door_angle_rad = 0.0;             ///< > 0: open, away from the robot side
  double handle_angle_rad = 0.0;
  bool handle_attached = false;            ///< the gripper holds the door handle (in simulation: the fixed joint exists)
  bool door_seen = true;                   ///< the door was observed at least once
  std::uint64_t door_age_ticks = 0;        ///< tick - the door observation's capture tick
  double arm_q_rad = 0.0;                  ///< arm joint (q > 0 lowers the link)
  Vec3 gripper_position_m = Vec3::Zero();  ///< gripper point, world
  bool gripper_closed = false;             ///< the gripper reports closed
  bool arm_fault = false;                  ///< the arm driver is in a fault state
  int consecutive_solver_failures = 0;     ///< MPC / planner / pose solves failed in a row
  bool pose_reached = false;               ///< locomotion: the walk-to goal is reached and the base settled
  bool operator_pause = false;             ///< level: paused while true
  bool operator_abort = false;             ///< level: abort once seen
  /// The gripper point at the arm angle of the latest request's lift to an arm angle (from the base as
  /// it is; the mission controller's forward kinematics): where the lifted object is held once that
  /// lift is done. Unused otherwise.
  Vec3 lift_angle_gripper_m = Vec3::Zero();
};

/// When and from where the current manipulation motion began. A new motion begins with every phase
/// and sub-phase, and at the mission's end when the arm's task changes with it (a last phase that
/// lifts: the post-mission hold carries the object where the lift put it); its plan must not leak into
/// the next one.
struct MotionStart {
  std::uint64_t tick = 0;
  /// Where the gripper is (a held object moves rigidly with it): the grasp point of a reach; after a
  /// lift to an arm angle, the point that angle puts it at (MissionObservation::lift_angle_gripper_m).
  Vec3 gripper_m = Vec3::Zero();
  double arm_q_rad = 0.0;
  Vec3 base_rpy_rad = Vec3::Zero();  ///< trunk ZYX Euler angles
  double door_angle_rad = 0.0;
  double handle_angle_rad = 0.0;
};

enum class MotionRequest : std::uint8_t {
  kStand,       ///< stand still (four feet) at stand_height_m
  kVelocity,    ///< walk (trot) at velocity
  kWalkToPose,  ///< walk (trot) to walk_goal at most walk_speed_mps, stop there
  kSitDown,     ///< lower the trunk to the ground (safe stop when standing is impossible)
  kFollowPlan,  ///< walk (trot) along the pose optimisation's trunk path (pushing a door open)
};
const char* motionRequestName(MotionRequest m);
EnumNames enumNames(MotionRequest);  ///< the same names (core/enum_names.hpp)

enum class ArmMode : std::uint8_t {
  kHold,        ///< hold the current joint angle (stiff)
  kDampedHold,  ///< safe stop: damping only
  kReach,       ///< reach the gripper to the tracked object's grasp point (arm + body pose)
  kLift,        ///< move the held object along object_motion (or the arm to lift_arm_angle_rad)
  kCarry,       ///< hold the held object while walking
  kPlace,       ///< lower the held object along object_motion
  kHandle,      ///< hold the door handle and turn it to handle_target_rad
  kPushDoor,    ///< push the door to door_target_rad (force perpendicular to the door)
};
const char* armModeName(ArmMode m);
EnumNames enumNames(ArmMode);  ///< the same names (core/enum_names.hpp)

enum class MissionGripper : std::uint8_t { kOpen, kClose };
EnumNames enumNames(MissionGripper);  ///< "open", "close" (core/enum_names.hpp)

/// An object height profile: from start_z to target_z (centre, world) over
/// duration_ticks starting at start_tick (the planner shapes it, eq:obj_dyn).
struct ObjectMotion {
  double start_z_m = 0.0;
  double target_z_m = 0.0;
  std::uint64_t start_tick = 0;
  std::uint64_t duration_ticks = 0;
};

struct PhaseRequest {
  MissionStatus status = MissionStatus::kNotStarted;
  int phase = -1;                          ///< active (or failed) phase index, -1 before the start
  PhaseKind phase_kind = PhaseKind::kWait;
  SubPhase sub_phase = SubPhase::kNone;
  bool paused = false;                     ///< operator pause or stale observation: stand still, timers held
  bool observation_paused = false;         ///< paused for a stale observation (rule 8b)
  // Locomotion.
  MotionRequest locomotion = MotionRequest::kStand;
  double stand_height_m = 0.0;             ///< kStand (and the height while walking)
  Vec3 velocity = Vec3::Zero();            ///< kVelocity: vx, vy (m/s), yaw rate (rad/s), yaw-aligned frame
  PlanarPose walk_goal;                    ///< kWalkToPose, world
  double walk_speed_mps = 0.0;             ///< kWalkToPose
  // Manipulation.
  ArmMode arm = ArmMode::kHold;
  int object = -1;                         ///< tracked object (index into Mission::belief.boxes), -1 none
  Vec3 grasp_point_m = Vec3::Zero();       ///< tracked object's grasp point, world (this tick)
  MissionGripper gripper = MissionGripper::kOpen;
  ObjectMotion object_motion;              ///< kLift (by height), kPlace
  bool lift_by_arm_angle = false;          ///< kLift: target is lift_arm_angle_rad over lift_ticks
  double lift_arm_angle_rad = 0.0;
  std::uint64_t lift_ticks = 0;
  double door_target_rad = 0.0;            ///< kPushDoor
  double handle_target_rad = 0.0;          ///< kHandle, kPushDoor (kept turned)
  /// Which planners run (the mission controller plans only while pose_optimization_active, and gives
  /// the planning job an object task only while object_planner_active; manipulation/).
  bool object_planner_active = false;      ///< the object manipulation planner runs (eq:obj_dyn): lift, place, carry, door
  bool pose_optimization_active = false;   ///< the pose optimisation runs (eq:nlp_cost): every arm mode but hold
  // Safety.
  SafeStopKind safe_stop = SafeStopKind::kNone;
  MissionEvents events;                    ///< transitions of this tick, in order
  // The current manipulation motion.
  MotionStart motion;                      ///< when and from where it began
  bool motion_started = false;             ///< it began this tick
};

/// Outcome of one finished (or failed) phase.
enum class PhaseOutcome : std::uint8_t { kSucceeded, kFailed, kAborted };
const char* phaseOutcomeName(PhaseOutcome o);
EnumNames enumNames(PhaseOutcome);  ///< the same names (core/enum_names.hpp)

struct PhaseRecord {
  int phase = -1;
  PhaseKind kind = PhaseKind::kWait;
  std::uint64_t start_tick = 0;
  std::uint64_t end_tick = 0;
  PhaseOutcome outcome = PhaseOutcome::kSucceeded;
  MissionReason reason = MissionReason::kNone;
};

/// All mutable state of the mission in one value (snapshot = copy).
struct MissionState {
  MissionStatus status = MissionStatus::kNotStarted;
  int phase = -1;
  SubPhase sub_phase = SubPhase::kNone;
  std::uint64_t phase_entry_tick = 0;
  std::uint64_t sub_phase_entry_tick = 0;
  std::uint64_t last_tick = 0;
  std::uint64_t phase_active_ticks = 0;      ///< unpaused ticks since phase entry
  std::uint64_t sub_phase_active_ticks = 0;  ///< unpaused ticks since sub-phase entry
  std::uint64_t settle_ticks = 0;            ///< stand: consecutive ticks inside the success band
  bool paused = false;                       ///< latched operator pause (edge detection)
  bool observation_paused = false;           ///< latched stale-observation pause (rule 8b)
  std::uint64_t observation_pause_ticks = 0; ///< ticks of the current stale-observation pause
  int held_object = -1;                      ///< object the gripper holds (after a successful grasp)
  MissionGripper gripper = MissionGripper::kOpen;
  double stand_height_m = 0.0;               ///< last stand phase's height (lift, grasp, ... stand at it)
  // Captured by entry actions.
  PlanarPose walk_goal;
  ObjectMotion object_motion;
  // Safe stop (latched).
  SafeStopKind safe_stop = SafeStopKind::kNone;
  MissionReason stop_reason = MissionReason::kNone;
  double safe_stop_height_m = 0.0;
  FixedVector<PhaseRecord, kMaxMissionPhases> outcomes;
  // The current manipulation motion (PhaseRequest::motion) and the latest request it is judged against.
  MotionStart motion;
  int motion_phase = -2;                     ///< phase and sub-phase of the current motion (-2: none yet)
  SubPhase motion_sub_phase = SubPhase::kNone;
  MissionStatus request_status = MissionStatus::kNotStarted;  ///< the latest request's status, arm mode
  ArmMode request_arm = ArmMode::kHold;
  bool request_arm_angle_lift = false;       ///< ... and whether it lifted to an arm angle
};

/// The state before the first tick (stand height from the first stand phase
/// or the defaults of the mission's first phase of kind stand).
MissionState initialMissionState(const Mission& mission);

/// The fall rules (rule 5): the abort limit the base breaches (kFallHeight,
/// kFallRoll, kFallPitch, checked in that order), kNone inside them. Also
/// what `locoman run` judges the ticks after the mission's end by.
MissionReason fallLimitBreached(const AbortLimits& limits, const Vec3& base_position_m, const Vec3& base_rpy_rad);

/// Advances the mission by one tick (see the file comment). Pure: the same
/// mission, ticks, observations and state give the same requests and state.
/// Allocates nothing.
PhaseRequest update(const Mission& mission, std::uint64_t tick, const MissionObservation& obs,
                    MissionState& state);

}  // namespace locoman
