// SimMotor and CanArmPlant state capture: saveState()/restoreState() continue
// bit-identically (same replies, same torques, same hash), into the same
// object and into a fresh one; bad states are rejected.

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "locoman/arm/mit_protocol.hpp"
#include "locoman/arm/motor_model.hpp"
#include "locoman/core/error.hpp"
#include "sim/can_arm_plant.hpp"
#include "sim/sim_motor.hpp"

namespace locoman::sim {
namespace {

MotorModel ak10() { return loadMotorModel("config/arm/motors/ak10-9.yaml"); }

/// What the motor saw and did in one step.
struct MotorStep {
  std::uint64_t k = 0;
  bool replied = false;
  CanFrame reply;
  double torque_nm = 0.0;
  bool operator==(const MotorStep& o) const {
    return k == o.k && replied == o.replied && (!replied || reply == o.reply) &&
           std::memcmp(&torque_nm, &o.torque_nm, sizeof(double)) == 0;
  }
};

/// The frame the "controller" sends at step k (a function of k only): enter,
/// commands, a gap that trips the watchdog, exit, set zero (1 s silent),
/// commands outside motor mode, enter again, commands, a forced temperature.
bool frameAt(const MotorModel& m, std::uint64_t k, CanFrame& f) {
  if (k == 0 || k == 200) {
    f = mit::specialFrame(m.actuator, mit::SpecialFrame::kEnterMotorMode);
  } else if (k == 100) {
    f = mit::specialFrame(m.actuator, mit::SpecialFrame::kExitMotorMode);
  } else if (k == 101) {
    f = mit::specialFrame(m.actuator, mit::SpecialFrame::kSetZero);
  } else if ((k > 0 && k < 60) || k > 101) {
    const double p = 0.3 * std::sin(0.01 * static_cast<double>(k));
    f = mit::packCommand(m.actuator, mit::MotorCommand{p, 0.0, 40.0, 1.0, 0.5}).frame;
  } else {
    return false;
  }
  return true;
}

void runMotor(SimMotor& s, const MotorModel& m, std::uint64_t from, std::uint64_t to, std::vector<MotorStep>& log) {
  for (std::uint64_t k = from; k < to; ++k) {
    if (k == 700) {
      SimMotorFaults f;
      f.force_temperature = true;
      f.forced_temperature_c = 30.0;
      s.setFaults(f);
    }
    const std::uint64_t now_us = k * 1000;
    const double q = 0.2 * std::sin(0.003 * static_cast<double>(k)), qd = 0.6 * std::cos(0.003 * static_cast<double>(k));
    s.sense(q, qd);
    MotorStep st;
    st.k = k;
    CanFrame f;
    if (frameAt(m, k, f)) st.replied = s.onFrame(now_us, f, st.reply);
    st.torque_nm = s.update(now_us, q, qd, 0.001);
    log.push_back(st);
  }
}

std::vector<MotorStep> tail(const std::vector<MotorStep>& log, std::uint64_t from) {
  std::vector<MotorStep> out;
  for (const MotorStep& s : log)
    if (s.k >= from) out.push_back(s);
  return out;
}

TEST(SimMotorSnapshot, RestoreContinuesBitIdentically) {
  const MotorModel m = ak10();
  constexpr std::uint64_t kSnap = 150, kEnd = 1300;
  SimMotor ref(m);
  std::vector<MotorStep> ref_log;
  runMotor(ref, m, 0, kEnd, ref_log);
  // The run exercised what the state must carry.
  EXPECT_GE(ref.watchdogTrips(), 1u);
  EXPECT_EQ(ref.zeroings(), 1u);
  EXPECT_GE(ref.commandsIgnored(), 1u);

  SimMotor a(m);
  std::vector<MotorStep> a_log;
  runMotor(a, m, 0, kSnap, a_log);
  const SimMotor::State st = a.saveState();
  EXPECT_TRUE(st.silent_window);  // inside the 1 s silent window after set-zero
  EXPECT_FALSE(st.motor_mode);
  const std::uint64_t h = hashState(st);
  std::vector<MotorStep> cont;
  runMotor(a, m, kSnap, kEnd, cont);
  EXPECT_TRUE(cont == tail(ref_log, kSnap));
  EXPECT_EQ(hashState(a.saveState()), hashState(ref.saveState()));
  EXPECT_NE(hashState(a.saveState()), h);

  // Back into the same motor, and into a fresh one.
  a.restoreState(st);
  EXPECT_EQ(hashState(a.saveState()), h);
  std::vector<MotorStep> again;
  runMotor(a, m, kSnap, kEnd, again);
  EXPECT_TRUE(again == tail(ref_log, kSnap));

  SimMotor fresh(m);
  fresh.restoreState(st);
  std::vector<MotorStep> fresh_log;
  runMotor(fresh, m, kSnap, kEnd, fresh_log);
  EXPECT_TRUE(fresh_log == tail(ref_log, kSnap));
  EXPECT_EQ(hashState(fresh.saveState()), hashState(ref.saveState()));
  EXPECT_EQ(fresh.zeroOffset(), ref.zeroOffset());
  EXPECT_EQ(fresh.temperature(), ref.temperature());

  // Without the state a fresh motor does not continue the same way.
  SimMotor cold(m);
  std::vector<MotorStep> cold_log;
  runMotor(cold, m, kSnap, kEnd, cold_log);
  EXPECT_FALSE(cold_log == tail(ref_log, kSnap));
}

TEST(SimMotorSnapshot, HashCoversEveryField) {
  const MotorModel m = ak10();
  SimMotor s(m);
  const SimMotor::State base = s.saveState();
  const std::uint64_t h = hashState(base);
  std::vector<SimMotor::State> variants(17, base);
  variants[0].faults.forced_error = 2;
  variants[1].faults.force_temperature = true;
  variants[2].faults.silent = true;
  variants[3].faults.deaf = true;
  variants[4].motor_mode = true;
  variants[5].limp = false;
  variants[6].command.kp_nm_per_rad = 1.0;
  variants[7].last_command_us = 5;
  variants[8].silent_until_us = 5;
  variants[9].silent_window = true;
  variants[10].q_joint_rad = 1e-12;
  variants[11].zero_offset_rad = 1e-12;
  variants[12].temperature_c += 1e-9;
  variants[13].tau_nm = 0.5;
  variants[14].frames_received = 1;
  variants[15].watchdog_trips = 1;
  variants[16].faults.forced_temperature_c = 1.0;
  for (std::size_t i = 0; i < variants.size(); ++i) EXPECT_NE(hashState(variants[i]), h) << "variant " << i;
}

TEST(SimMotorSnapshot, RejectsNonFiniteStateAndKeepsTheOld) {
  const MotorModel m = ak10();
  SimMotor s(m);
  s.sense(0.4, 0.1);
  const std::uint64_t h = hashState(s.saveState());
  SimMotor::State bad = s.saveState();
  bad.temperature_c = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(s.restoreState(bad), Error);
  bad = s.saveState();
  bad.command.p_des_rad = std::numeric_limits<double>::infinity();
  EXPECT_THROW(s.restoreState(bad), Error);
  EXPECT_EQ(hashState(s.saveState()), h);
}

/// Drives a CanArmPlant like the sim backend does, with a function of k as the
/// controller: enter motor mode, then a position command every tick.
void runArm(CanArmPlant& p, const MotorModel& m, std::uint64_t from, std::uint64_t to,
            std::vector<std::vector<CanFrame>>& replies, std::vector<double>& torques) {
  for (std::uint64_t k = from; k < to; ++k) {
    CanFrameList rx, tx;
    p.collectReplies(k, rx);
    replies.emplace_back(rx.begin(), rx.end());
    if (k == 0)
      tx.push_back(mit::specialFrame(m.actuator, mit::SpecialFrame::kEnterMotorMode));
    else
      tx.push_back(mit::packCommand(m.actuator, mit::MotorCommand{0.2, 0.0, 30.0, 1.0, 0.0}).frame);
    p.onControllerFrames(k, tx);
    const double q = 0.1 * std::sin(0.01 * static_cast<double>(k));
    torques.push_back(p.jointTorque(k, q, 0.0));
  }
}

TEST(CanArmPlantSnapshot, BusMotorAndCountersRoundTrip) {
  const MotorModel m = ak10();
  constexpr std::uint64_t kSnap = 120, kEnd = 300;
  const auto faulted = [&](CanArmPlant& p) {
    // Replies to the controller are delayed 3 bus ticks and every 4th is
    // duplicated; the controller's frames are dropped with p = 0.2 (seeded),
    // and in sim ticks [100, 115).
    CanEndpointFaults c;
    c.rx.delay_ticks = 3;
    c.rx.duplicate_every_n = 4;
    c.tx.drop_probability = 0.2;
    c.tx.seed = 7;
    c.tx.drop_from_tick = CanArmPlant::busTick(100);
    c.tx.drop_until_tick = CanArmPlant::busTick(115);
    p.bus().setFaults(CanArmPlant::kControllerEndpoint, c);
  };
  CanArmPlant ref(m, m.actuator, 0.001);
  faulted(ref);
  std::vector<std::vector<CanFrame>> ref_rx;
  std::vector<double> ref_tau;
  runArm(ref, m, 0, kEnd, ref_rx, ref_tau);

  CanArmPlant a(m, m.actuator, 0.001);
  faulted(a);
  std::vector<std::vector<CanFrame>> rx;
  std::vector<double> tau;
  runArm(a, m, 0, kSnap, rx, tau);
  const CanArmPlant::State st = a.saveState();
  // A delayed reply is pending at the snapshot: the bus state must carry it.
  ASSERT_EQ(st.bus.endpoints.size(), 2u);
  EXPECT_FALSE(st.bus.endpoints[CanArmPlant::kControllerEndpoint].delayed.empty());
  EXPECT_GT(st.bus.endpoints[CanArmPlant::kControllerEndpoint].fault_counters.dropped, 0u);
  EXPECT_EQ(hashState(st), a.stateHash());

  CanArmPlant fresh(m, m.actuator, 0.001);  // no faults configured: they come with the state
  fresh.restoreState(st);
  EXPECT_EQ(fresh.stateHash(), a.stateHash());
  std::vector<std::vector<CanFrame>> fresh_rx;
  std::vector<double> fresh_tau;
  runArm(fresh, m, kSnap, kEnd, fresh_rx, fresh_tau);
  ASSERT_EQ(fresh_rx.size(), kEnd - kSnap);
  for (std::uint64_t k = kSnap; k < kEnd; ++k) {
    EXPECT_EQ(fresh_rx[k - kSnap], ref_rx[k]) << "tick " << k;
    EXPECT_EQ(fresh_tau[k - kSnap], ref_tau[k]) << "tick " << k;
  }
  EXPECT_EQ(fresh.stateHash(), ref.stateHash());
  EXPECT_EQ(fresh.sendFailures(), ref.sendFailures());

  // A plant without the snapshot's state ends elsewhere.
  CanArmPlant cold(m, m.actuator, 0.001);
  faulted(cold);
  std::vector<std::vector<CanFrame>> cold_rx;
  std::vector<double> cold_tau;
  runArm(cold, m, kSnap, kEnd, cold_rx, cold_tau);
  EXPECT_NE(cold.stateHash(), ref.stateHash());
}

TEST(CanArmPlantSnapshot, RejectsAStateOfAnotherBusShapeAndKeepsTheOld) {
  const MotorModel m = ak10();
  CanArmPlant p(m, m.actuator, 0.001);
  std::vector<std::vector<CanFrame>> rx;
  std::vector<double> tau;
  runArm(p, m, 0, 20, rx, tau);
  const std::uint64_t h = p.stateHash();
  CanArmPlant::State bad = p.saveState();
  bad.bus.endpoints.pop_back();
  bad.motor.tau_nm = 123.0;  // would be applied if the bus check came too late
  EXPECT_THROW(p.restoreState(bad), Error);
  EXPECT_EQ(p.stateHash(), h);
}

}  // namespace
}  // namespace locoman::sim
