#pragma once
/// @file
/// What the layer above wants from the arm this tick (the arm driver's input,
/// arm/arm_driver.hpp; logged in every output record): a light header, so the
/// cycle records do not pull in the driver.

namespace locoman {

/// enable is a level (kept true while the arm should be powered); zero and
/// clear_faults act on their rising edge.
struct ArmCommand {
  bool enable = false;
  bool zero = false;          ///< run the set-zero procedure (rising edge)
  bool clear_faults = false;  ///< clear latched faults (rising edge)
  bool hold = false;          ///< hold the position measured when hold became true, hold gains
  double q_des_rad = 0.0;     ///< used when !hold
  double qd_des_radps = 0.0;
  double kp_nm_per_rad = 0.0;
  double kd_nms_per_rad = 0.0;
  double tau_ff_nm = 0.0;
};

}  // namespace locoman
