#pragma once
/// @file
/// The one writer of every command's outputs (docs/cli.md "Outputs"), so no
/// output destroys an input and no output lies:
/// - OutputDir, a run's output folder (`--out DIR`):
///   - the path is validated first (not empty, not the filesystem root even
///     through a symlink, not an existing non-folder);
///   - no output (final or partial) may be one of the command's inputs (same
///     device and inode: also a symlink or a hard link to it); the command
///     reads and validates its inputs before it opens the folder;
///   - DIR/.lock is locked (flock, non-blocking) for the folder's lifetime: a
///     second run into the same folder is refused instead of mixing files;
///   - opening removes every output a previous run left there (the names the
///     command declares, and their partial files), so nothing stale survives;
///   - every file is written as DIR/.NAME.partial and renamed to DIR/NAME by
///     commit(), summary.json last: a summary.json next to the files means the
///     set is complete and current;
///   - a run that does not reach commit() (an error, an exception, a write
///     failure) leaves only DIR/summary.json = {"ok": false, "failed": true, ...}.
/// - AtomicFile, one output file (`export --csv FILE`, `view --out FILE`):
///   written to FILE.partial and renamed onto FILE by commit(); a failure
///   removes the partial file and leaves FILE as it was.
/// Write failures (a full disk, an I/O error) are RunFailure (exit 1) naming
/// the path and the errno text; a path that cannot be an output is Error (exit 2).
/// Set-up and tear-down only; nothing here runs inside a cycle.

#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace locoman {

/// The outputs of a simulation command: summary.json, timeseries.csv, can.log,
/// view.json, run.lmlog (a command that writes fewer still removes stale ones).
const std::vector<std::string>& simulationOutputs();

/// Throws Error "<reason>" unless `dir` can be an output folder. The root
/// check is made on the resolved path (symlinks, `..`, /proc/self/root).
void validateOutputDir(const std::string& dir);

/// Throws Error "<label><output> is ...: refusing to overwrite it" if writing
/// `output` would overwrite one of `inputs`: the same device and inode (also
/// through a symlink or a hard link) or, when either does not exist, the same
/// resolved path. `label` prefixes the message (e.g. "--csv ").
void refuseInputPaths(const std::string& label, const std::string& output, const std::vector<std::string>& inputs);

/// Writes `text` to `path` via `path`.partial + rename (an AtomicFile). Throws
/// RunFailure on a write failure, Error for a path that cannot be an output.
void writeFileAtomically(const std::string& path, const std::string& text);

/// Writes `text` to `path` (created or truncated). On failure removes `path`
/// and throws RunFailure "cannot write PATH: <errno text>". For partial files.
void writeOutputFile(const std::string& path, const std::string& text);

/// Messages OutputDir could not print while an exception was on its way to
/// the command's handler (so the primary error is printed first). Taken once.
std::vector<std::string> takeDeferredOutputMessages();

/// One output file written atomically: stream() writes FILE.partial (next to
/// the file a symlink FILE points to: the link stays), commit() renames it
/// onto FILE. Not committed (an error, an exception): the partial file is
/// removed and FILE is left as it was. An existing FILE that is not a regular
/// file (a terminal, a pipe, /dev/null: `--csv /dev/stdout`) is written
/// directly, as a stream cannot be replaced.
class AtomicFile {
 public:
  /// Validates `path` (not empty, not a folder, not one of `inputs`, see
  /// refuseInputPaths with `label`) and creates the partial file. Throws Error
  /// for a bad path (no such folder, read-only, an input), RunFailure when the
  /// disk is full.
  AtomicFile(std::string path, const std::vector<std::string>& inputs = {}, const std::string& label = "");
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  /// Where the content goes; a write failure is kept and reported by commit().
  std::ostream& stream();
  /// Flushes, closes and renames; throws RunFailure "cannot write ...: <errno
  /// text>" (the partial file removed) on any failure.
  void commit();
  /// The failure a write already met ("" if none): "cannot write PATH: <errno text> ...".
  std::string error() const;
  const std::string& path() const { return path_; }

 private:
  class Buffer;
  void discard() noexcept;
  std::string failure(const std::string& what, int error) const;
  std::string path_;     ///< as the user gave it
  std::string target_;   ///< the file renamed onto (symlinks resolved)
  std::string partial_;  ///< target_ + ".partial"; empty when writing a stream directly
  int fd_ = -1;
  std::unique_ptr<Buffer> buffer_;
  std::unique_ptr<std::ostream> stream_;
  bool committed_ = false;
};

class OutputDir {
 public:
  /// Validates `dir`, refuses outputs that are one of `inputs` (the files the
  /// command read: give them all; see refuseInputPaths), creates `dir` (like
  /// mkdir -p), locks DIR/.lock and removes the files `names` (and their
  /// partial files) of a previous run. Throws Error for a bad path, an input
  /// among the outputs, a folder in use by another run, or one that cannot be
  /// created or cleaned.
  OutputDir(std::string dir, std::vector<std::string> names, const std::vector<std::string>& inputs = {});
  /// Not committed and not failed: fail("the run stopped before ..."); then unlocks.
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  const std::string& dir() const { return dir_; }
  /// DIR/NAME.
  std::string finalPath(const std::string& name) const;
  /// DIR/.NAME.partial: where a stream written during the run goes (e.g. the
  /// CAN log); commit() renames it. `name` must be one of the declared names.
  std::string partialPath(const std::string& name) const;
  /// Writes DIR/.NAME.partial now; renamed with the rest by commit(). Throws RunFailure.
  void write(const std::string& name, const std::string& text);
  /// Renames every partial file present to its final name, summary.json
  /// last. Close or flush streams writing partial files before. Throws RunFailure.
  void commit();
  /// Removes every output and partial file and writes summary.json with
  /// ok false and `reason`. Never throws (a failure to write is reported on
  /// stderr, after the command's own error when an exception is in flight).
  void fail(const std::string& reason) noexcept;
  bool committed() const { return committed_; }

  /// DIR/.lock: held (flock) while the folder is open; the file stays.
  static constexpr const char* kLockName = ".lock";

 private:
  void check(const std::string& name) const;
  void lock();
  std::string dir_;
  std::vector<std::string> names_;
  int lock_fd_ = -1;
  bool committed_ = false;
  bool failed_ = false;
};

}  // namespace locoman
