#include "locoman/runtime/run_metrics.hpp"

#include <algorithm>
#include <cmath>

namespace locoman {

RunMetrics::RunMetrics(std::uint64_t from_tick, double height_m, double ground_z_m)
    : from_tick_(from_tick), height_m_(height_m), ground_z_m_(ground_z_m) {}

void RunMetrics::onCycle(const CycleInput& in, const CycleOutput& out) {
  const BaseStateEstimate& b = in.base;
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
  if (h < 0.5 * height_m_ || std::abs(b.rpy_rad.x()) > 1.0 || std::abs(b.rpy_rad.y()) > 1.0 || !std::isfinite(h))
    fell_ = true;
}

}  // namespace locoman
