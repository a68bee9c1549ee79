#include <gtest/gtest.h>

#include "locoman/config/robot_config.hpp"
#include "locoman/runtime/cycle_loop.hpp"
#include "locoman/runtime/run_report.hpp"
#include "locoman/runtime/stand_controller.hpp"
#include "support/alloc_counter.hpp"

using namespace locoman;

namespace {

// A scripted world: joint states follow the commanded PD targets exactly.
class ScriptedBackend : public IoBackend {
 public:
  explicit ScriptedBackend(std::uint64_t end_tick) : end_tick_(end_tick) {}
  bool read(std::uint64_t tick, CycleInput& in) override {
    if (tick >= end_tick_) return false;
    in.q_rad = q_;
    in.foot_force_n[0] = 0.2 + 1e-4 * static_cast<double>(tick);  // a reading that changes every tick
    in.can_rx.clear();
    if (tick % 7 == 0) in.can_rx.push_back(CanFrame{0x0, false, false, false, 2, {1, 2}});
    reads.push_back(tick);
    return true;
  }
  void write(const CycleOutput& out) override {
    for (int i = 0; i < kNumLegJoints; ++i) q_[i] = out.joints[i].q_des_rad;
    ++writes;
  }
  std::vector<std::uint64_t> reads;
  int writes = 0;

 private:
  std::uint64_t end_tick_;
  LegJointArray q_{};
};

class CountingObserver : public CycleObserver {
 public:
  void onCycle(const CycleInput& in, const SimTruth&, const CycleOutput& out) override {
    ++count;
    ticks_match = ticks_match && in.tick == out.tick;
  }
  int count = 0;
  bool ticks_match = true;
};

struct Fixture {
  RobotModel model{loadRobotConfig("config/robot/aliengo.yaml")};
  StandController stand{model, loadStandConfig("config/controller/stand.yaml"),
                        loadArmDriverConfig("config/arm/driver.yaml")};
};

}  // namespace

TEST(CycleLoop, MovesRecordsInTickOrderUntilTheBackendEnds) {
  Fixture f;
  ScriptedBackend backend(250);
  CountingObserver obs;
  LoopOptions opt;
  opt.first_tick = 100;
  opt.unbounded = true;
  CycleLoop loop(backend, f.stand, opt);
  loop.addObserver(&obs);
  const LoopStats stats = loop.run();
  EXPECT_EQ(stats.ticks, 150u);
  EXPECT_EQ(obs.count, 150);
  EXPECT_TRUE(obs.ticks_match);
  ASSERT_EQ(backend.reads.size(), 150u);
  for (std::size_t i = 0; i < backend.reads.size(); ++i) EXPECT_EQ(backend.reads[i], 100 + i);
  EXPECT_EQ(backend.writes, 150);
  EXPECT_EQ(loop.nextTick(), 250u);
}

TEST(CycleLoop, MaxTicksAndRealTimePacing) {
  Fixture f;
  ScriptedBackend backend(1000000);
  LoopOptions opt;
  opt.max_ticks = 30;
  opt.pacing = Pacing::kRealTime;
  opt.period_ns = 200000;  // 5 kHz keeps the test short; behaviour, not timing, is checked
  CycleLoop loop(backend, f.stand, opt);
  const LoopStats stats = loop.run();
  EXPECT_EQ(stats.ticks, 30u);
  EXPECT_LE(stats.overruns, 30u);
  EXPECT_GT(stats.worst_cycle_ns, 0);
}

TEST(CycleLoop, StandControllerRampsFromCrouchToStand) {
  Fixture f;
  CycleInput in;
  CycleOutput out;
  in.tick = 0;
  f.stand.step(in, out);
  EXPECT_EQ(out.phase, StandController::kCrouch);
  EXPECT_NEAR(out.joints[1].q_des_rad, f.stand.crouchJoints(0)[1], 1e-12);
  in.tick = f.stand.settleTicks() + f.stand.standUpTicks() + 5;
  f.stand.step(in, out);
  EXPECT_EQ(out.phase, StandController::kHolding);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Vec3 q = f.stand.standJoints(leg);
    const Vec3 foot = f.model.footPositionInBody(leg, q);
    EXPECT_NEAR(foot.z(), -(0.38 - f.model.config().legs.foot_radius_m), 1e-9);
    EXPECT_NEAR(out.joints[leg * 3 + 2].q_des_rad, q[2], 1e-12);
    // Weight feed-forward: the calf pushes the foot down (knee torque sign is fixed).
    EXPECT_NE(out.joints[leg * 3 + 2].tau_ff_nm, 0.0);
  }
}

TEST(CycleLoop, TheOneKilohertzPathDoesNotAllocate) {
  Fixture f;
  ScriptedBackend backend(5000);
  backend.reads.reserve(5000);
  RunReport report("alloc", 10, 0.001);
  report.reserve(5000);
  CycleLoop loop(backend, f.stand, LoopOptions{});
  loop.addObserver(&report);
  for (int i = 0; i < 10; ++i) ASSERT_TRUE(loop.stepOnce());  // start-up
  const long before = test::allocationCount();
  for (int i = 0; i < 1000; ++i) ASSERT_TRUE(loop.stepOnce());
  EXPECT_EQ(test::allocationCount() - before, 0);
  // The counter itself works (so the check above can fail).
  std::vector<double> probe(64, 1.0);
  EXPECT_GT(test::allocationCount() - before, 0);
  EXPECT_EQ(probe.size(), 64u);
}

TEST(RunReport, SummaryJsonHasTheContractFields) {
  RunReport r("stand", 10, 0.001);
  r.setOk(true);
  r.setTicks(2500);
  r.setStateHash("00ff00ff00ff00ff");
  r.setMetric("final_base_height_m", 0.3799);
  const std::string j = r.summaryJson();
  for (const char* key : {"\"ok\": true", "\"ticks\": 2500", "\"sim_time_s\": 2.5", "\"state_hash\": \"00ff00ff00ff00ff\"",
                          "\"metrics\": {", "\"final_base_height_m\": 0.3799"})
    EXPECT_NE(j.find(key), std::string::npos) << key << "\n" << j;
}
