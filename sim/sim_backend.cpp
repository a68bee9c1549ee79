#include "sim/sim_backend.hpp"

#include <algorithm>
#include <cmath>

namespace locoman::sim {

double jointTorqueFromCommand(const JointCommand& c, double q, double qd, double limit) {
  const double tau = c.tau_ff_nm + c.kp_nm_per_rad * (c.q_des_rad - q) + c.kd_nms_per_rad * (c.qd_des_radps - qd);
  // A non-finite command must not poison the physics; the drive outputs nothing.
  if (!std::isfinite(tau)) return 0.0;
  return std::clamp(tau, -limit, limit);
}

SimBackend::SimBackend(World& world, ArmPlant& arm) : world_(world), arm_(arm) {}

bool SimBackend::read(std::uint64_t tick, CycleInput& in) {
  tick_ = tick;
  const Sensors& s = world_.sensors();
  in.tick = tick;
  in.q_rad = s.q_rad;
  in.qd_radps = s.qd_radps;
  in.imu = s.imu;
  in.base.position_m = s.base.position_m;
  in.base.rpy_rad = s.base_rpy_rad;
  in.base.velocity_mps = s.base.velocity_mps;
  in.base.omega_radps = s.base.omega_radps;
  in.base.valid = true;  // ground truth from the simulator
  in.foot_contact = s.foot_contact;
  in.can_rx.clear();
  arm_.collectReplies(tick, in.can_rx);
  in.command = command_;
  return true;
}

void SimBackend::write(const CycleOutput& out) {
  const Sensors& s = world_.sensors();
  const Vec3 lim = world_.model().jointTorqueLimit();
  for (int i = 0; i < kNumLegJoints; ++i)
    tau_[i] = jointTorqueFromCommand(out.joints[i], s.q_rad[i], s.qd_radps[i], lim[i % 3]);
  world_.setLegTorques(tau_);
  arm_.onControllerFrames(tick_, out.can_tx);
  const double arm_tau = arm_.jointTorque(tick_, s.arm_q_rad, s.arm_qd_radps);
  world_.setArmTorque(std::isfinite(arm_tau) ? arm_tau : 0.0);
  world_.step();
}

}  // namespace locoman::sim
