// The sensor faults of docs/faults.md ("Sensing"), one short run each through
// `locoman run` with the sensor profile's fault windows (`--set sensors.*`) or
// a test mission: what the robot does is asserted from the run's output and
// summary (exit code, events, reasons, the truth record's figures).
//
// Missions: tests/data/missions/sensor_faults_grasp.yaml (stand, approach the
// default mission's box, grasp, lift: 6.4 s), sensor_faults_slip.yaml (a trot
// across a low-friction ground patch).

#include <gtest/gtest.h>

#include <string>

#include "support/debugger_logs.hpp"
#include "support/program_runner.hpp"

namespace locoman {
namespace {

using test::CommandResult;
using test::readFile;
using test::runLocoman;

const char* const kGrasp = "tests/data/missions/sensor_faults_grasp.yaml";
const char* const kSlip = "tests/data/missions/sensor_faults_slip.yaml";

struct FaultRun {
  CommandResult r;
  std::string out;
  std::string summary;
};

FaultRun runMission(const std::string& name, const std::string& mission, const std::string& sets) {
  FaultRun run;
  run.out = test::freshTempDir("sensor_faults", name).string();
  run.r = runLocoman("run " + mission + " " + sets + " --out " + run.out);
  run.summary = readFile(run.out + "/summary.json");
  return run;
}

bool has(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

/// The time (s) of the first console event line containing `what` ("t=   2.345 s  paused ..."), -1 if none.
double eventTime(const std::string& output, const std::string& what) {
  const std::size_t at = output.find(what);
  if (at == std::string::npos) return -1.0;
  const std::size_t line = output.rfind("t=", at);
  return line == std::string::npos ? -1.0 : std::stod(output.substr(line + 2));
}

/// A value "NAME = VALUE" of the debugger's print output; NaN if absent.
double printed(const std::string& output, const std::string& name) {
  const std::size_t at = output.find(name + " = ");
  if (at == std::string::npos) return std::nan("");
  return std::stod(output.substr(at + name.size() + 3));
}

// --- IMU ------------------------------------------------------------------

// A 30 ms dropout (shorter than health.max_imu_invalid_ticks = 50): the
// estimator propagates without the IMU and the mission goes on.
TEST(SensorFaults, AShortImuDropoutIsRiddenThrough) {
  const FaultRun run = runMission("imu_short", kGrasp,
                             "--set sensors.faults.imu_dropout.start_s=2 --set sensors.faults.imu_dropout.duration_s=0.03");
  EXPECT_EQ(run.r.exit_code, 0) << run.r.output;
  EXPECT_EQ(test::jsonNumber(run.summary, "ticks_invalid"), 0.0) << run.summary;
}

// The IMU lost for 0.5 s in the approach: after 50 ticks the estimate is
// invalid, and the mission sits down (base_estimate_invalid), upright.
TEST(SensorFaults, ALongImuDropoutSitsTheRobotDown) {
  const FaultRun run = runMission("imu_long", kGrasp,
                             "--set sensors.faults.imu_dropout.start_s=2 --set sensors.faults.imu_dropout.duration_s=0.5");
  EXPECT_EQ(run.r.exit_code, 1) << run.r.output;
  EXPECT_TRUE(has(run.r.output, "safe stop: sit_down")) << run.r.output;
  EXPECT_TRUE(has(run.summary, "base_estimate_invalid")) << run.summary;
  const double t = eventTime(run.r.output, "phase_failed");
  EXPECT_GT(t, 2.04);  // 50 ticks after the dropout began ...
  EXPECT_LT(t, 2.1);   // ... not later
}

// An accelerometer whose range (9 m/s^2) is below gravity: saturated in every
// reading, so the estimator never trusts it: the mission sits down at once.
TEST(SensorFaults, ASaturatedImuSitsTheRobotDown) {
  const FaultRun run = runMission("imu_saturated", kGrasp, "--set sensors.imu.accel.range=9.0");
  EXPECT_EQ(run.r.exit_code, 1) << run.r.output;
  EXPECT_TRUE(has(run.r.output, "safe stop: sit_down")) << run.r.output;
  EXPECT_TRUE(has(run.summary, "base_estimate_invalid")) << run.summary;
  EXPECT_LT(eventTime(run.r.output, "phase_failed"), 0.2) << run.r.output;
}

// --- Estimator divergence ---------------------------------------------------

// No leg measurement at all (a contact threshold of 1000 N on the foot force
// readings: no foot is ever judged in contact): the filter dead-reckons on the
// IMU, its velocity covariance grows past health.max_velocity_sigma_mps and the
// estimate is declared diverged (invalid): the robot sits down, upright.
TEST(SensorFaults, EstimatorDivergenceSitsTheRobotDown) {
  const FaultRun run = runMission("divergence", kGrasp,
                             "--set estimation.contact.force_on_n=1000 --set estimation.contact.force_off_n=999");
  EXPECT_EQ(run.r.exit_code, 1) << run.r.output;
  EXPECT_TRUE(has(run.r.output, "safe stop: sit_down")) << run.r.output;
  EXPECT_TRUE(has(run.summary, "base_estimate_invalid")) << run.summary;
  EXPECT_GT(test::jsonNumber(run.summary, "ticks_invalid"), 0.0) << run.summary;
  EXPECT_GT(eventTime(run.r.output, "phase_failed"), 1.0) << run.r.output;  // valid until the covariance grew
}

// --- A foot slipping on a low-friction patch -----------------------------

// mu 0.05 under the trot for 1 m: the slipping stance feet fail the
// estimator's gate (rejected measurements), the estimate stays valid and the
// robot does not fall; the mission succeeds.
TEST(SensorFaults, FeetSlippingOnALowFrictionPatchAreRejectedAndTheRobotWalksOn) {
  const FaultRun slip = runMission("slip", kSlip, "");
  EXPECT_EQ(slip.r.exit_code, 0) << slip.r.output;
  EXPECT_EQ(test::jsonNumber(slip.summary, "ticks_invalid"), 0.0) << slip.summary;
  const FaultRun dry = runMission("dry", kSlip, "--set world.ground.patches.0.friction=0.8");
  EXPECT_EQ(dry.r.exit_code, 0) << dry.r.output;
  // The gate's count at the end of each run.
  const std::string cmd = "goto 9000;print state.core.estimation.estimator.health.rejected_measurements";
  const CommandResult a = test::replayExec(slip.out + "/run.lmlog", cmd);
  const CommandResult b = test::replayExec(dry.out + "/run.lmlog", cmd);
  const double slipped = printed(a.output, "rejected_measurements");
  const double dried = printed(b.output, "rejected_measurements");
  ASSERT_FALSE(std::isnan(slipped)) << a.output;
  ASSERT_FALSE(std::isnan(dried)) << b.output;
  EXPECT_GT(slipped, dried + 20) << a.output << b.output;
}

// --- Perception ---------------------------------------------------------

// The camera lost for 2 s in the approach: the approach pauses (stands still)
// once the box's observation is older than max_observation_age_s (0.5 s),
// resumes when captures return, and the mission succeeds.
TEST(SensorFaults, PerceptionLostForTwoSecondsPausesTheApproachThenSucceeds) {
  const FaultRun run = runMission("lost_2s", kGrasp,
                             "--set sensors.faults.perception_lost.start_s=2 "
                             "--set sensors.faults.perception_lost.duration_s=2");
  EXPECT_EQ(run.r.exit_code, 0) << run.r.output;
  const double paused = eventTime(run.r.output, "paused  phase 1 approach  (observation_stale)");
  const double resumed = eventTime(run.r.output, "resumed  phase 1 approach  (observation_fresh)");
  EXPECT_GT(paused, 2.4) << run.r.output;  // the last capture before 2 s, 0.5 s old
  EXPECT_LT(paused, 2.6) << run.r.output;
  EXPECT_GT(resumed, 4.0) << run.r.output;  // the first capture after 4 s, 50 ms late
  EXPECT_LT(resumed, 4.2) << run.r.output;
}

// Lost for longer than the approach's timeout (3 s here): the pause fails the
// phase with observation_lost and the robot stands still.
TEST(SensorFaults, PerceptionLostLongerThanTheTimeoutFailsTheMission) {
  const FaultRun run = runMission("lost_long", kGrasp,
                             "--set phases.1.timeout_s=3 --set sensors.faults.perception_lost.start_s=2 "
                             "--set sensors.faults.perception_lost.duration_s=100");
  EXPECT_EQ(run.r.exit_code, 1) << run.r.output;
  EXPECT_TRUE(has(run.r.output, "safe stop: stand_still")) << run.r.output;
  EXPECT_TRUE(has(run.summary, "observation_lost")) << run.summary;
  const double paused = eventTime(run.r.output, "(observation_stale)");
  const double failed = eventTime(run.r.output, "phase_failed");
  EXPECT_NEAR(failed - paused, 3.0, 0.002) << run.r.output;
}

// Every box position seen 3 cm too far (+x) from the start: the mission
// still succeeds (the grasp closes within its tolerances), the gripper
// holding the box off its nominal grasp point; the lift still raises it.
TEST(SensorFaults, PerceptionBiasedByThreeCentimetresStillLiftsTheBox) {
  const FaultRun run = runMission("bias_3cm", kGrasp,
                             "--set sensors.faults.perception_bias.start_s=0 "
                             "--set sensors.faults.perception_bias.duration_s=100 "
                             "--set 'sensors.faults.perception_bias.position_m=[0.03, 0.0, 0.0]'");
  EXPECT_EQ(run.r.exit_code, 0) << run.r.output;
  EXPECT_TRUE(has(run.r.output, "phase_succeeded  phase 2 grasp")) << run.r.output;
}

}  // namespace
}  // namespace locoman
