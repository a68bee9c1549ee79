#pragma once
/// @file
/// The object manipulation planner (paper eq:obj_dyn): a linear MPC over the
/// object's states, A_m dX_o/dt = f_mu + f_m, with the same horizon N and step
/// dt as the robot MPC, solved as one QP with the project's QP solver (own
/// dual active set by default; Ipopt for cross-checks).
///
/// Model. Each task (object_task.hpp) has up to 3 decoupled generalized
/// coordinates q_i with X_o = [q_i, q_i_dot] and, per coordinate,
///   M_i q_i_ddot = -K_i q_i - D_i q_i_dot + b_i + j_{i,k}^T f_k      (eq:obj_dyn)
/// where M_i is the diagonal of A_m (mass or inertia), -K q - D q_dot + b the
/// external forces f_mu (gravity -m g; hinge spring, damping, Coulomb
/// friction -F_c against opening; handle spring and preload), and f_k in R^3
/// the force the robot applies ON the object over step k (world frame), mapped
/// to the coordinate by j_{i,k} (lift: e_z; carry: the unit axes; door: the
/// lever arm times the push direction at the step's reference angle).
/// Exact ZOH over dt gives x_{k+1} = Ad x_k + Bd (j_k^T f_k + b).
///
/// QP over F = [f_0 .. f_{N-1}] (3N variables, states condensed out):
///   min sum_k sum_i w_q (q_{i,k+1} - q_ref)^2 + w_qd (q_dot_{i,k+1} - q_dot_ref)^2
///            + w_f |f_k - f_qs,k|^2
/// with f_qs,k the quasi-static force at the reference state (FixedForcePlanner),
/// subject to, per step: component bounds on f_k (lift/carry: vertical
/// [min, max], lateral |.| <= max), a bound on the push along the task
/// direction (door: 0 <= d_k . f_k <= max, the robot only pushes), equality
/// rows that keep the force perpendicular to the surface (door push:
/// u(theta) . f = a . f = 0, i.e. f along the door normal; handle: f along the
/// lever tip's tangent), and upper state bounds (handle <= its stop, door <=
/// its open limit).
///
/// Output (ObjectPlan): per step the planned object state x_{k+1}, the force on
/// the object f_k, the manipulation force on the robot's gripper
/// f_m,k = -f_k (the convention of MpcInput::manipulation_force_world_n, e.g.
/// (0, 0, -m g) for a held mass at rest), and the planned grasp-point
/// position at t_{k+1} (the gripper target for pose optimization).
///
/// Usage (planning cycle):
///   ObjectPlanner planner(loadPlannerConfig("config/controller/planner.yaml"),
///                         mpc_cfg.horizon, mpc_cfg.dt_s, model.gravity(), door_params);
///   ObjectTask task; task.kind = ObjectTaskKind::kLift; task.lift = {...};
///   ObjectPlan plan;
///   planner.solve(task, plan);   // plan.manipulation_force_world_n[k] -> MPC, pose
/// solve() allocates nothing after construction (own solvers). A failed solve
/// (bad input, infeasible, iteration cap) returns false; `out` is then the
/// last good plan shifted by one step (or, before any, the quasi-static plan
/// of the task), with reused_previous = true, the QP status and a reason.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "locoman/config/config_node.hpp"

#include "locoman/planner/object_task.hpp"
#include "locoman/qp/qp_problem.hpp"
#include "locoman/qp/qp_solver.hpp"

