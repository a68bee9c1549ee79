// The state of a core controller (the mission controller's: src/manipulation/mission_controller_state.cpp), field by
// field (visitState, runtime/controller.hpp): the run log's snapshots and the
// replay debugger's print / watch / break when. Kept apart from the
// controllers' step code. The value types are visited in state_visit.hpp.
//
// The mission controller's state is whole only while its planning pipeline is
// idle (snapshotReady()): a running planning cycle lives on a coroutine's
// stack inside Ipopt. Between cycles everything that affects later ticks is
// a value: the mission state machine, the published plan, the object
// planner's last plan, the pose optimiser's warm start (PoseOptimizer::State:
// Ipopt's primal and dual start point per knot), the locomotion core and the
// arm driver. Ipopt's own objects keep no numbers between solves (each solve
// starts from the warm start given), so a rebuilt controller that loads this
// state continues bit for bit (tests/integration/replay_missions_test.cpp).

#include "locoman/runtime/core_controller.hpp"
#include "state_visit.hpp"

namespace locoman {
namespace {

// A member added to one of these without a line in its visit function would
// be missing from every snapshot, and goto would silently diverge: their
// sizes (x86-64, libstdc++) make such a change fail here. Visit the new
// member (here or in state_visit.hpp), then update the size (the message
// names the type).
static_assert(sizeof(void*) != 8 || sizeof(MissionState) == 2312, "MissionState: a member was added or changed");
static_assert(sizeof(void*) != 8 || sizeof(PhaseRequest) == 488, "PhaseRequest: a member was added or changed");
static_assert(sizeof(void*) != 8 || sizeof(LocomotionGoal) == 1736, "LocomotionGoal: a member was added or changed");
static_assert(sizeof(void*) != 8 || sizeof(LocomotionCore::State) == 12120, "LocomotionCore::State: a member was added or changed");
static_assert(sizeof(void*) != 8 || sizeof(PoseOptimizer::State) == 18736, "PoseOptimizer::State: a member was added or changed");
static_assert(sizeof(void*) != 8 || sizeof(ObjectPlanner::State) == 2776, "ObjectPlanner::State: a member was added or changed");
static_assert(sizeof(void*) != 8 || sizeof(CoreController) == 31424, "CoreController: a member was added or changed");
static_assert(sizeof(void*) != 8 || sizeof(PlanningPipeline) == 15488, "PlanningPipeline: a member was added or changed");

}  // namespace

void CoreController::visitState(FieldVisitor& v) {
  // The core's state is one value: visit a copy, then load it back (unchanged unless a decoder wrote it).
  LocomotionCore::State s = core_.saveState();
  v.beginGroup({"loco"});
  v.field({"started"}, s.started);
  v.field({"mpc_started"}, s.mpc_started);
  v.field({"goal_phase"}, s.goal_phase);
  v.field({"first_tick"}, s.first_tick);
  v.field({"balance_start_tick"}, s.balance_start_tick);
  visitArray(v, "q_start", s.q_start);
  v.field({"start_height_m"}, s.start_height_m);
  v.field({"ground_z_m"}, s.ground_z_m);
  visitVec3(v, "cmd", s.cmd);
  visitVec3(v, "p_des", s.p_des);
  v.field({"yaw_des"}, s.yaw_des);
  v.field({"height_offset_m"}, s.height_offset_m);
  v.beginGroup({"gait"});
  s.gait.visitState(v);
  v.endGroup();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    SwingTrajectory& sw = s.swing[static_cast<std::size_t>(leg)];
    Vec3 liftoff = sw.liftoff(), touchdown = sw.touchdown();
    double apex = sw.apexHeightM(), duration = sw.durationS();
    v.beginGroup({"swing", leg});
    visitVec3(v, "liftoff_m", liftoff);
    visitVec3(v, "touchdown_m", touchdown);
    v.field({"apex_height_m"}, apex);
    v.field({"duration_s"}, duration);
    v.endGroup();
    sw.start(liftoff, apex, duration);
    sw.setTouchdown(touchdown);
  }
  visitArray(v, "in_swing", s.in_swing);
  v.field({"pose_reached"}, s.pose_reached);
  v.field({"pose_active"}, s.pose_active);
  v.field({"pose_x_m"}, s.pose_x_m);
  v.field({"pose_y_m"}, s.pose_y_m);
  v.field({"pose_yaw_rad"}, s.pose_yaw_rad);
  visitStruct(v, "diag", s.diag);
  v.endGroup();
  v.beginGroup({"mpc"});
  v.field({"have_plan"}, s.have_plan);
  v.field({"plan_tick"}, s.plan_tick);
  visitArray(v, "last_solve_contact", s.last_solve_contact);
  visitStruct(v, "plan", s.plan);
  visitStruct(v, "input", s.mpc_in);
  visitStruct(v, "solver", s.mpc);
  v.endGroup();
  if (!v.failed()) core_.restoreState(s);

  visitStruct(v, "goal", goal_);
  visitEnum(v, "gripper", gripper_);
  if (arm_) {
    v.beginGroup({"arm"});
    arm_->visitState(v);
    v.endGroup();
  }
  estimation_.visitState(v);
}

}  // namespace locoman
