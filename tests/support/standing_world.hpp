#pragma once
// A robot standing in a simulated world under a joint PD hold (crouched legs,
// feet on the ground), stepped through the sim backend: what the simulator
// tests that need a live plant but no controller start from.

#include "locoman/config/robot_config.hpp"
#include "locoman/config/world_config.hpp"
#include "sim/arm_plant.hpp"
#include "sim/sim_backend.hpp"

namespace locoman::test {

struct StandingWorld {
  static constexpr double kThighRad = 0.8;
  static constexpr double kCalfRad = -1.5;
  static constexpr double kKpNmPerRad = 120.0;
  static constexpr double kKdNmsPerRad = 3.0;

  StandingWorld(const RobotConfig& robot, const WorldConfig& wc)
      : world(robot, wc), arm(wc.held_arm, robot.arm.actuator.torque_limit_nm), backend(world, arm) {
    LegJointArray q{};
    for (int leg = 0; leg < kNumLegs; ++leg) {
      q[leg * 3 + 1] = kThighRad;
      q[leg * 3 + 2] = kCalfRad;
    }
    BasePose p;
    p.position_m.z() = world.groundTouchHeight(q);
    world.setInitialPose(p, q, 0.0);
    for (int i = 0; i < kNumLegJoints; ++i) {
      out.joints[i].q_des_rad = q[i];
      out.joints[i].kp_nm_per_rad = kKpNmPerRad;
      out.joints[i].kd_nms_per_rad = kKdNmsPerRad;
    }
  }

  sim::World world;
  sim::HeldArmPlant arm;
  sim::SimBackend backend;
  CycleInput in;
  CycleOutput out;  ///< the PD hold, written every step
};

}  // namespace locoman::test
