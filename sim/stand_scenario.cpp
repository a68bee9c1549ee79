#include "sim/stand_scenario.hpp"

#include <cmath>

#include "locoman/core/error.hpp"

namespace locoman::sim {

RunReport runStandScenario(const StandScenarioOptions& o) {
  if (!(o.seconds > 0.0)) throw Error("stand: --seconds must be positive");
  ScenarioDescription d;
  d.files = o.files;
  d.stand_file = o.stand_config;
  d.controller = ScenarioController::kStand;
  d.seconds = o.seconds;
  d.can_log_path = o.can_log_path;
  {
    // The holding window starts `settle_s` after the stand-up.
    const StandConfig c = loadStandConfig(o.stand_config);
    const auto settle = static_cast<std::uint64_t>(std::llround(c.settle_time_s * c.tick_rate_hz));
    const auto up = static_cast<std::uint64_t>(std::llround(c.stand_up_time_s * c.tick_rate_hz));
    d.metrics_from_tick = settle + up + static_cast<std::uint64_t>(std::llround(o.settle_s / kStepSeconds));
  }
  Scenario s(d);
  const std::uint64_t ticks = s.ticks();
  const std::uint64_t track_from = *d.metrics_from_tick;
  RunReport report("stand", 10, kStepSeconds);
  report.reserve(ticks);
  s.loop().addObserver(&report);
  const LoopStats stats = s.run();
  const RunMetrics& m = s.metrics();

  report.setTicks(stats.ticks);
  report.setStateHash(s.plant().stateHash());  // world + arm motor + virtual bus
  report.setMetric("final_base_height_m", m.finalHeight());
  report.setMetric("target_base_height_m", s.standConfig().height_m);
  report.setMetric("max_height_error_holding_m", ticks > track_from ? m.maxHeightError() : NAN);
  report.setMetric("max_abs_roll_rad", m.maxAbsRollOverRun());
  report.setMetric("max_abs_pitch_rad", m.maxAbsPitchOverRun());
  report.setMetric("arm_q_rad", s.world().sensors().arm_q_rad);
  report.setMetric("arm_fault_flags", m.armFaultFlags());
  report.setMetric("arm_replies_missed", s.loop().lastOutput().diag.arm.replies_missed);
  const bool stood = ticks > track_from && m.maxHeightError() <= o.height_tolerance_m;
  report.setOk(stood && m.armFaultFlags() == 0);
  if (ticks <= track_from) report.setNote("ok", "run too short to reach the holding phase");
  return report;
}

}  // namespace locoman::sim
