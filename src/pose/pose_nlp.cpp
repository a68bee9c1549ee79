#include "locoman/pose/pose_nlp.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "locoman/core/error.hpp"
#include "locoman/core/rotation.hpp"

namespace locoman {
namespace {

constexpr int kP = 0, kTh = 3, kQ = 6, kF = 7;

// Rotation factor and its first two derivatives about one axis.
void axisMats(int axis, double angle, Mat3 out[3]) {
  const double c = std::cos(angle), s = std::sin(angle);
  for (int i = 0; i < 3; ++i) out[i].setZero();
  const int u = (axis + 1) % 3, v = (axis + 2) % 3;  // the rotated plane (u, v)
  out[0](axis, axis) = 1.0;
  out[0](u, u) = c;
  out[0](u, v) = -s;
  out[0](v, u) = s;
  out[0](v, v) = c;
  out[1](u, u) = -s;
  out[1](u, v) = -c;
  out[1](v, u) = c;
  out[1](v, v) = -s;
  out[2](u, u) = -c;
  out[2](u, v) = s;
  out[2](v, u) = -s;
  out[2](v, v) = -c;
}

bool finite(const Vec3& v) { return v.allFinite(); }

}  // namespace

Vec3 armComOffsetInBody(const RobotModel& model, double q) {
  const ArmConfig& a = model.config().arm;
  const double kappa = a.link_mass_kg / model.totalMass();
  return kappa * (a.mount_m + 0.5 * a.link_length_m * Vec3(std::cos(q), 0.0, -std::sin(q)));
}

int doorFramePostObstacles(const Vec3& hinge_m, const Vec3& closed_direction, double door_width_m, double gap_m,
                           double post_width_m, double post_depth_m, PoseObstacle* out) {
  const Vec3 u = closed_direction.normalized();
  const double r = 0.5 * std::hypot(post_width_m, post_depth_m);
  const Vec3 a = hinge_m + u * (-gap_m - 0.5 * post_width_m);
  const Vec3 b = hinge_m + u * (door_width_m + gap_m + 0.5 * post_width_m);
  out[0] = {a.x(), a.y(), r};
  out[1] = {b.x(), b.y(), r};
  return 2;
}

PoseNlp::PoseNlp(const RobotModel& model, const PoseConfig& config) : model_(model), config_(config) {
  if (!(config.hip_height_max_m > config.hip_height_min_m)) throw Error("PoseNlp: empty hip height band");
  const ArmConfig& a = model.config().arm;
  q_min_ = a.joint_min_rad + config.arm_joint_margin_rad;
  q_max_ = a.joint_max_rad - config.arm_joint_margin_rad;
  if (!(q_max_ > q_min_)) throw Error("PoseNlp: the arm joint margin leaves no range");
  weights_ = config.weights;
  const double L = a.link_length_m;
  torque_b_ = Vec3(0.0, 0.0, -L);
  torque_d_ = Vec3(-L, 0.0, 0.0);
  num_check_ = config.collision.num_body_points + config.collision.num_arm_points;
  jac_nnz_ = 4 * 4 + 14 + 3;
  in_.num_knots = 1;
  rebuildPoints();
}

void PoseNlp::rebuildPoints() {
  const ArmConfig& a = model_.config().arm;
  const double kappa = a.link_mass_kg / model_.totalMass();
  const double L = a.link_length_m;
  const Vec3 ex(1.0, 0.0, 0.0), ez(0.0, 0.0, 1.0);
  // c(q) = c_legs + kappa (mount + L/2 (cos q ex - sin q ez)); a body point s becomes s - c(q).
  const Vec3 c0 = in_.com_offset_legs_body_m + kappa * a.mount_m;
  const Vec3 bc = -kappa * 0.5 * L * ex, dc = kappa * 0.5 * L * ez;
  auto body = [&](const Vec3& s) {
    PointCoeffs p;
    p.a = s - c0;
    p.b = bc;
    p.d = dc;
    return p;
  };
  auto arm = [&](double frac) {
    PointCoeffs p;
    p.a = a.mount_m - c0;
    p.b = frac * L * ex + bc;
    p.d = -frac * L * ez + dc;
    return p;
  };
  for (int leg = 0; leg < kNumLegs; ++leg) hips_[leg] = body(model_.hipOffset(leg));
  gripper_ = arm(1.0);
  trunk_ = body(Vec3::Zero());
  int n = 0;
  for (int i = 0; i < config_.collision.num_body_points; ++i) check_[n++] = body(config_.collision.body_points_m[i]);
  for (int i = 0; i < config_.collision.num_arm_points; ++i) check_[n++] = arm(config_.collision.arm_fractions[i]);
}

void PoseNlp::setInput(const PoseInput& in) {
  if (in.num_knots < 1 || in.num_knots > kPoseMaxKnots)
    throw Error("PoseNlp: num_knots " + std::to_string(in.num_knots) + " outside 1.." + std::to_string(kPoseMaxKnots));
  if (in.num_obstacles < 0 || in.num_obstacles > kPoseMaxObstacles)
    throw Error("PoseNlp: num_obstacles " + std::to_string(in.num_obstacles) + " outside 0.." +
                std::to_string(kPoseMaxObstacles));
  if (!finite(in.com_offset_legs_body_m)) throw Error("PoseNlp: non-finite CoM offset");
  if (!(in.held_mass_kg >= 0.0) || !std::isfinite(in.held_mass_kg) || !finite(in.held_com_offset_m) ||
      !(in.support_weight >= 0.0) || !std::isfinite(in.support_weight))
    throw Error("PoseNlp: held mass and support weight must be finite and >= 0, the CoM offset finite");
  for (int k = 0; k < in.num_knots; ++k) {
    const PoseKnotInput& c = in.knots[k];
    if (!finite(c.gripper_target_m) || !finite(c.force_n) || !std::isfinite(c.com_height_ref_m) ||
        !finite(c.rpy_ref_rad) || !std::isfinite(c.roll_target_rad) || !std::isfinite(c.pitch_target_rad) ||
        !std::isfinite(c.arm_target_rad) || !std::isfinite(c.ground_height_m))
      throw Error("PoseNlp: knot " + std::to_string(k) + " has a non-finite value");
    if (in.has_support && !(c.support_min_x_m <= c.support_max_x_m && c.support_min_y_m <= c.support_max_y_m &&
                            std::isfinite(c.support_min_x_m) && std::isfinite(c.support_max_x_m) &&
                            std::isfinite(c.support_min_y_m) && std::isfinite(c.support_max_y_m)))
      throw Error("PoseNlp: knot " + std::to_string(k) + " needs a finite support region with min <= max");
  }
  for (int o = 0; o < in.num_obstacles; ++o) {
    const PoseObstacle& ob = in.obstacles[o];
    if (!std::isfinite(ob.x_m) || !std::isfinite(ob.y_m) || !(ob.radius_m >= 0.0) || !std::isfinite(ob.radius_m))
      throw Error("PoseNlp: obstacle " + std::to_string(o) + " needs a finite centre and radius >= 0");
  }
  in_ = in;
  const int orientation_rows = (in.constrain_roll ? 1 : 0) + (in.constrain_pitch_and_arm ? 2 : 0);
  rows_ = 10 + orientation_rows + num_check_ * in.num_obstacles;
  jac_nnz_ = 4 * 4 + 14 + 3 + orientation_rows + num_check_ * in.num_obstacles * 6;
  rebuildPoints();
}

int PoseNlp::pairIndex(int i, int j) {
  if (i > j) std::swap(i, j);
  static const int idx[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};
  return idx[i][j];
}

PoseNlp::Rotations PoseNlp::rotations(const double* x) {
  Mat3 X[3], Y[3], Z[3];
  axisMats(0, x[kTh + 0], X);
  axisMats(1, x[kTh + 1], Y);
  axisMats(2, x[kTh + 2], Z);
  // R = Z Y X; derivative orders per angle (roll -> X, pitch -> Y, yaw -> Z).
  auto prod = [&](int orx, int ory, int orz) -> Mat3 { return Z[orz] * Y[ory] * X[orx]; };
  Rotations r;
  r.R = prod(0, 0, 0);
  r.d1[0] = prod(1, 0, 0);
  r.d1[1] = prod(0, 1, 0);
  r.d1[2] = prod(0, 0, 1);
  for (int i = 0; i < 3; ++i)
    for (int j = i; j < 3; ++j) {
      int o[3] = {0, 0, 0};
      ++o[i];
      ++o[j];
      r.d2[pairIndex(i, j)] = prod(o[0], o[1], o[2]);
    }
  return r;
}

PoseNlp::PointEval PoseNlp::evalPoint(const PointCoeffs& c, const Rotations& r, const double* x) {
  const double cq = std::cos(x[kQ]), sq = std::sin(x[kQ]);
  const Vec3 v = c.a + cq * c.b + sq * c.d;
  const Vec3 v1 = -sq * c.b + cq * c.d;
  const Vec3 v2 = -cq * c.b - sq * c.d;
  PointEval e;
  e.P = Vec3(x[0], x[1], x[2]) + r.R * v;
  e.dq = r.R * v1;
  e.dqq = r.R * v2;
  for (int i = 0; i < 3; ++i) {
    e.dth[i] = r.d1[i] * v;
    e.dthq[i] = r.d1[i] * v1;
  }
  for (int i = 0; i < 6; ++i) e.dthth[i] = r.d2[i] * v;
  return e;
}

double PoseNlp::torque(const Rotations& r, const double* x) const {
  const double cq = std::cos(x[kQ]), sq = std::sin(x[kQ]);
  const Vec3 w = cq * torque_b_ + sq * torque_d_;
  return Vec3(x[kF], x[kF + 1], x[kF + 2]).dot(r.R * w);
}

void PoseNlp::bounds(int k, double* x_l, double* x_u, double* g_l, double* g_u) const {
  const PoseKnotInput& c = in_.knots[k];
  for (int i = 0; i < kPoseVarsPerKnot; ++i) {
    x_l[i] = -kPoseInfinity;
    x_u[i] = kPoseInfinity;
  }
  x_l[kTh] = config_.roll_min_rad;
  x_u[kTh] = config_.roll_max_rad;
  x_l[kTh + 1] = config_.pitch_min_rad;
  x_u[kTh + 1] = config_.pitch_max_rad;
  x_l[kTh + 2] = c.rpy_ref_rad.z() - config_.yaw_deviation_rad;
  x_u[kTh + 2] = c.rpy_ref_rad.z() + config_.yaw_deviation_rad;
  x_l[kQ] = q_min_;
  x_u[kQ] = q_max_;
  int r = 0;
  for (int leg = 0; leg < kNumLegs; ++leg, ++r) {
    g_l[r] = c.ground_height_m + config_.hip_height_min_m;
    g_u[r] = c.ground_height_m + config_.hip_height_max_m;
  }
  for (int i = 0; i < 3; ++i, ++r) g_l[r] = g_u[r] = c.gripper_target_m[i];
  for (int i = 0; i < 3; ++i, ++r) g_l[r] = g_u[r] = c.force_n[i];
  if (in_.constrain_roll) {
    g_l[r] = g_u[r] = c.roll_target_rad;
    ++r;
  }
  if (in_.constrain_pitch_and_arm) {
    g_l[r] = g_u[r] = c.pitch_target_rad;
    ++r;
    g_l[r] = g_u[r] = c.arm_target_rad;
    ++r;
  }
  for (int p = 0; p < num_check_; ++p)
    for (int o = 0; o < in_.num_obstacles; ++o, ++r) {
      const double d = in_.obstacles[o].radius_m + config_.collision.clearance_m;
      g_l[r] = d * d;
      g_u[r] = kPoseInfinity;
    }
}

void PoseNlp::supportRange(int k, double* lo, double* hi) const {
  // Static balance: (M p_r + m X_obj) / (M + m) in the support region, X_obj = target + offset (fixed by eq. Xe).
  const PoseKnotInput& c = in_.knots[k];
  const double M = model_.totalMass(), m = in_.held_mass_kg;
  const Vec3 obj = c.gripper_target_m + in_.held_com_offset_m;
  lo[0] = ((M + m) * c.support_min_x_m - m * obj.x()) / M;
  hi[0] = ((M + m) * c.support_max_x_m - m * obj.x()) / M;
  lo[1] = ((M + m) * c.support_min_y_m - m * obj.y()) / M;
  hi[1] = ((M + m) * c.support_max_y_m - m * obj.y()) / M;
}

double PoseNlp::supportExcess(int k, const double* x, int axis) const {
  double lo[2], hi[2];
  supportRange(k, lo, hi);
  if (x[axis] > hi[axis]) return x[axis] - hi[axis];
  if (x[axis] < lo[axis]) return x[axis] - lo[axis];
  return 0.0;
}

double PoseNlp::cost(int k, const double* x) const {
  const PoseKnotInput& c = in_.knots[k];
  const Rotations r = rotations(x);
  const double ez = x[2] - c.com_height_ref_m;
  double f = weights_.com_height * ez * ez;
  if (in_.has_support) {
    for (int a = 0; a < 2; ++a) {
      const double e = supportExcess(k, x, a);
      f += in_.support_weight * e * e;
    }
  }
  for (int i = 0; i < 3; ++i) {
    const double e = x[kTh + i] - c.rpy_ref_rad[i];
    f += weights_.rpy[i] * e * e;
  }
  const double tau = torque(r, x);
  return f + weights_.arm_torque * tau * tau;
}

void PoseNlp::gradient(int k, const double* x, double* g) const {
  const PoseKnotInput& c = in_.knots[k];
  const Rotations r = rotations(x);
  for (int i = 0; i < kPoseVarsPerKnot; ++i) g[i] = 0.0;
  g[2] = 2.0 * weights_.com_height * (x[2] - c.com_height_ref_m);
  if (in_.has_support)
    for (int a = 0; a < 2; ++a) g[a] = 2.0 * in_.support_weight * supportExcess(k, x, a);
  for (int i = 0; i < 3; ++i) g[kTh + i] = 2.0 * weights_.rpy[i] * (x[kTh + i] - c.rpy_ref_rad[i]);
  // tau = f . R w(q)
  const double cq = std::cos(x[kQ]), sq = std::sin(x[kQ]);
  const Vec3 w = cq * torque_b_ + sq * torque_d_, w1 = -sq * torque_b_ + cq * torque_d_;
  const Vec3 f(x[kF], x[kF + 1], x[kF + 2]);
  const double tau = f.dot(r.R * w);
  const double s = 2.0 * weights_.arm_torque * tau;
  for (int i = 0; i < 3; ++i) g[kTh + i] += s * f.dot(r.d1[i] * w);
  g[kQ] += s * f.dot(r.R * w1);
  const Vec3 Rw = r.R * w;
  for (int i = 0; i < 3; ++i) g[kF + i] += s * Rw[i];
}

void PoseNlp::constraints(int k, const double* x, double* g) const {
  (void)k;
  const Rotations r = rotations(x);
  int row = 0;
  for (int leg = 0; leg < kNumLegs; ++leg) g[row++] = evalPoint(hips_[leg], r, x).P.z();
  const Vec3 grip = evalPoint(gripper_, r, x).P;
  for (int i = 0; i < 3; ++i) g[row++] = grip[i];
  for (int i = 0; i < 3; ++i) g[row++] = x[kF + i];
  if (in_.constrain_roll) g[row++] = x[kTh];
  if (in_.constrain_pitch_and_arm) {
    g[row++] = x[kTh + 1];
    g[row++] = x[kQ];
  }
  for (int p = 0; p < num_check_; ++p) {
    const Vec3 P = evalPoint(check_[p], r, x).P;
    for (int o = 0; o < in_.num_obstacles; ++o) {
      const double dx = P.x() - in_.obstacles[o].x_m, dy = P.y() - in_.obstacles[o].y_m;
      g[row++] = dx * dx + dy * dy;
    }
  }
}

void PoseNlp::jacobianPattern(int* rows, int* cols) const {
  int n = 0, row = 0;
  auto put = [&](int r, int c) {
    rows[n] = r;
    cols[n] = c;
    ++n;
  };
  for (int leg = 0; leg < kNumLegs; ++leg, ++row)
    for (int c : {2, kTh, kTh + 1, kQ}) put(row, c);  // z does not depend on yaw
  for (int i = 0; i < 3; ++i, ++row) {  // gripper x, y, z; z has no yaw term
    put(row, kP + i);
    put(row, kTh);
    put(row, kTh + 1);
    if (i < 2) put(row, kTh + 2);
    put(row, kQ);
  }
  for (int i = 0; i < 3; ++i, ++row) put(row, kF + i);
  if (in_.constrain_roll) put(row++, kTh);
  if (in_.constrain_pitch_and_arm) {
    put(row++, kTh + 1);
    put(row++, kQ);
  }
  for (int p = 0; p < num_check_; ++p)
    for (int o = 0; o < in_.num_obstacles; ++o, ++row)
      for (int c : {0, 1, kTh, kTh + 1, kTh + 2, kQ}) put(row, c);
}

void PoseNlp::hessianPattern(int* rows, int* cols) {
  int n = 0;
  for (int i = 0; i < kPoseVarsPerKnot; ++i)
    for (int j = 0; j <= i; ++j) {
      rows[n] = i;
      cols[n] = j;
      ++n;
    }
}

void PoseNlp::jacobianValues(int k, const double* x, double* values) const {
  (void)k;
  const Rotations r = rotations(x);
  int n = 0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const PointEval e = evalPoint(hips_[leg], r, x);
    values[n++] = 1.0;
    values[n++] = e.dth[0].z();
    values[n++] = e.dth[1].z();
    values[n++] = e.dq.z();
  }
  const PointEval g = evalPoint(gripper_, r, x);
  for (int i = 0; i < 3; ++i) {
    values[n++] = 1.0;
    values[n++] = g.dth[0][i];
    values[n++] = g.dth[1][i];
    if (i < 2) values[n++] = g.dth[2][i];
    values[n++] = g.dq[i];
  }
  for (int i = 0; i < 3; ++i) values[n++] = 1.0;
  if (in_.constrain_roll) values[n++] = 1.0;
  if (in_.constrain_pitch_and_arm) {
    values[n++] = 1.0;
    values[n++] = 1.0;
  }
  for (int p = 0; p < num_check_; ++p) {
    const PointEval e = evalPoint(check_[p], r, x);
    for (int o = 0; o < in_.num_obstacles; ++o) {
      const double dx = e.P.x() - in_.obstacles[o].x_m, dy = e.P.y() - in_.obstacles[o].y_m;
      values[n++] = 2.0 * dx;
      values[n++] = 2.0 * dy;
      for (int i = 0; i < 3; ++i) values[n++] = 2.0 * (dx * e.dth[i].x() + dy * e.dth[i].y());
      values[n++] = 2.0 * (dx * e.dq.x() + dy * e.dq.y());
    }
  }
}

