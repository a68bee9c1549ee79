#pragma once
/// @file
/// Pose optimisation configuration (config/controller/pose.yaml), loaded
/// strictly: the cost weights of eq. (nlp_cost) with the paper's presets,
/// the bounds of eq. (pz) and (theta), the door-frame collision check points,
/// and the Ipopt settings (iteration bound, never CPU time).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "locoman/config/config_node.hpp"

#include "locoman/core/types.hpp"

namespace locoman {

/// Weights of eq. (nlp_cost): Q_p (p_rz - p_rz_ref)^2 + ||Theta - Theta_ref||^2_QTheta + Q_tau tau^2.
struct PoseWeights {
  double com_height = 0.0;        ///< Q_p [1/m^2]
  Vec3 rpy = Vec3::Zero();        ///< diag(Q_Theta) on roll, pitch, yaw [1/rad^2]
  double arm_torque = 0.0;        ///< Q_tau [1/(N m)^2]
};

/// The paper's weight presets (E4): lower Q_p -> squat, lower Q_Theta -> pitch, balanced -> mixed.
enum class PosePreset : int { kBaseline = 0, kSquat = 1, kPitch = 2, kMixed = 3 };
constexpr int kNumPosePresets = 4;
const char* posePresetName(PosePreset p);
/// Throws Error naming the allowed names.
PosePreset posePresetFromName(const std::string& name);

/// per_knot: one small NLP per horizon knot (one IpoptApplication, ReOptimizeTNLP);
/// stacked: one block-diagonal NLP over all knots.
enum class PoseSolveMode { kPerKnot, kStacked };

constexpr int kPoseMaxBodyCheckPoints = 12;
constexpr int kPoseMaxArmCheckPoints = 4;

struct PoseCollisionConfig {
  /// Trunk points (body frame, about the trunk centre) kept clear of obstacles.
  int num_body_points = 0;
  std::array<Vec3, kPoseMaxBodyCheckPoints> body_points_m{};
  /// Arm points as fractions of the link from the hinge (1 = gripper point).
  int num_arm_points = 0;
  std::array<double, kPoseMaxArmCheckPoints> arm_fractions{};
  /// Extra horizontal distance beyond an obstacle's radius [m].
  double clearance_m = 0.0;
};

/// The linear solver of Ipopt's KKT systems (docs/performance.md, "KKT solver").
enum class PoseLinearSolver : std::uint8_t {
  kBlockLdlt,  ///< locoman's block / leaf / Bunch-Kaufman LDL^T (pose/kkt_block_ldlt.hpp)
  kMumps,      ///< MUMPS, Ipopt's default on Debian
};

struct PoseSolverConfig {
  PoseSolveMode mode = PoseSolveMode::kStacked;
  PoseLinearSolver linear_solver = PoseLinearSolver::kBlockLdlt;
  int max_iterations = 50;         ///< Ipopt max_iter per solve
  double tolerance = 1e-8;         ///< Ipopt tol
  double constraint_tolerance = 1e-8;  ///< Ipopt constr_viol_tol
  double acceptable_tolerance = 1e-6;  ///< Ipopt acceptable_tol
  bool warm_start = true;          ///< primal + dual start from the previous cycle
  double warm_mu_init = 1e-4;      ///< mu_init of a warm start
  double warm_bound_push = 1e-6;   ///< warm_start_bound_push / mult_bound_push / bound_frac
  /// Largest constraint violation [m, rad, N] for a solution to be accepted (own check).
  double accept_violation = 1e-6;
};

struct PoseConfig {
  PosePreset preset = PosePreset::kMixed;          ///< the preset in use
  std::array<PoseWeights, kNumPosePresets> presets{};
  PoseWeights weights;                             ///< = presets[preset] after loading
  /// eq. (pz): each hip's height above the ground in [min, max] [m].
  double hip_height_min_m = 0.0;
  double hip_height_max_m = 0.0;
  /// eq. (theta): roll and pitch bounds [rad]; yaw within +-yaw_deviation of its reference.
  double roll_min_rad = 0.0, roll_max_rad = 0.0;
  double pitch_min_rad = 0.0, pitch_max_rad = 0.0;
  double yaw_deviation_rad = 0.0;
  /// eq. (qarm): the robot's arm joint limits narrowed by this margin [rad].
  double arm_joint_margin_rad = 0.0;
  PoseCollisionConfig collision;
  PoseSolverConfig solver;
};

PoseConfig loadPoseConfig(const std::string& path);
/// Same with `--set` overrides applied to the file's tree first (ConfigNode::loadFile).
PoseConfig loadPoseConfig(const std::string& path, const std::vector<ConfigOverride>& overrides);
PoseConfig loadPoseConfigFromString(const std::string& text, const std::string& source_name);

}  // namespace locoman
