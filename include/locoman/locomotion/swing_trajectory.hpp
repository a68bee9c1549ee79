#pragma once
/// @file
/// Swing-foot trajectories and footholds, in the world frame.
///
/// The horizontal path is a cubic Bezier with both inner control points on
/// the end points (p = p0 + (pf - p0) b(s), b = 3s^2 - 2s^3): it leaves and
/// reaches the ground with zero horizontal velocity. The height is two
/// quintic segments (lift to the apex over the first half, descend over the
/// second) with zero velocity and acceleration at lift-off, apex and
/// touch-down. The foothold is the Raibert heuristic (raibertFoothold).

#include "locoman/core/types.hpp"
#include "locoman/locomotion/locomotion_config.hpp"

namespace locoman {

/// Position, velocity and acceleration of a point, world frame.
struct FootReference {
  Vec3 position_m = Vec3::Zero();
  Vec3 velocity_mps = Vec3::Zero();
  Vec3 acceleration_mps2 = Vec3::Zero();
};

class SwingTrajectory {
 public:
  /// Starts a swing at the lift-off point; the target defaults to it.
  void start(const Vec3& liftoff_m, double apex_height_m, double duration_s);
  /// Moves the touch-down point (may be called every tick during the swing).
  void setTouchdown(const Vec3& touchdown_m) { touchdown_ = touchdown_m; }
  /// Reference at swing phase s (clamped to [0, 1]).
  FootReference evaluate(double s) const;

  const Vec3& liftoff() const { return liftoff_; }
  const Vec3& touchdown() const { return touchdown_; }
  double durationS() const { return duration_s_; }
  double apexHeightM() const { return apex_height_m_; }

 private:
  Vec3 liftoff_ = Vec3::Zero();
  Vec3 touchdown_ = Vec3::Zero();
  double apex_height_m_ = 0.0;
  double duration_s_ = 0.1;
};

/// Everything the Raibert foothold needs, world frame unless named otherwise.
struct FootholdInput {
  Vec3 shoulder_m = Vec3::Zero();        ///< nominal foot point under the hip now (base + R * shoulder offset)
  Vec3 base_position_m = Vec3::Zero();
  Vec3 base_velocity_mps = Vec3::Zero();
  Vec3 command_velocity_mps = Vec3::Zero();  ///< commanded base velocity, world frame (horizontal)
  double command_yaw_rate_radps = 0.0;
  double swing_time_left_s = 0.0;
  double stance_duration_s = 0.0;
  double height_m = 0.38;                ///< trunk height above the ground (centrifugal term)
  double gravity_mps2 = 9.81;
  double ground_z_m = 0.0;               ///< foot-centre height on the ground
};

/// Raibert foothold: the shoulder where it will be at touch-down (moved by
/// the commanded velocity and yaw rate), plus v T_stance / 2, plus
/// k (v - v_cmd), plus optionally 0.5 h / g (v x omega_cmd); the horizontal
/// offset from the predicted shoulder is clamped to max_step_offset_m.
Vec3 raibertFoothold(const FootholdInput& in, const SwingConfig& config);

/// Quintic smooth step 10s^3 - 15s^4 + 6s^5 and its first two derivatives.
void quinticStep(double s, double& value, double& d1, double& d2);

}  // namespace locoman
