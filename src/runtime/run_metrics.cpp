#include "locoman/runtime/run_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace locoman {

RunMetrics::RunMetrics(std::uint64_t from_tick, double height_m, double ground_z_m)
    : from_tick_(from_tick), height_m_(height_m), ground_z_m_(ground_z_m) {}

void RunMetrics::onCycle(const CycleInput& in, const SimTruth& truth, const CycleOutput& out) {
  BaseStateEstimate estimate;
  if (!truth.valid) {
    const EstimationDiagnostics& e = out.diag.estimation;
    estimate = BaseStateEstimate{e.position_m, e.rpy_rad, e.velocity_mps, e.omega_radps, e.valid != 0};
  }
  const BaseStateEstimate& b = truth.valid ? truth.base : estimate;
  ++cycles_;
  mpc_failures_ = out.diag.mpc.failures;
  mpc_solves_ = out.diag.mpc.solves;
  arm_faults_ |= out.diag.arm.fault_flags;
  run_max_roll_ = std::max(run_max_roll_, std::abs(b.rpy_rad.x()));
  run_max_pitch_ = std::max(run_max_pitch_, std::abs(b.rpy_rad.y()));
  final_height_ = b.position_m.z() - ground_z_m_;
  if (in.tick < from_tick_) return;
  const double yaw = b.rpy_rad.z();
  const double c = std::cos(yaw), s = std::sin(yaw);
  sum_forward_ += c * b.velocity_mps.x() + s * b.velocity_mps.y();
  sum_lateral_ += -s * b.velocity_mps.x() + c * b.velocity_mps.y();
  sum_yaw_rate_ += b.omega_radps.z();
  ++n_;
  const double h = b.position_m.z() - ground_z_m_;
  max_height_error_ = std::max(max_height_error_, std::abs(h - height_m_));
  min_height_ = std::min(min_height_, h);
  max_roll_ = std::max(max_roll_, std::abs(b.rpy_rad.x()));
  max_pitch_ = std::max(max_pitch_, std::abs(b.rpy_rad.y()));
  if (!fell_ && (h < fallHeightLimit() || std::abs(b.rpy_rad.x()) > kFallAngleRad ||
                 std::abs(b.rpy_rad.y()) > kFallAngleRad || !std::isfinite(h))) {
    fell_ = true;
    fall_tick_ = in.tick;
    fall_height_ = h;
    fall_roll_ = b.rpy_rad.x();
    fall_pitch_ = b.rpy_rad.y();
  }
}

std::string RunMetrics::fallReason(double tick_s) const {
  if (!fell_) return "";
  char b[256];
  const double t = static_cast<double>(fall_tick_) * tick_s;
  if (!std::isfinite(fall_height_))
    std::snprintf(b, sizeof b, "robot fell at t=%.3f s: the trunk height is not a finite number", t);
  else if (fall_height_ < fallHeightLimit())
    std::snprintf(b, sizeof b, "robot fell at t=%.3f s: trunk height %.3f m below the fall limit %.3f m (half the %.3f m height)",
                  t, fall_height_, fallHeightLimit(), height_m_);
  else if (std::abs(fall_roll_) > kFallAngleRad)
    std::snprintf(b, sizeof b, "robot fell at t=%.3f s: |roll| %.3f rad above the fall limit %.3f rad", t,
                  std::abs(fall_roll_), kFallAngleRad);
  else
    std::snprintf(b, sizeof b, "robot fell at t=%.3f s: |pitch| %.3f rad above the fall limit %.3f rad", t,
                  std::abs(fall_pitch_), kFallAngleRad);
  return b;
}

}  // namespace locoman
