#pragma once
/// @file
/// Reads a run log (replay/log_format.hpp) from its file, block by block
/// (pread into a small cache of decoded blocks: memory does not grow with the
/// log), or from bytes in memory. Two ways to open:
///  - LogOpen::kVerifyAll (replay --verify, diff, export, tests): every
///    block's checksum is checked in file order and what is good is kept: on
///    the first bad block (truncated by a killed run or a full disk, a flipped
///    bit) it stops there; every cycle before that block stays readable. A
///    bad snapshot block is skipped when the block after it is whole and
///    continues the cycles (no cycle needs a snapshot). A closed log's index
///    block is checked against the blocks found, and the footer must end the
///    file. completeness() is the one answer to "is this log whole, and if
///    not, what is lost": the first untrusted byte, what is wrong there and
///    the cycles affected; the commands decide from it alone.
///    A log whose header block is damaged (cut, flipped byte) cannot be
///    replayed at all (the header holds the configs): the constructor throws
///    RunFailure naming the byte (the CLI's exit 1), while a file that is no
///    run log at all (no block marker, no header) throws Error (exit 2).
///  - LogOpen::kByIndex (the interactive debugger): a closed log is opened
///    from its footer, index and end block alone (a few reads, whatever the
///    log's length); each block's checksum is checked when the block is first
///    read, and a bad one throws Error naming its byte offset and cycles. A
///    log without a usable footer and index is scanned as with kVerifyAll.
/// Records are decoded on demand.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "locoman/replay/log_format.hpp"
#include "locoman/replay/run_log_writer.hpp"
#include "locoman/runtime/controller.hpp"

namespace locoman::replay {

/// One place where a log is not whole.
struct LogDamage {
  std::uint64_t byte = 0;   ///< the first byte not trusted: the start of the bad block, or where the log ends early
  std::string what;         ///< what is wrong there, e.g. "checksum mismatch in a cycles block"
  bool cycles_lost = true;  ///< cycles the log held may be unreadable (false: every cycle was read)
  std::string cycles;       ///< the cycles affected, in words ("cycles 1400..2499 (1100 of 2500) are unreadable")
};

/// What of a log is whole: the one value `replay --verify`, `diff` and
/// `export` decide from. Only a LogOpen::kVerifyAll reader checked every
/// block; one opened by its index checked the header, index, end block and
/// footer (its blocks are checked when read).
struct LogCompleteness {
  std::vector<LogDamage> damage;  ///< in file order; empty: the log is whole
  bool whole() const { return damage.empty(); }
  /// Every cycle the log held was read (any damage is in a snapshot, the index, the end block, the footer or after it).
  bool allCyclesRead() const {
    for (const LogDamage& d : damage)
      if (d.cycles_lost) return false;
    return true;
  }
  /// The first damaged byte (whole(): 0).
  std::uint64_t firstBadByte() const { return damage.empty() ? 0 : damage.front().byte; }
};

enum class LogOpen : std::uint8_t {
  kVerifyAll,  ///< check every block at open (damage() says where a damaged log breaks)
  kByIndex,    ///< a closed log from its index, blocks checked as they are read
};

class RunLogReader {
 public:
  /// Throws Error if the file cannot be read or is no run log of this format; RunFailure (an Error)
  /// if it is one whose header block is damaged or cut (an empty file is one cut before its header).
  explicit RunLogReader(const std::string& path, LogOpen open = LogOpen::kVerifyAll);
  /// The same over bytes already in memory (fuzzing, tests); `source_name`
  /// stands in for the path in messages.
  RunLogReader(std::vector<std::uint8_t> bytes, const std::string& source_name,
               LogOpen open = LogOpen::kVerifyAll);
  ~RunLogReader();
  RunLogReader(const RunLogReader&) = delete;
  RunLogReader& operator=(const RunLogReader&) = delete;

  const std::string& path() const { return path_; }
  const LogHeader& header() const { return header_; }

  std::uint64_t cycleCount() const { return cycle_count_; }
  bool empty() const { return cycle_count_ == 0; }
  std::uint64_t firstCycle() const { return first_cycle_; }
  /// The last readable cycle (firstCycle() - 1 ... when empty: check empty()).
  std::uint64_t lastCycle() const { return first_cycle_ + cycle_count_ - 1; }
  bool hasCycle(std::uint64_t cycle) const { return cycle >= first_cycle_ && cycle - first_cycle_ < cycle_count_; }

  /// Decodes the logged input of `cycle`; throws Error if it is not in the log.
  void input(std::uint64_t cycle, CycleInput& in) const;
  /// Decodes the logged truth record of `cycle` (valid = false: the run had none).
  void truth(std::uint64_t cycle, SimTruth& truth) const;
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

