#include "sim/stand_scenario.hpp"

#include <cmath>

#include "locoman/arm/arm_driver.hpp"
#include "locoman/core/error.hpp"
#include "locoman/runtime/cycle_loop.hpp"
#include "locoman/runtime/stand_controller.hpp"
#include "sim/view_recorder.hpp"
#include "locoman/replay/controller_registry.hpp"

namespace locoman::sim {

replay::LogHeader standLogHeader(const StandScenarioOptions& o) {
  replay::LogHeader h;
  h.build_id = replay::buildId();
  h.command_line = o.command_line;
  h.controller = "stand";
  h.addFile("robot", o.files.robot);
  h.addFile("world", o.files.world);
  h.addFile("arm_driver", o.files.arm_driver);
  h.addFile("stand", o.stand_config);
  return h;
}

RunReport runStandScenario(const StandScenarioOptions& o) {
  if (!(o.seconds > 0.0)) throw Error("stand: --seconds must be positive");
  SimPlant plant(o.files);
  if (!o.can_log_path.empty()) plant.logCanTraffic(o.can_log_path);
  // The controller is built from the header's texts, exactly as `replay` rebuilds it.
  const replay::LogHeader header = standLogHeader(o);
  replay::ControllerRegistry registry;
  replay::addRuntimeControllers(registry);
  replay::BuiltController built = registry.get("stand").build(header);
  StandController& controller = static_cast<StandController&>(*built.controller);
  const StandConfig stand_cfg = loadStandConfigFromString(header.file("stand").text, o.stand_config);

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
  opt.stop_flag = o.stop_flag;
  CycleLoop loop(plant.backend(), controller, opt);
  loop.addObserver(&report);
  loop.addObserver(&metrics);
  ViewRecorder view(plant.world(), {"stand", kViewSampleEveryTicks, kStepSeconds, {"crouch", "standing_up", "holding"}});
  view.setTrunkHeightReference(stand_cfg.height_m);
  if (!o.view_path.empty()) {
    view.reserve(ticks);
    loop.addObserver(&view);
  }
  std::unique_ptr<replay::RunLogWriter> log;
  if (!o.run_log_path.empty()) {
    replay::RunLogOptions lo = o.run_log;
    lo.expected_cycles = ticks;
    log = std::make_unique<replay::RunLogWriter>(o.run_log_path, header, lo, built.snapshotable);
    loop.addObserver(log.get());
  }
  const LoopStats stats = loop.run();
  if (log && !log->close(loop.stopped() ? replay::EndReason::kStopped : replay::EndReason::kCompleted))
    throw Error(log->error());
  if (!o.view_path.empty()) view.write(o.view_path);

  report.setTicks(stats.ticks);
  if (loop.stopped()) report.setNote("stopped", "by a signal");
  report.setStateHash(plant.stateHash());  // world + arm motor + virtual bus
  report.setMetric("final_base_height_m", metrics.finalHeight());
  report.setMetric("target_base_height_m", stand_cfg.height_m);
  report.setMetric("max_height_error_holding_m", ticks > track_from ? metrics.maxHeightError() : NAN);
  report.setMetric("max_abs_roll_rad", metrics.maxAbsRoll());
  report.setMetric("max_abs_pitch_rad", metrics.maxAbsPitch());
  report.setMetric("arm_q_rad", plant.world().sensors().arm_q_rad);
  report.setMetric("arm_fault_flags", metrics.armFaultFlags());
  report.setMetric("arm_replies_missed", loop.lastOutput().diag.arm.replies_missed);
  const bool stood = !loop.stopped() && ticks > track_from && metrics.maxHeightError() <= o.height_tolerance_m;
  report.setOk(stood && metrics.armFaultFlags() == 0);
  if (ticks <= track_from) report.setNote("ok", "run too short to reach the holding phase");
  return report;
}

}  // namespace locoman::sim
