// The mission controller's state field by field (visitState, runtime/controller.hpp): its State value,
// then the planning pipeline, the object planner, the pose optimiser's warm start and the core's
// (src/runtime/controller_state.cpp says why this is whole between planning cycles). The current
// motion's start is the mission state machine's (state.mission.motion, state.request.motion).

#include "../runtime/state_visit.hpp"  // the value types' visit functions, shared with the core's state
#include "locoman/manipulation/mission_controller.hpp"

namespace locoman {
namespace {

// Signed ticks (-1: none) as their two's-complement u64 (a round trip is exact).
void visitTick64(FieldVisitor& v, const char* name, std::int64_t& x) {
  std::uint64_t u = static_cast<std::uint64_t>(x);
  v.field({name}, u);
  x = static_cast<std::int64_t>(u);
}

/// State, once. `planning_busy` is shown only (a snapshot is taken while the pipeline is idle).
void visit(FieldVisitor& v, MissionController::State& s, bool planning_busy) {
  visitStruct(v, "mission", s.mission);
  visitStruct(v, "request", s.request);
  v.beginGroup({"controller"});
  v.field({"planning_busy"}, planning_busy);
  visitTick64(v, "ended_at_tick", s.ended_at_tick);
  visitTick64(v, "stow_start_tick", s.stow_start_tick);
  v.field({"stow_start_q_rad"}, s.stow_start_q_rad);
  visitVec3(v, "reach_correction_m", s.reach_correction_m);
  visitStruct(v, "active_plan", s.active_plan);
  visitStruct(v, "previous_plan", s.previous_plan);
  v.field({"active_since_tick"}, s.active_since_tick);
  visitStruct(v, "diag", s.diag);
  v.endGroup();
}

}  // namespace

bool MissionController::snapshotReady() const { return !pipeline_->busy(); }

void MissionController::visitState(FieldVisitor& v) {
  visit(v, s_, pipeline_->busy());
  v.beginGroup({"pipeline"});
  pipeline_->visitState(v);
  v.endGroup();
  if (auto* planner = dynamic_cast<ObjectPlanner*>(source_.get())) {
    ObjectPlanner::State s = planner->state();
    visitStruct(v, "planner", s);
    if (!v.failed()) planner->restoreState(s);
  }
  PoseOptimizer::State p = pose_->state();
  visitStruct(v, "pose", p);
  if (!v.failed()) pose_->setState(p);
  v.beginGroup({"core"});
  CoreController::visitState(v);
  v.endGroup();
}

}  // namespace locoman
