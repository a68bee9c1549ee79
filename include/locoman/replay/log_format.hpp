#pragma once
/// @file
/// The run log's binary layout (docs/replay.md has every field). A log is a
/// sequence of blocks, all little-endian:
///
///     u32 magic 'LMBK' | u16 block type | u16 block version | u32 payload bytes
///     | u64 first cycle | u32 record count | payload | u64 hashBytes() of all before it
///
/// followed, in a log that was closed, by a 16-byte footer (u64 offset of the
/// index block, u64 kFooterMagic). Block and record type numbers are never
/// reused or renumbered; a changed layout gets a new version, and readers
/// reject versions they do not know, naming them.

#include <cstdint>

namespace locoman::replay {

/// 4: a truth record in every cycle (input, truth, output); 3: hashBytes() over 8-byte words in four lanes;
/// 2: four byte-wise FNV-1a lanes; 1: one FNV-1a 64 chain.
constexpr std::uint32_t kFormatVersion = 4;
constexpr std::uint32_t kBlockMagic = 0x4B424D4CU;                 ///< "LMBK" in file order
constexpr std::uint64_t kFooterMagic = 0x5844494747474F4CULL;      ///< "LOGGGIDX" in file order
constexpr std::size_t kBlockHeaderBytes = 24;
constexpr std::size_t kBlockTrailerBytes = 8;
constexpr std::size_t kFooterBytes = 16;

/// Block types.
enum class BlockType : std::uint16_t {
  kHeader = 1,    ///< format version, build id, command line, controller kind, parameters, config texts
  kCycles = 2,    ///< consecutive cycles: records below
  kSnapshot = 3,  ///< the controller's whole state after the step of `first cycle`
  kIndex = 4,     ///< every block before it: type, first cycle, count, file offset
  kEnd = 5,       ///< cycles written, why the run ended, message, index offset
};
// Every block's checksum is hashBytes(): 2 the four byte-wise lanes, 3 the word-wise lanes.
constexpr std::uint16_t kHeaderBlockVersion = 3;
constexpr std::uint16_t kCyclesBlockVersion = 4;  // 4: three records per cycle (the truth record)
constexpr std::uint16_t kSnapshotBlockVersion = 5;  // 5: the mission's stale-observation pause; 4: the mission controller's state regrouped (manipulation/), the estimation stage's state
/// The controllers' state schemas at kSnapshotBlockVersion (replay/schema_fingerprint.hpp; schema_fingerprint_test).
constexpr std::uint64_t kStandStateSchema = 0x9EDDFA822EF97133ULL;
constexpr std::uint64_t kWalkStateSchema = 0xE7A91D238C0B22B1ULL;
constexpr std::uint64_t kMissionStateSchema = 0xA43A72F18C11CC02ULL;
constexpr std::uint16_t kIndexBlockVersion = 3;
constexpr std::uint16_t kEndBlockVersion = 3;

/// Record types inside a cycles block: u8 type | u8 version | u16 bytes | bytes.
/// Each cycle is one kInput record, one kTruth record, then one kOutputHash or kOutput record.
enum class RecordType : std::uint8_t {
  kInput = 1,       ///< CycleInput, field by field (visit(FieldVisitor&, CycleInput&))
  kOutputHash = 2,  ///< u64 hashBytes() of the encoded CycleOutput
  kOutput = 3,      ///< CycleOutput, field by field
  kTruth = 4,       ///< SimTruth, field by field (valid = false on hardware); never fed to the controller
};
/// Records in a cycles block per cycle.
constexpr std::uint32_t kRecordsPerCycle = 3;
/// Bump when a record's visit() function changes (a field appended, a type changed).
constexpr std::uint8_t kInputRecordVersion = 3;   // 3: sensors only (tau_est, foot forces, gripper, measurements); 2: pause, objects, door
constexpr std::uint8_t kOutputRecordVersion = 4;  // 4: diag.mission.observation_paused; 3: diag.estimation; 2: gripper, arm_command, diag.mission
constexpr std::uint8_t kTruthRecordVersion = 1;
constexpr std::uint8_t kOutputHashRecordVersion = 3;  // 3: the word-wise hash (2: byte-wise lanes)
/// Each record's schema at its version above: its fields' names, kinds and list capacities in visit order,
/// hashed (replay/schema_fingerprint.hpp). A field changed without a version bump fails schema_fingerprint_test.
constexpr std::uint64_t kInputRecordSchema = 0x17CB3AA02819E8D5ULL;
constexpr std::uint64_t kOutputRecordSchema = 0x105D885B4EB29928ULL;
constexpr std::uint64_t kTruthRecordSchema = 0xABDA53E14EB4D713ULL;

/// Why a run ended (end block).
enum class EndReason : std::uint32_t {
  kCompleted = 0,  ///< the run ended normally (its own success is in its summary)
  kStopped = 1,    ///< a signal (SIGINT, SIGTERM) ended it early
  kError = 2,      ///< an error ended it (message in the end block)
};
const char* endReasonName(EndReason r);

}  // namespace locoman::replay
