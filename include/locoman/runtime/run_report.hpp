#pragma once
/// @file
/// The `--out DIR` contract shared by every simulation subcommand:
/// DIR/summary.json (ok, ticks, sim_time_s, state_hash, metrics) and
/// DIR/timeseries.csv (one row per `row_every_ticks`: time, base position,
/// Euler angles, leg joint positions, phase, body references, arm, gripper,
/// object, manipulation force, door; the unit in every header). An observer of the cycle loop;
/// it writes files only in write(), never inside a cycle.

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "locoman/core/json_writer.hpp"  // jsonString, the one JSON string writer
#include "locoman/runtime/controller.hpp"

namespace locoman {

class OutputDir;

/// Creates `dir` and its parents (like mkdir -p); throws Error on failure.
void makeDirectories(const std::string& dir);

class RunReport : public CycleObserver {
 public:
  RunReport(std::string scenario, std::uint64_t row_every_ticks, double tick_s);

  /// Preallocates rows for a run of `ticks` so recording never allocates.
  void reserve(std::uint64_t ticks);
  void onCycle(const CycleInput& in, const SimTruth& truth, const CycleOutput& out) override;

  void setOk(bool ok) { ok_ = ok; }
  /// How the run ended: summary.json's top-level "status" ("succeeded",
  /// "failed", "stopped", "max_seconds_reached", ...) and "reason", the
  /// specific why of a run that did not succeed (which phase, which limit,
  /// the measured value), null when empty. Unset: "succeeded" / "failed"
  /// from ok(); a run too short for its metrics window is "failed" with
  /// that reason whatever was set.
  void setStatus(std::string status, std::string reason = "") {
    status_ = std::move(status);
    reason_ = std::move(reason);
  }
  void setTicks(std::uint64_t ticks) { ticks_ = ticks; }
  std::uint64_t ticks() const { return ticks_; }
  double tickSeconds() const { return tick_s_; }
  void setStateHash(std::string hash) { state_hash_ = std::move(hash); }
  void setMetric(const std::string& name, double value) { metrics_[name] = value; }
  void setNote(const std::string& name, const std::string& text) { notes_[name] = text; }
  /// A top-level summary.json member with its JSON text as given (e.g. the mission's phases list).
  void setJson(const std::string& name, const std::string& json) { json_[name] = json; }
  /// The metrics cover ticks >= `from_tick`: a run that ends before it has
  /// no metrics to report, so it is not ok (note "ok" says why) whatever
  /// setOk said. Records metrics_from_s.
  void setMetricsWindow(std::uint64_t from_tick);
  /// setOk() and a non-empty metrics window (if one was set).
  bool ok() const;
  const std::map<std::string, double>& metrics() const { return metrics_; }

  /// Writes summary.json and timeseries.csv into the output folder and
  /// commits it (output_dir.hpp): close every other output stream first.
  void write(OutputDir& out) const;
  /// Creates `dir` if needed and writes summary.json and timeseries.csv,
  /// each via a partial file and a rename; throws RunFailure on I/O failure.
  void write(const std::string& dir) const;
  /// timeseries.csv text.
  std::string timeseriesCsv() const;
  /// summary.json text.
  std::string summaryJson() const;

 private:
  struct Row {
    double t_s;
    Vec3 p, rpy;
    LegJointArray q;
    int phase;
    double ref_z, ref_roll, ref_pitch;  ///< body references (MissionDiagnostics; 0 for other controllers)
    double arm_q, arm_q_target, arm_tau, arm_tau_ff;
    int gripper;
    Vec3 object;                        ///< the held (else the first) object's centre, world
    Vec3 fm;                            ///< manipulation force on the robot given to the MPC
    double door;
  };
  std::string scenario_;
  std::uint64_t row_every_ticks_;
  double tick_s_;
  std::vector<Row> rows_;
  bool ok_ = false;
  bool has_window_ = false;
  std::uint64_t window_from_tick_ = 0;
  std::uint64_t ticks_ = 0;
  std::string state_hash_;
  std::string status_, reason_;
  std::map<std::string, double> metrics_;
  std::map<std::string, std::string> notes_;
  std::map<std::string, std::string> json_;
};

}  // namespace locoman
