#pragma once
/// @file
/// Robustness campaigns (docs/campaigns.md): a campaign file names a mission,
/// the controllers to compare and axes over any `--set` path of the run (the
/// mission, its configs, the world, the sensor profile, the CAN faults); it
/// expands into runs, each one `locoman run` command line with its overrides
/// and its seed. Loaded through the one config loader (config_node.hpp):
/// every error is "file:line: key 'k': ...", exit 2.
///
/// Expansion (deterministic: the same file gives the same runs, bit for bit):
/// - points = the grid axes' cross product (the first axis varies slowest),
///   each repeated `samples` times; every point has a seed, from `seed.base`
///   and the point's index (splitmix64), shared by the controllers so that
///   they meet the same conditions (paired runs);
/// - a random axis draws its value at each point from the point's seed and
///   the axis's index (the project's own generator: no std:: distribution,
///   whose output differs between standard libraries);
/// - runs = points x controllers (the controller varies fastest); run i is
///   named r%05d and writes DIR/runs/<name>/.
/// Set-up time only: nothing here runs inside a cycle.

#include <cstdint>
#include <string>
#include <vector>

namespace locoman::campaign {

/// kSets: a grid axis whose values are labelled lists of overrides (several paths that move
/// together, e.g. a door's damping, spring and friction scaled by one factor); the results
/// column holds the label.
enum class AxisKind { kValues, kRange, kUniform, kNormal, kChoice, kSets };

struct Axis {
  std::string name;  ///< the results column (default: the path)
  std::string path;  ///< the `--set` path (empty for kSets: each value names its overrides)
  AxisKind kind = AxisKind::kValues;
  std::vector<std::string> values;  ///< kValues / kChoice: YAML texts, as written; kSets: the labels
  std::vector<std::vector<std::string>> sets;  ///< kSets: each label's overrides (PATH=VALUE), maybe none
  double lo = 0.0, hi = 0.0, step = 0.0;  ///< kRange, kUniform (lo, hi)
  double mean = 0.0, stddev = 0.0;        ///< kNormal
  bool clipped = false;                   ///< kNormal: clipped to [lo, hi]
  bool random() const { return kind == AxisKind::kUniform || kind == AxisKind::kNormal || kind == AxisKind::kChoice; }
  /// The grid values of a kValues / kRange axis, as the texts given to --set (kSets: the labels).
  std::vector<std::string> gridValues() const;
  /// The overrides (PATH=VALUE) that value `value` of this axis gives a run.
  std::vector<std::string> overrides(const std::string& value) const;
};

struct Campaign {
  std::string file;         ///< the campaign file's path
  std::string name;
  std::string description;
  std::string mission;      ///< the mission file (relative to the working folder, like every locoman path)
  std::vector<std::string> controllers;
  std::vector<std::string> set;  ///< `--set` overrides of every run (PATH=VALUE)
  std::vector<std::string> run_options;  ///< further options of every `locoman run`, e.g. [--max-seconds, 4]
  std::vector<Axis> axes;
  int samples = 1;               ///< repetitions of each grid point (each with its own seed)
  std::uint64_t base_seed = 1;
  std::vector<std::string> seed_paths;  ///< `--set` paths that receive each run's seed
  bool keep_all_outputs = false;  ///< false: a successful run keeps only its summary.json
};

/// Loads and validates a campaign file. Throws Error "file:line: key 'k': ...".
Campaign loadCampaign(const std::string& path);

/// One run of a campaign.
struct CampaignRun {
  std::size_t index = 0;
  std::string id;          ///< r00000, r00001, ...
  std::size_t point = 0;   ///< the point's index (shared by its controllers)
  std::string controller;
  std::uint64_t seed = 0;
  std::vector<std::string> axis_values;  ///< one text per axis, in the campaign's order
  std::string out_dir;     ///< DIR/runs/<id>
  std::vector<std::string> argv;  ///< the command, argv[0] the locoman binary
};

/// The campaign's runs writing under `out_dir`, run by `binary`.
std::vector<CampaignRun> expandCampaign(const Campaign& c, const std::string& binary, const std::string& out_dir);

/// The runs a campaign expands to, at most (a guard against a typo'd step).
constexpr std::size_t kMaxCampaignRuns = 1000000;

/// `word` quoted for a POSIX shell when it needs it (a plain word unchanged).
std::string shellQuote(const std::string& word);
/// The argv as one shell command line.
std::string commandLine(const std::vector<std::string>& argv);
/// DIR/jobs.txt: one command line per run, in run order.
std::string jobsText(const std::vector<CampaignRun>& runs);

/// The seed of point `point` of a campaign with base seed `base` (splitmix64 of both).
std::uint64_t pointSeed(std::uint64_t base, std::size_t point);
/// A uniform double in [0, 1) from `seed` and `stream` (splitmix64).
double unitDraw(std::uint64_t seed, std::uint64_t stream);

}  // namespace locoman::campaign
