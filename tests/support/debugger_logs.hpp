#pragma once
// The runs the replay debugger's tests replay, each written once per test
// process (a function-local static), and the debugger driven with --exec.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "support/program_runner.hpp"

namespace locoman::test {

/// The debugger on `log`, its commands separated by ';' (replay --exec).
inline CommandResult replayExec(const std::filesystem::path& log, const std::string& commands) {
  return runLocoman("replay " + log.string() + " --exec '" + commands + "'");
}

/// A 3 s stand run (crouch 0..499, standing_up 500..1999, holding 2000..2999; snapshots every 1000 cycles).
inline const std::filesystem::path& standLog3s() {
  static const std::filesystem::path log = [] {
    const std::filesystem::path d = freshTempDir("locoman_debugger_logs", "stand_3s");
    const CommandResult r = runLocoman("stand --seconds 3 --out " + (d / "out").string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return d / "out" / "run.lmlog";
  }();
  return log;
}

/// The baseline controller carrying 8 kg (E2's mission): it falls in the carry (fall_pitch).
inline const std::filesystem::path& baseline8kgFallLog() {
  static const std::filesystem::path log = [] {
    const std::filesystem::path d = freshTempDir("locoman_debugger_logs", "baseline_8kg");
    const CommandResult r = runLocoman("run config/missions/experiments/e2_lift_carry.yaml --controller baseline --set "
                                       "world.boxes.0.mass_kg=8 --out " + (d / "out").string());
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find("fall_pitch"), std::string::npos) << r.output;
    return d / "out" / "run.lmlog";
  }();
  return log;
}

}  // namespace locoman::test
