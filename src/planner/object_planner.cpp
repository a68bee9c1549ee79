#include "locoman/planner/object_planner.hpp"

#include <cmath>

#include "locoman/config/config_node.hpp"
#include "locoman/core/error.hpp"
#include "object_model.hpp"

namespace locoman {
namespace {

/// Rows per step at most: 3 component bounds, 1 direction bound, 2 equalities, 3 state bounds.
constexpr int kMaxRowsPerStep = 3 + 1 + 2 + kObjectMaxDofs;

PlannerTrackingWeights parseWeights(const ConfigNode& n) {
  PlannerTrackingWeights w;
  w.position_weight = n.getDouble("position_weight", 0.0, 1e12);
  w.velocity_weight = n.getDouble("velocity_weight", 0.0, 1e12);
  w.force_weight = n.getDouble("force_weight", 1e-12, 1e6);
  return w;
}

void checkConfig(const PlannerConfig& c) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (c.max_iterations < 1 || !positive(c.tolerance)) throw Error("ObjectPlanner: max_iterations >= 1 and tolerance > 0");
  for (const PlannerTrackingWeights* w : {&c.lift, &c.carry, &c.door})
    if (!(w->position_weight >= 0.0) || !(w->velocity_weight >= 0.0) || !positive(w->force_weight) ||
        !std::isfinite(w->position_weight) || !std::isfinite(w->velocity_weight))
      throw Error("ObjectPlanner: weights must be finite, >= 0, force weights > 0");
  if (!(c.lift_vertical_force_max_n > c.lift_vertical_force_min_n) || !positive(c.lift_lateral_force_max_n) ||
      !(c.carry_vertical_force_max_n > c.carry_vertical_force_min_n) || !positive(c.carry_lateral_force_max_n) ||
      !positive(c.door_handle_force_max_n) || !positive(c.door_push_force_max_n))
    throw Error("ObjectPlanner: force bounds must be positive with max > min");
}

void checkDoor(const DoorModelParams& d) {
  if (!d.enabled) return;
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!d.hinge_position_m.allFinite() || !d.hinge_axis.allFinite() || !d.closed_direction.allFinite() ||
      std::abs(d.hinge_axis.norm() - 1.0) > 1e-9 || std::abs(d.closed_direction.norm() - 1.0) > 1e-9 ||
      std::abs(d.hinge_axis.dot(d.closed_direction)) > 1e-9)
    throw Error("ObjectPlanner: door hinge_axis and closed_direction must be unit and perpendicular");
  if (!positive(d.width_m) || !positive(d.thickness_m) || !positive(d.mass_kg) || !positive(d.handle_length_m) ||
      !positive(d.handle_mass_kg) || !positive(d.open_limit_rad))
    throw Error("ObjectPlanner: door sizes, masses and open limit must be > 0");
  if (!nonneg(d.damping_nms_per_rad) || !nonneg(d.spring_nm_per_rad) || !nonneg(d.coulomb_friction_nm) ||
      !nonneg(d.handle_spring_nm_per_rad) || !nonneg(d.handle_spring_preload_nm) ||
      !nonneg(d.handle_damping_nms_per_rad) || !nonneg(d.bottom_clearance_m) ||
      !d.handle_position_on_door_m.allFinite() || !(d.handle_max_rad > d.handle_min_rad) ||
      !std::isfinite(d.latch_angle_rad))
    throw Error("ObjectPlanner: door resistance terms must be finite and >= 0, handle max > min");
}

void fillQuasiStatic(const ObjectModel& m, ObjectPlan& out) {
  out.task = m.task.kind;
  out.horizon = m.horizon;
  out.dt_s = m.dt_s;
  out.num_dofs = m.ndof;
  for (int k = 0; k < kPlannerMaxHorizon; ++k) {
    const bool in = k < m.horizon;
    for (int i = 0; i < kObjectMaxDofs; ++i) {
      const bool used = in && i < m.ndof;
      out.q[k][i] = out.q_ref[k][i] = used ? m.q_ref[k][i] : 0.0;
      out.q_dot[k][i] = out.q_dot_ref[k][i] = used ? m.qd_ref[k][i] : 0.0;
    }
    out.force_on_object_world_n[k] = in ? m.f_qs[k] : Vec3::Zero();
    out.manipulation_force_world_n[k] = -out.force_on_object_world_n[k];
    out.object_position_world_m[k] = in ? m.graspPosition(out.q[k]) : Vec3::Zero();
  }
}

void zeroPlan(int horizon, double dt_s, ObjectTaskKind kind, ObjectPlan& out) {
  out = ObjectPlan{};
  out.task = kind;
  out.horizon = horizon;
  out.dt_s = dt_s;
}

}  // namespace

