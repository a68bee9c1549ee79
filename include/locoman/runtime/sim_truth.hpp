#pragma once
/// @file
/// The simulator's truth of one tick: what the world is, as opposed to what
/// the robot's sensors say (CycleInput). The simulation backend produces it
/// for observers only (run log, metrics, run report, viewer:
/// CycleObserver::onCycle); Controller::step never receives it, so a
/// controller cannot depend on it. Hardware has none (valid = false). The
/// run log stores it as its own record (replay feeds the controller only the
/// CycleInput).

#include <array>
#include <cstdint>

#include "locoman/core/field_visitor.hpp"
#include "locoman/core/robot_state.hpp"
#include "locoman/runtime/cycle_records.hpp"

namespace locoman {

struct SimTruth {
  bool valid = false;                                ///< false: no truth (hardware, a replayed log without one)
  BaseStateEstimate base;                            ///< trunk centre, world (valid = true with truth)
  std::array<bool, kNumLegs> foot_contact{};         ///< the foot touched anything in the last step
  std::array<Vec3, kNumLegs> foot_force_world_n{};   ///< total contact force on each foot
  /// The first kMaxObservedObjects boxes of the world (source kGroundTruth, age 0), valid = false past them.
  ObjectObservationList objects{};
  DoorObservation door;                              ///< valid = false without a door
  std::uint64_t door_frame_contact_ticks = 0;        ///< ticks with a robot part touching the door frame, since start
};

/// The record's fields (the run log's truth record; bump kTruthRecordVersion
/// in replay/log_format.hpp when they change).
inline void visit(FieldVisitor& v, SimTruth& r) {
  v.field({"valid"}, r.valid);
  visitStruct(v, "base", r.base);
  visitArray(v, "foot_contact", r.foot_contact);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    v.beginGroup({"foot_force_world_n", leg});
    visitVec3(v, "xyz", r.foot_force_world_n[static_cast<std::size_t>(leg)]);
    v.endGroup();
  }
  visitStructArray(v, "objects", r.objects);
  visitStruct(v, "door", r.door);
  v.field({"door_frame_contact_ticks"}, r.door_frame_contact_ticks);
}

}  // namespace locoman
