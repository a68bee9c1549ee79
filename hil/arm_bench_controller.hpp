#pragma once
/// @file
/// The arm bench's controller (`locoman arm`): enable, zero (optional),
/// settle, follow the joint trajectory, hold, disable. Deterministic like
/// every controller: the same inputs give the same outputs. It also keeps the
/// tracking metrics: each fresh reply at tick t is compared with the angle
/// commanded at t - 1 (the command that reply answers).

#include <cstdint>

#include "locoman/arm/arm_driver.hpp"
#include "locoman/arm/arm_trajectory.hpp"
#include "locoman/runtime/controller.hpp"

namespace locoman::hil {

enum class BenchPhase : int {
  kEnable = 0,
  kZero = 1,
  kSettle = 2,
  kTrack = 3,
  kHold = 4,
  kDisable = 5,
  kDone = 6,
};
const char* to_string(BenchPhase p);

struct BenchMetrics {
  std::uint64_t samples = 0;          ///< fresh replies during track + hold
  double sum_sq_error = 0.0;
  double max_abs_error_rad = 0.0;
  double rms() const;
};

struct BenchTimeouts {
  int enable_ticks = 500;             ///< enable must complete within this
  int zero_extra_ticks = 500;         ///< beyond the driver's silent period
  int disable_ticks = 100;
};

class ArmBenchController final : public SnapshotableController {
 public:
  ArmBenchController(const ActuatorConfig& actuator, const ArmDriverConfig& driver, const ArmTrajectory& trajectory,
                     const BenchTimeouts& timeouts = BenchTimeouts{});

  void step(const CycleInput& in, CycleOutput& out) override;
  /// Phase, timers, failure, tracking metrics and the arm driver's state.
  void visitState(FieldVisitor& v) override;

  BenchPhase phase() const { return phase_; }
  /// True if the bench ran to the end without a fault, stop request or timeout.
  bool succeeded() const { return phase_ == BenchPhase::kDone && !failed_; }
  /// Why it failed ("" on success): "fault", "stop requested", "timeout in <phase>".
  const char* failure() const { return failure_; }
  const BenchMetrics& metrics() const { return metrics_; }
  const ArmDriver& driver() const { return driver_; }
  std::uint32_t eventsSeen() const { return events_seen_; }
  /// Upper bound on the ticks a complete run takes (for the loop's max_ticks).
  std::uint64_t maxTicks() const;

 private:
  void enter(BenchPhase p);
  void fail(const char* why);

  ArmDriver driver_;
  ArmTrajectory trajectory_;
  BenchTimeouts timeouts_;
  BenchPhase phase_ = BenchPhase::kEnable;
  std::uint64_t phase_ticks_ = 0;
  std::uint32_t zeroings_at_start_ = 0;
  bool failed_ = false;
  const char* failure_ = "";
  double last_q_des_rad_ = 0.0;
  bool last_q_des_valid_ = false;
  std::uint32_t last_replies_ok_ = 0;
  std::uint32_t events_seen_ = 0;
  BenchMetrics metrics_;
};

}  // namespace locoman::hil
