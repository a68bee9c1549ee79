#pragma once
/// @file
/// The planning stack of the paper (object manipulation planner, eq:obj_dyn
/// -> pose optimisation, eq:nlp_cost-fm) spread over the ticks of one
/// planning period, on the controller's one thread.
///
/// Schedule (docs/architecture.md, "The planning pipeline"):
///  - start(job, tick) at a planning tick t0 arms a cycle with a copy of the
///    job (object task and pose inputs as observed at t0);
///  - every tick, step() resumes the cycle's coroutine once. The body runs
///    the object planner (one QP, tens of us) in its first slice, then the
///    pose optimisation, which yields after every `hooks_per_slice` Ipopt hook
///    points of the kinds in `yield_points` (iteration ends, Hessian, trial
///    points, between knot solves: PoseOptimizer::setIterationHook), so a
///    slice is a bounded amount of work;
///  - at t0 + latency_ticks the finished cycle's result is published
///    (published(), with its base tick t0). The split is by work done, the
///    publication at a fixed tick: the same inputs give the same ticks and the
///    same bytes, in simulation, on hardware and in replay. A cycle that has
///    not finished by then runs on to its end (a solve is never cut off in
///    the middle: Ipopt's state lives on the coroutine's stack), its result is
///    dropped as late, counted in diagnostics, and the last published plan
///    stays; the next cycle starts at the first planning tick after it.
///
/// Time base: knot k of a plan is the pose at t0 + (k + 1) dt (dt the MPC
/// step), the instant of the MPC's reference[k] for a solve at t0.
///
/// Allocation: the coroutine stack is allocated once; the planner allocates
/// nothing; Ipopt allocates inside its solve (docs/performance.md).

#include <algorithm>
#include <cstdint>
#include <memory>

#include "locoman/core/coroutine.hpp"
#include "locoman/core/field_visitor.hpp"
#include "locoman/planner/object_planner.hpp"
#include "locoman/pose/pose_optimizer.hpp"
#include "locoman/pose/pose_types.hpp"

namespace locoman {

/// What one planning cycle plans (filled by the mission controller at t0).
struct PlanningJob {
  /// true: the object task is planned (eq:obj_dyn) and gives the gripper
  /// targets and forces; false: the gripper targets are `static_target_m`
  /// with zero force (reaching).
  bool has_task = false;
  ObjectTask task;
  Vec3 static_target_m = Vec3::Zero();
  /// false: the pose optimisation sees no force (the baseline controller knows
  /// nothing of the object); the plan's forces are still reported.
  bool force_to_pose = true;
  PoseInput pose;                 ///< knots' gripper targets and forces are overwritten by the cycle
  /// A door handle held by a fixed grasp (eq:Xe with orientation; needs a
  /// door task and pose.constrain_roll): knot k's roll target becomes
  /// door_roll_base_rad - q_k[0] (the lever turns the gripper, and with it the
  /// trunk, about the door normal, the robot's forward axis) and its yaw
  /// reference door_yaw_base_rad + q_k[1] (the door turns it about the hinge),
  /// from the plan's handle and door angles of that knot.
  bool orientation_from_door_plan = false;
  double door_roll_base_rad = 0.0;
  double door_yaw_base_rad = 0.0;
};

/// Where an instant falls between a plan's knots: knot j and j1 = min(j + 1, last), weight w of j1.
struct PlanKnots {
  int j = 0;
  int j1 = 0;
  double w = 0.0;
};

/// A published plan: the robot reference and manipulation force per knot.
struct ManipulationPlan {
  /// The knots around t_s after base_tick (knot j is the pose at base + (j + 1) dt; clamped to the first
  /// and the last knot). The one sampler of a plan: samplePlanPose (door_motion.hpp) and the mission
  /// controller's samplePlan (manipulation/plan_sample.hpp) interpolate between these.
  PlanKnots knotsAt(double t_s) const {
    const int last = num_knots - 1;
    const double x = std::clamp(t_s / dt_s - 1.0, 0.0, static_cast<double>(last));
    PlanKnots k;
    k.j = std::min(static_cast<int>(x), last);
    k.j1 = std::min(k.j + 1, last);
    k.w = x - k.j;
    return k;
  }

  bool valid = false;
  std::uint64_t base_tick = 0;    ///< t0 of the cycle that produced it
  int num_knots = 0;
  double dt_s = 0.05;
  PosePlan pose;                  ///< trunk pose, arm angle, arm torque per knot
  ObjectPlan object;              ///< object states and forces (when the job had a task)
  /// Force ON the robot at the gripper per knot (MpcInput convention).
  std::array<Vec3, kPoseMaxKnots> force_on_robot_world_n{};
  std::array<Vec3, kPoseMaxKnots> gripper_target_m{};
};

struct PlanningPipelineDiagnostics {
  std::uint64_t cycles_started = 0;
  std::uint64_t cycles_published = 0;
  std::uint64_t cycles_late = 0;        ///< not finished at the publication tick (dropped)
  std::uint64_t planner_failures = 0;
  std::uint64_t pose_failures = 0;
  int consecutive_failures = 0;         ///< planner or pose failures since the last good cycle
  int last_slices = 0;                  ///< resumes the latest cycle took
  int max_slices = 0;
  int last_pose_iterations = 0;
};

class PlanningPipeline {
 public:
  /// `source` (the planner or the fixed-force variant) and `pose` must outlive
  /// the pipeline. `latency_ticks` >= 2; `hooks_per_slice` >= 1: Ipopt hook
  /// points (pose_optimizer.hpp) of the kinds in `yield_points` (poseHookBit;
  /// at least one) run between two yields; the other kinds do not count.
  PlanningPipeline(ObjectPlanSource& source, PoseOptimizer& pose, int latency_ticks, int hooks_per_slice = 1,
                   std::uint8_t yield_points = kAllPoseHookPoints);
  ~PlanningPipeline();
  PlanningPipeline(const PlanningPipeline&) = delete;
  PlanningPipeline& operator=(const PlanningPipeline&) = delete;

  /// Arms a cycle at `tick`; false (nothing armed) while the previous one runs.
  bool start(const PlanningJob& job, std::uint64_t tick);
  /// One slice of the running cycle; publishes at its publication tick.
  void step(std::uint64_t tick);
  /// True while a cycle is armed and not yet published or dropped.
  bool busy() const { return armed_; }
  const ManipulationPlan& published() const { return published_; }
  const PlanningPipelineDiagnostics& diagnostics() const { return diag_; }
  /// Forgets the published plan (a new phase must not use the last one's).
  void invalidate() { published_.valid = false; }
  /// Visits the state between cycles field by field: the published and the
  /// pending plan and the diagnostics (start() rewrites everything else).
  /// A snapshot is whole only while !busy(): a running cycle's state is on
  /// the coroutine's stack (inside Ipopt), which cannot be saved.
  void visitState(FieldVisitor& v);

 private:
  static void body(Coroutine& co, void* self);
  void runCycle();

  ObjectPlanSource& source_;
  PoseOptimizer& pose_;
  int latency_ticks_;
  int hooks_per_slice_;
  std::uint8_t yield_points_;
  int hooks_ = 0;
  Coroutine co_;
  PlanningJob job_;
  ManipulationPlan pending_;
  ManipulationPlan published_;
  bool armed_ = false;
  bool finished_ = false;   ///< the body returned; waiting for the publication tick
  bool late_ = false;       ///< the publication tick passed before the body returned
  bool cycle_ok_ = false;
  std::uint64_t start_tick_ = 0;
  int slices_ = 0;
  PlanningPipelineDiagnostics diag_;
};

}  // namespace locoman
