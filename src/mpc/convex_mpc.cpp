#include "locoman/mpc/convex_mpc.hpp"

#include <cmath>

#include "locoman/config/config_node.hpp"
#include "locoman/core/error.hpp"
#include "locoman/mpc/condensed_qp.hpp"

namespace locoman {

const char* manipulationForceFormName(ManipulationForceForm form) {
  return form == ManipulationForceForm::kDecision ? "decision" : "known_input";
}

MpcConfig parseMpcConfig(const ConfigNode& n) {
  MpcConfig c;
  c.horizon = n.getInt("horizon", 1, kMpcMaxHorizon);
  c.dt_s = n.getDouble("dt_s", 1e-3, 1.0);
  c.solve_every_ticks = n.getInt("solve_every_ticks", 1, 10000);
  const auto w = n.getDoubleList("state_weights", 12, 0.0, 1e6);
  for (int i = 0; i < 12; ++i) c.state_weights[i] = w[i];
  c.force_weight = n.getDouble("force_weight", 1e-12, 1e3);
  c.mu = n.getDouble("mu", 0.01, 3.0);
  c.fz_min_n = n.getDouble("fz_min_n", 0.0, 1e4);
  c.fz_max_n = n.getDouble("fz_max_n", 0.0, 1e5);
  if (!(c.fz_max_n > c.fz_min_n)) n.fail("fz_max_n", "must be greater than fz_min_n");
  c.solver = parseQpSolverKind(n.getEnum("solver", {"own", "alglib", "ipopt", "own_active_set"}));
  c.max_iterations = n.getInt("max_iterations", 1, 10000);
  c.tolerance = n.getDouble("tolerance", 1e-14, 1e-2);
  if (n.has("manipulation_force"))
    c.manipulation_force = n.getEnum("manipulation_force", {"decision", "known_input"}) == "decision"
                               ? ManipulationForceForm::kDecision
                               : ManipulationForceForm::kKnownInput;
  return c;
}

namespace {
MpcConfig parseRoot(const ConfigNode& root) {
  const MpcConfig c = parseMpcConfig(root.child("mpc"));
  root.finish();
  return c;
}
}  // namespace

MpcConfig loadMpcConfig(const std::string& path) { return parseRoot(ConfigNode::loadFile(path)); }

MpcConfig loadMpcConfig(const std::string& path, const std::vector<ConfigOverride>& overrides) {
  return parseRoot(ConfigNode::loadFile(path, overrides));
}

MpcConfig loadMpcConfigFromString(const std::string& text, const std::string& source_name) {
  return parseRoot(ConfigNode::loadString(text, source_name));
}

ConvexMpc::ConvexMpc(const RobotModel& model, const MpcConfig& config) : config_(config) {
  if (config.horizon < 1 || config.horizon > kMpcMaxHorizon) throw Error("ConvexMpc: horizon out of range");
  if (!(config.dt_s > 0.0) || !(config.force_weight > 0.0) || !(config.mu > 0.0) ||
      !(config.fz_max_n > config.fz_min_n) || config.max_iterations < 1 || !(config.tolerance > 0.0))
    throw Error("ConvexMpc: invalid configuration");
  for (double w : config.state_weights)
    if (!(w >= 0.0) || !std::isfinite(w)) throw Error("ConvexMpc: state weights must be finite and >= 0");
  qp_ = std::make_unique<CondensedQp>(model, config);
  QpSettings settings;
  settings.max_iterations = config.max_iterations;
  settings.tolerance = config.tolerance;
  solver_ = makeQpSolver(config.solver, settings, qp_->maxVars(), qp_->maxRows(), qp_->rank());
  solution_ = VecX::Zero(qp_->maxVars());
}

ConvexMpc::~ConvexMpc() = default;

const QpProblem& ConvexMpc::lastProblem() const { return qp_->problem(); }

QpResult ConvexMpc::resolveWith(QpSolver& solver, Eigen::Ref<VecX> x) const {
  return solver.solve(qp_->problem(), x);
}

bool ConvexMpc::solve(const MpcInput& in, MpcOutput& out) {
  ++state_.diagnostics.solves;
  QpResult res;
  const bool built = qp_->build(in, solver_->kind() != QpSolverKind::kOwn && solver_->kind() != QpSolverKind::kOwnActiveSet);
  if (built) {
    res = solver_->solve(qp_->problem(), solution_);
  } else {
    res.status = QpStatus::kInvalidProblem;
  }
  state_.diagnostics.last_status = static_cast<std::int32_t>(res.status);
  state_.diagnostics.last_iterations = res.iterations;
  if (res.status == QpStatus::kOptimal) {
    qp_->unpack(solution_, out);
    out.status = res.status;
    out.iterations = res.iterations;
    out.cost = res.objective + qp_->costConstant();
    out.reused_previous = false;
    out.stance_variables = qp_->numVars();
    state_.diagnostics.last_cost = out.cost;
    state_.diagnostics.consecutive_failures = 0;
    state_.previous = out;
    state_.has_previous = true;
    return true;
  }
  // Failure: shift the previous plan by one step and reuse it; feet that are
  // not in stance in the new schedule get zero force.
  ++state_.diagnostics.failures;
  ++state_.diagnostics.consecutive_failures;
  const int N = config_.horizon;
  if (state_.has_previous) {
    for (int k = 0; k + 1 < N; ++k) {
      state_.previous.force_world_n[k] = state_.previous.force_world_n[k + 1];
      state_.previous.predicted[k] = state_.previous.predicted[k + 1];
      state_.previous.manipulation_force_world_n[k] = state_.previous.manipulation_force_world_n[k + 1];
    }
  } else {
    state_.previous = MpcOutput{};
    state_.previous.horizon = N;
  }
  out = state_.previous;
  for (int k = 0; k < N; ++k)
    for (int leg = 0; leg < kNumLegs; ++leg)
      if (!in.contact[k][leg]) out.force_world_n[k][leg].setZero();
  out.foot_force_world_n = out.force_world_n[0];
  out.status = res.status;
  out.iterations = res.iterations;
  out.reused_previous = true;
  out.stance_variables = qp_->numVars();
  return false;
}

}  // namespace locoman
