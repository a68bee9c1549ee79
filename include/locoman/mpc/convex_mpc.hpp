#pragma once
/// @file
/// Convex MPC over ground reaction forces (Di Carlo et al. 2018) with the
/// paper's optional manipulation force (loco-manipulation MPC, eq:dyn_1,
/// eq:dyn_2, eq:cost ... eq:fm_constr). The baseline MPC is the same with
/// `has_manipulation_force = false`.
///
/// Conventions: world frame REP-103 (z up); the robot position is the trunk
/// centre (the SRB origin of RobotModel); every force is the force ON the robot
/// (ground reaction at a foot; f_m is the force the object/door exerts on the
/// gripper, e.g. (0, 0, -m g) for a held mass). Step k of the horizon applies
/// the inputs u_k over [k dt, (k+1) dt) and the reference of step k is the
/// target for the state x_{k+1} (eq:cost).
///
/// Usage (locomotion layer, every solve_every_ticks ticks):
///   ConvexMpc mpc(model, loadMpcConfig("config/controller/mpc.yaml"));
///   MpcInput in; ... fill state, feet, contact, reference ...
///   MpcOutput out;
///   mpc.solve(in, out);            // out.foot_force_world_n[leg]
/// solve() allocates nothing; a failed or iteration-capped QP returns false,
/// and `out` then holds the previous plan shifted by one step (swing feet of
/// the new schedule set to zero), with `out.reused_previous = true`.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "locoman/config/config_node.hpp"

#include "locoman/core/types.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/qp/qp_solver.hpp"
#include "locoman/mpc/mpc_diagnostics.hpp"

namespace locoman {

class ConfigNode;

/// Largest horizon any config may ask for (fixed-size input/output records).
constexpr int kMpcMaxHorizon = 16;

/// How the loco-manipulation MPC carries the planned manipulation force f_m
/// (eq:fm_constr). kDecision: f_m is a QP variable per horizon step (3 per
/// step, with its moment r_m x f_m in the step's wrench), fixed by the
/// equality rows f_m = f_m_des, the paper's form. kKnownInput: f_m is
/// eliminated into the free response. Both give the same forces and states
/// (tests/unit/mpc_test.cpp); the known input is the smaller QP.
enum class ManipulationForceForm : int { kDecision = 0, kKnownInput = 1 };
const char* manipulationForceFormName(ManipulationForceForm form);

struct MpcConfig {
  int horizon = 10;              ///< N
  double dt_s = 0.05;            ///< prediction step
  int solve_every_ticks = 33;    ///< controller ticks between solves (about 30 Hz at 1 kHz)
  /// Q_r diagonal on [roll, pitch, yaw, x, y, z, wx, wy, wz, vx, vy, vz] (eq:cost).
  std::array<double, 12> state_weights{{0.25, 0.25, 10, 2, 2, 50, 0, 0, 0.3, 0.2, 0.2, 0.1}};
  double force_weight = 4e-5;    ///< R_r = alpha I on every force (eq:cost)
  double mu = 0.6;               ///< friction pyramid coefficient (eq:fric_constr)
  double fz_min_n = 0.0;         ///< normal-force bounds per stance foot
  double fz_max_n = 250.0;
  QpSolverKind solver = QpSolverKind::kOwnActiveSet;
  int max_iterations = 50;       ///< QP iteration cap
  double tolerance = 1e-9;       ///< QP optimality tolerance
  /// YAML `manipulation_force: decision | known_input` (optional, default decision).
  ManipulationForceForm manipulation_force = ManipulationForceForm::kDecision;
};

/// Parses the `mpc:` keys of a node (strict; errors name file:line:key).
MpcConfig parseMpcConfig(const ConfigNode& node);
/// Loads config/controller/mpc.yaml (strict: unknown keys are errors).
MpcConfig loadMpcConfig(const std::string& path);
/// Same with `--set` overrides applied to the file's tree first (ConfigNode::loadFile).
MpcConfig loadMpcConfig(const std::string& path, const std::vector<ConfigOverride>& overrides);
/// Same from text (tests); `source_name` stands in for the file name.
MpcConfig loadMpcConfigFromString(const std::string& text, const std::string& source_name);

/// The 12 physical SRB states (the 13th, g, is implicit).
struct MpcState {
  Vec3 rpy_rad = Vec3::Zero();              ///< ZYX Euler angles
  Vec3 position_m = Vec3::Zero();           ///< trunk centre, world
  Vec3 omega_world_radps = Vec3::Zero();    ///< angular velocity, world
  Vec3 velocity_world_mps = Vec3::Zero();   ///< linear velocity, world
};

using MpcContact = std::array<bool, kNumLegs>;

struct MpcInput {
  MpcState state;                                            ///< x_0
  /// Foot positions (world) per horizon step; for feet in contact this is the
  /// stance point. Fill every step (e.g. all equal to the current feet, or
  /// with the planned footholds after touch-down). Ignored for swing feet.
  std::array<std::array<Vec3, kNumLegs>, kMpcMaxHorizon> foot_position_world_m{};
  /// Contact schedule: contact[k][leg] for input step k (eq:swing_constr).
  std::array<MpcContact, kMpcMaxHorizon> contact{};
  /// Reference for x_{k+1}, k = 0..N-1 (eq:cost).
  std::array<MpcState, kMpcMaxHorizon> reference{};
  /// Loco-manipulation MPC: the planned force on the robot at the gripper per
  /// step, f_m_des of eq:fm_constr (a QP variable fixed to it, or an eliminated
  /// input: MpcConfig::manipulation_force); false gives the baseline MPC.
  bool has_manipulation_force = false;
  std::array<Vec3, kMpcMaxHorizon> manipulation_force_world_n{};
  std::array<Vec3, kMpcMaxHorizon> gripper_position_world_m{};

