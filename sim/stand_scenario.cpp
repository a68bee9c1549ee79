#include "sim/stand_scenario.hpp"

#include <cmath>
#include <cstdio>

#include "locoman/core/error.hpp"
#include "locoman/replay/run_log_writer.hpp"
#include "locoman/runtime/output_dir.hpp"
#include "sim/view_recorder.hpp"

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
  if (o.add_to_header) o.add_to_header(h);
  return h;
}

RunReport runStandScenario(const StandScenarioOptions& o) {
  if (!(o.seconds >= kTickSeconds && o.seconds <= kMaxRunSeconds))
    throw Error("stand: the duration must be in [" + std::to_string(kTickSeconds) + ", " +
                std::to_string(kMaxRunSeconds) + "] s");
  ScenarioDescription d;
  d.files = o.files;
  d.stand_file = o.stand_config;
  d.controller = ScenarioController::kStand;
  d.seconds = o.seconds;
  d.sensors = o.sensors;
  d.estimation_overrides = o.estimation_overrides;
  d.stop_flag = o.stop_flag;
  {
    // The holding window starts `settle_s` after the stand-up.
    const StandConfig c = loadStandConfig(o.stand_config);
    const auto settle = static_cast<std::uint64_t>(std::llround(c.settle_time_s * c.tick_rate_hz));
    const auto up = static_cast<std::uint64_t>(std::llround(c.stand_up_time_s * c.tick_rate_hz));
    d.metrics_from_tick = settle + up + static_cast<std::uint64_t>(std::llround(o.settle_s / kStepSeconds));
  }
  Scenario s(d);  // loads and validates every input file
  StandOutputPaths paths{o.can_log_path, o.view_path, o.run_log_path};
  if (o.open_outputs) paths = o.open_outputs(s);
  if (!paths.can_log.empty()) s.plant().logCanTraffic(paths.can_log);
  const std::uint64_t ticks = s.ticks();
  const std::uint64_t track_from = *d.metrics_from_tick;
  RunReport report("stand", 10, kStepSeconds);
  report.reserve(ticks);
  s.loop().addObserver(&report);
  ViewRecorder view(s.world(), {"stand", kViewSampleEveryTicks, kStepSeconds, {"crouch", "standing_up", "holding"}});
  view.setTrunkHeightReference(s.standConfig().height_m);
  if (!paths.view.empty()) {
    view.reserve(ticks);
    s.loop().addObserver(&view);
  }
  // The run log's header holds the texts replay rebuilds the controller from
  // (replay --verify checks that it gives this run's outputs).
  std::unique_ptr<replay::RunLogWriter> log;
  if (!paths.run_log.empty()) {
    replay::RunLogOptions lo = o.run_log;
    lo.expected_cycles = ticks;
    log = std::make_unique<replay::RunLogWriter>(paths.run_log, standLogHeader(o), lo,
                                                 dynamic_cast<SnapshotableController*>(&s.controller()));
    s.loop().addObserver(log.get());
  }
  const LoopStats stats = s.run();
  if (log && !log->close(s.loop().stopped() ? replay::EndReason::kStopped : replay::EndReason::kCompleted))
    throw RunFailure(log->error());
  if (!paths.view.empty()) writeOutputFile(paths.view, view.json());  // a write failure is RunFailure (exit 1)
  const RunMetrics& m = s.metrics();

  report.setTicks(stats.ticks);
  if (s.loop().stopped()) report.setNote("stopped", "by a signal");
  report.setStateHash(s.plant().stateHash());  // world + arm motor + virtual bus
  report.setMetric("final_base_height_m", m.finalHeight());
  report.setJson("estimation", s.estimationMetrics().json(kStepSeconds));
  report.setMetric("target_base_height_m", s.standConfig().height_m);
  report.setMetric("max_height_error_holding_m", ticks > track_from ? m.maxHeightError() : NAN);
  report.setMetric("max_abs_roll_rad", m.maxAbsRollOverRun());
  report.setMetric("max_abs_pitch_rad", m.maxAbsPitchOverRun());
  report.setMetric("arm_q_rad", s.world().sensors().arm_q_rad);
  report.setMetric("arm_fault_flags", m.armFaultFlags());
  report.setMetric("arm_replies_missed", s.loop().lastOutput().diag.arm.replies_missed);
  const bool stood = !s.loop().stopped() && ticks > track_from && m.maxHeightError() <= o.height_tolerance_m;
  report.setOk(stood && m.armFaultFlags() == 0);
  if (ticks <= track_from) report.setNote("ok", "run too short to reach the holding phase");
  // Why it did not succeed (the command names the signal of a stopped run).
  char b[256];
  if (s.loop().stopped()) {
    std::snprintf(b, sizeof b, "stopped by a signal at t=%.3f s", static_cast<double>(stats.ticks) * kStepSeconds);
    report.setStatus("stopped", b);
  } else if (ticks <= track_from) {
    std::snprintf(b, sizeof b, "run too short to reach the holding phase (it starts at t=%.3f s)",
                  static_cast<double>(track_from) * kStepSeconds);
    report.setStatus("failed", b);
  } else if (!stood) {
    std::snprintf(b, sizeof b, "max height error while holding %.4f m above the tolerance %.4f m",
                  m.maxHeightError(), o.height_tolerance_m);
    report.setStatus("failed", b);
  } else if (m.armFaultFlags() != 0) {
    std::snprintf(b, sizeof b, "arm fault flags 0x%x", static_cast<unsigned>(m.armFaultFlags()));
    report.setStatus("failed", b);
  } else {
    report.setStatus("succeeded");
  }
  return report;
}

}  // namespace locoman::sim
