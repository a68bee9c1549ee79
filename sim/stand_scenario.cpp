#include "sim/stand_scenario.hpp"

#include <cmath>

#include "locoman/arm/arm_driver.hpp"
#include "locoman/core/error.hpp"
#include "locoman/runtime/cycle_loop.hpp"
#include "locoman/runtime/stand_controller.hpp"

namespace locoman::sim {

RunReport runStandScenario(const StandScenarioOptions& o) {
  if (!(o.seconds >= kTickSeconds && o.seconds <= kMaxRunSeconds))
    throw Error("stand: the duration must be in [" + std::to_string(kTickSeconds) + ", " +
                std::to_string(kMaxRunSeconds) + "] s");
  SimPlant plant(o.files);
  if (!o.can_log_path.empty()) plant.logCanTraffic(o.can_log_path);
  const StandConfig stand_cfg = loadStandConfig(o.stand_config);
  StandController controller(plant.model(), stand_cfg, loadArmDriverConfig(o.files.arm_driver));

  LegJointArray q0{};
  for (int leg = 0; leg < kNumLegs; ++leg)
    for (int j = 0; j < kJointsPerLeg; ++j) q0[leg * kJointsPerLeg + j] = controller.crouchJoints(leg)[j];
  BasePose start;
  start.position_m = Vec3(0.0, 0.0, plant.world().groundTouchHeight(q0));
  plant.world().setInitialPose(start, q0, stand_cfg.arm_q_rad);

  const auto ticks = static_cast<std::uint64_t>(std::llround(o.seconds / kStepSeconds));
  const std::uint64_t track_from = controller.settleTicks() + controller.standUpTicks() +
                                   static_cast<std::uint64_t>(std::llround(o.settle_s / kStepSeconds));
  RunReport report("stand", 10, kStepSeconds);
  report.reserve(ticks);
  MotionMetrics metrics(track_from, stand_cfg.height_m);
  LoopOptions opt;
  opt.max_ticks = ticks;
  CycleLoop loop(plant.backend(), controller, opt);
  loop.addObserver(&report);
  loop.addObserver(&metrics);
  const LoopStats stats = loop.run();

  report.setTicks(stats.ticks);
  report.setStateHash(plant.stateHash());  // world + arm motor + virtual bus
  report.setMetric("final_base_height_m", metrics.finalHeight());
  report.setMetric("target_base_height_m", stand_cfg.height_m);
  report.setMetric("max_height_error_holding_m", ticks > track_from ? metrics.maxHeightError() : NAN);
  report.setMetric("max_abs_roll_rad", metrics.maxAbsRoll());
  report.setMetric("max_abs_pitch_rad", metrics.maxAbsPitch());
  report.setMetric("arm_q_rad", plant.world().sensors().arm_q_rad);
  report.setMetric("arm_fault_flags", metrics.armFaultFlags());
  report.setMetric("arm_replies_missed", loop.lastOutput().diag.arm.replies_missed);
  const bool stood = ticks > track_from && metrics.maxHeightError() <= o.height_tolerance_m;
  report.setOk(stood && metrics.armFaultFlags() == 0);
  if (ticks <= track_from) report.setNote("ok", "run too short to reach the holding phase");
  return report;
}

}  // namespace locoman::sim