PlannerConfig parsePlannerConfig(const ConfigNode& n) {
  PlannerConfig c;
  c.solver = parseQpSolverKind(n.getEnum("solver", {"own", "alglib", "ipopt", "own_active_set"}));
  c.max_iterations = n.getInt("max_iterations", 1, 100000);
  c.tolerance = n.getDouble("tolerance", 1e-14, 1e-2);
  const ConfigNode lift = n.child("lift");
  c.lift = parseWeights(lift);
  c.lift_vertical_force_min_n = lift.getDouble("vertical_force_min_n", -1e4, 1e4);
  c.lift_vertical_force_max_n = lift.getDouble("vertical_force_max_n", -1e4, 1e4);
  if (!(c.lift_vertical_force_max_n > c.lift_vertical_force_min_n))
    lift.fail("vertical_force_max_n", "must be greater than vertical_force_min_n");
  c.lift_lateral_force_max_n = lift.getDouble("lateral_force_max_n", 1e-6, 1e4);
  const ConfigNode carry = n.child("carry");
  c.carry = parseWeights(carry);
  c.carry_vertical_force_min_n = carry.getDouble("vertical_force_min_n", -1e4, 1e4);
  c.carry_vertical_force_max_n = carry.getDouble("vertical_force_max_n", -1e4, 1e4);
  if (!(c.carry_vertical_force_max_n > c.carry_vertical_force_min_n))
    carry.fail("vertical_force_max_n", "must be greater than vertical_force_min_n");
  c.carry_lateral_force_max_n = carry.getDouble("lateral_force_max_n", 1e-6, 1e4);
  const ConfigNode door = n.child("door");
  c.door = parseWeights(door);
  c.door_handle_force_max_n = door.getDouble("handle_force_max_n", 1e-6, 1e4);
  c.door_push_force_max_n = door.getDouble("push_force_max_n", 1e-6, 1e4);
  return c;
}

namespace {
PlannerConfig parseRoot(const ConfigNode& root) {
  const PlannerConfig c = parsePlannerConfig(root.child("planner"));
  root.finish();
  return c;
}
}  // namespace

PlannerConfig loadPlannerConfig(const std::string& path) { return parseRoot(ConfigNode::loadFile(path)); }

PlannerConfig loadPlannerConfig(const std::string& path, const std::vector<ConfigOverride>& overrides) {
  return parseRoot(ConfigNode::loadFile(path, overrides));
}

PlannerConfig loadPlannerConfigFromString(const std::string& text, const std::string& source_name) {
  return parseRoot(ConfigNode::loadString(text, source_name));
}

// ---------------- ObjectPlanner ----------------

ObjectPlanner::ObjectPlanner(const PlannerConfig& config, int horizon, double dt_s, double gravity_mps2,
                             const DoorModelParams& door)
    : config_(config), horizon_(horizon), dt_s_(dt_s) {
  if (horizon < 1 || horizon > kPlannerMaxHorizon) throw Error("ObjectPlanner: horizon out of [1, 16]");
  if (!std::isfinite(dt_s) || !(dt_s > 0.0)) throw Error("ObjectPlanner: dt_s must be > 0");
  if (!std::isfinite(gravity_mps2) || !(gravity_mps2 > 0.0)) throw Error("ObjectPlanner: gravity must be > 0");
  checkConfig(config);
  checkDoor(door);
  model_ = std::make_unique<ObjectModel>(horizon, dt_s, gravity_mps2, door);
  const int n = 3 * horizon, m = kMaxRowsPerStep * horizon, nx = 2 * kObjectMaxDofs * horizon;
  problem_.reserve(n, m, 0);
  QpSettings settings;
  settings.max_iterations = config.max_iterations;
  settings.tolerance = config.tolerance;
  solver_ = makeQpSolver(config.solver, settings, n, m, 0);
  gamma_ = MatX::Zero(nx, n);
  qgamma_col_ = VecX::Zero(nx);
  xfree_ = xref_ = qdiag_ = err_ = VecX::Zero(nx);
  solution_ = VecX::Zero(n);
  zeroPlan(horizon, dt_s, ObjectTaskKind::kLift, state_.last_plan);
}

ObjectPlanner::~ObjectPlanner() = default;

