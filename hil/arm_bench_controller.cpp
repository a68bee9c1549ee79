#include "hil/arm_bench_controller.hpp"

#include <cmath>
#include <cstring>

namespace locoman::hil {

const char* to_string(BenchPhase p) {
  switch (p) {
    case BenchPhase::kEnable: return "enable";
    case BenchPhase::kZero: return "zero";
    case BenchPhase::kSettle: return "settle";
    case BenchPhase::kTrack: return "track";
    case BenchPhase::kHold: return "hold";
    case BenchPhase::kDisable: return "disable";
    case BenchPhase::kDone: return "done";
  }
  return "unknown";
}

double BenchMetrics::rms() const { return samples ? std::sqrt(sum_sq_error / static_cast<double>(samples)) : 0.0; }

ArmBenchController::ArmBenchController(const ActuatorConfig& actuator, const ArmDriverConfig& driver,
                                       const ArmTrajectory& trajectory, const BenchTimeouts& timeouts)
    : driver_(actuator, driver), trajectory_(trajectory), timeouts_(timeouts) {}

std::uint64_t ArmBenchController::maxTicks() const {
  const auto secs = [](double s) { return static_cast<std::uint64_t>(std::ceil(s * 1000.0)); };
  return static_cast<std::uint64_t>(timeouts_.enable_ticks) +
         (trajectory_.zero_first ? static_cast<std::uint64_t>(driver_.config().zero_silent_ticks + timeouts_.zero_extra_ticks) : 0) +
         secs(trajectory_.settle_s) + secs(trajectory_.duration()) + secs(trajectory_.hold_s) +
         static_cast<std::uint64_t>(timeouts_.disable_ticks) + 100;
}

void ArmBenchController::enter(BenchPhase p) {
  phase_ = p;
  phase_ticks_ = 0;
}

void ArmBenchController::fail(const char* why) {
  if (!failed_) {
    failed_ = true;
    failure_ = why;
  }
  if (phase_ != BenchPhase::kDisable && phase_ != BenchPhase::kDone) enter(BenchPhase::kDisable);
}

void ArmBenchController::step(const CycleInput& in, CycleOutput& out) {
  out = CycleOutput{};
  out.tick = in.tick;
  if (in.command.stop) fail("stop requested");
  if (driver_.faults() != 0) fail("fault");

  ArmCommand cmd;
  cmd.kp_nm_per_rad = trajectory_.kp_nm_per_rad;
  cmd.kd_nms_per_rad = trajectory_.kd_nms_per_rad;
  const auto ms = [](double s) { return static_cast<std::uint64_t>(std::llround(s * 1000.0)); };
  bool tracking = false;
  switch (phase_) {
    case BenchPhase::kEnable:
      cmd.enable = true;
      cmd.hold = true;
      if (driver_.state() == ArmState::kEnabled) {
        zeroings_at_start_ = driver_.diagnostics().zeroings;
        enter(trajectory_.zero_first ? BenchPhase::kZero : BenchPhase::kSettle);
      } else if (phase_ticks_ > static_cast<std::uint64_t>(timeouts_.enable_ticks)) {
        fail("timeout in enable");
      }
      break;
    case BenchPhase::kZero:
      cmd.enable = true;
      cmd.hold = true;
      cmd.zero = true;  // rising edge at the first tick of this phase
      if (driver_.diagnostics().zeroings > zeroings_at_start_ && driver_.state() == ArmState::kEnabled) {
        enter(BenchPhase::kSettle);
      } else if (phase_ticks_ >
                 static_cast<std::uint64_t>(driver_.config().zero_silent_ticks + timeouts_.zero_extra_ticks)) {
        fail("timeout in zero");
      }
      break;
    case BenchPhase::kSettle:
    case BenchPhase::kTrack:
    case BenchPhase::kHold: {
      cmd.enable = true;
      double t = 0.0;
      if (phase_ == BenchPhase::kTrack) t = static_cast<double>(phase_ticks_) * 1e-3;
      if (phase_ == BenchPhase::kHold) t = trajectory_.duration();
      trajectory_.evaluate(t, cmd.q_des_rad, cmd.qd_des_radps);
      tracking = phase_ != BenchPhase::kSettle;
      if (phase_ == BenchPhase::kSettle && phase_ticks_ + 1 >= ms(trajectory_.settle_s)) enter(BenchPhase::kTrack);
      else if (phase_ == BenchPhase::kTrack && phase_ticks_ + 1 >= ms(trajectory_.duration())) enter(BenchPhase::kHold);
      else if (phase_ == BenchPhase::kHold && phase_ticks_ + 1 >= ms(trajectory_.hold_s)) enter(BenchPhase::kDisable);
      else ++phase_ticks_;
      break;
    }
    case BenchPhase::kDisable:
      cmd.enable = false;
      if (driver_.state() == ArmState::kDisabled) enter(BenchPhase::kDone);
      else if (phase_ticks_ > static_cast<std::uint64_t>(timeouts_.disable_ticks)) {
        failed_ = true;
        failure_ = "timeout in disable";
        enter(BenchPhase::kDone);
      }
      break;
    case BenchPhase::kDone:
      cmd.enable = false;
      break;
  }
  if (phase_ == BenchPhase::kEnable || phase_ == BenchPhase::kZero || phase_ == BenchPhase::kDisable) ++phase_ticks_;

  const std::uint32_t ev = driver_.step(in.tick, in.can_rx, cmd, out.can_tx, out.diag.arm);
  out.diag.events |= ev;
  events_seen_ |= ev;

  // Tracking error: a fresh reply now answers the command sent last tick.
  const ArmDiagnostics& d = out.diag.arm;
  if (d.replies_ok != last_replies_ok_ && last_q_des_valid_) {
    const double e = driver_.joint().q_rad - last_q_des_rad_;
    ++metrics_.samples;
    metrics_.sum_sq_error += e * e;
    if (std::fabs(e) > metrics_.max_abs_error_rad) metrics_.max_abs_error_rad = std::fabs(e);
  }
  last_replies_ok_ = d.replies_ok;
  last_q_des_valid_ = tracking && !cmd.hold && driver_.state() == ArmState::kEnabled;
  last_q_des_rad_ = cmd.q_des_rad;
  out.phase = static_cast<int>(phase_);
}

namespace {
// failure_ points at one of these literals; a snapshot stores its index.
const char* const kFailures[] = {"", "fault", "stop requested", "timeout in enable", "timeout in zero",
                                 "timeout in disable"};
}  // namespace

void ArmBenchController::visitState(FieldVisitor& v) {
  std::int32_t phase = static_cast<std::int32_t>(phase_);
  v.field({"phase"}, phase);
  phase_ = static_cast<BenchPhase>(phase);
  v.field({"phase_ticks"}, phase_ticks_);
  v.field({"zeroings_at_start"}, zeroings_at_start_);
  v.field({"failed"}, failed_);
  std::uint32_t failure = 0;
  for (std::uint32_t i = 0; i < sizeof kFailures / sizeof kFailures[0]; ++i)
    if (std::strcmp(failure_, kFailures[i]) == 0) failure = i;
  v.field({"failure"}, failure);
  failure_ = kFailures[failure < sizeof kFailures / sizeof kFailures[0] ? failure : 0];
  v.field({"last_q_des_rad"}, last_q_des_rad_);
  v.field({"last_q_des_valid"}, last_q_des_valid_);
  v.field({"last_replies_ok"}, last_replies_ok_);
  v.field({"events_seen"}, events_seen_);
  v.beginGroup({"metrics"});
  v.field({"samples"}, metrics_.samples);
  v.field({"sum_sq_error"}, metrics_.sum_sq_error);
  v.field({"max_abs_error_rad"}, metrics_.max_abs_error_rad);
  v.endGroup();
  v.beginGroup({"arm"});
  driver_.visitState(v);
  v.endGroup();
}

}  // namespace locoman::hil
