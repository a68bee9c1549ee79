#pragma once
/// @file
/// The LocomotionGoal of a mission tick, composed by pure functions in this order
/// (MissionController::makeGoal):
///  1. requestGoal: locomotion mode and targets from the request, arm enabled and holding;
///  2. stowArmGoal: without an object in a hold phase, the arm to its stow angle (minimum-jerk);
///  3. planGoal: while manipulating, body references, manipulation force and the arm's target and
///     feed-forward from the plan sampled at this tick (the variant's policy decides the force's use);
///  4. the door's changes (applyDoorGoal, runtime/door_motion.hpp);
///  5. safeStopGoal: damped arm hold, no body reference or force (safe stop, ArmMode::kDampedHold);
///  6. armDisableDue: after the mission's end and its final hold, the arm motor off.

#include <cstdint>

#include "locoman/locomotion/locomotion_goal.hpp"
#include "locoman/manipulation/manipulation_context.hpp"
#include "locoman/manipulation/plan_sample.hpp"

namespace locoman {

/// Step 1: the request's locomotion (stand, velocity, walk to pose with the phase's tolerances, sit down,
/// follow plan = stand until the door's goal walks), the arm enabled and holding.
void requestGoal(const ManipulationSetup& s, const PhaseRequest& r, LocomotionGoal& g);

/// Step 2: the stow motion begun at `start_tick` from `start_q_rad` (to config.arm_stow_q_rad at about
/// arm_stow_speed_radps), at `tick`.
void stowArmGoal(const MissionControllerConfig& c, std::uint64_t start_tick, double start_q_rad, std::uint64_t tick,
                 double tick_s, LocomotionGoal& g);

/// Step 3: the plan's sample `ps` into the goal (`held_object`: the gripper's object, -1 none; `motion`:
/// the current motion's start, for a lift to an arm angle).
void planGoal(const ManipulationSetup& s, const ManipulationContext& ctx, const PhaseRequest& r, int held_object,
              const PlanSample& ps, const MotionStart& motion, LocomotionGoal& goal);

/// Step 5: the arm in a damped hold at `arm_q_rad`, no body reference, no manipulation force.
void safeStopGoal(const MissionControllerConfig& c, double arm_q_rad, LocomotionGoal& g);

/// Step 6: true once the arm motor is to be off: `ended_at_tick` (>= 0) the first tick after the mission's
/// end, then the post-mission hold (success) or abort_arm_disable_ticks (failure, abort).
bool armDisableDue(const MissionControllerConfig& c, MissionStatus status, std::int64_t ended_at_tick,
                   std::uint64_t tick);

}  // namespace locoman
