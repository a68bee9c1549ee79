#pragma once
/// @file
/// The door parts of the mission controller (paper E5: turn the handle by
/// rolling the trunk, then push the door open, collision-free with the frame),
/// kept apart from the lift / carry code: what a planning cycle plans in each
/// open_door sub-phase, and what the published plan changes in the
/// locomotion goal.
///
/// Planning job per sub-phase (mission_state_machine.hpp, docs/missions.md):
///  - reach, close, reach_push: the mission controller's reach (a static
///    gripper target); here only the frame obstacles are added;
///  - turn_handle (ArmMode::kHandle): door task kTurnHandle (eq:obj_dyn) from
///    the handle angle at the sub-phase's start to handle_angle_rad over
///    turn_time_s; the gripper holds the lever, so the planned grasp point is
///    the lever point it closed on (DoorTask::grasp_on_lever) and the
///    orientation part of eq:Xe holds: roll_k = roll_s + phi_s - phi_k (the
///    lever turns the gripper, and the trunk with it, about the door normal),
///    and the link keeps its pitch: trunk pitch 0, q_arm = q_s + pitch_s
///    (PoseInput::constrain_pitch_and_arm; with the trunk rolled, a link
///    attitude R_x(roll) R_y(q) is reached exactly only at zero trunk pitch);
///  - crack_door (kHandle): door task kPushDoor through the held lever (the
///    handle kept where it is) from the door angle at the start to
///    crack_angle_rad + angle_tolerance_rad over crack_time_s; roll as above,
///    yaw reference yaw_s + theta_k - theta_s (the door turns the held gripper
///    about the hinge);
///  - push (kPushDoor): door task kPushDoor at the push point
///    (push_distance_from_hinge_m, push_height_m, push_depth_m behind the
///    surface) from the door angle at the start to target_angle_rad over
///    push_time_s: the planned force is perpendicular to the door (the
///    planner's equality rows) and the gripper target follows the push
///    point's arc; the yaw reference stays the start yaw.
/// Every sub-phase adds the door frame's two posts as pose obstacles (the
/// collision rows of eq:nlp_cost-fm, pose_nlp.hpp).
///
/// Goal (after MissionController's resampling of the plan): the yaw reference
/// per MPC step from the plan (yaw_offset = plan yaw - the core's yaw_des),
/// the manipulation force of the plan in the MPC (eq:fm_constr) and the arm
/// feed-forward tau = J_arm^T f_m (both off for the baseline controller);
/// MotionRequest::kFollowPlan walks (trot) with the velocity of the planned
/// trunk path plus goal.position_gain_per_s times the planned trunk's lead
/// over the core's integrated reference position, plus
/// goal.plan_tracking_gain_per_s times the planned trunk's lead over the
/// estimated trunk (`trunk`): the trunk's tracking error.

#include <cstdint>

#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/locomotion/locomotion_goal.hpp"
#include "locoman/mission/mission.hpp"
#include "locoman/mission/mission_state_machine.hpp"
#include "locoman/planner/object_task.hpp"
#include "locoman/runtime/cycle_records.hpp"
#include "locoman/runtime/planning_pipeline.hpp"

namespace locoman {

/// What a door motion starts from (captured on a sub-phase's first tick).
struct DoorMotionStart {
  std::uint64_t tick = 0;
  double handle_rad = 0.0;
  double door_rad = 0.0;
  Vec3 rpy_rad = Vec3::Zero();  ///< trunk ZYX Euler angles
  double arm_q_rad = 0.0;
};

DoorMotionStart doorMotionStart(std::uint64_t tick, const MissionObservation& obs);
/// The door parts of the mission's motion start (PhaseRequest::motion).
DoorMotionStart doorMotionStart(const MotionStart& motion);

/// True for the arm modes whose planning job fillDoorPlanningJob fills.
bool doorTaskMode(ArmMode mode);

/// Adds the believed door frame's posts to `pose.obstacles` (doorFramePostObstacles);
/// nothing without a door or without room for two more obstacles.
void addDoorFrameObstacles(const DoorBelief& door, PoseInput& pose);

/// Fills the door task and the door's orientation parts of `job` for the
/// request's sub-phase (turn_handle, crack_door, push; see the file comment).
/// `job.pose` must already hold the knots' references (height, ground, yaw).
void fillDoorPlanningJob(const DoorModelParams& door, const OpenDoorParams& params, const PhaseRequest& request,
                         const DoorMotionStart& start, std::uint64_t tick, double tick_s,
                         const MissionObservation& obs, double door_rate_radps, PlanningJob& job);

/// A plan's pose at t_s after its base tick (knot j at (j + 1) dt, linear in
/// between, clamped to the first and last knot).
PoseReference samplePlanPose(const ManipulationPlan& plan, double t_s);

/// The door's changes to a goal the mission controller filled from `plan`
/// (see the file comment). `with_force`: the variant puts f_m into the MPC
/// and the arm feed-forward (false: the baseline). `p_des_m`, `yaw_des_rad`:
/// the locomotion core's integrated reference (LocomotionCore::State).
void applyDoorGoal(const ManipulationPlan& plan, const PhaseRequest& request, bool with_force, const Vec3& p_des_m,
                   const BaseStateEstimate& trunk, double yaw_des_rad, const LocomotionConfig& loco, int horizon, double mpc_dt_s, std::uint64_t tick,
                   double tick_s, GaitType walking_gait, LocomotionGoal& goal);

}  // namespace locoman
