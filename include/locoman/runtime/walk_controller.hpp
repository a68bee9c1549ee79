#pragma once
/// @file
/// The walking controller (baseline convex MPC, no manipulation force).
///
/// Phases (CycleOutput::phase):
///  - kStandUp: joint PD on a cosine ramp from the joints measured at the first
///    tick to the nominal stance at the configured height, with the weight
///    feed-forward faded in (skipped when stand_up_s is 0);
///  - kBalance: MPC with all four feet in stance, reference height ramping
///    from the measured height to the target;
///  - kWalking: the configured gait (trot by default); commands from
///    CycleInput::command (rate-limited);
///  - kHoldNoEstimate: no valid (or a non-finite) base estimate or joint
///    measurement: joint PD to the nominal stance until it is valid again.
///
/// Every tick: the base state is taken from CycleInput::base (in simulation
/// this is the simulator's ground truth), the gait advances from the tick
/// counter, and the leg controller maps the latest MPC forces (stance) and
/// the swing trajectories (swing) to joint torques, clamped to the limits.
/// The MPC runs every solve_every_ticks ticks and additionally on the tick a
/// foot's contact state changes (so a touching-down foot never waits up to
/// 33 ticks for a force). A failed solve reuses the MPC's shifted previous
/// plan and is counted in diag.mpc.failures.
///
/// The MPC's rigid body is placed at the
/// whole-robot centre of mass (LegController::centerOfMassInBody).
///
/// An optional arm driver is stepped every tick: it consumes in.can_rx and
/// appends its frame to out.can_tx (enabled and holding its position).
///
/// Allocation-free after construction; no clock, file or thread in step().

#include <array>
#include <cstdint>
#include <limits>
#include <memory>

#include "locoman/arm/arm_driver.hpp"
#include "locoman/locomotion/gait_scheduler.hpp"
#include "locoman/locomotion/leg_controller.hpp"
#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/locomotion/swing_trajectory.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/mpc/convex_mpc.hpp"
#include "locoman/runtime/controller.hpp"

namespace locoman {

class WalkController : public Controller {
 public:
  enum Phase : int { kStandUp = 0, kBalance = 1, kWalking = 2, kHoldNoEstimate = 3 };

  /// `model` must outlive the controller. `arm_driver` (may be null): when given,
  /// the controller owns an arm driver for the robot's actuator and steps it.
  WalkController(const RobotModel& model, const LocomotionConfig& loco, const MpcConfig& mpc,
                 const ArmDriverConfig* arm_driver = nullptr);

  void step(const CycleInput& in, CycleOutput& out) override;

  const GaitScheduler& gait() const { return gait_; }
  const MpcOutput& lastPlan() const { return plan_; }
  const MpcInput& lastMpcInput() const { return mpc_in_; }
  const LegController& legController() const { return legs_; }
  const LocomotionConfig& config() const { return loco_; }
  const MpcConfig& mpcConfig() const { return mpc_config_; }
  /// Nominal stance joints at the configured height (stand-up target).
  const Vec3& standJoints(int leg) const { return stand_q_[leg]; }
  /// Ticks after the first step at which balancing / walking begins.
  std::uint64_t balanceStartTick() const { return loco_.start.stand_up_ticks; }
  std::uint64_t walkStartTick() const { return loco_.start.stand_up_ticks + loco_.start.balance_ticks; }
  /// The rate-limited command in use (yaw-aligned vx, vy; yaw rate).
  const Vec3& filteredCommand() const { return cmd_; }
  const ArmDriver* armDriver() const { return arm_.get(); }
  /// Benchmarks only: skip MPC solves (the last plan stays in use) so step()
  /// measures the 1 kHz path alone.
  void setSolvesSuppressed(bool suppressed) { solves_suppressed_ = suppressed; }

 private:
  /// A valid base estimate and finite base and joint measurements.
  static bool estimateUsable(const CycleInput& in);
  void standUp(const CycleInput& in, std::uint64_t t, CycleOutput& out);
  void startMpcPhase(const CycleInput& in);
  void updateCommand(const CycleInput& in, bool walking);
  double targetHeight(const CycleInput& in) const;
  double referenceHeight(const CycleInput& in, std::uint64_t tick) const;
  void updateFootholds(const CycleInput& in, const BaseKinematics& base, std::uint64_t tick);
  void buildMpcInput(const CycleInput& in, const BaseKinematics& base, std::uint64_t tick);
  void runLegs(const CycleInput& in, const BaseKinematics& base, std::uint64_t tick, CycleOutput& out);
  void holdJoints(const CycleInput& in, CycleOutput& out);