namespace locoman {

class ConfigNode;

struct PlannerTrackingWeights {
  double position_weight = 1e6;   ///< w_q on the coordinate (m^-2 or rad^-2)
  double velocity_weight = 1e3;   ///< w_qd on its rate
  double force_weight = 1e-4;     ///< w_f on |f - f_qs|^2 (N^-2)
};

struct PlannerConfig {
  QpSolverKind solver = QpSolverKind::kOwnActiveSet;
  int max_iterations = 100;
  double tolerance = 1e-9;
  PlannerTrackingWeights lift, carry, door;
  double lift_vertical_force_min_n = 0.0;    ///< the gripper holds, it does not push down
  double lift_vertical_force_max_n = 300.0;
  double lift_lateral_force_max_n = 50.0;
  double carry_vertical_force_min_n = 0.0;
  double carry_vertical_force_max_n = 300.0;
  double carry_lateral_force_max_n = 100.0;
  double door_handle_force_max_n = 40.0;     ///< along the lever tip's tangent
  double door_push_force_max_n = 100.0;      ///< along the door normal
};

/// Parses the `planner:` keys of a node (strict; errors name file:line:key).
PlannerConfig parsePlannerConfig(const ConfigNode& node);
/// Loads config/controller/planner.yaml (strict).
PlannerConfig loadPlannerConfig(const std::string& path);
/// Same with `--set` overrides applied to the file's tree first (ConfigNode::loadFile).
PlannerConfig loadPlannerConfig(const std::string& path, const std::vector<ConfigOverride>& overrides);
PlannerConfig loadPlannerConfigFromString(const std::string& text, const std::string& source_name);

/// The plan over the horizon (fixed size). Coordinates per task: lift q[.][0]
/// = grasp height; carry q[.][0..2] = grasp x, y, z; door q[.][0] = handle
/// angle, q[.][1] = door angle.
struct ObjectPlan {
  ObjectTaskKind task = ObjectTaskKind::kLift;
  int horizon = 0;
  double dt_s = 0.0;
  int num_dofs = 0;
  /// Planned x_{k+1} (at t_{k+1}) and its reference.
  std::array<std::array<double, kObjectMaxDofs>, kPlannerMaxHorizon> q{}, q_dot{}, q_ref{}, q_dot_ref{};
  /// Force the robot applies on the object over step k, world.
  std::array<Vec3, kPlannerMaxHorizon> force_on_object_world_n{};
  /// f_m,k = -force_on_object: the force the object exerts ON the gripper
  /// (MpcInput::manipulation_force_world_n).
  std::array<Vec3, kPlannerMaxHorizon> manipulation_force_world_n{};
  /// Planned grasp point (gripper target) at t_{k+1}, world.
  std::array<Vec3, kPlannerMaxHorizon> object_position_world_m{};
  QpStatus status = QpStatus::kInvalidProblem;
  int iterations = 0;
  double cost = 0.0;              ///< the QP cost above at the solution (with its constant)
  bool reused_previous = false;   ///< failed: this is the previous plan shifted (or quasi-static)
  const char* error = "";         ///< why it failed (static text), "" when optimal
};

/// Where the pipeline takes the object plan from: the planner or the fixed force.
class ObjectPlanSource {
 public:
  virtual ~ObjectPlanSource() = default;
  /// Plans `task` over the horizon into `out`; false when `out` is a fallback.
  virtual bool solve(const ObjectTask& task, ObjectPlan& out) = 0;
  virtual int horizon() const = 0;
  virtual double dtS() const = 0;
};

struct ObjectModel;  // per-task model (src/planner/object_model.hpp)

class ObjectPlanner final : public ObjectPlanSource {
 public:
  /// The mutable state, one value (snapshot = copy).
  struct State {
    ObjectPlan last_plan;
    bool has_plan = false;
    std::uint64_t solves = 0;
    std::uint64_t failures = 0;
    int consecutive_failures = 0;
  };

  /// Preallocates everything for `horizon` steps of `dt_s`; throws Error on a
  /// bad config, horizon outside [1, kPlannerMaxHorizon], dt <= 0, or gravity <= 0.
  ObjectPlanner(const PlannerConfig& config, int horizon, double dt_s, double gravity_mps2,
                const DoorModelParams& door = DoorModelParams{});
  ~ObjectPlanner() override;
  ObjectPlanner(const ObjectPlanner&) = delete;
  ObjectPlanner& operator=(const ObjectPlanner&) = delete;

  bool solve(const ObjectTask& task, ObjectPlan& out) override;
  int horizon() const override { return horizon_; }
  double dtS() const override { return dt_s_; }

  const State& state() const { return state_; }
  void restoreState(const State& s) { state_ = s; }
  const PlannerConfig& config() const { return config_; }
  /// The QP of the latest solve (tests: the Ipopt cross-check).
  const QpProblem& lastProblem() const { return problem_; }
  /// Constant of the latest QP: plan cost = QP objective + this.
  double costConstant() const { return cost_constant_; }

 private:
  bool build();
  void unpack(const Eigen::Ref<const VecX>& f, ObjectPlan& out) const;
  void fallback(const ObjectTask& task, QpStatus status, const char* why, ObjectPlan& out);

  PlannerConfig config_;
  int horizon_ = 0;
  double dt_s_ = 0.0;
  std::unique_ptr<ObjectModel> model_;
  std::unique_ptr<QpSolver> solver_;
  QpProblem problem_;
  MatX gamma_;            ///< condensed state map, rows 2 (k ndof + i) + {0, 1}
  VecX xfree_, xref_, qdiag_, err_, qgamma_col_, solution_;
  double cost_constant_ = 0.0;
  State state_;
};

/// The fixed-force variant (paper E3 comparison): the quasi-static force over
/// the whole horizon, no optimisation. Lift and carry: the object's weight,
/// force on the object (0, 0, m g), f_m = (0, 0, -m g); door: the force that
/// balances the hinge's static resistance at the reference angle along the
/// push direction. The object states and positions follow the task's
/// reference, as the planner's would. Always succeeds on valid input;
/// invalid input gives false with a zero-force plan and the reason.
class FixedForcePlanner final : public ObjectPlanSource {
 public:
  FixedForcePlanner(int horizon, double dt_s, double gravity_mps2, const DoorModelParams& door = DoorModelParams{});
  ~FixedForcePlanner() override;
  bool solve(const ObjectTask& task, ObjectPlan& out) override;
  int horizon() const override { return horizon_; }
  double dtS() const override { return dt_s_; }

 private:
  int horizon_ = 0;
  double dt_s_ = 0.0;
  std::unique_ptr<ObjectModel> model_;
};

}  // namespace locoman
