#pragma once
/// @file
/// The controller's estimation stage in every CycleOutput (CoreController,
/// StandController): the base state it estimated, its contact decision, its
/// health, and how old the object and door observations it used were. The
/// run's metrics compare it with the truth record (runtime/sim_truth.hpp).

#include <cstdint>

#include "locoman/core/field_visitor.hpp"
#include "locoman/core/types.hpp"

namespace locoman {

struct EstimationDiagnostics {
  Vec3 position_m = Vec3::Zero();       ///< estimated trunk centre, world
  Vec3 rpy_rad = Vec3::Zero();
  Vec3 velocity_mps = Vec3::Zero();     ///< world frame
  Vec3 omega_radps = Vec3::Zero();      ///< world frame
  std::uint32_t valid = 0;              ///< 1: the estimate is valid (0: diverged / not started)
  std::uint32_t contact_mask = 0;       ///< bit leg: the contact estimator says the foot is in contact
  /// Largest age of the object observations used this tick (ticks; -1: none seen).
  std::int32_t max_object_age_ticks = -1;
  std::int32_t door_age_ticks = -1;     ///< -1: no door observation
  std::uint32_t held = 0;               ///< 1: an object's pose is the arm's (kinematics), 2: the handle is held
};

inline void visit(FieldVisitor& v, EstimationDiagnostics& d) {
  visitVec3(v, "position_m", d.position_m);
  visitVec3(v, "rpy_rad", d.rpy_rad);
  visitVec3(v, "velocity_mps", d.velocity_mps);
  visitVec3(v, "omega_radps", d.omega_radps);
  v.field({"valid"}, d.valid);
  v.field({"contact_mask"}, d.contact_mask);
  v.field({"max_object_age_ticks"}, d.max_object_age_ticks);
  v.field({"door_age_ticks"}, d.door_age_ticks);
  v.field({"held"}, d.held);
}

}  // namespace locoman
