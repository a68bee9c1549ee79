#pragma once
// Hand-built inputs for the mission controller's pieces (tests/unit/manipulation_*_test.cpp): the shipped
// robot, locomotion and mission-controller configs, the default mission, and a context of the robot
// standing at the origin (no simulator).

#include <memory>

#include "locoman/config/robot_config.hpp"
#include "locoman/locomotion/leg_controller.hpp"
#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/manipulation/manipulation_context.hpp"
#include "locoman/mission/mission.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/mpc/convex_mpc.hpp"

namespace locoman::test {

struct ManipulationFixture {
  RobotModel model{loadRobotConfig("config/robot/aliengo.yaml")};
  LocomotionConfig loco = loadLocomotionConfig("config/controller/locomotion.yaml");
  LegController legs{model, loco.leg};
  MpcConfig mpc = loadMpcConfig("config/controller/mpc.yaml");
  Mission mission = loadMission("config/missions/default.yaml", {}, loco.tick_s);
  MissionControllerConfig config = loadMissionControllerConfig("config/controller/mission_controller.yaml");

  ManipulationSetup setup(MissionVariant variant = MissionVariant::kLocoManip) const {
    return ManipulationSetup{model, legs, mission, loco, config, variantPolicy(variant),
                             mpc.horizon, mpc.dt_s, loco.tick_s, DoorModelParams{}};
  }

  /// Standing at (0, 0, 0.38), level, legs at (0, 0.8, -1.6), arm at `arm_q_rad`; box 0 where the mission puts it.
  ManipulationContext standing(double arm_q_rad = 0.3, double yaw_rad = 0.0) const {
    ManipulationContext c;
    c.tick = 1000;
    c.base.valid = true;
    c.base.position_m = Vec3(0.0, 0.0, 0.38);
    c.base.rpy_rad = Vec3(0.0, 0.0, yaw_rad);
    for (int leg = 0; leg < kNumLegs; ++leg) {
      c.leg_q_rad[static_cast<std::size_t>(leg * 3 + 1)] = 0.8;
      c.leg_q_rad[static_cast<std::size_t>(leg * 3 + 2)] = -1.6;
    }
    c.arm_q_rad = arm_q_rad;
    c.gripper_m = gripperAt(model, c.base, arm_q_rad);
    c.objects[0].valid = true;
    c.objects[0].position_m = mission.world.boxes[0].position_m;
    return c;
  }
};

}  // namespace locoman::test
