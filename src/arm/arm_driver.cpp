#include "locoman/arm/arm_driver.hpp"

#include <cmath>

#include "locoman/config/config_node.hpp"
#include "locoman/core/error.hpp"

namespace locoman {
namespace {

/// SocketCAN error class bit for bus-off (linux/can/error.h CAN_ERR_BUSOFF),
/// carried in the identifier of an error frame.
constexpr std::uint32_t kCanErrBusOff = 0x40;

// Ticks of the fixed sequences: command slot 0 sends the zero command, slot 1 the special frame.
constexpr int kSlotZeroCommand = 0;
constexpr int kSlotSpecial = 1;

ArmDriverConfig parseDriver(const ConfigNode& root) {
  ArmDriverConfig c;
  c.comm_timeout_ticks = root.getInt("comm_timeout_ticks", 1, 1000);
  const int dlc = root.getInt("reply_length", 6, 8);
  mit::replyFormatFromDlc(dlc, c.reply_format);
  c.zero_silent_ticks = root.getInt("zero_silent_ticks", 0, 60000);
  const ConfigNode hold = root.child("hold");
  c.hold_kp_nm_per_rad = hold.getDouble("kp_nm_per_rad", 0.0, 5000.0);
  c.hold_kd_nms_per_rad = hold.getDouble("kd_nms_per_rad", 0.0, 500.0);
  c.fault_damping_kd_nms_per_rad = root.child("fault").getDouble("damping_kd_nms_per_rad", 0.0, 500.0);
  c.exit_attempts = root.getInt("exit_attempts", 1, 20, c.exit_attempts);
  root.finish();
  return c;
}

}  // namespace

namespace {
const char* const kArmStateNames[] = {"disabled", "enabling", "enabled", "disabling", "zeroing", "fault"};
}  // namespace

EnumNames enumNames(ArmState) { return enumNamesOf<ArmState::kFault>(kArmStateNames); }

const char* to_string(ArmState s) { return enumNames(s).nameOr(static_cast<int>(s), "unknown"); }

ArmDriverConfig loadArmDriverConfig(const std::string& path) { return parseDriver(ConfigNode::loadFile(path)); }

ArmDriverConfig loadArmDriverConfigFromString(const std::string& text, const std::string& source_name) {
  return parseDriver(ConfigNode::loadString(text, source_name));
}

ArmDriver::ArmDriver(const ActuatorConfig& actuator, const ArmDriverConfig& config)
    : actuator_(actuator), config_(config) {
  mit::validateActuator(actuator_);
  if (config_.comm_timeout_ticks < 1) throw Error("arm driver: comm_timeout_ticks must be >= 1");
  if (config_.zero_silent_ticks < 0) throw Error("arm driver: zero_silent_ticks must be >= 0");
  if (config_.exit_attempts < 1) throw Error("arm driver: exit_attempts must be >= 1");
  if (!(config_.hold_kp_nm_per_rad >= 0.0) || !(config_.hold_kd_nms_per_rad >= 0.0) ||
      !(config_.fault_damping_kd_nms_per_rad >= 0.0))
    throw Error("arm driver: gains must be >= 0");
  if (config_.hold_kp_nm_per_rad > actuator_.kp_max || config_.hold_kd_nms_per_rad > actuator_.kd_max ||
      config_.fault_damping_kd_nms_per_rad > actuator_.kd_max)
    throw Error("arm driver: hold / damping gains exceed the actuator's kp / kd range");
}

void ArmDriver::enter(ArmState s) {
  state_ = s;
  phase_ticks_ = 0;
  if (s == ArmState::kDisabling) {  // a new disable sequence (its retries stay in the state)
    exit_frames_ = 0;
    exit_acknowledged_ = false;
  }
}

std::uint32_t ArmDriver::latch(std::uint32_t bit) {
  if (faults_ & bit) return 0;
  faults_ |= bit;
  if (bit == kArmFaultCommLost) ++diag_.comm_lost_events;
  if (bit == kArmFaultMotorError) ++diag_.motor_error_events;
  if (bit == kArmFaultBusOff) ++diag_.bus_off_events;
  return kEventArmFault;
}

void ArmDriver::send(const CanFrame& f, bool expect_reply, ArmFrameList& tx) {
  if (!tx.push_back(f)) {
    ++diag_.tx_overflow;
    return;
  }
  ++diag_.frames_sent;
  outstanding_ = expect_reply;
}

void ArmDriver::sendCommand(const mit::MotorCommand& c, ArmFrameList& tx) {
  const mit::PackResult r = mit::packCommand(actuator_, c);
  if (r.clamped) ++diag_.clamped_commands;
  send(r.frame, true, tx);
}

void ArmDriver::sendSpecial(mit::SpecialFrame kind, bool expect_reply, ArmFrameList& tx) {
  send(mit::specialFrame(actuator_, kind), expect_reply, tx);
}

void ArmDriver::processRx(std::uint64_t tick, const ArmFrameList& rx, bool& got_reply, bool& motor_error,
                          bool& bus_off) {
  for (const CanFrame& f : rx) {
    if (f.error) {
      if (f.id & kCanErrBusOff) bus_off = true;
      continue;
    }
    mit::MotorReply r;
    switch (mit::decodeReply(actuator_, f, config_.reply_format, r)) {
      case mit::DecodeStatus::kOk:
        got_reply = true;
        ++diag_.replies_ok;
        joint_.valid = true;
        joint_.q_rad = r.p_rad;
        joint_.qd_radps = r.v_radps;
        joint_.tau_nm = r.t_nm;
        joint_.tick = tick;
        if (r.has_temperature) joint_.temperature_c = r.temperature_c;
        joint_.error_code = r.has_error ? r.error_code : 0;
        if (joint_.error_code != 0) motor_error = true;
        break;
      case mit::DecodeStatus::kBadLength: ++diag_.bad_length; break;
      case mit::DecodeStatus::kWrongMotor: ++diag_.bad_id; break;
      case mit::DecodeStatus::kNotReply: ++diag_.foreign_frames; break;
    }
  }
}

std::uint32_t ArmDriver::step(std::uint64_t tick, const ArmFrameList& rx, const ArmCommand& cmd, ArmFrameList& tx,
                              ArmDiagnostics& diag) {
  std::uint32_t events = 0;
  bool got_reply = false, motor_error = false, bus_off = false;
  processRx(tick, rx, got_reply, motor_error, bus_off);

  // Reply accounting: a frame sent last tick is answered in this tick's input.
  if (got_reply) {
    missed_streak_ = 0;
  } else if (outstanding_) {
    ++diag_.replies_missed;
    ++missed_streak_;
  }
  outstanding_ = false;

  // Rising edges of the one-shot requests.
  const bool zero_edge = cmd.zero && !prev_zero_;
  const bool clear_edge = cmd.clear_faults && !prev_clear_;
  prev_zero_ = cmd.zero;
  prev_clear_ = cmd.clear_faults;
  if (zero_edge) zero_pending_ = true;

  if (clear_edge) {
    faults_ = 0;
    missed_streak_ = 0;
    if (state_ == ArmState::kFault) {
      // A caller asking for hold holds where the arm is now, not where it was before the fault.
      hold_q_rad_ = joint_.q_rad;
      prev_hold_ = true;
      enter(cmd.enable ? ArmState::kEnabled : ArmState::kDisabling);
    }
  }

  if (missed_streak_ >= config_.comm_timeout_ticks) events |= latch(kArmFaultCommLost);
  if (motor_error) events |= latch(kArmFaultMotorError);
  if (bus_off) events |= latch(kArmFaultBusOff);
  if ((events & kEventArmFault) &&
      (state_ == ArmState::kEnabling || state_ == ArmState::kEnabled || state_ == ArmState::kZeroing)) {
    // Zeroing may have left motor mode already; then there is nothing to damp.
    enter(in_motor_mode_ ? ArmState::kFault : ArmState::kDisabled);
  }

  // State machine; each branch sends at most one frame.
  bool again = true;
  while (again) {
    again = false;
    switch (state_) {
      case ArmState::kDisabled:
        if (faults_ == 0 && zero_pending_) {
          zero_pending_ = false;
          enter(ArmState::kZeroing);
          again = true;
        } else if (faults_ == 0 && cmd.enable) {
          enter(ArmState::kEnabling);
          again = true;
        }
        break;

      case ArmState::kEnabling:
        if (!cmd.enable) {
          enter(ArmState::kDisabling);
          again = true;
          break;
        }
        if (phase_ticks_ == kSlotZeroCommand) {
          sendZeroCommand(tx);
        } else if (phase_ticks_ == kSlotSpecial) {
          sendSpecial(mit::SpecialFrame::kEnterMotorMode, true, tx);
          in_motor_mode_ = true;
        } else if (got_reply) {
          // The reply to FC (or a later one) confirms motor mode; command from this tick on.
          hold_q_rad_ = joint_.q_rad;
          prev_hold_ = true;
          events |= kEventArmEnabled;
          enter(ArmState::kEnabled);
          again = true;
          break;
        } else {
          sendZeroCommand(tx);  // keep the watchdog fed until the motor answers
        }
        ++phase_ticks_;
        break;

      case ArmState::kEnabled: {
        if (!cmd.enable) {
          enter(ArmState::kDisabling);
          again = true;
          break;
        }
        if (zero_pending_) {
          zero_pending_ = false;
          enter(ArmState::kZeroing);
          again = true;
          break;
        }
        mit::MotorCommand c;
        if (cmd.hold) {
          if (!prev_hold_) hold_q_rad_ = joint_.q_rad;
          c.p_des_rad = hold_q_rad_;
          c.kp_nm_per_rad = config_.hold_kp_nm_per_rad;
          c.kd_nms_per_rad = config_.hold_kd_nms_per_rad;
        } else {
          c.p_des_rad = cmd.q_des_rad;
          c.v_des_radps = cmd.qd_des_radps;
          c.kp_nm_per_rad = cmd.kp_nm_per_rad;
          c.kd_nms_per_rad = cmd.kd_nms_per_rad;
          c.t_ff_nm = cmd.tau_ff_nm;
        }
        prev_hold_ = cmd.hold;
        sendCommand(c, tx);
        ++phase_ticks_;
        break;
      }

      case ArmState::kDisabling:
        // Best effort, in ticks: zero command, FD; the tick after, the reply to
        // FD acknowledges the exit. Without one (a motor that went quiet, a
        // frame the bus dropped) the sequence goes out again, up to
        // exit_attempts times, so the motor's last frames are always these two.
        if (phase_ticks_ == kSlotZeroCommand) {
          sendZeroCommand(tx);
        } else if (phase_ticks_ == kSlotSpecial) {
          sendSpecial(mit::SpecialFrame::kExitMotorMode, true, tx);
          ++exit_frames_;
          if (in_motor_mode_) events |= kEventArmDisabled;
          in_motor_mode_ = false;
        } else if (!got_reply && exit_frames_ < config_.exit_attempts) {
          phase_ticks_ = kSlotZeroCommand;  // no answer to FD: the whole sequence again, this tick
          again = true;
          break;
        } else {
          exit_acknowledged_ = got_reply;
          enter(ArmState::kDisabled);
          again = faults_ == 0 && cmd.enable;  // re-enable at once if asked
          break;
        }
        ++phase_ticks_;
        break;

      case ArmState::kZeroing: {
        // zero command, FD, FE, silent wait, then enabling (if enable) or disabled.
        const int t = phase_ticks_;
        if (t == 0) {
          sendZeroCommand(tx);
        } else if (t == 1) {
          sendSpecial(mit::SpecialFrame::kExitMotorMode, true, tx);
          if (in_motor_mode_) events |= kEventArmDisabled;
          in_motor_mode_ = false;
        } else if (t == 2) {
          // The firmware may stay silent after set-zero: no reply expected.
          sendSpecial(mit::SpecialFrame::kSetZero, false, tx);
        } else if (t >= 3 + config_.zero_silent_ticks) {
          ++diag_.zeroings;
          enter(cmd.enable ? ArmState::kEnabling : ArmState::kDisabled);
          again = cmd.enable;
          break;
        }
        ++phase_ticks_;
        break;
      }

      case ArmState::kFault:
        if (!cmd.enable) {
          enter(ArmState::kDisabling);
          again = true;
          break;
        }
        {
          mit::MotorCommand c;
          c.kd_nms_per_rad = config_.fault_damping_kd_nms_per_rad;
          sendCommand(c, tx);
        }
        ++phase_ticks_;
        break;
    }
  }

  diag_.state = static_cast<std::int32_t>(state_);
  diag_.fault_flags = faults_;
  diag_.last_error_code = joint_.error_code;
  diag_.reply_valid = joint_.valid ? 1u : 0u;
  diag_.q_rad = joint_.q_rad;
  diag_.qd_radps = joint_.qd_radps;
  diag_.tau_nm = joint_.tau_nm;
  diag_.temperature_c = joint_.temperature_c;
  diag = diag_;
  return events;
}

void ArmDriver::visitState(FieldVisitor& v) {
  std::int32_t state = static_cast<std::int32_t>(state_);
  visitEnumAs<ArmState>(v, {"state"}, state);
  state_ = static_cast<ArmState>(state);
  v.field({"faults"}, faults_);
  field(v, {"phase_ticks"}, phase_ticks_);
  field(v, {"missed_streak"}, missed_streak_);
  v.field({"outstanding"}, outstanding_);
  v.field({"in_motor_mode"}, in_motor_mode_);
  v.field({"prev_zero"}, prev_zero_);
  v.field({"prev_clear"}, prev_clear_);
  v.field({"prev_hold"}, prev_hold_);
  v.field({"zero_pending"}, zero_pending_);
  field(v, {"exit_frames"}, exit_frames_);
  v.field({"exit_acknowledged"}, exit_acknowledged_);
  v.field({"hold_q_rad"}, hold_q_rad_);
  visitStruct(v, "joint", joint_);
  visitStruct(v, "diag", diag_);
}

}  // namespace locoman
