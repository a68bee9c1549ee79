#pragma once
/// @file
/// The locomotion layer's diagnostics block carried in every CycleOutput
/// (owned by the locomotion layer; filled by LocomotionCore).

#include <cstdint>

#include "locoman/core/field_visitor.hpp"

namespace locoman {

enum class GaitType : int;  // locomotion/locomotion_config.hpp
EnumNames enumNames(GaitType);

struct LocomotionDiagnostics {
  std::int32_t gait = 0;                  ///< current GaitType
  std::uint32_t stance_mask = 0;          ///< bit i set: leg i in stance (FR, FL, RR, RL)
  std::uint32_t clamped_ticks = 0;        ///< ticks on which some joint torque hit its limit
  std::uint32_t invalid_estimate_ticks = 0;  ///< ticks without a valid base estimate (joints held)
  std::uint32_t contact_change_solves = 0;   ///< extra MPC solves triggered by a contact change
  double max_swing_error_m = 0.0;         ///< largest swing-foot tracking error so far
  std::int32_t mode = 0;                  ///< LocomotionMode of the goal in use
  std::uint32_t goal_reached = 0;         ///< 1: the kWalkToPose target is reached (latched)
  double goal_distance_m = 0.0;           ///< kWalkToPose: horizontal trunk distance to the target
  double goal_yaw_error_rad = 0.0;        ///< kWalkToPose: target yaw - yaw, wrapped
  std::uint32_t manipulation_force = 0;   ///< 1: the latest MPC solve included a manipulation force
};

/// Every field once, for the log codec (append new fields at the end).
inline void visit(FieldVisitor& v, LocomotionDiagnostics& d) {
  visitEnumAs<GaitType>(v, {"gait"}, d.gait);
  v.field({"stance_mask"}, d.stance_mask);
  v.field({"clamped_ticks"}, d.clamped_ticks);
  v.field({"invalid_estimate_ticks"}, d.invalid_estimate_ticks);
  v.field({"contact_change_solves"}, d.contact_change_solves);
  v.field({"max_swing_error_m"}, d.max_swing_error_m);
}

}  // namespace locoman
