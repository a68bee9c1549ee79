#pragma once
/// @file
/// The stand scenario's controller: hold a crouch, stand up to the configured
/// height with a joint PD on a smooth ramp, then hold. Joint targets come from
/// the leg IK with each foot under its hip; once standing, each leg also gets
/// the feed-forward torque that carries a quarter of the robot's weight.
/// The arm is enabled over CAN through the ArmDriver and held at a set angle.

#include <string>

#include "locoman/arm/arm_driver.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/runtime/controller.hpp"
#include "locoman/runtime/estimation_stage.hpp"

namespace locoman {

struct StandConfig {
  double tick_rate_hz = 1000.0;
  Vec3 crouch_joint_rad = Vec3::Zero();
  double settle_time_s = 0.0;
  double height_m = 0.38;
  double stance_width_extra_m = 0.0;
  double stand_up_time_s = 1.0;
  Vec3 kp_nm_per_rad = Vec3::Zero();
  Vec3 kd_nms_per_rad = Vec3::Zero();
  bool gravity_feedforward = true;
  double arm_q_rad = 0.0;               ///< arm angle held over CAN while standing
  double arm_kp_nm_per_rad = 0.0;
  double arm_kd_nms_per_rad = 0.0;
  /// "file:line: key 'crouch.joint_rad': " of the loaded file, for messages.
  std::string crouch_where;
  /// The same for 'stand.height_m' (a height the legs cannot reach is named there).
  std::string height_where;
};

StandConfig loadStandConfig(const std::string& path);
StandConfig loadStandConfigFromString(const std::string& text, const std::string& source_name);

/// Throws Error naming the file and key (crouch_where) if a crouch joint
/// angle of any leg is outside the robot's joint limits. StandController
/// checks it; call it wherever the crouch is used without one (walk --start crouch).
void checkCrouchWithinLimits(const StandConfig& config, const RobotModel& model);

/// Crouch joint angles of one leg: the configured (right-leg) angles with the
/// hip mirrored for the left legs.
Vec3 crouchJoints(const StandConfig& config, int leg);

class StandController : public SnapshotableController {
 public:
  enum Phase : int { kCrouch = 0, kStandingUp = 1, kHolding = 2 };

  StandController(const RobotModel& model, const StandConfig& config, const ArmDriverConfig& arm_config);
  void step(const CycleInput& in, CycleOutput& out) override;
  /// The state is the arm driver's and the estimation stage's (the phase follows from the tick).
  void visitState(FieldVisitor& v) override;

  /// Joint angles of one leg at the configured standing height.
  Vec3 standJoints(int leg) const { return stand_q_[leg]; }
  /// Crouch joint angles of one leg (hip sign mirrored for the left legs).
  Vec3 crouchJoints(int leg) const;
  std::uint64_t settleTicks() const { return settle_ticks_; }
  std::uint64_t standUpTicks() const { return stand_up_ticks_; }
  const ArmDriver& arm() const { return arm_; }
  const EstimatedInput& estimated() const { return estimated_; }
  const EstimationStage& estimation() const { return estimation_; }
  /// As CoreController::configureEstimator.
  void configureEstimator(const EstimationConfig& config, const Vec3& start_position_m) {
    estimation_.configureEstimator(config, start_position_m);
  }

 private:
  const RobotModel& model_;
  StandConfig config_;
  std::array<Vec3, kNumLegs> stand_q_;
  std::array<Vec3, kNumLegs> stand_tau_ff_;
  std::uint64_t settle_ticks_ = 0;
  std::uint64_t stand_up_ticks_ = 0;
  ArmDriver arm_;
  EstimationStage estimation_;   ///< first stage of the step: the pitch for the arm's feed-forward
  EstimatedInput estimated_;     ///< rebuilt every tick (not state)
};

}  // namespace locoman
