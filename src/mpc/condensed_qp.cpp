#include "locoman/mpc/condensed_qp.hpp"

#include <cmath>

#include "locoman/core/error.hpp"
#include "locoman/core/rotation.hpp"

namespace locoman {
namespace {

/// Weight (N^-2) of the term 1/2 w |f_m - f_m_des|^2 on the decision f_m: zero
/// on the equality f_m = f_m_des, so the optimum is unchanged, but it puts the
/// unconstrained minimiser's f_m at f_m_des instead of at the huge values the
/// tiny force weight alpha would allow, which keeps the active-set solve as
/// accurate as the known-input form (1e-9 N instead of 1e-8 N).
constexpr double kFmAnchorWeight = 1.0;

bool finite(const Vec3& v) { return v.allFinite(); }
bool finite(const MpcState& s) {
  return finite(s.rpy_rad) && finite(s.position_m) && finite(s.omega_world_radps) && finite(s.velocity_world_mps);
}

}  // namespace

SrbVec srbStateVector(const MpcState& s, double gravity_mps2) {
  SrbVec x;
  x << s.rpy_rad, s.position_m, s.omega_world_radps, s.velocity_world_mps, gravity_mps2;
  return x;
}

CondensedQp::CondensedQp(const RobotModel& model, const MpcConfig& config)
    : model_(model), config_(config), horizon_(config.horizon) {
  if (horizon_ < 1 || horizon_ > kMpcMaxHorizon) throw Error("CondensedQp: horizon out of range");
  mass_kg_ = model.totalMass();
  inertia_body_ = model.bodyInertia();
  for (int i = 0; i < 12; ++i) q_diag_[i] = config.state_weights[i];
  q_diag_[12] = 0.0;
  problem_.reserve(maxVars(), maxRows(), rank());
  const int N = horizon_;
  ad_.assign(N, SrbMatA::Zero());
  bd_.assign(N, SrbMatBw::Zero());
  t_.assign(N * N, SrbMatBw::Zero());
  u_.assign(N * N, SrbMatBw::Zero());
  xfree_.assign(N + 1, SrbVec::Zero());
  xref_.assign(N, SrbVec::Zero());
  err_.assign(N, SrbVec::Zero());
  adj_.assign(N, SrbVec::Zero());
  wm_.assign(N, Wrench::Zero());
  wrench_maps_.resize(N);
  gw_ = VecX::Zero(6 * N);
  for (auto& row : var_index_) row.fill(-1);
  fm_index_.fill(-1);
}

bool CondensedQp::build(const MpcInput& in, bool dense_hessian) {
  const int N = horizon_;
  const double dt = config_.dt_s, g = model_.gravity();
  // ---- input checks (no NaN reaches the solver) ----
  bool ok = finite(in.state);
  for (int k = 0; k < N && ok; ++k) {
    ok = finite(in.reference[k]);
    for (int leg = 0; leg < kNumLegs && ok; ++leg)
      if (in.contact[k][leg]) ok = finite(in.foot_position_world_m[k][leg]);
    if (in.has_manipulation_force && ok)
      ok = finite(in.manipulation_force_world_n[k]) && finite(in.gripper_position_world_m[k]);
  }
  if (!ok) {
    problem_.reset(0, 0, 0, /*clear_dense=*/false);
    return false;
  }

  // ---- variables: 3 per stance foot and step (eq:swing_constr removes swing feet),
  //      then f_m of the step when it is a decision variable (eq:fm_constr) ----
  const bool fm_decision =
      in.has_manipulation_force && config_.manipulation_force == ManipulationForceForm::kDecision;
  int n = 0, feet = 0;
  for (int k = 0; k < N; ++k) {
    for (int leg = 0; leg < kNumLegs; ++leg) {
      var_index_[k][leg] = in.contact[k][leg] ? n : -1;
      if (in.contact[k][leg]) {
        n += 3;
        ++feet;
      }
    }
    fm_index_[k] = fm_decision ? n : -1;
    if (fm_decision) n += 3;
  }
  problem_.reset(n, kRowsPerFoot * feet + (fm_decision ? 3 * N : 0), 6 * N, /*clear_dense=*/false);

  // ---- per-step model: yaw (unwrapped) and lever arms from x_k ----
  x0_ = srbStateVector(in.state, g);
  double yaw_prev = in.state.rpy_rad.z();
  Vec3 lever_origin = in.state.position_m;
  double yaw_k = yaw_prev;
  for (int k = 0; k < N; ++k) {
    const SrbMatA A = srbContinuousA(yaw_k);
    const SrbMatBw Bw = srbContinuousBw(yaw_k, inertia_body_, mass_kg_);
    srbDiscretize(A, Bw, dt, ad_[k], bd_[k]);  // eq:A, eq:B -> A_d, B_d
    for (int leg = 0; leg < kNumLegs; ++leg)
      if (in.contact[k][leg]) wrench_maps_[k][leg] = forceToWrench(in.foot_position_world_m[k][leg] - lever_origin);
    // eq:fm_constr: f_m = f_m_des; as a known input its wrench (r_m x f_m, f_m)
    // drives the free response, as a decision variable it enters through G.
    wm_[k].setZero();
    fm_known_[k].setZero();
    if (in.has_manipulation_force) {
      fm_maps_[k] = forceToWrench(in.gripper_position_world_m[k] - lever_origin);
      fm_known_[k] = in.manipulation_force_world_n[k];
      if (!fm_decision) wm_[k] = fm_maps_[k] * in.manipulation_force_world_n[k];
    }
    // reference for x_{k+1}, yaw unwrapped against the previous step
    xref_[k] = srbStateVector(in.reference[k], g);
    const double yaw_ref = yaw_prev + wrapAngle(in.reference[k].rpy_rad.z() - yaw_prev);
    xref_[k][2] = yaw_ref;
    yaw_prev = yaw_ref;
    yaw_k = yaw_ref;
    lever_origin = in.reference[k].position_m;
  }

  // ---- free response and its error against the reference (eq:dyn_constr with u = 0) ----
  xfree_[0] = x0_;
  for (int k = 0; k < N; ++k) {
    xfree_[k + 1].noalias() = ad_[k] * xfree_[k];
    xfree_[k + 1].noalias() += bd_[k] * wm_[k];
    err_[k] = xfree_[k + 1] - xref_[k];
  }
  cost_constant_ = 0.0;
  for (int k = 0; k < N; ++k) cost_constant_ += err_[k].dot(q_diag_.cwiseProduct(err_[k]));
  // the decision f_m's 1/2 w |f_m|^2 - w f_m_des^T f_m is the constant -1/2 w |f_m_des|^2 at
  // f_m = f_m_des, not part of eq:cost
  if (fm_decision)
    for (int k = 0; k < N; ++k) cost_constant_ += 0.5 * kFmAnchorWeight * fm_known_[k].squaredNorm();

  // ---- T_{k,j} = A_k ... A_{j+1} B_j (k >= j) ----
  for (int j = 0; j < N; ++j) {
    T(j, j) = bd_[j];
    for (int k = j + 1; k < N; ++k) T(k, j) = srbAdTimes<6>(ad_[k], T(k - 1, j));
  }
  // ---- adjoint: U_{i,j} = Q T_{i,j} + A_{i+1}^T U_{i+1,j};  Hw_{ij} = B_i^T U_{i,j} (eq:cost) ----
  auto W = problem_.W();
  for (int j = 0; j < N; ++j) {
    U(N - 1, j) = q_diag_.asDiagonal() * T(N - 1, j);
    for (int i = N - 2; i >= j; --i) {
      U(i, j) = q_diag_.asDiagonal() * T(i, j);
      U(i, j) += srbAdTransposeTimes<6>(ad_[i + 1], U(i + 1, j));
    }
    for (int i = j; i < N; ++i) {
      const Eigen::Matrix<double, 6, 6> hij = 2.0 * bd_[i].transpose() * U(i, j);
      W.block<6, 6>(6 * i, 6 * j) = hij;
      if (i != j) W.block<6, 6>(6 * j, 6 * i) = hij.transpose();
    }
  }
  // ---- gradient over wrenches: lambda_k = Q e_k + A_{k+1}^T lambda_{k+1}, gw_k = 2 B_k^T lambda_k ----
  for (int k = N - 1; k >= 0; --k) {
    adj_[k] = q_diag_.cwiseProduct(err_[k]);
    if (k + 1 < N) adj_[k] += srbAdTransposeTimes<1>(ad_[k + 1], adj_[k + 1]);
    gw_.segment<6>(6 * k).noalias() = 2.0 * bd_[k].transpose() * adj_[k];
  }

  // ---- G (foot forces -> step wrench), gradient, diagonal, friction rows ----
  auto G = problem_.G();
  auto gvec = problem_.g();
  auto C = problem_.C();
  auto lo = problem_.lower();
  auto up = problem_.upper();
  problem_.hessianDiagonal().setConstant(2.0 * config_.force_weight);
  const double mu = config_.mu;
  int row = 0, step_start = 0;
  for (int k = 0; k < N; ++k) {
    QpStage stage;
    stage.var_offset = step_start;
    stage.row_offset = 6 * k;
    stage.row_count = 6;
    int stage_vars = 0;
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const int v = var_index_[k][leg];
      if (v < 0) continue;
      stage_vars += 3;
      G.block<6, 3>(6 * k, v) = wrench_maps_[k][leg];
      gvec.segment<3>(v).noalias() = wrench_maps_[k][leg].transpose() * gw_.segment<6>(6 * k);
      // eq:fric_constr
      const double rows[kRowsPerFoot][3] = {{1, 0, -mu}, {1, 0, mu}, {0, 1, -mu}, {0, 1, mu}, {0, 0, 1}};
      for (int r = 0; r < kRowsPerFoot; ++r)
        for (int c = 0; c < 3; ++c) C(row + r, v + c) = rows[r][c];
      up[row + 0] = 0.0;
      lo[row + 1] = 0.0;
      up[row + 2] = 0.0;
      lo[row + 3] = 0.0;
      lo[row + 4] = config_.fz_min_n;
      up[row + 4] = config_.fz_max_n;
      QpGroup grp;
      grp.var_offset = v;
      grp.var_count = 3;
      grp.row_offset = row;
      grp.row_count = kRowsPerFoot;
      problem_.groups().push_back(grp);
      row += kRowsPerFoot;
    }
    if (fm_decision) {
      // f_m of step k: its wrench in the step's stage, equality rows f_m = f_m_des (eq:fm_constr)
      const int v = fm_index_[k];
      stage_vars += 3;
      G.block<6, 3>(6 * k, v) = fm_maps_[k];
      gvec.segment<3>(v).noalias() = fm_maps_[k].transpose() * gw_.segment<6>(6 * k);
      gvec.segment<3>(v) -= kFmAnchorWeight * fm_known_[k];
      problem_.hessianDiagonal().segment<3>(v).setConstant(kFmAnchorWeight);
      for (int c = 0; c < 3; ++c) {
        C(row + c, v + c) = 1.0;
        lo[row + c] = fm_known_[k][c];
        up[row + c] = fm_known_[k][c];
      }
      QpGroup grp;
      grp.var_offset = v;
      grp.var_count = 3;
      grp.row_offset = row;
      grp.row_count = 3;
      problem_.groups().push_back(grp);
      row += 3;
    }
    stage.var_count = stage_vars;  // 0 in flight: an empty stage
    step_start += stage_vars;
    problem_.stages().push_back(stage);
  }
  problem_.objective_offset = cost_constant_;
  if (dense_hessian) {
    problem_.formDenseHessian(problem_.H());
    problem_.dense_hessian_valid = true;
  }
  return true;
}

