#pragma once
/// @file
/// candump log files (can-utils `candump -l` / `candump -L`, `canplayer -I`):
/// one frame a line,
///
///     (1700000000.123456) vcan0 141#0123456789ABCDEF
///
/// - timestamp: seconds, '.', exactly six digits of microseconds, in ();
/// - interface name;
/// - frame: 3 hex digits = standard ID, 8 = extended ID, then '#', then the
///   data as hex pairs (upper case when written; '.' separators accepted when
///   read), or 'R' for a remote frame, optionally followed by its DLC digit;
/// - error frames as candump writes them: 8 hex digits with CAN_ERR_FLAG
///   (0x20000000) set in the ID, e.g. `20000040#0000000000000000` (bus-off).
///
/// The writer never reads a clock: the caller passes the timestamp (in the
/// simulation tick * 1 ms, see tickTimestampUs). The reader skips lines that
/// do not start with '(' as canplayer does and reports every malformed line
/// with its file name and line number. CAN FD lines (`##`) are rejected.

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include "locoman/can/can_frame.hpp"

namespace locoman {

/// One parsed log line.
struct CandumpRecord {
  std::uint64_t timestamp_us = 0;  ///< seconds * 1e6 + microseconds
  std::string interface;
  CanFrame frame;
  int line = 0;                    ///< 1-based line number in the source
};

/// Longest line formatCandumpLine writes, without the newline:
/// "(" 20 digits "." 6 digits ") " 15-char name " " 8 + 1 + 16 chars.
constexpr std::size_t kCandumpMaxLine = 1 + 20 + 1 + 6 + 2 + 15 + 1 + 8 + 1 + 16;

/// Longest line the reader accepts (a valid line is at most 77 characters;
/// canplayer's buffer is 100). Longer lines are an error, and messages quote
/// at most kCandumpQuoteMax characters of a bad line.
constexpr std::size_t kCandumpReadMaxLine = 1024;
constexpr std::size_t kCandumpQuoteMax = 100;

/// Timestamp of a tick: epoch_us + tick * tick_period_us.
constexpr std::uint64_t tickTimestampUs(std::uint64_t tick, std::uint64_t tick_period_us = 1000,
                                        std::uint64_t epoch_us = 0) {
  return epoch_us + tick * tick_period_us;
}

/// Formats one line (no newline) into @p buf (capacity >= kCandumpMaxLine + 1,
/// NUL-terminated); returns its length. Allocates nothing. Throws Error if the
/// interface name is empty, longer than 15 characters or has white space, or
/// the frame is invalid (see isValidCanFrame).
std::size_t formatCandumpLine(char* buf, std::size_t capacity, std::uint64_t timestamp_us,
                              const std::string& interface, const CanFrame& frame);
/// Convenience form returning a string.
std::string formatCandumpLine(std::uint64_t timestamp_us, const std::string& interface, const CanFrame& frame);

/// Parses one line that starts with '('. Throws Error "<where>: <what>"
/// for a malformed line.
CandumpRecord parseCandumpLine(const std::string& line, const std::string& where);

/// Throws Error unless `name` can be a candump interface name (1..15
/// characters, no blank, '#', '(' or ')'): check options before opening outputs.
void validateCandumpInterfaceName(const std::string& name);

/// Writes a candump log to a file or a stream.
class CandumpWriter {
 public:
  /// Creates (truncates) the file. If that fails, throws RunFailure naming it
  /// and the errno text: a log file is an output of a run whose input was
  /// accepted (inside its open output folder), so that is a failed run (exit 1).
  CandumpWriter(const std::string& path, std::string interface);
  /// Writes to a caller-owned stream.
  CandumpWriter(std::ostream& os, std::string interface);
  ~CandumpWriter();
  CandumpWriter(const CandumpWriter&) = delete;
  CandumpWriter& operator=(const CandumpWriter&) = delete;

  /// Appends one line on the writer's interface.
  void write(std::uint64_t timestamp_us, const CanFrame& frame);
  /// Appends one line on another interface name.
  void write(std::uint64_t timestamp_us, const std::string& interface, const CanFrame& frame);
  /// Flushes; throws RunFailure "cannot write NAME: <errno text>" if the
  /// stream has failed (disk full, closed), like write().
  void flush();
  std::uint64_t linesWritten() const { return lines_; }

 private:
  [[noreturn]] void throwWriteFailure() const;
  std::unique_ptr<std::ofstream> file_;
  std::ostream* os_;
  std::string interface_;
  std::string name_;
  std::uint64_t lines_ = 0;
};

/// Reads a candump log line by line.
class CandumpReader {
 public:
  /// Opens the file; throws Error naming it if that fails.
  explicit CandumpReader(const std::string& path);
  /// Reads a caller-owned stream; @p source_name stands in for the file name in errors.
  CandumpReader(std::istream& is, std::string source_name);
  ~CandumpReader();
  CandumpReader(const CandumpReader&) = delete;
  CandumpReader& operator=(const CandumpReader&) = delete;

  /// The next frame line; false at the end of the input. Throws Error
  /// "file:line: ..." on a malformed line.
  bool next(CandumpRecord& record);
  /// Lines read so far (including skipped ones).
  int line() const { return line_; }
  /// Lines skipped because they do not start with '('.
  int skipped() const { return skipped_; }

 private:
  std::unique_ptr<std::ifstream> file_;
  std::istream* is_;
  std::string name_;
  int line_ = 0;
  int skipped_ = 0;
};

/// Reads a whole log file.
std::vector<CandumpRecord> readCandumpFile(const std::string& path);

}  // namespace locoman
