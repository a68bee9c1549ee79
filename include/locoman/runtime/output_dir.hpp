#pragma once
/// @file
/// The one writer of a run's output folder (`--out DIR`), so outputs never
/// lie:
/// - the path is validated first (not empty, not the filesystem root, not an
///   existing non-folder);
/// - opening removes every output a previous run left there (the names the
///   command declares, and their partial files), so nothing stale survives;
/// - every file is written as DIR/.NAME.partial and renamed to DIR/NAME by
///   commit(), summary.json last: a summary.json next to the files means the
///   set is complete and current;
/// - a run that does not reach commit() (an error, an exception) leaves only
///   DIR/summary.json = {"ok": false, "failed": true, "error": ...}.
/// Set-up and tear-down only; nothing here runs inside a cycle.

#include <string>
#include <vector>

namespace locoman {

/// The outputs of a simulation command: summary.json, timeseries.csv, can.log,
/// view.json, run.lmlog (a command that writes fewer still removes stale ones).
const std::vector<std::string>& simulationOutputs();

/// Throws Error "<reason>" unless `dir` can be an output folder.
void validateOutputDir(const std::string& dir);

/// Writes `text` to `path` via `path`.partial + rename; throws RunFailure.
void writeFileAtomically(const std::string& path, const std::string& text);

class OutputDir {
 public:
  /// Validates and creates `dir` (like mkdir -p) and removes the files
  /// `names` (and their partial files) of a previous run. Throws Error for a
  /// bad path or a folder that cannot be created or cleaned.
  OutputDir(std::string dir, std::vector<std::string> names);
  /// Not committed and not failed: fail("the run stopped before ...").
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  const std::string& dir() const { return dir_; }
  /// DIR/NAME.
  std::string finalPath(const std::string& name) const;
  /// DIR/.NAME.partial: where a stream written during the run goes (e.g. the
  /// CAN log); commit() renames it. `name` must be one of the declared names.
  std::string partialPath(const std::string& name) const;
  /// Writes DIR/.NAME.partial now; renamed with the rest by commit().
  void write(const std::string& name, const std::string& text);
  /// Renames every partial file present to its final name, summary.json
  /// last. Close or flush streams writing partial files before. Throws RunFailure.
  void commit();
  /// Removes every output and partial file and writes summary.json with
  /// ok false and `reason`. Never throws (a failure to write is reported on stderr).
  void fail(const std::string& reason) noexcept;
  bool committed() const { return committed_; }

 private:
  void check(const std::string& name) const;
  std::string dir_;
  std::vector<std::string> names_;
  bool committed_ = false;
  bool failed_ = false;
};

}  // namespace locoman