void CondensedQp::unpack(const Eigen::Ref<const VecX>& u, MpcOutput& out) const {
  const int N = horizon_;
  SrbVec x = x0_;
  for (int k = 0; k < N; ++k) {
    Wrench w = wm_[k];
    if (fm_index_[k] >= 0) {
      out.manipulation_force_world_n[k] = u.segment<3>(fm_index_[k]);
      w.noalias() += fm_maps_[k] * u.segment<3>(fm_index_[k]);
    } else {
      out.manipulation_force_world_n[k] = fm_known_[k];
    }
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const int v = var_index_[k][leg];
      if (v < 0) {
        out.force_world_n[k][leg].setZero();
        continue;
      }
      out.force_world_n[k][leg] = u.segment<3>(v);
      w.noalias() += wrench_maps_[k][leg] * u.segment<3>(v);
    }
    const SrbVec xn = ad_[k] * x + bd_[k] * w;
    x = xn;
    MpcState& s = out.predicted[k];
    s.rpy_rad = x.segment<3>(SrbIndex::kTheta);
    s.position_m = x.segment<3>(SrbIndex::kPos);
    s.omega_world_radps = x.segment<3>(SrbIndex::kOmega);
    s.velocity_world_mps = x.segment<3>(SrbIndex::kVel);
  }
  for (int k = N; k < kMpcMaxHorizon; ++k) {
    for (auto& f : out.force_world_n[k]) f.setZero();
    out.manipulation_force_world_n[k].setZero();
    out.predicted[k] = MpcState{};
  }
  out.foot_force_world_n = out.force_world_n[0];
  out.horizon = N;
}

}  // namespace locoman
