#pragma once
/// @file
/// The one metrics observer of simulated and real runs (a CycleObserver,
/// outside the controller). The base state is the truth record's
/// (SimTruth::base); without truth (hardware) the controller's estimate
/// (CycleOutput::diag.estimation).
///
/// Over the whole run: largest |roll| and |pitch|, the final height, the OR of
/// the arm driver's fault flags, the latest MPC solve / failure counters.
/// From `from_tick` on (the "window"): means of the yaw-aligned forward and
/// lateral base velocity and of the yaw rate, the largest trunk-height error
/// against `height_m` above `ground_z_m`, the smallest height, the largest
/// |roll| and |pitch|, and whether the robot fell (trunk below half the
/// height, |roll| or |pitch| above 1 rad, or a non-finite height).

#include <cstdint>
#include <limits>
#include <string>

#include "locoman/runtime/controller.hpp"

namespace locoman {

class RunMetrics : public CycleObserver {
 public:
  RunMetrics(std::uint64_t from_tick, double height_m, double ground_z_m = 0.0);
  void onCycle(const CycleInput& in, const SimTruth& truth, const CycleOutput& out) override;

  std::uint64_t fromTick() const { return from_tick_; }
  // Window (ticks >= from_tick).
  std::uint64_t samples() const { return n_; }
  // Without samples (a run shorter than the window) every window metric is NaN, never a made-up 0.
  double meanForwardSpeed() const { return n_ ? sum_forward_ / static_cast<double>(n_) : kNoSample; }
  double meanLateralSpeed() const { return n_ ? sum_lateral_ / static_cast<double>(n_) : kNoSample; }
  double meanYawRate() const { return n_ ? sum_yaw_rate_ / static_cast<double>(n_) : kNoSample; }
  double maxHeightError() const { return n_ ? max_height_error_ : kNoSample; }
  double maxAbsRoll() const { return n_ ? max_roll_ : kNoSample; }
  double maxAbsPitch() const { return n_ ? max_pitch_ : kNoSample; }
  static constexpr double kNoSample = std::numeric_limits<double>::quiet_NaN();
  double minHeight() const { return n_ ? min_height_ : kNoSample; }
  bool fell() const { return fell_; }
  /// The first fall (fell()): its tick and the trunk height above the ground and roll / pitch there.
  std::uint64_t fallTick() const { return fall_tick_; }
  double fallHeight() const { return fall_height_; }
  double fallRoll() const { return fall_roll_; }
  double fallPitch() const { return fall_pitch_; }
  /// The fall limits: trunk below fallHeightLimit() (half the height), |roll| or |pitch| above kFallAngleRad.
  double fallHeightLimit() const { return 0.5 * height_m_; }
  static constexpr double kFallAngleRad = 1.0;
  /// Why the robot fell, with the measured value and the limit (empty if it did not).
  std::string fallReason(double tick_s) const;
  // Whole run (NaN before the first cycle).
  double maxAbsRollOverRun() const { return cycles_ ? run_max_roll_ : kNoSample; }
  double maxAbsPitchOverRun() const { return cycles_ ? run_max_pitch_ : kNoSample; }
  double finalHeight() const { return cycles_ ? final_height_ : kNoSample; }
  std::uint32_t armFaultFlags() const { return arm_faults_; }
  std::uint32_t mpcFailures() const { return mpc_failures_; }
  std::uint32_t mpcSolves() const { return mpc_solves_; }

 private:
  std::uint64_t from_tick_;
  double height_m_, ground_z_m_;
  std::uint64_t n_ = 0;
  double sum_forward_ = 0.0, sum_lateral_ = 0.0, sum_yaw_rate_ = 0.0;
  double max_height_error_ = 0.0, max_roll_ = 0.0, max_pitch_ = 0.0, min_height_ = 1e9;
  bool fell_ = false;
  std::uint64_t fall_tick_ = 0, cycles_ = 0;
  double fall_height_ = 0.0, fall_roll_ = 0.0, fall_pitch_ = 0.0;
  double run_max_roll_ = 0.0, run_max_pitch_ = 0.0, final_height_ = 0.0;
  std::uint32_t arm_faults_ = 0, mpc_failures_ = 0, mpc_solves_ = 0;
};

}  // namespace locoman
