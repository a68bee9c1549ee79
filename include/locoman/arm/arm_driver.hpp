#pragma once
/// @file
/// The arm driver: the controller-side state machine of the one-joint arm's
/// MIT-protocol motor. It lives inside the deterministic core: it sees the bus
/// only through the cycle records (frames received since the last tick in,
/// frames to send this tick out), counts time in ticks and allocates nothing
/// after construction.
///
/// States:
///   disabled -> enabling (zero command, then enter motor mode FC, then the
///   first reply) -> enabled (one command frame per tick) -> disabling (zero
///   command, then exit FD; again while the exit gets no reply, up to
///   exit_attempts sequences in all, counted in ticks) -> disabled. Whatever
///   ends a run (the caller's disable, a fault, a stop), the last frames the
///   driver sends are that sequence; exitAcknowledged() says whether the
///   motor answered its last exit frame.
///   zeroing (from disabled or enabled): zero command, exit FD, set zero FE,
///   wait the silent period, then enabling again if enable is still requested.
///   fault: a latched fault while the motor is in motor mode; the driver sends
///   a damping command (kp = 0, configured kd) every tick so a loaded arm
///   sinks slowly instead of falling, until the caller disables or clears.
///
/// Faults (bits of fault_flags; docs/faults.md has detection, reaction and
/// recovery of each): communication lost (no reply for comm_timeout_ticks
/// ticks), motor error byte non-zero, bus-off (an error frame with the
/// SocketCAN CAN_ERR_BUSOFF class in the received frames). Replies with a
/// wrong length or from another motor id are counted and ignored. A newly
/// latched fault raises kEventArmFault in the returned event mask.

#include <cstdint>
#include <string>

#include "locoman/arm/arm_command.hpp"
#include "locoman/arm/mit_protocol.hpp"
#include "locoman/config/robot_config.hpp"
#include "locoman/core/enum_names.hpp"
#include "locoman/core/fixed_vector.hpp"
#include "locoman/arm/arm_diagnostics.hpp"

namespace locoman {

/// The frame list type of the cycle records (same as runtime's CanFrameList).
using ArmFrameList = FixedVector<CanFrame, 16>;

/// Event bits the driver raises (OR-ed into Diagnostics::events by the controller).
constexpr std::uint32_t kEventArmFault = 1u << 8;     ///< a fault was latched this tick
constexpr std::uint32_t kEventArmEnabled = 1u << 9;   ///< the motor entered motor mode this tick
constexpr std::uint32_t kEventArmDisabled = 1u << 10; ///< the motor left motor mode this tick

/// Driver states (ArmDiagnostics::state holds the integer value).
enum class ArmState : std::int32_t {
  kDisabled = 0,
  kEnabling = 1,
  kEnabled = 2,
  kDisabling = 3,
  kZeroing = 4,
  kFault = 5,
};
const char* to_string(ArmState s);
/// The names to_string gives (core/enum_names.hpp).
EnumNames enumNames(ArmState);

/// Latched fault bits (ArmDiagnostics::fault_flags).
enum ArmFault : std::uint32_t {
  kArmFaultCommLost = 1u << 0,
  kArmFaultMotorError = 1u << 1,
  kArmFaultBusOff = 1u << 2,
};

/// Driver configuration (config/arm/driver.yaml).
struct ArmDriverConfig {
  int comm_timeout_ticks = 5;         ///< consecutive ticks without a reply -> communication lost
  mit::ReplyFormat reply_format = mit::ReplyFormat::kFull8;  ///< reply DLC the motor's firmware sends
  int zero_silent_ticks = 1000;       ///< wait after set-zero before re-entering motor mode
  double hold_kp_nm_per_rad = 40.0;   ///< gains of the position hold (ArmCommand::hold)
  double hold_kd_nms_per_rad = 2.0;
  double fault_damping_kd_nms_per_rad = 2.0;  ///< damping command sent while in fault
  /// Disable sequences (zero command, exit motor mode) sent in all while the
  /// exit frame gets no reply (a motor that went quiet); at least 1.
  int exit_attempts = 3;
};

/// Loads config/arm/driver.yaml strictly (file:line:key errors).
ArmDriverConfig loadArmDriverConfig(const std::string& path);
ArmDriverConfig loadArmDriverConfigFromString(const std::string& text, const std::string& source_name);

/// The arm joint as the latest reply reported it.
struct ArmJointState {
  bool valid = false;         ///< a reply has been decoded since construction
  double q_rad = 0.0;
  double qd_radps = 0.0;
  double tau_nm = 0.0;
  double temperature_c = 0.0; ///< 8-byte replies only
  std::uint8_t error_code = 0;
  std::uint64_t tick = 0;     ///< tick whose input carried the reply
};

inline void visit(FieldVisitor& v, ArmJointState& s) {
  v.field({"valid"}, s.valid);
  v.field({"q_rad"}, s.q_rad);
  v.field({"qd_radps"}, s.qd_radps);
  v.field({"tau_nm"}, s.tau_nm);
  v.field({"temperature_c"}, s.temperature_c);
  v.field({"error_code"}, s.error_code);
  v.field({"tick"}, s.tick);
}

class ArmDriver {
 public:
  /// Throws Error if the actuator ranges or the driver configuration are invalid.
  ArmDriver(const ActuatorConfig& actuator, const ArmDriverConfig& config);