bool ObjectPlanner::build() {
  ObjectModel& om = *model_;
  const int N = horizon_, nd = om.ndof, n = 3 * N;
  const int nx = 2 * nd * N;
  auto row_of = [nd](int k, int i) { return 2 * (k * nd + i); };
  // ---- condensed dynamics: x_{k+1} = Ad x_k + Bd (j_k^T f_k + b) (eq:obj_dyn, exact ZOH) ----
  auto G = gamma_.topLeftCorner(nx, n);
  G.setZero();
  for (int i = 0; i < nd; ++i) {
    const DofModel& d = om.dof[i];
    Eigen::Vector2d xf(om.q0[i], om.qd0[i]);
    for (int k = 0; k < N; ++k) {
      const int r = row_of(k, i);
      xf = d.ad * xf + d.bd * (d.bias + om.bias_step[k][i]);
      xfree_.segment<2>(r) = xf;
      xref_[r] = om.q_ref[k][i];
      xref_[r + 1] = om.qd_ref[k][i];
      qdiag_[r] = d.frozen ? 0.0 : om.weights.position_weight;
      qdiag_[r + 1] = d.frozen ? 0.0 : om.weights.velocity_weight;
      if (d.frozen) continue;
      if (k > 0)
        for (int j = 0; j < k; ++j) G.block<2, 3>(r, 3 * j).noalias() = d.ad * G.block<2, 3>(row_of(k - 1, i), 3 * j);
      G.block<2, 3>(r, 3 * k).noalias() = d.bd * om.jac[k][i].transpose();
    }
  }
  // ---- cost: |X - X_ref|^2_Q + w_f |F - F_qs|^2 = 1/2 F^T H F + g^T F + c0 ----
  const double wf = om.weights.force_weight;
  int m = 0;
  for (int i = 0; i < nd; ++i)
    if (om.dof[i].has_upper) m += N;
  m += N * (3 + (om.has_direction_row ? 1 : 0) + om.num_equalities);
  problem_.reset(n, m);
  auto H = problem_.H();
  auto g = problem_.g();
  auto err = err_.head(nx);
  err = xfree_.head(nx) - xref_.head(nx);
  cost_constant_ = err.dot(qdiag_.head(nx).cwiseProduct(err));
  for (int c = 0; c < n; ++c) {
    // column c of Q Gamma, then one column of Gamma^T Q Gamma (no temporaries)
    auto qc = qgamma_col_.head(nx);
    qc = qdiag_.head(nx).cwiseProduct(G.col(c));
    H.col(c).noalias() = 2.0 * G.transpose() * qc;
    g[c] = 2.0 * qc.dot(err);
  }
  for (int k = 0; k < N; ++k) {
    H.diagonal().segment<3>(3 * k).array() += 2.0 * wf;
    g.segment<3>(3 * k) -= 2.0 * wf * om.f_qs[k];
    cost_constant_ += wf * om.f_qs[k].squaredNorm();
  }
  problem_.dense_hessian_valid = true;
  problem_.objective_offset = cost_constant_;
  // ---- rows: force bounds, push direction, perpendicularity equalities, state bounds ----
  auto C = problem_.C();
  auto lo = problem_.lower();
  auto up = problem_.upper();
  int row = 0;
  for (int k = 0; k < N; ++k) {
    for (int c = 0; c < 3; ++c, ++row) {
      C(row, 3 * k + c) = 1.0;
      lo[row] = om.box_lo[c];
      up[row] = om.box_hi[c];
    }
    if (om.has_direction_row) {
      C.block<1, 3>(row, 3 * k) = om.direction[k].transpose();
      lo[row] = om.direction_lo;
      up[row] = om.direction_hi;
      ++row;
    }
    for (int e = 0; e < om.num_equalities; ++e, ++row) {
      C.block<1, 3>(row, 3 * k) = om.equality[k][e].transpose();
      lo[row] = 0.0;
      up[row] = 0.0;
    }
    for (int i = 0; i < nd; ++i) {
      if (!om.dof[i].has_upper) continue;
      const int r = row_of(k, i);
      C.row(row) = G.row(r);
      up[row] = om.dof[i].upper - xfree_[r];
      ++row;
    }
  }
  return row == m;
}