void PoseNlp::hessianValues(int k, const double* x, double obj_factor, const double* lambda, double* values) const {
  KnotHessian H;
  hessianBlock(k, x, obj_factor, lambda, H);
  int n = 0;
  for (int i = 0; i < kPoseVarsPerKnot; ++i)
    for (int j = 0; j <= i; ++j) values[n++] = H(i, j);
}

MatX PoseNlp::hessianDense(int k, const double* x, double obj_factor, const double* lambda) const {
  KnotHessian H;
  hessianBlock(k, x, obj_factor, lambda, H);
  return H;
}

void PoseNlp::hessianBlock(int k, const double* x, double obj_factor, const double* lambda, KnotHessian& H) const {
  (void)k;
  H.setZero();
  const Rotations r = rotations(x);
  // Adds lambda * e . Hessian(P) over the (Theta, q) block (P is linear in p).
  auto addPoint = [&](const PointEval& e, const Vec3& wv) {
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) H(kTh + i, kTh + j) += wv.dot(e.dthth[pairIndex(i, j)]);
      const double t = wv.dot(e.dthq[i]);
      H(kTh + i, kQ) += t;
      H(kQ, kTh + i) += t;
    }
    H(kQ, kQ) += wv.dot(e.dqq);
  };

  // Cost.
  if (obj_factor != 0.0) {
    H(2, 2) += obj_factor * 2.0 * weights_.com_height;
    if (in_.has_support)
      for (int a = 0; a < 2; ++a)
        if (supportExcess(k, x, a) != 0.0) H(a, a) += obj_factor * 2.0 * in_.support_weight;
    for (int i = 0; i < 3; ++i) H(kTh + i, kTh + i) += obj_factor * 2.0 * weights_.rpy[i];
    const double cq = std::cos(x[kQ]), sq = std::sin(x[kQ]);
    const Vec3 w = cq * torque_b_ + sq * torque_d_, w1 = -sq * torque_b_ + cq * torque_d_;
    const Vec3 f(x[kF], x[kF + 1], x[kF + 2]);
    // Gradient and Hessian of tau over (Theta, q, f).
    Eigen::Matrix<double, 7, 1> gt;
    Eigen::Matrix<double, 7, 7> Ht;
    Ht.setZero();
    const Vec3 Rw = r.R * w, Rw1 = r.R * w1;
    for (int i = 0; i < 3; ++i) gt[i] = f.dot(r.d1[i] * w);
    gt[3] = f.dot(Rw1);
    for (int i = 0; i < 3; ++i) gt[4 + i] = Rw[i];
    const double tau = f.dot(Rw);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) Ht(i, j) = f.dot(r.d2[pairIndex(i, j)] * w);
      Ht(i, 3) = Ht(3, i) = f.dot(r.d1[i] * w1);
      const Vec3 Riw = r.d1[i] * w;
      for (int j = 0; j < 3; ++j) Ht(i, 4 + j) = Ht(4 + j, i) = Riw[j];
    }
    Ht(3, 3) = -tau;  // w'' = -w
    for (int j = 0; j < 3; ++j) Ht(3, 4 + j) = Ht(4 + j, 3) = Rw1[j];
    const Eigen::Matrix<double, 7, 7> Hc = 2.0 * weights_.arm_torque * (gt * gt.transpose() + tau * Ht);
    H.block<7, 7>(kTh, kTh) += obj_factor * Hc;
  }

  // Constraints.
  int row = 0;
  for (int leg = 0; leg < kNumLegs; ++leg, ++row)
    if (lambda[row] != 0.0) addPoint(evalPoint(hips_[leg], r, x), Vec3(0.0, 0.0, lambda[row]));
  {
    const Vec3 l(lambda[row], lambda[row + 1], lambda[row + 2]);
    if (!l.isZero(0.0)) addPoint(evalPoint(gripper_, r, x), l);
    row += 3;
  }
  row += 3;  // force rows are linear
  if (in_.constrain_roll) ++row;
  if (in_.constrain_pitch_and_arm) row += 2;  // linear
  for (int p = 0; p < num_check_; ++p) {
    const PointEval e = evalPoint(check_[p], r, x);
    // J (3 x 7 over p, Theta, q) of the horizontal part of P.
    Eigen::Matrix<double, 2, 7> J;
    J.setZero();
    J(0, 0) = 1.0;
    J(1, 1) = 1.0;
    for (int i = 0; i < 3; ++i) {
      J(0, 3 + i) = e.dth[i].x();
      J(1, 3 + i) = e.dth[i].y();
    }
    J(0, 6) = e.dq.x();
    J(1, 6) = e.dq.y();
    for (int o = 0; o < in_.num_obstacles; ++o, ++row) {
      const double lam = lambda[row];
      if (lam == 0.0) continue;
      const double dx = e.P.x() - in_.obstacles[o].x_m, dy = e.P.y() - in_.obstacles[o].y_m;
      H.block<7, 7>(0, 0) += 2.0 * lam * J.transpose() * J;
      addPoint(e, Vec3(2.0 * lam * dx, 2.0 * lam * dy, 0.0));
    }
  }
}

