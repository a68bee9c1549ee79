#pragma once
/// @file
/// The 1 kHz locomotion core: gait, swing legs, stance torque mapping, MPC
/// scheduling and solve, driven by a LocomotionGoal (locomotion_goal.hpp).
/// Controllers above it (runtime WalkController, GoalController, the mission
/// controller) only fill the goal and move the arm setpoint to the arm driver.
///
/// Phases (LocomotionOutput::phase):
///  - kStandUp: joint PD on a cosine ramp from the joints measured at the first
///    tick to the nominal stance at the configured height, with the weight
///    feed-forward faded in (skipped when stand_up_s is 0);
///  - kBalance: MPC with all four feet in stance for balance_s, reference
///    height ramping from the measured height to the goal's over height_ramp_s;
///  - kGoal: the goal is followed (mode, gait, velocity / target pose, body
///    references, manipulation force); the gait switches at safe ticks;
///  - kHoldNoEstimate: no valid (or a non-finite) base estimate or joint
///    measurement: joint PD to the nominal stance until it is valid again.
///
/// Every tick: the base state is LocomotionInput::base, the gait advances from
/// the tick counter, and the leg controller maps the latest MPC forces (stance)
/// and the swing trajectories (swing) to joint torques, clamped to the limits.
/// The MPC runs every solve_every_ticks ticks and additionally on the tick a
/// foot's contact state changes. A failed solve reuses the MPC's shifted
/// previous plan and is counted in the MPC diagnostics. The MPC's rigid body
/// sits at the whole-robot centre of mass (LegController::centerOfMassInBody)
/// for the measured arm angle (LocomotionInput::arm_q_rad; the configured
/// start.com_arm_q_rad while no measurement is valid).
///
/// MPC reference (step k = 0..N-1, b = (k+1)/N): the path integrated from the
/// rate-limited command from the measured base, plus b times the gap to the
/// integrated desired pose; height ground + h_k (ramped) + the height
/// integral; roll, pitch and yaw offset from the goal's body references
/// (else 0); the CoM offset rotated with the reference attitude.
///
/// All mutable state lives in one value, State: saveState() / restoreState()
/// (a copy, fixed-size, no allocation) give bit-identical continuation, and
/// stateHash() hashes it. The ConvexMpc's workspace is outside the state (it
/// is rebuilt by every solve); its fallback plan and counters are inside.
/// Allocation-free after construction; no clock, file or thread in step().

#include <array>
#include <cstdint>

#include "locoman/core/robot_state.hpp"
#include "locoman/locomotion/gait_scheduler.hpp"
#include "locoman/locomotion/leg_controller.hpp"
#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/locomotion/locomotion_diagnostics.hpp"
#include "locoman/locomotion/locomotion_goal.hpp"
#include "locoman/locomotion/swing_trajectory.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/mpc/convex_mpc.hpp"

namespace locoman {

/// What the core reads each tick (the runtime copies it from the CycleInput
/// and the arm driver).
struct LocomotionInput {
  std::uint64_t tick = 0;
  LegJointArray q_rad{};               ///< leg joints, leg-major (FR hip, thigh, calf, FL ...)
  LegJointArray qd_radps{};
  BaseStateEstimate base;              ///< in simulation: the simulator's ground truth
  bool arm_valid = false;              ///< arm_q_rad is a measurement (e.g. ArmDriver::joint().valid)
  double arm_q_rad = 0.0;              ///< measured arm angle (CoM and gripper point)
};

/// What the core produces each tick.
struct LocomotionOutput {
  std::array<JointCommand, kNumLegJoints> joints{};
  int phase = 0;                       ///< LocomotionCore::Phase
  ArmSetpoint arm;                     ///< for the arm driver (LocomotionCore::armSetpoint of the goal)
  LocomotionDiagnostics diag;
  MpcDiagnostics mpc;
};

class LocomotionCore {
 public:
  enum Phase : int { kStandUp = 0, kBalance = 1, kGoal = 2, kHoldNoEstimate = 3 };

  /// All mutable state (a copy is a snapshot; see the file comment).
  struct State {
    bool started = false;
    bool mpc_started = false;
    bool goal_phase = false;           ///< past the balance phase
    std::uint64_t first_tick = 0;
    std::uint64_t balance_start_tick = 0;
    LegJointArray q_start{};           ///< joints at the first tick (stand-up start)
    double start_height_m = 0.0;       ///< measured height at the balance start
    double ground_z_m = 0.0;           ///< flat ground height from the four feet at the balance start
    Vec3 cmd = Vec3::Zero();           ///< filtered (vx, vy, yaw rate), yaw-aligned frame
    Vec3 p_des = Vec3::Zero();         ///< integrated reference position (xy), world
    double yaw_des = 0.0;              ///< integrated reference yaw
    double height_offset_m = 0.0;      ///< integral action on the trunk height
    GaitScheduler gait;
    std::array<SwingTrajectory, kNumLegs> swing{};
    std::array<bool, kNumLegs> in_swing{};
    MpcInput mpc_in;                   ///< input of the latest solve
    MpcOutput plan;                    ///< output of the latest solve
    std::uint64_t plan_tick = 0;
    bool have_plan = false;
    std::array<bool, kNumLegs> last_solve_contact{};
    ConvexMpc::State mpc;              ///< fallback plan and counters of the MPC
    // Walk to pose.
    bool pose_reached = false;
    bool pose_active = false;          ///< the previous tick was in kWalkToPose
    double pose_x_m = 0.0, pose_y_m = 0.0, pose_yaw_rad = 0.0;  ///< target the latch belongs to
    LocomotionDiagnostics diag;