  /// What is whole and what is not (see LogCompleteness).
  const LogCompleteness& completeness() const { return completeness_; }
  /// Empty for an intact log, else one line per damage: "LOG: damaged at byte N (what); read up to
  /// cycle C, the last good one; the cycles affected".
  const std::string& damage() const { return damage_; }
  bool damaged() const { return !completeness_.whole(); }
  /// True if the log was closed (end block present).
  bool closed() const { return closed_; }
  EndReason endReason() const { return end_reason_; }
  const std::string& endMessage() const { return end_message_; }
  /// True if the footer's index was present and matched the blocks.
  bool indexed() const { return indexed_; }
  /// True if the log was opened from its index (LogOpen::kByIndex on a closed log).
  bool openedByIndex() const { return by_index_; }
  std::uint64_t fileBytes() const { return size_; }
  /// Blocks read and decoded since opening (the cache's misses; tests, benchmarks).
  std::uint64_t blockReads() const { return block_reads_; }

 private:
  struct Cycle {
    std::uint32_t in_off, in_len;    ///< within the block's bytes
    std::uint32_t out_off, out_len;  ///< out_len 0: hash only
    std::uint64_t out_hash;
    std::uint32_t truth_off, truth_len;
  };
  /// A data block: where it is and what it holds.
  struct BlockRef {
    std::uint16_t type;
    std::uint64_t first_cycle;
    std::uint32_t count;   ///< records (a cycles block: kRecordsPerCycle per cycle)
    std::uint64_t offset;  ///< of the block in the file
  };
  struct LoadedBlock {
    std::size_t block = SIZE_MAX;  ///< index into cycle_blocks_
    std::vector<std::uint8_t> bytes;
    std::vector<Cycle> cycles;
    std::uint64_t last_use = 0;
  };
  struct SnapshotRef {
    std::uint64_t cycle;
    std::uint64_t offset;  ///< of the block
  };

  /// The end block's payload.
  struct EndRecord {
    std::uint64_t cycles = 0;
    std::uint32_t reason = 0;
    std::string message;
    std::uint64_t index_offset = 0;
  };
  /// Decode an index / end block's payload (the one layout both ways of opening read); false if malformed.
  static bool decodeIndex(const std::uint8_t* payload, std::size_t size, std::vector<BlockRef>& blocks);
  static bool decodeEnd(const std::uint8_t* payload, std::size_t size, EndRecord& end);

  /// The end block found from the footer (or at `hint`, the offset after a bad block), checksum
  /// checked; false when there is none. Used only to say how many cycles a damage lost.
  bool findEnd(std::uint64_t hint, EndRecord& end) const;
  /// The blocks the footer's index lists (and the index block's offset), when the footer and the index block are whole.
  bool listedBlocks(std::vector<BlockRef>& listed, std::uint64_t& index_offset) const;
  /// At a bad block at `off`: if it is a snapshot (its header or the index says so) and the
  /// block after it is whole and continues the cycles, records the damage, sets `next` and returns true.
  bool skipDamagedSnapshot(std::uint64_t off, const std::string& why, std::uint64_t& next, BlockRef& skipped);
  void addDamage(std::uint64_t byte, const std::string& what, bool cycles_lost, const std::string& cycles);
  /// Adds the damage that ends the readable cycles at `byte`: `all_read` when the index already
  /// matched every block, else the cycles affected from the end block (found at `hint` or from the footer).
  void addStop(std::uint64_t byte, const std::string& what, std::uint64_t hint, bool all_read);
  std::string allCyclesText() const;
  /// The header's texts are named as stored in this log (LogConfigFile::source).
  void nameStoredTexts();

  void openFile();
  void scan();
  bool openByIndex();
  /// Reads n bytes at off (false if the log is shorter).
  bool readAt(std::uint64_t off, std::size_t n, std::uint8_t* dst) const;
  /// Reads the block at `off` into `buf` (header, payload, checksum); "" or what is wrong with it.
  std::string readBlock(std::uint64_t off, std::vector<std::uint8_t>& buf) const;
  /// Checks a cycles block's `count` records; fills `cycles` with offsets into `buf`.
  bool parseCycles(const std::vector<std::uint8_t>& buf, std::uint32_t count, std::vector<Cycle>& cycles,
                   std::string& why) const;
  const LoadedBlock& load(std::size_t block) const;
  const Cycle& at(std::uint64_t cycle, const LoadedBlock*& block) const;
  std::string lastGood() const;

  std::string path_;
  int fd_ = -1;
  std::vector<std::uint8_t> mem_;  ///< the bytes (in-memory source)
  bool in_memory_ = false;
  std::uint64_t size_ = 0;
  LogHeader header_;
  std::uint64_t first_cycle_ = 0;
  std::uint64_t cycle_count_ = 0;
  std::vector<BlockRef> cycle_blocks_;  ///< in cycle order
  std::vector<SnapshotRef> snapshots_;
  std::vector<std::uint64_t> snapshot_cycles_;
  LogCompleteness completeness_;
  std::string damage_;
  bool closed_ = false;
  EndReason end_reason_ = EndReason::kError;
  std::string end_message_;
  bool indexed_ = false;
  bool by_index_ = false;
  mutable std::array<LoadedBlock, 4> cache_;
  mutable std::uint64_t uses_ = 0;
  mutable std::uint64_t block_reads_ = 0;
};

}  // namespace locoman::replay
