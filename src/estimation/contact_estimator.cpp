#include "locoman/estimation/contact_estimator.hpp"

#include <algorithm>

namespace locoman {

void ContactEstimator::reset(ContactState& s, const EstimatorInput& in) const {
  for (int leg = 0; leg < kNumLegs; ++leg) {
    s.force_contact[leg] = !config_.use_foot_force || in.foot_force_n[leg] > config_.force_off_n;
    s.contact[leg] = s.force_contact[leg];
    s.trust[leg] = s.contact[leg] ? 1.0 : 0.0;
    s.touchdown[leg] = false;
  }
}

double ContactEstimator::phaseTrust(double phase) const {
  const double w = config_.phase_trust_window;
  double t = 1.0;
  if (w > 0.0) t = std::min({1.0, phase / w, (1.0 - phase) / w});
  return std::max(config_.min_trust, std::min(1.0, t));
}

void ContactEstimator::update(ContactState& s, const EstimatorInput& in) const {
  for (int leg = 0; leg < kNumLegs; ++leg) {
    if (!config_.use_foot_force) {
      s.force_contact[leg] = true;
    } else {
      const double f = in.foot_force_n[leg];
      if (s.force_contact[leg] && !(f >= config_.force_off_n)) s.force_contact[leg] = false;  // NaN: off
      else if (!s.force_contact[leg] && f > config_.force_on_n) s.force_contact[leg] = true;
    }
    const bool scheduled = in.scheduled_contact[leg];
    const bool was = s.contact[leg];
    s.contact[leg] = s.force_contact[leg] && (scheduled || !config_.require_schedule) &&
                     (scheduled || config_.use_foot_force);
    // A foot in contact outside its scheduled stance (early touch-down) gets the least trust.
    s.trust[leg] = !s.contact[leg] ? 0.0 : scheduled ? phaseTrust(in.stance_phase[leg]) : config_.min_trust;
    s.touchdown[leg] = s.contact[leg] && !was;
  }
}

}  // namespace locoman
