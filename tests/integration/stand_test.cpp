// The stand scenario in the ODE simulator, arm on the virtual CAN bus.

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "locoman/can/candump.hpp"
#include "locoman/core/error.hpp"
#include "sim/stand_scenario.hpp"

using namespace locoman;

TEST(StandScenario, StandsUpAndHoldsHeightWithinOneCentimetreForTenSeconds) {
  sim::StandScenarioOptions o;
  o.seconds = 12.5;  // 2 s to stand up + 0.5 s settle, then 10 s of holding
  const RunReport r = sim::runStandScenario(o);
  const auto& m = r.metrics();
  EXPECT_TRUE(r.ok()) << r.summaryJson();
  EXPECT_LT(m.at("max_height_error_holding_m"), 0.01);
  EXPECT_NEAR(m.at("final_base_height_m"), 0.38, 0.01);
  EXPECT_LT(m.at("max_abs_roll_rad"), 0.05);
  EXPECT_LT(m.at("max_abs_pitch_rad"), 0.05);
  // The arm was held over CAN the whole time.
  EXPECT_EQ(m.at("arm_fault_flags"), 0.0);
  EXPECT_EQ(m.at("arm_replies_missed"), 0.0);
  EXPECT_NEAR(m.at("arm_q_rad"), 0.0, 0.05);
}

TEST(StandScenario, TwoRunsGiveTheSameStateHash) {
  sim::StandScenarioOptions o;
  o.seconds = 3.0;
  const RunReport a = sim::runStandScenario(o);
  const RunReport b = sim::runStandScenario(o);
  const std::string ha = a.summaryJson(), hb = b.summaryJson();
  EXPECT_EQ(ha, hb);
  EXPECT_NE(ha.find("\"state_hash\": \""), std::string::npos);
  // A different run (other duration) ends in another state.
  o.seconds = 3.001;
  EXPECT_NE(sim::runStandScenario(o).summaryJson().substr(ha.find("state_hash")), ha.substr(ha.find("state_hash")));
}

TEST(StandScenario, WritesTheOutContract) {
  sim::StandScenarioOptions o;
  o.seconds = 0.5;
  const std::string dir = testing::TempDir() + "locoman_stand_out/nested";
  makeDirectories(dir);
  o.can_log_path = dir + "/can.log";
  const RunReport r = sim::runStandScenario(o);
  r.write(dir);
  // can.log: the enable sequence (zero command, then enter motor mode), then one
  // command from the controller (ID 1) and one reply on the master ID (0) per tick.
  const auto log = readCandumpFile(dir + "/can.log");
  ASSERT_EQ(log.size(), 1000u);
  EXPECT_EQ(log[0].interface, "simcan0");
  EXPECT_EQ(log[0].frame.id, 1u);
  EXPECT_EQ(log[2].frame.data[7], 0xFC);
  EXPECT_EQ(log[1].frame.id, 0u);
  EXPECT_EQ(log[1].frame.data[0], 1u);  // reply names the motor in byte 0
  EXPECT_EQ(log[999].timestamp_us, 499500u);
  std::ifstream s(dir + "/summary.json");
  std::string summary((std::istreambuf_iterator<char>(s)), std::istreambuf_iterator<char>());
  for (const char* key : {"\"ok\"", "\"ticks\": 500", "\"sim_time_s\"", "\"state_hash\"", "\"metrics\"",
                          "final_base_height_m", "max_abs_roll_rad", "max_abs_pitch_rad"})
    EXPECT_NE(summary.find(key), std::string::npos) << key;
  std::ifstream t(dir + "/timeseries.csv");
  std::string header, line;
  std::getline(t, header);
  EXPECT_EQ(header.rfind("t_s,x_m,y_m,z_m,roll_rad,pitch_rad,yaw_rad,q_fr_hip_rad", 0), 0u);
  int rows = 0;
  while (std::getline(t, line)) ++rows;
  EXPECT_EQ(rows, 50);  // one row per 10 ms
}

TEST(StandScenario, BadOptionsAreClearErrors) {
  sim::StandScenarioOptions o;
  o.seconds = -1;
  EXPECT_THROW(sim::runStandScenario(o), Error);
  o.seconds = 1;
  o.files.robot = "config/robot/missing.yaml";
  try {
    sim::runStandScenario(o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.yaml"), std::string::npos);
  }
}
