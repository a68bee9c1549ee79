#pragma once
/// @file
/// Reads a run log (replay/log_format.hpp). Opening validates every block's
/// checksum in file order and keeps what is good: on the first bad block
/// (truncated by a killed run or a full disk, a flipped bit) it stops there,
/// and damage() names the byte offset, the reason and the last good cycle;
/// every cycle before that block stays readable. A closed log's index block
/// is checked against the blocks found. Records are decoded on demand.

#include <cstdint>
#include <string>
#include <vector>

#include "locoman/replay/log_format.hpp"
#include "locoman/replay/run_log_writer.hpp"
#include "locoman/runtime/controller.hpp"

namespace locoman::replay {

class RunLogReader {
 public:
  /// Throws Error if the file cannot be read or has no valid header block.
  explicit RunLogReader(const std::string& path);
  /// The same over bytes already in memory (fuzzing, tests); `source_name`
  /// stands in for the path in messages.
  RunLogReader(std::vector<std::uint8_t> bytes, const std::string& source_name);

  const std::string& path() const { return path_; }
  const LogHeader& header() const { return header_; }

  std::uint64_t cycleCount() const { return cycles_.size(); }
  bool empty() const { return cycles_.empty(); }
  std::uint64_t firstCycle() const { return first_cycle_; }
  /// The last readable cycle (firstCycle() - 1 ... when empty: check empty()).
  std::uint64_t lastCycle() const { return first_cycle_ + cycles_.size() - 1; }
  bool hasCycle(std::uint64_t cycle) const { return cycle >= first_cycle_ && cycle - first_cycle_ < cycles_.size(); }

  /// Decodes the logged input of `cycle`; throws Error if it is not in the log.
  void input(std::uint64_t cycle, CycleInput& in) const;
  /// The output's hash (computed from the full record where one is logged).
  std::uint64_t outputHash(std::uint64_t cycle) const;
  /// True (and fills `out`) if the full output of `cycle` is logged.
  bool fullOutput(std::uint64_t cycle, CycleOutput& out) const;

  /// Snapshot cycles, ascending.
  const std::vector<std::uint64_t>& snapshotCycles() const { return snapshot_cycles_; }
  /// The latest snapshot at or before `cycle`; false if there is none.
  bool nearestSnapshot(std::uint64_t cycle, std::uint64_t& snapshot_cycle) const;
  /// Loads the snapshot taken after `snapshot_cycle` into `controller`; throws Error if malformed.
  void loadSnapshot(std::uint64_t snapshot_cycle, SnapshotableController& controller) const;

  /// Empty for an intact log, else what is wrong and the last good cycle.
  const std::string& damage() const { return damage_; }
  bool damaged() const { return !damage_.empty(); }
  /// True if the log was closed (end block present).
  bool closed() const { return closed_; }
  EndReason endReason() const { return end_reason_; }
  const std::string& endMessage() const { return end_message_; }
  /// True if the footer's index was present and matched the blocks.
  bool indexed() const { return indexed_; }
  std::uint64_t fileBytes() const { return data_.size(); }

 private:
  struct Cycle {
    std::uint32_t in_off, in_len;
    std::uint32_t out_off, out_len;  ///< out_len 0: hash only
    std::uint64_t out_hash;
  };
  struct SnapshotRef {
    std::uint64_t cycle;
    std::size_t off, len;
  };
  struct BlockRef {
    std::uint16_t type;
    std::uint64_t first_cycle;
    std::uint32_t count;
    std::uint64_t offset;
  };
  void scan();
  bool parseCycles(std::size_t payload_off, std::size_t payload_len, std::uint64_t first, std::uint32_t count,
                   std::string& why);
  void checkIndex(const std::vector<BlockRef>& blocks, std::uint64_t index_offset);
  std::string lastGood() const;
  const Cycle& at(std::uint64_t cycle) const;

  std::string path_;
  std::vector<std::uint8_t> data_;
  LogHeader header_;
  std::uint64_t first_cycle_ = 0;
  std::vector<Cycle> cycles_;
  std::vector<SnapshotRef> snapshots_;
  std::vector<std::uint64_t> snapshot_cycles_;
  std::string damage_;
  bool closed_ = false;
  EndReason end_reason_ = EndReason::kError;
  std::string end_message_;
  bool indexed_ = false;
};

}  // namespace locoman::replay
