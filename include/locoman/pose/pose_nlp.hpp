#pragma once
/// @file
/// The pose optimisation NLP of one horizon knot, eq. (nlp_cost)-(fm), with
/// analytic first and second derivatives; independent of Ipopt (the TNLP in
/// src/pose/pose_optimizer.cpp stacks these blocks).
///
/// Variables of a knot, x (kPoseVarsPerKnot = 10):
///   [p_r (3, CoM in world) | Theta = roll, pitch, yaw (3, ZYX) | q_arm | f_m (3, world)]
/// Cost (eq. nlp_cost):
///   Q_p (p_rz - p_rz_ref)^2 + sum_i Q_Theta,i (Theta_i - Theta_ref,i)^2 + Q_tau tau^2
///   [+ Q_s |p_r,xy outside its static-balance range|^2 if PoseInput::has_support],
///   tau = J_arm^T f_m,  J_arm = d gripper_world / d q_arm = R(Theta) L [-sin q, 0, -cos q].
/// Constraint rows of a knot, in this order:
///   4  hip heights   hip_z,i - ground in [hip_min, hip_max]              (eq. pz)
///   3  gripper       gripper_world(x) = X_obj                            (eq. Xe)
///   3  force         f_m = f_m^plan                                      (eq. fm)
///   1  roll target   roll = roll_target, only if PoseInput::constrain_roll (eq. Xe, orientation)
///   2  pitch, arm    pitch = pitch_target, q_arm = arm_target, only if PoseInput::constrain_pitch_and_arm
///   P*O collision    (P_x - o_x)^2 + (P_y - o_y)^2 >= (r_o + clearance)^2 for every
///                    check point P (trunk points, then arm points) and obstacle o
/// Variable bounds: roll, pitch (eq. theta), yaw within +-deviation of its
/// reference, q_arm within the robot's limits less a margin (eq. qarm).
/// Every robot point is P = p_r + R(Theta) (a + b cos q + d sin q) with body
/// vectors a, b, d (the CoM offset c(q_arm) folded in, see pose_types.hpp).

#include <array>

#include "locoman/core/types.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/pose/pose_config.hpp"
#include "locoman/pose/pose_types.hpp"

namespace locoman {

constexpr int kPoseVarsPerKnot = 10;
constexpr int kPoseMaxCheckPoints = kPoseMaxBodyCheckPoints + kPoseMaxArmCheckPoints;
constexpr int kPoseMaxRowsPerKnot = 4 + 3 + 3 + 1 + 2 + kPoseMaxCheckPoints * kPoseMaxObstacles;
constexpr int kPoseMaxJacobianPerKnot = 4 * 4 + 14 + 3 + 1 + 2 + kPoseMaxCheckPoints * kPoseMaxObstacles * 6;
/// Dense lower triangle of the 10 x 10 knot Hessian.
constexpr int kPoseHessianPerKnot = kPoseVarsPerKnot * (kPoseVarsPerKnot + 1) / 2;
constexpr double kPoseInfinity = 2e19;  ///< Ipopt's "no bound"

/// Arm part of the CoM offset from the trunk centre, body frame:
/// (m_arm / m_total) (arm_mount + L/2 [cos q, 0, -sin q]).
Vec3 armComOffsetInBody(const RobotModel& model, double q_arm_rad);

class PoseNlp {
 public:
  PoseNlp(const RobotModel& model, const PoseConfig& config);

  /// Sets the knot data (copied); validates sizes and finiteness (throws Error).
  void setInput(const PoseInput& in);
  void setWeights(const PoseWeights& w) { weights_ = w; }
  const PoseInput& input() const { return in_; }
  const PoseWeights& weights() const { return weights_; }

  int rowsPerKnot() const { return rows_; }
  int jacobianNonzerosPerKnot() const { return jac_nnz_; }
  /// Knot-local (row, column) of each Jacobian nonzero, in value order.
  void jacobianPattern(int* rows, int* cols) const;
  /// Knot-local (row, column), row >= column, of each Hessian entry, in value order.
  static void hessianPattern(int* rows, int* cols);

  void bounds(int k, double* x_l, double* x_u, double* g_l, double* g_u) const;
  double cost(int k, const double* x) const;
  void gradient(int k, const double* x, double* grad) const;
  void constraints(int k, const double* x, double* g) const;
  void jacobianValues(int k, const double* x, double* values) const;
  /// obj_factor * Hessian(cost) + sum_r lambda_r Hessian(g_r), lower triangle.
  void hessianValues(int k, const double* x, double obj_factor, const double* lambda, double* values) const;

  /// Dense forms for tests: J is rows x 10, H is 10 x 10 (symmetric).
  MatX jacobianDense(int k, const double* x) const;
  MatX hessianDense(int k, const double* x, double obj_factor, const double* lambda) const;

  /// A start that satisfies eq. (Xe) and (fm): Theta from its reference,
  /// q_arm chosen so the CoM height is close to its reference.
  void initialGuess(int k, double* x) const;
  /// Largest violation of a bound or constraint at x (0 when feasible).
  double violation(int k, const double* x) const;
  /// The pose reference of x (derived: trunk, gripper, tau).
  PoseReference reference(int k, const double* x) const;

 private:
  struct PointCoeffs {
    Vec3 a = Vec3::Zero(), b = Vec3::Zero(), d = Vec3::Zero();
  };
  struct Rotations {
    Mat3 R;
    std::array<Mat3, 3> d1;      // dR / dTheta_i
    std::array<Mat3, 6> d2;      // d2R / dTheta_i dTheta_j, i <= j (00, 01, 02, 11, 12, 22)
  };
  /// A point and its derivatives wrt (Theta, q).
  struct PointEval {
    Vec3 P, dq, dqq;
    std::array<Vec3, 3> dth, dthq;
    std::array<Vec3, 6> dthth;
  };
  using KnotHessian = Eigen::Matrix<double, kPoseVarsPerKnot, kPoseVarsPerKnot>;
  void hessianBlock(int k, const double* x, double obj_factor, const double* lambda, KnotHessian& H) const;
  static Rotations rotations(const double* x);
  static PointEval evalPoint(const PointCoeffs& c, const Rotations& r, const double* x);
  static int pairIndex(int i, int j);
  double torque(const Rotations& r, const double* x) const;
  /// p_r x, y range of the static-balance region of knot k (PoseInput::has_support).
  void supportRange(int k, double* lo, double* hi) const;
  /// p_r[axis] beyond that range (0 inside).
  double supportExcess(int k, const double* x, int axis) const;
  void rebuildPoints();

  const RobotModel& model_;
  PoseConfig config_;
  PoseWeights weights_;
  PoseInput in_;
  int rows_ = 10;
  int jac_nnz_ = 0;
  int num_check_ = 0;
  std::array<PointCoeffs, kNumLegs> hips_{};
  PointCoeffs gripper_, trunk_;
  std::array<PointCoeffs, kPoseMaxCheckPoints> check_{};
  Vec3 torque_b_ = Vec3::Zero(), torque_d_ = Vec3::Zero();  // J_arm body = b cos q + d sin q
  double q_min_ = 0.0, q_max_ = 0.0;
};

}  // namespace locoman
