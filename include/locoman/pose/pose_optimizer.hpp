#pragma once
/// @file
/// Pose optimisation (paper eq. nlp_cost - fm) over the MPC horizon with
/// Ipopt 3.11: the NLP of pose_nlp.hpp per knot, solved either per knot
/// (one small NLP per knot) or stacked (one block-diagonal NLP over all
/// knots), chosen in config (docs/pose.md, docs/performance.md).
///
/// Usage, once per planning cycle:
///   PoseOptimizer pose(model, loadPoseConfig("config/controller/pose.yaml"));
///   PoseInput in;  ... num_knots, per knot: gripper target, force, refs ...
///   const PosePlan& plan = pose.solve(in);   // plan.knots[k].com_position_m, ...
///
/// Solver settings: one IpoptApplication for the optimiser's lifetime;
/// ReOptimizeTNLP whenever the NLP structure (knots per NLP, roll constraint,
/// obstacle count) is the one of the previous solve, else OptimizeTNLP; warm
/// start of primal and dual variables (x, z_L, z_U, lambda) per knot from the
/// last good solve (cold start the first time, after a structure change or
/// after resetWarmStart()); iterations bounded by max_iter, never CPU time;
/// print_level 0, no timing output.
///
/// Failure: a knot whose solve ends other than optimal / acceptable, or whose
/// point violates a bound or constraint by more than accept_violation_max, or
/// is not finite, keeps its last good reference (fresh = false) and reports
/// the status; before any good solve it reports the start point (valid = false).
/// Output values are always finite.
///
/// Cooperative slicing: setIterationHook() installs a function called after
/// every Ipopt iteration (from intermediate_callback), at every Hessian
/// evaluation (before the KKT factorisation), at every objective evaluation
/// at a new point (after the step, in the line search) and, in per-knot mode,
/// between two knot solves; PoseIterationInfo::point says which. A hook that
/// yields at kIterationEnd only gives one slice per iteration; yielding at
/// every point gives about three per iteration (docs/pose.md). Calling Coroutine::yield() there makes solve()
/// resumable across ticks on one thread; the result does not depend on where
/// it is suspended (tests: PoseOptimizer.CoroutineSolveIsBitIdentical).
///
/// Pattern (tests/unit/pose_optimizer_test.cpp, CoroutineSolveIsBitIdentical):
///   Coroutine co;                                   // at construction
///   pose.setIterationHook([](void* c, const PoseIterationInfo&) {
///     static_cast<Coroutine*>(c)->yield(); }, &co);
///   co.start(planning_body);   // planning_body(Coroutine&) calls pose.solve(in), ...
///   every tick: if (co.active()) co.resume();      // one slice per tick
/// The hook must not throw (Ipopt would report the solve as failed).
///
/// Determinism: the answer depends only on the inputs and State (warm start),
/// not on timing. Ipopt allocates on the heap inside a solve (planning work,
/// not the 1 kHz low level).

#include <cstdint>
#include <memory>
#include <string>

#include "locoman/model/robot_model.hpp"
#include "locoman/pose/pose_config.hpp"
#include "locoman/pose/pose_nlp.hpp"
#include "locoman/pose/pose_types.hpp"

namespace locoman {

/// Where the hook is called from.
enum class PoseHookPoint : std::uint8_t {
  kIterationEnd,    ///< Ipopt's intermediate_callback: an iteration (or the initialisation) finished
  kHessian,         ///< eval_h, once per iteration before the factorisation of the KKT system
  kTrialPoint,      ///< first evaluation at a new point (after the step computation: a line-search trial)
  kBetweenSolves,   ///< per-knot mode: one knot solved, the next not started
};

/// A set of hook points as bits (PlanningPipeline's yield points).
constexpr std::uint8_t poseHookBit(PoseHookPoint p) { return static_cast<std::uint8_t>(1u << static_cast<int>(p)); }
constexpr std::uint8_t kAllPoseHookPoints = 0x0F;

struct PoseIterationInfo {
  PoseHookPoint point = PoseHookPoint::kIterationEnd;
  int first_knot = 0;         ///< the NLP being solved covers knots [first_knot, first_knot + num_knots)
  int num_knots = 0;
  int iteration = 0;          ///< Ipopt iteration (at kIterationEnd: just finished, 0 = initialisation); -1 between solves
  bool between_solves = false;  ///< = (point == kBetweenSolves)
};

class PoseOptimizer {
 public:
  using IterationHook = void (*)(void* context, const PoseIterationInfo& info);

  /// Warm-start data of one knot (primal and dual), from its last good solve.
  struct KnotWarmStart {
    bool valid = false;
    std::array<double, kPoseVarsPerKnot> x{}, z_l{}, z_u{};
    std::array<double, kPoseMaxRowsPerKnot> lambda{};
  };
  /// Everything that affects later solves, in one value (snapshot = copy).
  struct State {
    std::array<KnotWarmStart, kPoseMaxKnots> warm{};
    int warm_rows = -1;                      ///< rows per knot the warm duals belong to
    std::array<PoseReference, kPoseMaxKnots> last_good{};  ///< per knot; valid = false if never solved
    PosePlan plan;                           ///< the latest cycle's answer
    std::uint64_t cycles = 0;
  };

  PoseOptimizer(const RobotModel& model, const PoseConfig& config);
  ~PoseOptimizer();
  PoseOptimizer(const PoseOptimizer&) = delete;
  PoseOptimizer& operator=(const PoseOptimizer&) = delete;

  /// Solves every knot of `in` (throws Error on malformed input: bad counts,
  /// non-finite values). Returns plan().
  const PosePlan& solve(const PoseInput& in);
  const PosePlan& plan() const { return state_.plan; }

  void setPreset(PosePreset preset);
  void setWeights(const PoseWeights& weights);
  const PoseWeights& weights() const;
  void setMode(PoseSolveMode mode) { config_.solver.mode = mode; }
  PoseSolveMode mode() const { return config_.solver.mode; }
  /// Next solve starts cold (keeps the last good references).
  void resetWarmStart();
  void setIterationHook(IterationHook hook, void* context) {
    hook_ = hook;
    hook_context_ = context;
  }

  const State& state() const { return state_; }
  void setState(const State& s) { state_ = s; }
  const PoseConfig& config() const { return config_; }
  const PoseNlp& nlp() const { return *nlp_; }

  /// Diagnostics (tests, never the cycle): runs Ipopt's derivative checker
  /// ("second-order", print all) on `in` at the point `x` (num_knots x 10,
  /// stacked) in a separate IpoptApplication and returns its report text.
  std::string derivativeCheck(const PoseInput& in, const double* x);

  struct Impl;  // the Ipopt side (TNLP, application, buffers)

 private:
  void solveRange(int first, int count, bool warm);
  void commitKnots(int first, int count, PoseStatus status, int iterations);

  PoseConfig config_;
  std::unique_ptr<PoseNlp> nlp_;
  std::unique_ptr<Impl> impl_;
  State state_;
  IterationHook hook_ = nullptr;
  void* hook_context_ = nullptr;
};

}  // namespace locoman
