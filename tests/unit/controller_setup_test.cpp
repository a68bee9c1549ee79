// The controller setup (replay/controller_setup.hpp): what `run` builds from
// files and what `replay` builds from the run's log header are the same setup,
// and the controllers built from them give the same outputs.

#include <gtest/gtest.h>

#include "locoman/core/error.hpp"
#include "locoman/replay/codec.hpp"
#include "locoman/replay/controller_setup.hpp"

namespace locoman::replay {
namespace {

MissionSetupFiles defaultMission() {
  MissionSetupFiles f;
  f.mission = "config/missions/default.yaml";
  return f;
}

LogHeader recordedHeader(const ControllerSetup& s) {
  LogHeader h;
  s.writeTo(h);
  return h;
}

TEST(ControllerSetup, FromFilesThenFromItsHeaderIsTheSameSetup) {
  MissionSetupFiles f = defaultMission();
  f.overrides = parseConfigOverrides({"mpc.mpc.force_weight=2.5e-5", "mission_controller.run.post_mission_hold_s=0.5",
                                      "phases.0.timeout_s=7", "estimation.contact.force_on_n=31"});
  const ControllerSetup run = missionSetupFromFiles(f);
  const ControllerSetup replayed = setupFromHeader(recordedHeader(run));
  EXPECT_EQ(replayed.kind, "mission");
  EXPECT_EQ(replayed.variant, run.variant);
  EXPECT_EQ(replayed.mpc.force_weight, 2.5e-5);
  EXPECT_EQ(replayed.mission_controller.post_mission_hold_s, 0.5);
  ASSERT_EQ(replayed.mission.phases.size(), run.mission.phases.size());
  EXPECT_EQ(replayed.mission.phases[0].timeout_s, 7.0);
  EXPECT_EQ(replayed.mission.name, run.mission.name);
  ASSERT_TRUE(replayed.estimation.has_value());
  ASSERT_TRUE(run.estimation.has_value());
  EXPECT_EQ(replayed.estimation->contact.force_on_n, 31.0);
  EXPECT_EQ(replayed.estimation_start_m, run.estimation_start_m);
  // Written again, the recorded form is the same texts, in the same order.
  const LogHeader a = recordedHeader(run), b = recordedHeader(replayed);
  ASSERT_EQ(a.files.size(), b.files.size());
  for (std::size_t i = 0; i < a.files.size(); ++i) {
    EXPECT_EQ(a.files[i].role, b.files[i].role);
    EXPECT_EQ(a.files[i].text, b.files[i].text) << a.files[i].role;
  }
  EXPECT_EQ(a.params, b.params);
}

TEST(ControllerSetup, TheVariantDefaultsToTheMissionsNeed) {
  EXPECT_EQ(missionSetupFromFiles(defaultMission()).variant, MissionVariant::kLocoManip);  // it carries a box
  MissionSetupFiles f = defaultMission();
  f.variant = "fixed_force";
  const ControllerSetup s = missionSetupFromFiles(f);
  EXPECT_EQ(s.variant, MissionVariant::kFixedForce);
  EXPECT_EQ(recordedHeader(s).param("controller"), "fixed_force");
}

TEST(ControllerSetup, BadInputNamesTheFile) {
  MissionSetupFiles f = defaultMission();
  f.overrides = parseConfigOverrides({"arm_driver.exit_attempts=2"});
  EXPECT_THROW(missionSetupFromFiles(f), Error);
  f = defaultMission();
  f.planner = "no/such/planner.yaml";
  try {
    missionSetupFromFiles(f);
    FAIL() << "a missing planner file was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no/such/planner.yaml"), std::string::npos) << e.what();
  }
}

TEST(ControllerSetup, AHeaderWithoutAKnownKindIsRejected) {
  LogHeader h = recordedHeader(missionSetupFromFiles(defaultMission()));
  h.controller = "arm-bench";
  EXPECT_THROW(setupFromHeader(h), Error);
}

// The controllers built from the files' setup and from its header step alike (the same outputs for the
// same inputs): what `run` runs is what `replay` replays.
TEST(ControllerSetup, TheRunsAndTheReplaysControllersGiveTheSameOutputs) {
  const ControllerSetup run = missionSetupFromFiles(defaultMission());
  BuiltController a = buildController(run);
  BuiltController b = buildController(setupFromHeader(recordedHeader(run)));
  ASSERT_TRUE(a.controller && b.controller);
  EXPECT_EQ(a.phase_names, b.phase_names);
  EXPECT_EQ(a.phase_names.size(), run.mission.phases.size() + 2);  // the phases, then done, safe_stop
  CycleInput in;
  CycleOutput oa, ob;
  for (std::uint64_t t = 0; t < 50; ++t) {
    in.tick = t;
    a.controller->step(in, oa);
    b.controller->step(in, ob);
    ASSERT_EQ(oa.phase, ob.phase) << t;
    std::vector<std::uint8_t> ea(maxEncodedOutputBytes()), eb(maxEncodedOutputBytes());
    const std::size_t na = encodeOutput(oa, ea.data(), ea.size()), nb = encodeOutput(ob, eb.data(), eb.size());
    ASSERT_GT(na, 0u);
    ASSERT_EQ(na, nb);
    ASSERT_EQ(ea, eb) << "tick " << t;
  }
}

}  // namespace
}  // namespace locoman::replay
