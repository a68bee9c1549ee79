#pragma once
/// @file
/// Fixed-size diagnostics carried in every CycleOutput. Each layer owns one
/// block, defined in that layer's folder; counters are cumulative since start.

#include <cstdint>

#include "locoman/arm/arm_diagnostics.hpp"
#include "locoman/locomotion/locomotion_diagnostics.hpp"
#include "locoman/mpc/mpc_diagnostics.hpp"
#include "locoman/runtime/estimation_diagnostics.hpp"

namespace locoman {

// The mission enums the block holds as int32 (mission/mission_state_machine.hpp).
enum class MissionStatus : std::uint8_t;
enum class SubPhase : std::uint8_t;
enum class SafeStopKind : std::uint8_t;
EnumNames enumNames(MissionStatus);
EnumNames enumNames(SubPhase);
EnumNames enumNames(SafeStopKind);

/// The mission controller's view of a tick (zero for other controllers).
struct MissionDiagnostics {
  std::int32_t phase = -1;               ///< mission phase index (-1: none)
  std::int32_t status = 0;               ///< MissionStatus
  std::int32_t sub_phase = 0;            ///< SubPhase
  std::int32_t safe_stop = 0;            ///< SafeStopKind
  std::int32_t held_object = -1;
  std::uint32_t planning_published = 0;  ///< planning cycles published so far
  std::uint32_t planning_late = 0;       ///< cycles dropped as late
  std::uint32_t planner_failures = 0;
  std::uint32_t pose_failures = 0;
  std::int32_t pose_iterations = 0;      ///< Ipopt iterations of the latest cycle
  std::int32_t planning_slices = 0;      ///< ticks the latest cycle took
  Vec3 manipulation_force_world_n = Vec3::Zero();  ///< f_m on the robot given to the MPC (step 0)
  double ref_height_m = 0.0;             ///< trunk height reference (step 0), above the ground
  double ref_roll_rad = 0.0;
  double ref_pitch_rad = 0.0;
  double arm_q_target_rad = 0.0;
  double arm_tau_ff_nm = 0.0;
  std::int32_t observation_paused = 0;   ///< 1: the phase pauses for a stale observation (docs/faults.md)
};

inline void visit(FieldVisitor& v, MissionDiagnostics& d) {
  v.field({"phase"}, d.phase);
  visitEnumAs<MissionStatus>(v, {"status"}, d.status);
  visitEnumAs<SubPhase>(v, {"sub_phase"}, d.sub_phase);
  visitEnumAs<SafeStopKind>(v, {"safe_stop"}, d.safe_stop);
  v.field({"held_object"}, d.held_object);
  v.field({"planning_published"}, d.planning_published);
  v.field({"planning_late"}, d.planning_late);
  v.field({"planner_failures"}, d.planner_failures);
  v.field({"pose_failures"}, d.pose_failures);
  v.field({"pose_iterations"}, d.pose_iterations);
  v.field({"planning_slices"}, d.planning_slices);
  visitVec3(v, "manipulation_force_world_n", d.manipulation_force_world_n);
  v.field({"ref_height_m"}, d.ref_height_m);
  v.field({"ref_roll_rad"}, d.ref_roll_rad);
  v.field({"ref_pitch_rad"}, d.ref_pitch_rad);
  v.field({"arm_q_target_rad"}, d.arm_q_target_rad);
  v.field({"arm_tau_ff_nm"}, d.arm_tau_ff_nm);
  v.field({"observation_paused"}, d.observation_paused);
}

struct Diagnostics {
  MpcDiagnostics mpc;
  ArmDiagnostics arm;
  LocomotionDiagnostics loco;
  std::uint32_t events = 0;          ///< bit mask of events raised this tick
  MissionDiagnostics mission;
  EstimationDiagnostics estimation;
};

/// Every field once, for the log codec (append new fields at the end).
inline void visit(FieldVisitor& v, Diagnostics& d) {
  visitStruct(v, "mpc", d.mpc);
  visitStruct(v, "arm", d.arm);
  visitStruct(v, "loco", d.loco);
  v.field({"events"}, d.events);
  visitStruct(v, "mission", d.mission);
  visitStruct(v, "estimation", d.estimation);
}

}  // namespace locoman
