#pragma once
/// @file
/// What a planning cycle plans (PlanningJob, runtime/planning_pipeline.hpp),
/// built from the context and the mission's request by pure functions:
///  - the pose optimisation's knots: CoM height reference (eq:nlp_cost), yaw
///    reference, ground, the static-balance region of the feet as they stand
///    (supportRegion), the door frame's posts in open_door;
///  - per arm mode: reach (a static gripper target aimed above the grasp
///    point, with integral action on the remaining error and the CoM kept
///    over the planted feet), lift / place (an object lift task from where
///    the motion started, eq:obj_dyn), carry (gripper targets riding with the
///    trunk and shifted for static balance), the door's sub-phases
///    (fillDoorPlanningJob, runtime/door_motion.hpp).

#include <cstdint>

#include "locoman/manipulation/manipulation_context.hpp"
#include "locoman/runtime/door_motion.hpp"
#include "locoman/runtime/planning_pipeline.hpp"

namespace locoman {

/// The vertical force the arm can hold on the held object now: its torque limit (a fraction of it,
/// less the link's own weight) over the load's horizontal lever (0: none held or the bound off).
double armLiftCapacity(const ManipulationSetup& s, const ManipulationContext& ctx, int held_object);

/// PoseInput's static-balance region from the feet (and the held object's mass and CoM offset when the
/// variant's pose optimisation knows the object); nothing when support_margin_m < 0.
void setSupportRegion(const ManipulationSetup& s, const ManipulationContext& ctx, int held_object, PoseInput& pose);

/// The planning job of the request at the context's tick. `reach_correction_m`: the reach's integral
/// action, updated here on reach ticks (the controller keeps it; reset at each motion's start).
void makePlanningJob(const ManipulationSetup& s, const ManipulationContext& ctx, const MissionObservation& obs,
                     const PhaseRequest& r, int held_object, const MotionStart& motion, const DoorMotionStart& door,
                     Vec3& reach_correction_m, PlanningJob& job);

}  // namespace locoman