void ObjectPlanner::unpack(const Eigen::Ref<const VecX>& f, ObjectPlan& out) const {
  const ObjectModel& om = *model_;
  out.task = om.task.kind;
  out.horizon = horizon_;
  out.dt_s = dt_s_;
  out.num_dofs = om.ndof;
  for (int i = 0; i < kObjectMaxDofs; ++i) {
    // forward simulation of the model under the solution (more exact than the condensed map)
    Eigen::Vector2d x(i < om.ndof ? om.q0[i] : 0.0, i < om.ndof ? om.qd0[i] : 0.0);
    for (int k = 0; k < kPlannerMaxHorizon; ++k) {
      if (k >= horizon_ || i >= om.ndof) {
        out.q[k][i] = out.q_dot[k][i] = out.q_ref[k][i] = out.q_dot_ref[k][i] = 0.0;
        continue;
      }
      const DofModel& d = om.dof[i];
      x = d.ad * x + d.bd * (om.jac[k][i].dot(f.segment<3>(3 * k)) + d.bias + om.bias_step[k][i]);
      out.q[k][i] = x[0];
      out.q_dot[k][i] = x[1];
      out.q_ref[k][i] = om.q_ref[k][i];
      out.q_dot_ref[k][i] = om.qd_ref[k][i];
    }
  }
  for (int k = 0; k < kPlannerMaxHorizon; ++k) {
    const bool in = k < horizon_;
    out.force_on_object_world_n[k] = in ? Vec3(f.segment<3>(3 * k)) : Vec3::Zero();
    out.manipulation_force_world_n[k] = -out.force_on_object_world_n[k];
    out.object_position_world_m[k] = in ? om.graspPosition(out.q[k]) : Vec3::Zero();
  }
}

void ObjectPlanner::fallback(const ObjectTask& task, QpStatus status, const char* why, ObjectPlan& out) {
  ++state_.failures;
  ++state_.consecutive_failures;
  ObjectPlan& prev = state_.last_plan;
  if (state_.has_plan) {
    // shift by one step; the last step repeats
    const int N = horizon_;
    for (int k = 0; k + 1 < N; ++k) {
      prev.q[k] = prev.q[k + 1];
      prev.q_dot[k] = prev.q_dot[k + 1];
      prev.q_ref[k] = prev.q_ref[k + 1];
      prev.q_dot_ref[k] = prev.q_dot_ref[k + 1];
      prev.force_on_object_world_n[k] = prev.force_on_object_world_n[k + 1];
      prev.manipulation_force_world_n[k] = prev.manipulation_force_world_n[k + 1];
      prev.object_position_world_m[k] = prev.object_position_world_m[k + 1];
    }
    out = prev;
  } else if (why == nullptr || status != QpStatus::kInvalidProblem) {
    // the task was valid: its quasi-static plan is the safest first guess
    fillQuasiStatic(*model_, out);
  } else {
    zeroPlan(horizon_, dt_s_, task.kind, out);
  }
  out.status = status;
  out.iterations = 0;
  out.reused_previous = true;
  out.error = why ? why : qpStatusName(status);
}

bool ObjectPlanner::solve(const ObjectTask& task, ObjectPlan& out) {
  ++state_.solves;
  const char* why = model_->setup(task, &config_);
  if (why) {
    fallback(task, QpStatus::kInvalidProblem, why, out);
    return false;
  }
  if (!build()) {
    fallback(task, QpStatus::kInvalidProblem, "planner: inconsistent QP rows", out);
    return false;
  }
  const QpResult res = solver_->solve(problem_, solution_);
  if (res.status != QpStatus::kOptimal) {
    fallback(task, res.status, nullptr, out);
    out.iterations = res.iterations;
    return false;
  }
  unpack(solution_, out);
  out.status = res.status;
  out.iterations = res.iterations;
  out.cost = res.objective + cost_constant_;
  out.reused_previous = false;
  out.error = "";
  state_.last_plan = out;
  state_.has_plan = true;
  state_.consecutive_failures = 0;
  return true;
}

// ---------------- FixedForcePlanner ----------------

FixedForcePlanner::FixedForcePlanner(int horizon, double dt_s, double gravity_mps2, const DoorModelParams& door)
    : horizon_(horizon), dt_s_(dt_s) {
  if (horizon < 1 || horizon > kPlannerMaxHorizon) throw Error("FixedForcePlanner: horizon out of [1, 16]");
  if (!std::isfinite(dt_s) || !(dt_s > 0.0)) throw Error("FixedForcePlanner: dt_s must be > 0");
  if (!std::isfinite(gravity_mps2) || !(gravity_mps2 > 0.0)) throw Error("FixedForcePlanner: gravity must be > 0");
  checkDoor(door);
  model_ = std::make_unique<ObjectModel>(horizon, dt_s, gravity_mps2, door);
}

FixedForcePlanner::~FixedForcePlanner() = default;

bool FixedForcePlanner::solve(const ObjectTask& task, ObjectPlan& out) {
  const char* why = model_->setup(task, nullptr);
  if (why) {
    zeroPlan(horizon_, dt_s_, task.kind, out);
    out.status = QpStatus::kInvalidProblem;
    out.reused_previous = true;
    out.error = why;
    return false;
  }
  fillQuasiStatic(*model_, out);
  out.status = QpStatus::kOptimal;
  out.iterations = 0;
  out.cost = 0.0;
  out.reused_previous = false;
  out.error = "";
  return true;
}

}  // namespace locoman