MatX PoseNlp::jacobianDense(int k, const double* x) const {
  int rows[kPoseMaxJacobianPerKnot], cols[kPoseMaxJacobianPerKnot];
  double vals[kPoseMaxJacobianPerKnot];
  jacobianPattern(rows, cols);
  jacobianValues(k, x, vals);
  MatX J = MatX::Zero(rows_, kPoseVarsPerKnot);
  for (int i = 0; i < jac_nnz_; ++i) J(rows[i], cols[i]) += vals[i];
  return J;
}

void PoseNlp::initialGuess(int k, double* x) const {
  const PoseKnotInput& c = in_.knots[k];
  x[kTh] = in_.constrain_roll ? c.roll_target_rad : c.rpy_ref_rad.x();
  x[kTh] = std::min(config_.roll_max_rad, std::max(config_.roll_min_rad, x[kTh]));
  x[kTh + 1] = in_.constrain_pitch_and_arm ? c.pitch_target_rad : c.rpy_ref_rad.y();
  x[kTh + 1] = std::min(config_.pitch_max_rad, std::max(config_.pitch_min_rad, x[kTh + 1]));
  x[kTh + 2] = c.rpy_ref_rad.z();
  for (int i = 0; i < 3; ++i) x[kF + i] = c.force_n[i];
  x[0] = x[1] = 0.0;
  x[2] = 0.0;
  const Rotations r = rotations(x);
  // q_arm on a fixed grid: the one whose gripper height needs the CoM closest to its reference.
  constexpr int kSamples = 64;
  double best = kPoseInfinity, best_q = 0.5 * (q_min_ + q_max_);
  for (int i = 0; i < kSamples; ++i) {
    const double q = q_min_ + (q_max_ - q_min_) * (i + 0.5) / kSamples;
    x[kQ] = q;
    const double z = c.gripper_target_m.z() - evalPoint(gripper_, r, x).P.z();  // p_z that reaches the target
    const double e = std::abs(z - c.com_height_ref_m);
    if (e < best) {
      best = e;
      best_q = q;
    }
  }
  x[kQ] = in_.constrain_pitch_and_arm ? std::min(q_max_, std::max(q_min_, c.arm_target_rad)) : best_q;
  const Vec3 offset = evalPoint(gripper_, r, x).P;  // R v(q) with p = 0
  for (int i = 0; i < 3; ++i) x[i] = c.gripper_target_m[i] - offset[i];
}

