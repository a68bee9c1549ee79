#pragma once
/// @file
/// How well the controller knew the world (a CycleObserver, outside the
/// controller): its estimate (CycleOutput::diag.estimation) against the
/// simulator's truth (SimTruth) every tick with truth and a valid estimate.
/// RMS errors of the horizontal and vertical velocity, roll and pitch, trunk
/// height, the horizontal position error at the end and its largest value,
/// the yaw error at the end; the share of foot contact decisions that agree
/// with the truth; the largest and mean age of the object observations used.
/// summary.json "estimation" (json()).

#include <cstdint>
#include <string>

#include "locoman/runtime/controller.hpp"

namespace locoman {

class EstimationMetrics : public CycleObserver {
 public:
  void onCycle(const CycleInput& in, const SimTruth& truth, const CycleOutput& out) override;

  std::uint64_t samples() const { return n_; }
  std::uint64_t invalidTicks() const { return invalid_; }
  double rmsHorizontalVelocityError() const;
  double rmsVerticalVelocityError() const;
  double rmsRollPitchError() const;
  double rmsHeightError() const;
  double maxHorizontalPositionError() const;
  double finalHorizontalPositionError() const;
  double finalYawError() const;
  double contactAgreement() const;
  double maxObjectAgeS(double tick_s) const;
  double meanObjectAgeS(double tick_s) const;
  /// The summary's "estimation" object (null for what was never measured).
  std::string json(double tick_s) const;

 private:
  std::uint64_t n_ = 0, invalid_ = 0;
  double se_vxy_ = 0.0, se_vz_ = 0.0, se_rp_ = 0.0, se_z_ = 0.0;
  double max_pxy_ = 0.0, last_pxy_ = 0.0, last_yaw_ = 0.0;
  std::uint64_t contact_decisions_ = 0, contact_agree_ = 0;
  std::uint64_t age_samples_ = 0;
  double age_sum_ = 0.0;
  std::int32_t age_max_ = -1;
};

}  // namespace locoman
