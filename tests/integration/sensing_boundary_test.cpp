// The boundary carries sensors, not truth (issue 19): the controller's input
// record has no truth in it (checked at compile time), the simulator's truth
// is logged as its own record beside it and replay stays bit-exact, the
// summary reports the estimate against the truth, and the default mission
// succeeds with the estimator in the loop on realistic and ideal sensors.

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <type_traits>

#include "locoman/config/robot_config.hpp"
#include "locoman/model/robot_model.hpp"
#include "locoman/runtime/controller.hpp"
#include "locoman/runtime/observation_tracker.hpp"
#include "support/program_runner.hpp"

namespace locoman {
namespace {

// --- compile-time: nothing of the truth reaches Controller::step.

template <typename T, typename = void>
struct HasBase : std::false_type {};
template <typename T>
struct HasBase<T, std::void_t<decltype(std::declval<T>().base)>> : std::true_type {};
template <typename T, typename = void>
struct HasFootContact : std::false_type {};
template <typename T>
struct HasFootContact<T, std::void_t<decltype(std::declval<T>().foot_contact)>> : std::true_type {};
template <typename T, typename = void>
struct HasFrameContacts : std::false_type {};
template <typename T>
struct HasFrameContacts<T, std::void_t<decltype(std::declval<T>().frame_contact_count)>> : std::true_type {};

static_assert(!HasBase<CycleInput>::value, "CycleInput must not carry a base state (truth): the estimator makes it");
static_assert(!HasFootContact<CycleInput>::value, "CycleInput must not carry contact flags (truth)");
static_assert(!HasFrameContacts<DoorMeasurement>::value && !HasFrameContacts<DoorObservation>::value,
              "simulator instrumentation (door frame contacts) belongs to the truth record");
static_assert(HasBase<SimTruth>::value, "the truth record holds the base state");
static_assert(std::is_same<decltype(&Controller::step), void (Controller::*)(const CycleInput&, CycleOutput&)>::value,
              "Controller::step takes the sensors' record and nothing else");

using test::CommandResult;
using test::jsonNumber;
using test::readFile;
using test::runLocoman;

double estimationField(const std::string& summary, const std::string& key) {
  const std::size_t at = summary.find("\"estimation\":");
  if (at == std::string::npos) return NAN;
  return jsonNumber(summary.substr(at), key);
}

TEST(SensingBoundary, DefaultMissionSucceedsWithTheEstimatorOnRealisticSensors) {
  const std::string out = test::freshTempDir("sensing_boundary", "realistic").string();
  const CommandResult r = runLocoman("run config/missions/default.yaml --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string s = readFile(out + "/summary.json");
  EXPECT_NE(s.find("\"success\": true"), std::string::npos) << s;
  // The estimate against the truth record, every tick compared, none invalid.
  EXPECT_GT(estimationField(s, "ticks_compared"), 15000.0) << s;
  EXPECT_EQ(estimationField(s, "ticks_invalid"), 0.0) << s;
  EXPECT_LE(estimationField(s, "velocity_xy_rms_mps"), 0.05) << s;
  EXPECT_LE(estimationField(s, "velocity_z_rms_mps"), 0.03) << s;
  EXPECT_LE(estimationField(s, "roll_pitch_rms_rad"), 0.01) << s;
  EXPECT_LE(estimationField(s, "height_rms_m"), 0.01) << s;
  EXPECT_GE(estimationField(s, "contact_agreement"), 0.9) << s;
  // Perception at 30 Hz, 50 ms late: the observations the mission used are that old.
  EXPECT_GE(estimationField(s, "object_age_max_s"), 0.05) << s;
  // The run log holds the truth record beside the input; replay feeds the controller the input alone.
  const CommandResult v = runLocoman("replay " + out + "/run.lmlog --verify");
  EXPECT_EQ(v.exit_code, 0) << v.output;
  EXPECT_NE(v.output.find("identical"), std::string::npos) << v.output;
  const CommandResult p = runLocoman("replay " + out + "/run.lmlog --exec 'goto 5000;print truth.base.valid;print in.imu.valid'");
  EXPECT_NE(p.output.find("truth.base.valid = true"), std::string::npos) << p.output;
  EXPECT_NE(p.output.find("in.imu.valid = true"), std::string::npos) << p.output;
}

TEST(SensingBoundary, IdealSensorsAndAnotherSeedAlsoSucceed) {
  const std::string ideal = test::freshTempDir("sensing_boundary", "ideal").string();
  const CommandResult a = runLocoman("run config/missions/default.yaml --sensors ideal --out " + ideal);
  EXPECT_EQ(a.exit_code, 0) << a.output;
  const std::string seeded = test::freshTempDir("sensing_boundary", "seed7").string();
  const CommandResult b = runLocoman("run config/missions/default.yaml --set sensors.seed=7 --out " + seeded);
  EXPECT_EQ(b.exit_code, 0) << b.output;
  // Two seeds: another run (the sensor noise differs, so does the world).
  EXPECT_NE(test::jsonString(readFile(seeded + "/summary.json"), "state_hash"),
            test::jsonString(readFile(ideal + "/summary.json"), "state_hash"));
  const CommandResult d = runLocoman("diff " + seeded + "/run.lmlog " + ideal + "/run.lmlog");
  EXPECT_NE(d.output.find("in.imu"), std::string::npos) << d.output;
  const CommandResult bad = runLocoman("run config/missions/default.yaml --sensors no_such_profile --out " + seeded);
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
}

// An IMU lost for 1 s during the carry: the estimator declares its estimate invalid
// (after health.max_imu_invalid_ticks), and the mission goes to its safe stop, sitting down.
TEST(SensingBoundary, AnImuDropoutInvalidatesTheEstimateAndTheMissionSitsDown) {
  const std::string out = test::freshTempDir("sensing_boundary", "imu_dropout").string();
  const CommandResult r = runLocoman("run config/missions/default.yaml --set sensors.faults.imu_dropout.start_s=8 "
                                     "--set sensors.faults.imu_dropout.duration_s=1 --out " + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("safe stop: sit_down"), std::string::npos) << r.output;
  const std::string s = readFile(out + "/summary.json");
  EXPECT_NE(s.find("base_estimate_invalid: the base state estimate was not valid"), std::string::npos) << s;
  EXPECT_GT(estimationField(s, "ticks_invalid"), 0.0) << s;
}

// --- the observation tracker: ages, and a held object's pose from the arm.

TEST(ObservationTracker, AgesGrowWithoutMeasurementsAndAHeldObjectFollowsTheArm) {
  const RobotModel model(loadRobotConfig("config/robot/aliengo.yaml"));
  ObservationTrackerConfig c;
  c.num_objects = 1;
  c.objects[0].grasp_point_m = Vec3(0.0, 0.0, 0.1);
  ObservationTracker t(c);
  BaseStateEstimate base;
  base.position_m = Vec3(0.0, 0.0, 0.4);
  base.valid = true;
  BasePose pose{base.position_m, base.rpy_rad};
  const double q0 = 0.4;
  const Vec3 grip0 = model.gripperPositionWorld(pose, q0);
  CycleInput in;
  in.objects[0].valid = true;
  in.objects[0].index = 0;
  in.objects[0].source = ObservationSource::kPerception;
  in.objects[0].capture_tick = 0;
  in.objects[0].position_m = grip0 - Vec3(0.0, 0.0, 0.1);  // grasp point at the gripper
  EstimatedInput out;
  in.tick = 50;
  t.update(in, base, q0, grip0, out);
  ASSERT_TRUE(out.objects[0].valid);
  EXPECT_EQ(out.objects[0].age_ticks, 50u);
  in.objects[0].valid = false;  // no new capture: the age grows
  in.tick = 200;
  t.update(in, base, q0, grip0, out);
  EXPECT_EQ(out.objects[0].age_ticks, 200u);
  EXPECT_FALSE(out.objects[0].attached);
  // The gripper closes on it: held, its pose from the arm (age 0), and it moves with the arm.
  in.gripper.holding = true;
  in.tick = 201;
  t.update(in, base, q0, grip0, out);
  EXPECT_TRUE(out.objects[0].attached);
  EXPECT_EQ(out.objects[0].source, ObservationSource::kKinematics);
  EXPECT_EQ(out.objects[0].age_ticks, 0u);
  const double q1 = 0.0;  // the arm lifts
  const Vec3 grip1 = model.gripperPositionWorld(pose, q1);
  in.tick = 202;
  t.update(in, base, q1, grip1, out);
  EXPECT_GT(out.objects[0].position_m.z(), grip0.z() - 0.1 + 0.05);
  // The grasp point stays at the gripper.
  const Vec3 g = out.objects[0].position_m + out.objects[0].orientation * c.objects[0].grasp_point_m;
  EXPECT_LT((g - grip1).norm(), 1e-9);
  // Let go: no longer held.
  in.gripper.holding = false;
  in.tick = 203;
  t.update(in, base, q1, grip1, out);
  EXPECT_FALSE(out.objects[0].attached);
}

}  // namespace
}  // namespace locoman