  /// Every entry zero (Eigen leaves a default-constructed vector uninitialised).
  MpcInput() {
    for (auto& step : foot_position_world_m)
      for (Vec3& f : step) f.setZero();
    for (Vec3& f : manipulation_force_world_n) f.setZero();
    for (Vec3& g : gripper_position_world_m) g.setZero();
  }

  /// Convenience: same feet for every step.
  void setFeetConstant(const std::array<Vec3, kNumLegs>& feet_world_m) {
    for (auto& step : foot_position_world_m) step = feet_world_m;
  }
};

struct MpcOutput {
  /// Forces for the first step, per foot (zero for swing feet), world frame.
  std::array<Vec3, kNumLegs> foot_force_world_n{};
  /// Whole-horizon forces force_world_n[k][leg].
  std::array<std::array<Vec3, kNumLegs>, kMpcMaxHorizon> force_world_n{};
  /// The manipulation force on the robot per step that the solution used: the
  /// QP's f_m variables in the decision form (equal to the input to rounding),
  /// the input itself in the known-input form; zero for the baseline.
  std::array<Vec3, kMpcMaxHorizon> manipulation_force_world_n{};
  /// Predicted states x_1..x_N under the returned forces.
  std::array<MpcState, kMpcMaxHorizon> predicted{};
  int horizon = 0;
  QpStatus status = QpStatus::kInvalidProblem;
  int iterations = 0;
  double cost = 0.0;               ///< eq:cost at the solution (sum of both norms)
  bool reused_previous = false;    ///< QP failed; this is the previous plan shifted
  int stance_variables = 0;        ///< number of QP variables (3 per stance foot-step, + 3 per step for a decision f_m)

  /// Every force zero (Eigen leaves a default-constructed vector uninitialised).
  MpcOutput() {
    for (Vec3& f : foot_force_world_n) f.setZero();
    for (auto& step : force_world_n)
      for (Vec3& f : step) f.setZero();
    for (Vec3& f : manipulation_force_world_n) f.setZero();
  }
};

class SrbModel;
class CondensedQp;

class ConvexMpc {
 public:
  /// Preallocates every buffer for config.horizon; throws Error on a bad config.
  ConvexMpc(const RobotModel& model, const MpcConfig& config);
  ~ConvexMpc();
  ConvexMpc(const ConvexMpc&) = delete;
  ConvexMpc& operator=(const ConvexMpc&) = delete;

  /// Builds and solves the QP. Returns true on an optimal solve; false when
  /// the QP failed (then `out` is the previous plan shifted by one step, or zero
  /// forces when there is none yet, and reused_previous is set). Never NaN.
  bool solve(const MpcInput& in, MpcOutput& out);

  /// Everything of the MPC that decides its future outputs besides its
  /// inputs: the previous plan (the fallback of a failed solve) and the
  /// diagnostics counters. The QP workspace (condensed matrices, solver
  /// buffers, solution vector) is rebuilt by every solve and is not part of
  /// it, so restoreState(state()) + the same inputs give the same bits as an
  /// uninterrupted run. Fixed-size: a copy is a snapshot (allocation-free).
  struct State {
    MpcOutput previous;
    bool has_previous = false;
    MpcDiagnostics diagnostics;
  };
  const State& state() const { return state_; }
  void restoreState(const State& state) { state_ = state; }

  const MpcConfig& config() const { return config_; }
  const MpcDiagnostics& diagnostics() const { return state_.diagnostics; }
  /// The QP of the latest solve (tests, benchmarks, the solver cross-check).
  const QpProblem& lastProblem() const;
  /// Solves the latest QP again with another solver (tests/benchmarks only:
  /// this may allocate). Returns the forces in `x` (QP variable order).
  QpResult resolveWith(QpSolver& solver, Eigen::Ref<VecX> x) const;

 private:
  MpcConfig config_;
  std::unique_ptr<CondensedQp> qp_;
  std::unique_ptr<QpSolver> solver_;
  VecX solution_;
  State state_;
};

}  // namespace locoman
