#pragma once
/// @file
/// Contact from the gait schedule combined with the foot force readings: a
/// hysteresis on each foot's force and a trust in [0, 1] from the stance
/// phase (low at touch-down and lift-off, as Cheetah-Software's estimator
/// weights its legs). The filters scale a leg's measurement noise by its trust.

#include <array>

#include "locoman/core/field_visitor.hpp"
#include "locoman/core/types.hpp"
#include "locoman/estimation/estimation_config.hpp"
#include "locoman/estimation/estimator_input.hpp"

namespace locoman {

/// The contact estimator's mutable state and its decision of the last update.
struct ContactState {
  std::array<bool, kNumLegs> force_contact{};  ///< hysteresis state of the force reading
  std::array<bool, kNumLegs> contact{};        ///< decision: the foot is on the ground
  std::array<double, kNumLegs> trust{};        ///< 0 for a foot not in contact
  std::array<bool, kNumLegs> touchdown{};      ///< in contact now, not at the previous update
};

inline void visit(FieldVisitor& v, ContactState& s) {
  visitArray(v, "force_contact", s.force_contact);
  visitArray(v, "contact", s.contact);
  visitArray(v, "trust", s.trust);
  visitArray(v, "touchdown", s.touchdown);
}

class ContactEstimator {
 public:
  explicit ContactEstimator(const ContactEstimatorConfig& config) : config_(config) {}
  /// Every foot in contact at full trust when its force (or, without force sensing, the schedule) says so.
  void reset(ContactState& s, const EstimatorInput& in) const;
  void update(ContactState& s, const EstimatorInput& in) const;
  /// Trust of a stance at `phase` in [0, 1): ramps over the trust window at both ends.
  double phaseTrust(double phase) const;

 private:
  ContactEstimatorConfig config_;
};

}  // namespace locoman
