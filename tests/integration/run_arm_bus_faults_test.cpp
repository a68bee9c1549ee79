// A mission's `faults: arm_bus:` (docs/missions.md) reach the simulated arm
// bus of `locoman run`, in cycle ticks: a bus-off of the arm driver's
// interface latches the arm fault and the mission ends in its documented safe
// stop (arm_fault, docs/faults.md); the same run without it succeeds; with a
// real bus (--arm-bus socketcan:IFACE) the faults are refused (exit 2).

#include <gtest/gtest.h>

#include <string>

#include "support/program_runner.hpp"

namespace {

using locoman::test::freshTempDir;
using locoman::test::readFile;
using locoman::test::runLocoman;

const std::string kStand =
    "run tests/data/campaigns/stand_short.yaml --controller baseline --set mission_controller.run.post_mission_hold_s=0.2";

TEST(RunArmBusFaults, BusOffEndsInTheArmFaultSafeStop) {
  const std::string out = (freshTempDir("run_arm_bus_faults_test", "bus_off") / "run").string();
  const auto r = runLocoman(kStand + " --set 'faults.arm_bus.controller.bus_off_ticks=[300, 2000]' --out " + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  const std::string summary = readFile(out + "/summary.json");
  EXPECT_NE(summary.find("\"success\": false"), std::string::npos) << summary;
  EXPECT_NE(summary.find("arm_fault"), std::string::npos) << summary;
}

TEST(RunArmBusFaults, WithoutFaultsTheSameRunSucceeds) {
  const std::string out = (freshTempDir("run_arm_bus_faults_test", "none") / "run").string();
  const auto r = runLocoman(kStand + " --out " + out);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(readFile(out + "/summary.json").find("\"success\": true"), std::string::npos);
}

TEST(RunArmBusFaults, RefusedOnARealBus) {
  const auto r = runLocoman(kStand + " --set faults.arm_bus.controller.tx.delay_ticks=2 --arm-bus socketcan:vcan_none"
                            " --out " + (freshTempDir("run_arm_bus_faults_test", "socketcan") / "run").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("faults.arm_bus: injected on the simulated bus only"), std::string::npos) << r.output;
}

}  // namespace