    explicit State(const std::array<GaitPattern, kNumGaitTypes>& gaits) : gait(gaits) {}
  };

  /// `model` must outlive the core. Throws Error on a configuration the core
  /// cannot run (MPC step not whole ticks, horizon, unreachable height).
  LocomotionCore(const RobotModel& model, const LocomotionConfig& loco, const MpcConfig& mpc);
  LocomotionCore(const LocomotionCore&) = delete;  // ConvexMpc owns solver workspace; copy State instead
  LocomotionCore& operator=(const LocomotionCore&) = delete;

  /// One 1 kHz tick. `out` is fully overwritten. Allocation-free.
  void step(const LocomotionInput& in, const LocomotionGoal& goal, LocomotionOutput& out);

  /// The goal's arm request resolved for this input: hold passes through;
  /// otherwise gains from the goal or the config and tau_ff = goal tau_ff +
  /// (if arm.gravity_feedforward) -m_link g (L/2) cos(q + pitch). Pure; the
  /// runtime calls it before stepping the arm driver (step() returns the same).
  ArmSetpoint armSetpoint(const LocomotionGoal& goal, const LocomotionInput& in) const;

  const State& state() const { return s_; }
  State saveState() const { return s_; }
  /// Restores a state saved from a core built with the same model and configs.
  void restoreState(const State& state);
  /// FNV-1a 64 over every field of a state (core/hash.hpp).
  static std::uint64_t stateHash(const State& state);

  const GaitScheduler& gait() const { return s_.gait; }
  const MpcOutput& lastPlan() const { return s_.plan; }
  const MpcInput& lastMpcInput() const { return s_.mpc_in; }
  const LegController& legController() const { return legs_; }
  const LocomotionConfig& config() const { return loco_; }
  const MpcConfig& mpcConfig() const { return mpc_config_; }
  const RobotModel& model() const { return model_; }
  /// Nominal stance joints at the configured height (stand-up target).
  const Vec3& standJoints(int leg) const { return stand_q_[leg]; }
  /// Ticks after the first step at which balancing / the goal phase begins.
  std::uint64_t balanceStartTick() const { return static_cast<std::uint64_t>(loco_.start.stand_up_ticks); }
  std::uint64_t goalStartTick() const {
    return static_cast<std::uint64_t>(loco_.start.stand_up_ticks + loco_.start.balance_ticks);
  }
  /// The rate-limited command in use (yaw-aligned vx, vy; yaw rate).
  const Vec3& filteredCommand() const { return s_.cmd; }
  /// Estimated ground height (valid once the balance phase started).
  double groundZ() const { return s_.ground_z_m; }
  /// Benchmarks only: skip MPC solves (the last plan stays in use) so step()
  /// measures the 1 kHz path alone. A setting, not part of State.
  void setSolvesSuppressed(bool suppressed) { solves_suppressed_ = suppressed; }

 private:
  static bool estimateUsable(const LocomotionInput& in);
  void standUp(std::uint64_t t, LocomotionOutput& out) const;
  void holdJoints(LocomotionOutput& out) const;
  void startMpcPhase(const LocomotionInput& in);
  /// The velocity target of this tick (yaw-aligned vx, vy, yaw rate) before rate limiting.
  Vec3 goalVelocity(const LocomotionInput& in, const LocomotionGoal& goal, bool moving);
  void updateCommand(const LocomotionInput& in, const Vec3& target, double target_height_m);
  /// Goal height of step k (clamped), before the start ramp.
  double goalHeight(const LocomotionGoal& goal, int k) const;
  double referenceHeight(double target_height_m, std::uint64_t tick) const;
  void updateFootholds(const LocomotionInput& in, const LocomotionGoal& goal, const BaseKinematics& base,
                       double height_m);
  /// The goal's foothold shift, horizontal (non-finite: none).
  static Vec3 footholdShift(const LocomotionGoal& goal);
  void buildMpcInput(const LocomotionInput& in, const LocomotionGoal& goal, const BaseKinematics& base,
                     std::uint64_t tick);
  void runLegs(const LocomotionInput& in, const BaseKinematics& base, std::uint64_t tick, LocomotionOutput& out);

  const RobotModel& model_;
  LocomotionConfig loco_;
  MpcConfig mpc_config_;
  ConvexMpc mpc_;
  LegController legs_;
  std::array<Vec3, kNumLegs> stand_q_{};
  std::array<Vec3, kNumLegs> stand_tau_ff_{};
  std::array<Vec3, kNumLegs> shoulder_body_{};
  std::int64_t dt_ticks_ = 50;
  State s_;
  bool solves_suppressed_ = false;
};

}  // namespace locoman
