#pragma once
/// @file
/// The mission controller's configuration (config/controller/mission_controller.yaml), its
/// controller variants (`--controller`) and what each variant changes (VariantPolicy).

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "locoman/config/config_node.hpp"
#include "locoman/core/tick.hpp"
#include "locoman/pose/pose_optimizer.hpp"  // PoseHookPoint, kAllPoseHookPoints

namespace locoman {

enum class MissionVariant : int { kBaseline = 0, kLocoManip = 1, kFixedForce = 2 };
const char* missionVariantName(MissionVariant v);
/// "baseline" | "locomanip" | "fixed_force"; throws Error listing them.
MissionVariant missionVariantFromName(const std::string& name);

/// config/controller/mission_controller.yaml
struct MissionControllerConfig {
  int planning_period_ticks = 33;        ///< a planning cycle every this many ticks (about 30 Hz)
  int planning_latency_ticks = 33;       ///< its result is used this many ticks after its start
  int planning_hooks_per_slice = 1;      ///< Ipopt hook points per tick (a slice's work)
  /// Hook points that end a slice (poseHookBit); the others do not count.
  std::uint8_t planning_yield_points = kAllPoseHookPoints;
  int plan_blend_ticks = 33;             ///< a new plan takes over from the last one linearly over this many ticks (0: at once)
  double arm_kp_nm_per_rad = 80.0;       ///< arm tracking gains while manipulating
  double arm_kd_nms_per_rad = 2.5;
  double damped_hold_kd_nms_per_rad = 3.0;  ///< safe stop: damping only
  double arm_stow_q_rad = 0.0;           ///< arm angle without an object (hold phases), reached at
  double arm_stow_speed_radps = 1.0;     ///< about this mean rate (minimum-jerk)
  double reach_integral_gain_per_s = 1.0;  ///< reach: target += gain * dt * (grasp point - gripper)
  double reach_correction_max_m = 0.03;    ///< bound of that correction
  double reach_clearance_m = 0.005;        ///< reach: the tip's aim above its resting height on the face
  double reach_com_shift_max_m = 0.02;     ///< reach: the pose's horizontal CoM within this of the feet's centre (-1: off)
  /// The planner's vertical force on a held object is bounded by what the arm
  /// can hold: this fraction of its torque limit over the load's lever (0: off) ...
  double arm_capacity_fraction = 1.0;
  double arm_capacity_min_lever_m = 0.05;  ///< ... with the lever at least this
  double sit_height_m = 0.22;            ///< safe stop when standing is impossible
  /// Once the mission has failed or was aborted: the final, damped hold lasts
  /// this long, then the arm motor is disabled. After success the arm holds
  /// (the payload compensated) through the post-mission hold, then is disabled.
  int abort_arm_disable_ticks = 500;
  /// After the mission's end (its last phase succeeded, or its safe stop began) the run goes on this
  /// long, standing still with a held payload compensated, and every tick of it is judged like the
  /// mission's (`locoman run`: a fall-limit breach in it fails the run, `fell_after_mission`).
  double post_mission_hold_s = 3.0;
  /// The post-mission hold in ticks (of kTickSeconds, the tick every config is checked against).
  std::int64_t postMissionHoldTicks() const { return std::llround(post_mission_hold_s / kTickSeconds); }
  double com_height_ref_m = 0.0;         ///< pose eq:nlp_cost reference; 0: stand height + CoM offset
  /// Static balance of the pose optimisation: the CoM of robot and held object
  /// stays this far inside the feet's rectangle (< 0: no bound).
  double support_margin_m = 0.06;
  double support_weight = 1.0e4;         ///< its penalty outside, 1/m^2 (pose eq:nlp_cost units)
  /// Walking with a held load: the footholds shift under the CoM of robot and load, at most this far.
  double foothold_shift_max_m = 0.2;
};
MissionControllerConfig loadMissionControllerConfig(const std::string& path);
/// Same with `--set` overrides applied to the file's tree first (ConfigNode::loadFile).
MissionControllerConfig loadMissionControllerConfig(const std::string& path, const std::vector<ConfigOverride>& overrides);
MissionControllerConfig loadMissionControllerConfigFromString(const std::string& text, const std::string& source);

/// What the variant changes, fixed when the controller is built (the only place that looks at the variant).
struct VariantPolicy {
  /// eq:fm_constr: the held object's force is a known force of the MPC (and the footholds step around the
  /// CoM of robot and load, the door's plan torque is the arm's feed-forward). false: the baseline's MPC
  /// knows nothing of the object.
  bool force_to_mpc = true;
  /// The pose optimisation sees the planned force and the held mass in its balance region (PlanningJob::force_to_pose).
  bool force_to_pose = true;
  /// The arm's feed-forward on a held object: the planned force on it (true), or its static weight (false:
  /// an arm with its own payload compensation, the baseline).
  bool arm_ff_from_plan = true;
  /// The planner replaced by the object's weight (FixedForcePlanner).
  bool fixed_force_planner = false;
};
VariantPolicy variantPolicy(MissionVariant v);

}  // namespace locoman