  /// One 1 kHz tick: consumes `rx` (every frame received since the last tick),
  /// appends at most one frame to `tx`, fills `diag` and returns the event
  /// bits raised this tick. Allocation-free.
  std::uint32_t step(std::uint64_t tick, const ArmFrameList& rx, const ArmCommand& cmd, ArmFrameList& tx,
                     ArmDiagnostics& diag);

  ArmState state() const { return state_; }
  std::uint32_t faults() const { return faults_; }
  const ArmJointState& joint() const { return joint_; }
  const ArmDiagnostics& diagnostics() const { return diag_; }
  const ActuatorConfig& actuator() const { return actuator_; }
  const ArmDriverConfig& config() const { return config_; }
  /// Exit-motor-mode frames (FD) sent by the last disable sequence (0: none
  /// yet), and whether the motor answered the last of them.
  int exitFrames() const { return exit_frames_; }
  bool exitAcknowledged() const { return exit_acknowledged_; }
  /// Every mutable member once (snapshot save / load, printing): the
  /// configuration is not state. Loading a state saved from a driver built
  /// from the same configuration continues bit for bit.
  void visitState(FieldVisitor& v);

 private:
  void processRx(std::uint64_t tick, const ArmFrameList& rx, bool& got_reply, bool& motor_error, bool& bus_off);
  std::uint32_t latch(std::uint32_t bit);
  void enter(ArmState s);
  void send(const CanFrame& f, bool expect_reply, ArmFrameList& tx);
  void sendCommand(const mit::MotorCommand& c, ArmFrameList& tx);
  void sendZeroCommand(ArmFrameList& tx) { sendCommand(mit::MotorCommand{}, tx); }
  void sendSpecial(mit::SpecialFrame kind, bool expect_reply, ArmFrameList& tx);

  ActuatorConfig actuator_;
  ArmDriverConfig config_;
  ArmState state_ = ArmState::kDisabled;
  std::uint32_t faults_ = 0;
  int phase_ticks_ = 0;           ///< ticks spent in the current state
  int missed_streak_ = 0;         ///< consecutive ticks without an expected reply
  bool outstanding_ = false;      ///< a frame sent last tick expects a reply this tick
  bool in_motor_mode_ = false;    ///< FC sent and not yet FD
  bool prev_zero_ = false;
  bool prev_clear_ = false;
  bool prev_hold_ = false;
  bool zero_pending_ = false;
  int exit_frames_ = 0;           ///< FD frames of the current / last disable sequence
  bool exit_acknowledged_ = false;  ///< the motor answered the last FD
  double hold_q_rad_ = 0.0;
  ArmJointState joint_;
  ArmDiagnostics diag_;
};

}  // namespace locoman
