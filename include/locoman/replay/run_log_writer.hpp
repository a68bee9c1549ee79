#pragma once
/// @file
/// Writes DIR/run.lmlog (replay/log_format.hpp, docs/replay.md). Attach a
/// RunLogWriter to any CycleLoop as an observer; it records per cycle the
/// input record, the truth record (runtime/sim_truth.hpp) and the output's hash (the full output every
/// full_output_every cycles, on every phase change and at snapshots), and
/// every snapshot_every cycles the controller's state (when it is a
/// SnapshotableController).
///
/// The cycle path is buffered and allocation-free after construction (given
/// expected_cycles for the index): records go into a preallocated block, a
/// sealed block into a preallocated output buffer, and the buffer goes to
/// the file with one write() when it holds flush_bytes. The header block is
/// written at construction, so a killed run leaves a readable prefix. The
/// destructor closes the log (EndReason::kError unless close() was called),
/// so a run that ends with an exception still finishes its log.
///
/// Nothing time-of-day dependent is written: the same run writes the same bytes.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "locoman/config/config_node.hpp"
#include "locoman/replay/log_format.hpp"
#include "locoman/runtime/controller.hpp"

namespace locoman::replay {

struct LogConfigFile {
  std::string role;  ///< "robot", "mpc", ... (what the controller builder looks up)
  std::string path;  ///< where it was read from (information only)
  std::string text;  ///< the full text the run used
  /// What messages call this text when it is not the file on disk: a reader
  /// sets it to "the ROLE config stored in LOG (from PATH)" (not encoded).
  std::string source;
  /// The name loaders give in their errors: `source`, or `path` for a header the run itself built.
  const std::string& name() const { return source.empty() ? path : source; }
};

/// The log header: everything needed to rebuild the controller.
struct LogHeader {
  std::uint32_t format_version = kFormatVersion;
  std::string build_id;      ///< buildId() of the writing binary
  std::string command_line;  ///< the program's arguments, space-separated
  std::string controller;    ///< controller kind ("stand", "walk", "arm-bench")
  std::vector<std::pair<std::string, std::string>> params;  ///< settings that are not in a file (e.g. gait)
  std::vector<LogConfigFile> files;

  /// Reads `path` and records its text under `role`; returns the text. Throws Error if unreadable.
  const std::string& addFile(const std::string& role, const std::string& path);
  /// Same with `--set` overrides: records the text the loader saw after them
  /// (ConfigNode::textWithOverrides), so the replay loads it as it is.
  const std::string& addFile(const std::string& role, const std::string& path,
                             const std::vector<ConfigOverride>& overrides);
  /// Records a text the caller already holds (e.g. a mission's sources).
  const std::string& addText(const std::string& role, const std::string& path, const std::string& text);
  /// The text under `role`; throws Error naming the role if the header has none.
  const LogConfigFile& file(const std::string& role) const;
  bool hasFile(const std::string& role) const;
  void setParam(const std::string& key, const std::string& value);
  std::string param(const std::string& key, const std::string& fallback = "") const;
};

/// The binary's identity: the git commit at configure time and the compiler.
const char* buildId();
/// argv joined with spaces (argv[0] as given).
std::string joinCommandLine(int argc, char** argv);

struct RunLogOptions {
  std::uint32_t cycles_per_block = 100;
  std::uint32_t full_output_every = 100;  ///< also on phase changes, the first cycle and snapshots
  std::uint32_t snapshot_every = 1000;    ///< 0: no snapshots
  std::size_t flush_bytes = 1 << 20;
  std::uint64_t expected_cycles = 0;      ///< preallocates the index (allocation-free recording)
};

class RunLogWriter final : public CycleObserver {
 public:
  /// Creates (truncates) `path` and writes the header. `controller` (may be
  /// null) provides the snapshots. Throws RunFailure (a failed run, exit 1: the
  /// log is an output of a run whose input was accepted) naming the path and
  /// the errno text if the file cannot be created.
  RunLogWriter(const std::string& path, const LogHeader& header, const RunLogOptions& options = {},
               SnapshotableController* controller = nullptr);
  ~RunLogWriter() override;
  RunLogWriter(const RunLogWriter&) = delete;
  RunLogWriter& operator=(const RunLogWriter&) = delete;

  void onCycle(const CycleInput& in, const SimTruth& truth, const CycleOutput& out) override;
  /// Seals the last block, writes index, end block and footer, closes the
  /// file. Returns false if any write failed (error() says which). Idempotent.
  bool close(EndReason reason, const std::string& message = "");

  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  std::uint64_t cycles() const { return cycles_; }
  std::uint64_t bytesWritten() const { return file_bytes_; }
  const std::string& path() const { return path_; }

 private:
  struct IndexEntry {
    std::uint16_t type;
    std::uint64_t first_cycle;
    std::uint32_t count;
    std::uint64_t offset;
  };
  void beginBlock(BlockType type, std::uint16_t version, std::uint64_t first_cycle);
  void sealBlock();
  /// Where the next record's bytes go (after its 4-byte header in the open block).
  std::uint8_t* recordBody() { return block_.data() + block_len_ + 4; }
  /// Writes the header of the record whose `bytes` are already at recordBody().
  void appendRecord(RecordType type, std::uint8_t version, std::size_t bytes);
  void writeSnapshot(std::uint64_t cycle);
  void flush();

  std::string path_;
  RunLogOptions options_;
  SnapshotableController* controller_;
  int fd_ = -1;
  bool closed_ = false;
  std::string error_;

  std::vector<std::uint8_t> block_;   ///< the open block (header + payload), preallocated
  std::size_t block_len_ = 0;
  std::uint32_t block_records_ = 0;
  BlockType block_type_ = BlockType::kCycles;
  bool block_open_ = false;
  std::vector<std::uint8_t> out_;     ///< sealed blocks not yet written, preallocated
  std::size_t out_len_ = 0;
  std::uint64_t file_bytes_ = 0;      ///< offset of out_[0] in the file + out_len_ once flushed
  std::uint64_t sealed_bytes_ = 0;    ///< file offset where the next sealed block goes
  std::vector<IndexEntry> index_;

  std::uint64_t cycles_ = 0;
  std::uint32_t cycles_in_block_ = 0;
  int last_phase_ = 0;
  std::uint64_t since_full_ = 0;
  std::uint64_t since_snapshot_ = 0;
};

}  // namespace locoman::replay