double PoseNlp::violation(int k, const double* x) const {
  double xl[kPoseVarsPerKnot], xu[kPoseVarsPerKnot], gl[kPoseMaxRowsPerKnot], gu[kPoseMaxRowsPerKnot],
      g[kPoseMaxRowsPerKnot];
  bounds(k, xl, xu, gl, gu);
  constraints(k, x, g);
  double v = 0.0;
  for (int i = 0; i < kPoseVarsPerKnot; ++i) {
    if (!std::isfinite(x[i])) return kPoseInfinity;
    v = std::max({v, xl[i] - x[i], x[i] - xu[i]});
  }
  for (int i = 0; i < rows_; ++i) {
    if (!std::isfinite(g[i])) return kPoseInfinity;
    v = std::max({v, gl[i] - g[i], g[i] - gu[i]});
  }
  return v;
}

PoseReference PoseNlp::reference(int k, const double* x) const {
  (void)k;
  const Rotations r = rotations(x);
  PoseReference ref;
  ref.com_position_m = Vec3(x[0], x[1], x[2]);
  ref.rpy_rad = Vec3(x[kTh], x[kTh + 1], x[kTh + 2]);
  ref.arm_q_rad = x[kQ];
  ref.force_n = Vec3(x[kF], x[kF + 1], x[kF + 2]);
  ref.arm_torque_nm = torque(r, x);
  ref.trunk_position_m = evalPoint(trunk_, r, x).P;
  ref.gripper_m = evalPoint(gripper_, r, x).P;
  return ref;
}

}  // namespace locoman
