#include "locoman/runtime/estimation_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "locoman/core/json_writer.hpp"
#include "locoman/core/rotation.hpp"  // wrapAngle

namespace locoman {

void EstimationMetrics::onCycle(const CycleInput&, const SimTruth& truth, const CycleOutput& out) {
  const EstimationDiagnostics& e = out.diag.estimation;
  if (e.max_object_age_ticks >= 0) {
    ++age_samples_;
    age_sum_ += e.max_object_age_ticks;
    age_max_ = std::max(age_max_, e.max_object_age_ticks);
  }
  if (!truth.valid) return;
  if (!e.valid) {
    ++invalid_;
    return;
  }
  const BaseStateEstimate& t = truth.base;
  ++n_;
  const Vec3 dv = e.velocity_mps - t.velocity_mps;
  se_vxy_ += dv.x() * dv.x() + dv.y() * dv.y();
  se_vz_ += dv.z() * dv.z();
  const double dr = wrapAngle(e.rpy_rad.x() - t.rpy_rad.x()), dp = wrapAngle(e.rpy_rad.y() - t.rpy_rad.y());
  se_rp_ += 0.5 * (dr * dr + dp * dp);
  const double dz = e.position_m.z() - t.position_m.z();
  se_z_ += dz * dz;
  last_pxy_ = std::hypot(e.position_m.x() - t.position_m.x(), e.position_m.y() - t.position_m.y());
  max_pxy_ = std::max(max_pxy_, last_pxy_);
  last_yaw_ = wrapAngle(e.rpy_rad.z() - t.rpy_rad.z());
  for (int leg = 0; leg < kNumLegs; ++leg) {
    ++contact_decisions_;
    if (((e.contact_mask >> leg) & 1u) == (truth.foot_contact[static_cast<std::size_t>(leg)] ? 1u : 0u)) ++contact_agree_;
  }
}

double EstimationMetrics::rmsHorizontalVelocityError() const { return n_ ? std::sqrt(se_vxy_ / n_) : NAN; }
double EstimationMetrics::rmsVerticalVelocityError() const { return n_ ? std::sqrt(se_vz_ / n_) : NAN; }
double EstimationMetrics::rmsRollPitchError() const { return n_ ? std::sqrt(se_rp_ / n_) : NAN; }
double EstimationMetrics::rmsHeightError() const { return n_ ? std::sqrt(se_z_ / n_) : NAN; }
double EstimationMetrics::maxHorizontalPositionError() const { return n_ ? max_pxy_ : NAN; }
double EstimationMetrics::finalHorizontalPositionError() const { return n_ ? last_pxy_ : NAN; }
double EstimationMetrics::finalYawError() const { return n_ ? last_yaw_ : NAN; }
double EstimationMetrics::contactAgreement() const {
  return contact_decisions_ ? static_cast<double>(contact_agree_) / static_cast<double>(contact_decisions_) : NAN;
}
double EstimationMetrics::maxObjectAgeS(double tick_s) const { return age_max_ >= 0 ? age_max_ * tick_s : NAN; }
double EstimationMetrics::meanObjectAgeS(double tick_s) const {
  return age_samples_ ? age_sum_ / static_cast<double>(age_samples_) * tick_s : NAN;
}

std::string EstimationMetrics::json(double tick_s) const {
  std::ostringstream s;
  s << "{\"ticks_compared\": " << n_ << ", \"ticks_invalid\": " << invalid_
    << ", \"velocity_xy_rms_mps\": " << jsonNumber(rmsHorizontalVelocityError())
    << ", \"velocity_z_rms_mps\": " << jsonNumber(rmsVerticalVelocityError())
    << ", \"roll_pitch_rms_rad\": " << jsonNumber(rmsRollPitchError())
    << ", \"height_rms_m\": " << jsonNumber(rmsHeightError())
    << ", \"position_xy_max_error_m\": " << jsonNumber(maxHorizontalPositionError())
    << ", \"position_xy_final_error_m\": " << jsonNumber(finalHorizontalPositionError())
    << ", \"yaw_final_error_rad\": " << jsonNumber(finalYawError())
    << ", \"contact_agreement\": " << jsonNumber(contactAgreement())
    << ", \"object_age_max_s\": " << jsonNumber(maxObjectAgeS(tick_s))
    << ", \"object_age_mean_s\": " << jsonNumber(meanObjectAgeS(tick_s)) << "}";
  return s.str();
}

}  // namespace locoman
