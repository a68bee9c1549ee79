// The schema fingerprints next to the record and snapshot versions in
// replay/log_format.hpp: a logged record's or a controller state's fields
// (names, kinds, list capacities, in visit order) changed without a version
// bump fail here, on any platform (the fingerprint is over text).

#include <gtest/gtest.h>

#include <cstdio>

#include "locoman/replay/controller_setup.hpp"
#include "locoman/replay/log_format.hpp"
#include "locoman/replay/schema_fingerprint.hpp"

namespace locoman::replay {
namespace {

std::string hex(std::uint64_t v) {
  char b[24];
  std::snprintf(b, sizeof b, "0x%016llXULL", static_cast<unsigned long long>(v));
  return b;
}

void expectFingerprint(const char* what, const std::vector<SchemaField>& schema, std::uint64_t expected,
                       const char* version_name, int version) {
  ASSERT_FALSE(schema.empty()) << what;
  EXPECT_EQ(hex(schemaFingerprint(schema)), hex(expected))
      << what << "'s fields changed (" << version_name << " is " << version << "): bump " << version_name
      << " in include/locoman/replay/log_format.hpp and record the new fingerprint beside it. Its fields now:\n"
      << schemaText(schema);
}

TEST(SchemaFingerprint, LoggedRecords) {
  expectFingerprint("the input record", inputSchema(), kInputRecordSchema, "kInputRecordVersion", kInputRecordVersion);
  expectFingerprint("the output record", outputSchema(), kOutputRecordSchema, "kOutputRecordVersion",
                    kOutputRecordVersion);
  expectFingerprint("the truth record", truthSchema(), kTruthRecordSchema, "kTruthRecordVersion", kTruthRecordVersion);
}

ControllerSetup standardSetup(const std::string& kind) {
  ControllerSetup s;
  s.kind = kind;
  s.robot = loadRobotConfig("config/robot/aliengo.yaml");
  s.arm_driver = loadArmDriverConfig("config/arm/driver.yaml");
  s.stand = loadStandConfig("config/controller/stand.yaml");
  s.locomotion = loadLocomotionConfig("config/controller/locomotion.yaml");
  s.mpc = loadMpcConfig("config/controller/mpc.yaml");
  return s;
}

TEST(SchemaFingerprint, ControllerStates) {
  BuiltController stand = buildController(standardSetup("stand"));
  BuiltController walk = buildController(standardSetup("walk"));
  MissionSetupFiles f;
  f.mission = "config/missions/default.yaml";
  BuiltController mission = buildController(missionSetupFromFiles(f));
  ASSERT_TRUE(stand.snapshotable && walk.snapshotable && mission.snapshotable);
  expectFingerprint("the stand controller's state", stateSchema(*stand.snapshotable), kStandStateSchema,
                    "kSnapshotBlockVersion", kSnapshotBlockVersion);
  expectFingerprint("the walk controller's state", stateSchema(*walk.snapshotable), kWalkStateSchema,
                    "kSnapshotBlockVersion", kSnapshotBlockVersion);
  expectFingerprint("the mission controller's state", stateSchema(*mission.snapshotable), kMissionStateSchema,
                    "kSnapshotBlockVersion", kSnapshotBlockVersion);
}

// The fingerprint sees a renamed field, a retyped one and a changed capacity; not the enum names.
TEST(SchemaFingerprint, SeesNamesKindsAndCapacities) {
  const std::vector<SchemaField> base = {{"in.tick", "u64", {}, 0}, {"in.can_rx", "list", {}, 16}};
  std::vector<SchemaField> renamed = base, retyped = base, resized = base;
  renamed[0].path = "in.tock";
  retyped[0].type = "i32";
  resized[1].capacity = 32;
  EXPECT_NE(schemaFingerprint(base), schemaFingerprint(renamed));
  EXPECT_NE(schemaFingerprint(base), schemaFingerprint(retyped));
  EXPECT_NE(schemaFingerprint(base), schemaFingerprint(resized));
  EXPECT_EQ(schemaFingerprint(base), schemaFingerprint(std::vector<SchemaField>(base)));
  EXPECT_EQ(schemaText(base), "in.tick u64\nin.can_rx list 16\n");
}

}  // namespace
}  // namespace locoman::replay
