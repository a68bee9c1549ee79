#include "locoman/runtime/planning_pipeline.hpp"

#include "locoman/core/error.hpp"
#include "state_visit.hpp"

namespace locoman {
namespace {

// Coroutine stack for the planner + Ipopt + MUMPS call chain.
constexpr std::size_t kPlanningStackBytes = 4u << 20;

}  // namespace

PlanningPipeline::PlanningPipeline(ObjectPlanSource& source, PoseOptimizer& pose, int latency_ticks,
                                   int hooks_per_slice, std::uint8_t yield_points)
    : source_(source), pose_(pose), latency_ticks_(latency_ticks), hooks_per_slice_(hooks_per_slice),
      yield_points_(yield_points), co_(kPlanningStackBytes) {
  if (latency_ticks < 2) throw Error("planning pipeline: latency_ticks must be >= 2");
  if (hooks_per_slice < 1) throw Error("planning pipeline: hooks_per_slice must be >= 1");
  if ((yield_points & kAllPoseHookPoints) == 0) throw Error("planning pipeline: no yield point");
  // Every hooks_per_slice-th Ipopt hook point of the chosen kinds is a slice
  // boundary: the cycle yields back to the tick loop.
  pose_.setIterationHook(
      [](void* self, const PoseIterationInfo& info) {
        auto* p = static_cast<PlanningPipeline*>(self);
        if ((p->yield_points_ & poseHookBit(info.point)) == 0) return;
        if (++p->hooks_ % p->hooks_per_slice_ == 0) p->co_.yield();
      },
      this);
}

PlanningPipeline::~PlanningPipeline() {
  // A cycle still suspended inside Ipopt holds Ipopt's objects on the
  // coroutine's stack, which freeing the stack would leak: run it to its end
  // (bounded by the solver's iteration limit) so it unwinds. Not a 1 kHz path.
  while (co_.active()) co_.resume();
  pose_.setIterationHook(nullptr, nullptr);
}

bool PlanningPipeline::start(const PlanningJob& job, std::uint64_t tick) {
  if (armed_) return false;
  job_ = job;
  start_tick_ = tick;
  armed_ = true;
  finished_ = false;
  late_ = false;
  cycle_ok_ = false;
  slices_ = 0;
  hooks_ = 0;
  ++diag_.cycles_started;
  co_.start(&PlanningPipeline::body, this);
  return true;
}

void PlanningPipeline::body(Coroutine&, void* self) { static_cast<PlanningPipeline*>(self)->runCycle(); }

void PlanningPipeline::runCycle() {
  const int n = job_.pose.num_knots;
  ManipulationPlan& p = pending_;
  p.valid = false;
  p.base_tick = start_tick_;
  p.num_knots = n;
  p.dt_s = source_.dtS();
  bool ok = true;
  if (job_.has_task) {
    // eq:obj_dyn: the object's states and the force over the horizon.
    const bool planned = source_.solve(job_.task, p.object);
    if (!planned) {
      ++diag_.planner_failures;
      ok = false;
    }
    for (int k = 0; k < n; ++k) {
      const int j = k < p.object.horizon ? k : p.object.horizon - 1;
      p.gripper_target_m[k] = p.object.object_position_world_m[j];
      p.force_on_robot_world_n[k] = p.object.manipulation_force_world_n[j];
      if (job_.orientation_from_door_plan && job_.task.kind == ObjectTaskKind::kDoor) {
        PoseKnotInput& kn = job_.pose.knots[k];
        kn.roll_target_rad = job_.door_roll_base_rad - p.object.q[j][0];
        kn.rpy_ref_rad.z() = job_.door_yaw_base_rad + p.object.q[j][1];
      }
    }
  } else {
    p.object = ObjectPlan{};
    for (int k = 0; k < n; ++k) {
      p.gripper_target_m[k] = job_.static_target_m;
      p.force_on_robot_world_n[k] = Vec3::Zero();
    }
  }
  for (int k = 0; k < n; ++k) {
    job_.pose.knots[k].gripper_target_m = p.gripper_target_m[k];
    // The pose optimisation takes the force ON the object (eq:fm): -f_m.
    job_.pose.knots[k].force_n = job_.force_to_pose ? Vec3(-p.force_on_robot_world_n[k]) : Vec3(Vec3::Zero());
  }
  // eq:nlp_cost-fm; yields at every Ipopt hook point.
  p.pose = pose_.solve(job_.pose);
  diag_.last_pose_iterations = p.pose.iterations;
  if (!poseStatusGood(p.pose.status)) {
    ++diag_.pose_failures;
    ok = false;
  }
  // A failed pose keeps the last good poses (PoseOptimizer); they are usable once one exists.
  p.valid = p.pose.num_knots == n && p.pose.knots[0].valid;
  cycle_ok_ = ok;
}

void PlanningPipeline::step(std::uint64_t tick) {
  if (!armed_) return;
  if (!finished_) {
    co_.resume();
    ++slices_;
    if (!co_.active()) {
      finished_ = true;
      if (co_.status() == Coroutine::Status::kFailed) {
        // An exception inside the cycle (bad input): reported as a failed cycle.
        pending_.valid = false;
        cycle_ok_ = false;
        ++diag_.pose_failures;
      }
      diag_.last_slices = slices_;
      if (slices_ > diag_.max_slices) diag_.max_slices = slices_;
    }
  }
  const std::uint64_t publish_tick = start_tick_ + static_cast<std::uint64_t>(latency_ticks_);
  if (!finished_) {
    if (tick >= publish_tick) late_ = true;
    return;
  }
  if (late_) {
    ++diag_.cycles_late;
    diag_.consecutive_failures += 1;
    armed_ = false;
    return;
  }
  if (tick < publish_tick) return;
  if (pending_.valid) {
    published_ = pending_;
    ++diag_.cycles_published;
  }
  diag_.consecutive_failures = cycle_ok_ && pending_.valid ? 0 : diag_.consecutive_failures + 1;
  armed_ = false;
}

void PlanningPipeline::visitState(FieldVisitor& v) {
  visitStruct(v, "published", published_);
  visitStruct(v, "pending", pending_);
  visitStruct(v, "diagnostics", diag_);
}

}  // namespace locoman
