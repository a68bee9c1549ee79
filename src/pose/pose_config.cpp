#include "locoman/pose/pose_config.hpp"

#include <cmath>

#include "locoman/config/config_node.hpp"
#include "locoman/core/error.hpp"

namespace locoman {
namespace {

constexpr const char* kPresetNames[kNumPosePresets] = {"baseline", "squat", "pitch", "mixed"};

void range(const ConfigNode& n, const std::string& key, double lo, double hi, double& a, double& b) {
  const auto v = n.getDoubleList(key, 2, lo, hi);
  if (!(v[0] < v[1])) n.fail(key, "range must have min < max");
  a = v[0];
  b = v[1];
}

PoseWeights parseWeights(const ConfigNode& n) {
  PoseWeights w;
  w.com_height = n.getDouble("com_height_weight", 0.0, 1e8);
  w.rpy = n.getVec3("rpy_weights", 0.0, 1e8);
  w.arm_torque = n.getDouble("arm_torque_weight", 0.0, 1e8);
  if (!(w.com_height > 0.0) || !(w.rpy.minCoeff() > 0.0))
    n.fail("com_height_weight", "a preset needs positive height and angle weights (else the pose is not unique)");
  return w;
}

PoseConfig parse(const ConfigNode& file) {
  const ConfigNode root = file.child("pose");
  PoseConfig c;
  const ConfigNode presets = root.child("presets");
  for (int i = 0; i < kNumPosePresets; ++i) c.presets[i] = parseWeights(presets.child(kPresetNames[i]));
  c.preset = posePresetFromName(root.getEnum("preset", {"baseline", "squat", "pitch", "mixed"}));
  c.weights = c.presets[static_cast<int>(c.preset)];

  range(root, "hip_height_band_m", 0.0, 1.0, c.hip_height_min_m, c.hip_height_max_m);
  range(root, "roll_bounds_rad", -1.5, 1.5, c.roll_min_rad, c.roll_max_rad);
  range(root, "pitch_bounds_rad", -1.5, 1.5, c.pitch_min_rad, c.pitch_max_rad);
  c.yaw_deviation_rad = root.getDouble("yaw_deviation_rad", 1e-3, M_PI);
  c.arm_joint_margin_rad = root.getDouble("arm_joint_margin_rad", 0.0, 0.5);

  const ConfigNode col = root.child("collision");
  c.collision.clearance_m = col.getDouble("clearance_m", 0.0, 1.0);
  const ConfigNode pts = col.child("body_points_m");
  if (!pts.isSequence()) col.fail("body_points_m", "must be a list of [x, y, z] points");
  const std::vector<ConfigNode> elems = pts.elements();
  if (static_cast<int>(elems.size()) > kPoseMaxBodyCheckPoints)
    col.fail("body_points_m", "at most " + std::to_string(kPoseMaxBodyCheckPoints) + " points");
  for (const ConfigNode& e : elems) {
    const std::vector<ConfigNode> xyz = e.elements();
    if (xyz.size() != 3) col.fail("body_points_m", "each point is [x, y, z] (line " + std::to_string(e.line()) + ")");
    c.collision.body_points_m[c.collision.num_body_points++] =
        Vec3(xyz[0].asDouble(-2.0, 2.0), xyz[1].asDouble(-2.0, 2.0), xyz[2].asDouble(-2.0, 2.0));
  }
  const auto fr = col.getDoubleList("arm_fractions", -1, 0.0, 1.0);
  if (static_cast<int>(fr.size()) > kPoseMaxArmCheckPoints)
    col.fail("arm_fractions", "at most " + std::to_string(kPoseMaxArmCheckPoints) + " fractions");
  for (double f : fr) c.collision.arm_fractions[c.collision.num_arm_points++] = f;

  const ConfigNode s = root.child("solver");
  const std::string mode = s.getEnum("mode", {"stacked", "per_knot"});
  c.solver.mode = mode == "stacked" ? PoseSolveMode::kStacked : PoseSolveMode::kPerKnot;
  const std::string linear = s.getEnum("linear_solver", {"block_ldlt", "mumps"});
  c.solver.linear_solver = linear == "mumps" ? PoseLinearSolver::kMumps : PoseLinearSolver::kBlockLdlt;
  c.solver.max_iterations = s.getInt("max_iterations", 1, 1000);
  c.solver.tolerance = s.getDouble("tolerance", 1e-14, 1e-2);
  c.solver.constraint_tolerance = s.getDouble("constraint_tolerance", 1e-14, 1e-2);
  c.solver.acceptable_tolerance = s.getDouble("acceptable_tolerance", 1e-14, 1e-1);
  c.solver.warm_start = s.getBool("warm_start");
  c.solver.warm_mu_init = s.getDouble("warm_mu_init", 1e-12, 1.0);
  c.solver.warm_bound_push = s.getDouble("warm_bound_push", 1e-12, 0.5);
  c.solver.accept_violation = s.getDouble("accept_violation_max", 1e-12, 1e-1);
  file.finish();
  return c;
}

}  // namespace

const char* posePresetName(PosePreset p) { return kPresetNames[static_cast<int>(p)]; }

PosePreset posePresetFromName(const std::string& name) {
  for (int i = 0; i < kNumPosePresets; ++i)
    if (name == kPresetNames[i]) return static_cast<PosePreset>(i);
  throw Error("pose preset '" + name + "' is not one of: baseline, squat, pitch, mixed");
}

PoseConfig loadPoseConfig(const std::string& path) { return parse(ConfigNode::loadFile(path)); }

PoseConfig loadPoseConfig(const std::string& path, const std::vector<ConfigOverride>& overrides) {
  return parse(ConfigNode::loadFile(path, overrides));
}

PoseConfig loadPoseConfigFromString(const std::string& text, const std::string& source_name) {
  return parse(ConfigNode::loadString(text, source_name));
}

}  // namespace locoman
