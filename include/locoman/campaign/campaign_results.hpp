#pragma once
/// @file
/// A campaign's results (docs/campaigns.md "Results"): each run's summary.json
/// read back (core/json_check.hpp), one results.csv row per run, success rates
/// with their Wilson score intervals, and report.md. Everything here depends
/// only on the runs' summaries, never on the engine, the number of jobs or the
/// host's clock (the summary's tick timing metrics are left out of results.csv),
/// so the same campaign file gives the same results.csv wherever it ran.

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "locoman/campaign/campaign.hpp"

namespace locoman::campaign {

/// A run's summary.json, as the campaign needs it.
struct RunResult {
  /// The output set is complete: summary.json parses, is not an output
  /// folder's failure marker ("failed": true) and the run was not stopped by
  /// a signal ("aborted": true). An incomplete run is run again on a resume.
  bool complete = false;
  std::string problem;  ///< why it is not complete
  bool success = false;
  std::string status, reason;
  std::string phase_reached;  ///< "INDEX:NAME" of the last phase that ran (or "-")
  std::string state_hash;
  std::vector<std::pair<std::string, std::string>> metrics;  ///< name, value text ("" for null)
};

/// Reads a run's summary.json text (empty: the file is missing).
RunResult readRunResult(const std::string& summary_json);

/// The summary metrics left out of results.csv: measured on the host's
/// clock (tick_compute_*, tick_cpu_*, realtime_overruns), not by the run.
bool hostTimingMetric(const std::string& name);

/// The 95 % Wilson score interval of `successes` out of `n` (n = 0: [0, 1]).
std::pair<double, double> wilsonInterval(std::size_t successes, std::size_t n, double z = 1.959963984540054);

/// DIR/results.csv: a header, then one row per run in run order: run, point,
/// controller, each axis (by name), seed, success, status, reason,
/// failure_class, phase_reached, state_hash, then every metric any run reported (sorted by
/// name; empty where a run has none or it is null).
std::string resultsCsv(const Campaign& c, const std::vector<CampaignRun>& runs, const std::vector<RunResult>& results);

/// What report.md says about how the campaign ran (not part of results.csv).
struct ReportContext {
  std::string engine;
  int jobs = 1;
  std::string host;
  double wall_s = 0.0;           ///< the campaign's wall time, this invocation
  std::size_t runs_this_time = 0;  ///< runs started by this invocation (the rest were complete)
  std::vector<std::string> plots;  ///< PNG files written next to report.md (their names)
  std::string plots_problem;       ///< why there are no plots ("" when there are)
};

/// DIR/report.md: success rate per controller (with its interval), along
/// each axis, the failure reasons, and every failed run's exact re-run
/// command and the path of its run log.
std::string reportMarkdown(const Campaign& c, const std::vector<CampaignRun>& runs, const std::vector<RunResult>& results,
                           const ReportContext& ctx);

/// A failure reason without its run-specific numbers (times, values), to
/// group failures into classes: "phase 3 'lift' (lift) failed: fall_pitch".
std::string failureClass(const RunResult& r);

}  // namespace locoman::campaign