  const RobotModel& model_;
  LocomotionConfig loco_;
  MpcConfig mpc_config_;
  ConvexMpc mpc_;
  GaitScheduler gait_;
  LegController legs_;
  std::array<SwingTrajectory, kNumLegs> swing_{};
  std::array<Vec3, kNumLegs> stand_q_{};
  std::array<Vec3, kNumLegs> stand_tau_ff_{};
  std::array<Vec3, kNumLegs> shoulder_body_{};
  std::unique_ptr<ArmDriver> arm_;

  MpcInput mpc_in_;
  MpcOutput plan_;
  std::int64_t dt_ticks_ = 50;
  std::uint64_t plan_tick_ = 0;
  bool have_plan_ = false;

  bool started_ = false;
  bool mpc_started_ = false;
  bool walking_ = false;
  std::uint64_t first_tick_ = 0;
  std::uint64_t balance_start_tick_ = 0;
  std::array<bool, kNumLegs> in_swing_{};
  LegJointArray q_start_{};
  double start_height_m_ = 0.0;
  double ground_z_m_ = 0.0;
  Vec3 cmd_ = Vec3::Zero();         ///< filtered (vx, vy, yaw rate), yaw-aligned frame
  Vec3 p_des_ = Vec3::Zero();       ///< integrated reference position (xy), world
  double yaw_des_ = 0.0;            ///< integrated reference yaw (unwrapped relative to the base)
  double height_offset_m_ = 0.0;    ///< integral action on the trunk height
  std::array<bool, kNumLegs> last_solve_contact_{};
  LocomotionDiagnostics diag_;
  bool solves_suppressed_ = false;
};

/// Walking metrics from the record stream (a CycleObserver, outside the
/// controller): from `from_tick` on, means of the yaw-aligned forward and
/// lateral base velocity and of the yaw rate, the largest trunk-height error
/// against `height_m` above `ground_z_m`, the largest |roll| and |pitch|, and
/// the MPC failures. The base state is CycleInput::base (in simulation, ground truth).
class WalkMetrics : public CycleObserver {
 public:
  WalkMetrics(std::uint64_t from_tick, double height_m, double ground_z_m = 0.0);
  void onCycle(const CycleInput& in, const CycleOutput& out) override;

  std::uint64_t samples() const { return n_; }
  // Without samples (a run shorter than the window) every metric is NaN, never a made-up 0.
  double meanForwardSpeed() const { return n_ ? sum_forward_ / static_cast<double>(n_) : kNoSample; }
  double meanLateralSpeed() const { return n_ ? sum_lateral_ / static_cast<double>(n_) : kNoSample; }
  double meanYawRate() const { return n_ ? sum_yaw_rate_ / static_cast<double>(n_) : kNoSample; }
  double maxHeightError() const { return n_ ? max_height_error_ : kNoSample; }
  double maxAbsRoll() const { return n_ ? max_roll_ : kNoSample; }
  double maxAbsPitch() const { return n_ ? max_pitch_ : kNoSample; }
  static constexpr double kNoSample = std::numeric_limits<double>::quiet_NaN();
  double minHeight() const { return min_height_; }
  std::uint32_t mpcFailures() const { return mpc_failures_; }
  std::uint32_t mpcSolves() const { return mpc_solves_; }
  /// Trunk below half the height, or |roll| / |pitch| above 1 rad, at any sampled tick.
  bool fell() const { return fell_; }

 private:
  std::uint64_t from_tick_;
  double height_m_, ground_z_m_;
  std::uint64_t n_ = 0;
  double sum_forward_ = 0.0, sum_lateral_ = 0.0, sum_yaw_rate_ = 0.0;
  double max_height_error_ = 0.0, max_roll_ = 0.0, max_pitch_ = 0.0, min_height_ = 1e9;
  std::uint32_t mpc_failures_ = 0, mpc_solves_ = 0;
  bool fell_ = false;
};

}  // namespace locoman
