// Campaign files: loading, validation and expansion into runs (campaign.hpp).

#include <cmath>
#include <cstdio>
#include <set>

#include "locoman/campaign/campaign.hpp"
#include "locoman/config/config_node.hpp"
#include "locoman/core/error.hpp"

namespace locoman::campaign {
namespace {

// The controllers `locoman run --controller` knows (mission.hpp MissionVariant).
const std::vector<std::string> kControllers = {"locomanip", "baseline", "fixed_force"};

// The run options a campaign sets itself: a campaign's run_options may not repeat them.
const std::vector<std::string> kOwnRunOptions = {"--controller", "--out", "--set"};

// Grid points at most per range axis: a step far too small for its range is a typo.
constexpr double kMaxRangeValues = 100000.0;

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// A number as the text given to --set: 9 significant digits ("0.75", "3", "-0.123456789").
std::string numberText(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

/// A drawn number: 6 significant digits, so a run's command line stays short
/// and its value is exactly the one the run read.
std::string drawText(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", v);
  std::string s = b;
  return s == "-0" ? "0" : s;
}

std::vector<std::string> scalarList(const ConfigNode& n, const std::string& key, bool allow_empty = false) {
  const ConfigNode list = n.child(key);
  if (!list.isSequence()) n.fail(key, "expected a list");
  std::vector<std::string> out;
  for (const ConfigNode& e : list.elements()) out.push_back(e.asString());
  if (out.empty() && !allow_empty) n.fail(key, "expected at least one value");
  return out;
}

/// A kSets axis: `name` and `sets: [{label: L, set: [PATH=VALUE, ...]}, ...]` (no `path`).
Axis loadSetsAxis(const ConfigNode& a) {
  Axis x;
  x.kind = AxisKind::kSets;
  x.name = a.getString("name");
  const ConfigNode list = a.child("sets");
  if (!list.isSequence() || list.elements().empty()) a.fail("sets", "expected a list of {label: L, set: [PATH=VALUE, ...]}");
  std::set<std::string> labels;
  for (const ConfigNode& e : list.elements()) {
    if (!e.isMap()) e.fail("", "expected {label: L, set: [PATH=VALUE, ...]}");
    const std::string label = e.getString("label");
    if (!labels.insert(label).second) e.fail("label", "'" + label + "' labels another value of this axis too");
    std::vector<std::string> set = scalarList(e, "set", true);
    try {
      parseConfigOverrides(set);
    } catch (const Error& err) {
      e.fail("set", err.what());
    }
    e.finish();
    x.values.push_back(label);
    x.sets.push_back(std::move(set));
  }
  return x;
}

Axis loadAxis(const ConfigNode& a) {
  if (a.has("sets")) return loadSetsAxis(a);
  Axis x;
  x.path = a.getString("path");
  try {
    parseConfigOverride(x.path + "=0");
  } catch (const Error& e) {
    a.fail("path", std::string("not a --set path: ") + e.what());
  }
  x.name = a.getString("name", x.path);
  int kinds = 0;
  for (const char* k : {"values", "range", "uniform", "normal", "choice"}) kinds += a.has(k) ? 1 : 0;
  if (kinds != 1) a.fail("", "expected exactly one of values, range (with step), uniform, normal, choice, sets");
  if (a.has("values")) {
    x.kind = AxisKind::kValues;
    x.values = scalarList(a, "values");
  } else if (a.has("choice")) {
    x.kind = AxisKind::kChoice;
    x.values = scalarList(a, "choice");
  } else if (a.has("range")) {
    x.kind = AxisKind::kRange;
    const std::vector<double> r = a.getDoubleList("range", 2, -1e12, 1e12);
    x.lo = r[0];
    x.hi = r[1];
    if (x.hi < x.lo) a.fail("range", "expected [low, high] with low <= high");
    x.step = a.getDouble("step", 1e-12, 1e12);
    if ((x.hi - x.lo) / x.step > kMaxRangeValues)
      a.fail("step", "gives more than " + numberText(kMaxRangeValues) + " values over the range");
  } else if (a.has("uniform")) {
    x.kind = AxisKind::kUniform;
    const std::vector<double> r = a.getDoubleList("uniform", 2, -1e12, 1e12);
    x.lo = r[0];
    x.hi = r[1];
    if (x.hi < x.lo) a.fail("uniform", "expected [low, high] with low <= high");
  } else {
    x.kind = AxisKind::kNormal;
    const ConfigNode n = a.child("normal");
    if (!n.isMap()) a.fail("normal", "expected {mean: M, stddev: S} (optionally min, max)");
    x.mean = n.getDouble("mean", -1e12, 1e12);
    x.stddev = n.getDouble("stddev", 0.0, 1e12);
    x.clipped = n.has("min") || n.has("max");
    x.lo = n.getDouble("min", -1e12, 1e12, -1e12);
    x.hi = n.getDouble("max", -1e12, 1e12, 1e12);
    if (x.hi < x.lo) n.fail("max", "below min");
  }
  return x;
}

}  // namespace

std::vector<std::string> Axis::overrides(const std::string& value) const {
  if (kind != AxisKind::kSets) return {path + "=" + value};
  for (std::size_t i = 0; i < values.size(); ++i)
    if (values[i] == value) return sets[i];
  return {};
}

std::vector<std::string> Axis::gridValues() const {
  if (kind == AxisKind::kValues || kind == AxisKind::kSets) return values;
  std::vector<std::string> out;
  if (kind != AxisKind::kRange) return out;
  // lo + k step (not summed, so no drift), up to hi with a relative tolerance.
  const double n = std::floor((hi - lo) / step + 1e-9);
  for (double k = 0; k <= n; k += 1.0) out.push_back(numberText(lo + k * step));
  return out;
}

std::uint64_t pointSeed(std::uint64_t base, std::size_t point) {
  // 31 bits: a seed any config accepts (world.solver.seed is an int of [0, 2^31 - 1]).
  return splitmix64(splitmix64(base) ^ static_cast<std::uint64_t>(point)) >> 33;
}

double unitDraw(std::uint64_t seed, std::uint64_t stream) {
  return static_cast<double>(splitmix64(splitmix64(seed) + stream) >> 11) * 0x1.0p-53;
}

Campaign loadCampaign(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  if (!root.isMap()) root.fail("", "expected a mapping (docs/campaigns.md)");
  Campaign c;
  c.file = path;
  c.name = root.getString("name");
  c.description = root.getString("description", "");
  c.mission = root.getString("mission");
  c.controllers = scalarList(root, "controllers");
  {
    std::set<std::string> seen;
    for (const std::string& k : c.controllers) {
      bool known = false;
      for (const std::string& a : kControllers) known = known || a == k;
      if (!known) root.fail("controllers", "'" + k + "' is not one of: locomanip, baseline, fixed_force");
      if (!seen.insert(k).second) root.fail("controllers", "'" + k + "' is given twice");
    }
  }
  if (root.has("set")) {
    c.set = scalarList(root, "set", true);
    try {
      parseConfigOverrides(c.set);
    } catch (const Error& e) {
      root.fail("set", e.what());
    }
  }
  if (root.has("run_options")) {
    c.run_options = scalarList(root, "run_options", true);
    for (const std::string& o : c.run_options)
      for (const std::string& own : kOwnRunOptions)
        if (o == own || o.rfind(own + "=", 0) == 0)
          root.fail("run_options", o + " is set by the campaign itself (controllers, axes, set)");
  }
  std::set<std::string> paths;
  for (const std::string& s : c.set) paths.insert(parseConfigOverride(s).path);
  if (root.has("axes")) {
    const ConfigNode axes = root.child("axes");
    if (!axes.isSequence()) root.fail("axes", "expected a list of axes");
    std::set<std::string> names;
    for (const ConfigNode& a : axes.elements()) {
      if (!a.isMap()) a.fail("", "expected an axis: {path: P, values | range + step | uniform | normal | choice} or {name: N, sets}");
      Axis x = loadAxis(a);
      if (x.kind == AxisKind::kSets) {
        // Each path of the axis (in any of its values) is the axis's own: no other axis or set: may set it.
        std::set<std::string> own;
        for (const std::vector<std::string>& set : x.sets)
          for (const std::string& s : set) own.insert(parseConfigOverride(s).path);
        for (const std::string& p : own)
          if (!paths.insert(p).second) a.fail("sets", "'" + p + "' is already set by another axis or by set:");
      } else if (!paths.insert(x.path).second) {
        a.fail("path", "'" + x.path + "' is already set by another axis or by set:");
      }
      if (!names.insert(x.name).second) a.fail("name", "'" + x.name + "' names another axis too");
      c.axes.push_back(std::move(x));
    }
  }
  bool any_random = false;
  for (const Axis& x : c.axes) any_random = any_random || x.random();
  c.samples = root.getInt("samples", 1, 1000000, 1);
  if (any_random && !root.has("samples")) root.fail("samples", "missing required key (the campaign has random axes)");
  if (root.has("seed")) {
    const ConfigNode s = root.child("seed");
    if (!s.isMap()) root.fail("seed", "expected {base: N, paths: [PATH, ...]}");
    c.base_seed = static_cast<std::uint64_t>(s.getInt("base", 0, 2147483647));
    if (s.has("paths")) c.seed_paths = scalarList(s, "paths", true);
    for (const std::string& p : c.seed_paths) {
      try {
        parseConfigOverride(p + "=0");
      } catch (const Error& e) {
        s.fail("paths", std::string("not a --set path: ") + e.what());
      }
      if (!paths.insert(p).second) s.fail("paths", "'" + p + "' is already set by an axis or by set:");
    }
  } else if (any_random) {
    root.fail("seed", "missing required key (the campaign has random axes: give seed.base)");
  }
  c.keep_all_outputs = root.has("keep") && root.getEnum("keep", {"failures", "all"}) == "all";
  root.finish();
  std::size_t runs = static_cast<std::size_t>(c.samples) * c.controllers.size();
  for (const Axis& x : c.axes)
    if (!x.random()) {
      runs *= x.gridValues().size();
      if (runs > kMaxCampaignRuns) break;
    }
  if (runs > kMaxCampaignRuns)
    throw Error(path + ": the campaign expands to more than " + std::to_string(kMaxCampaignRuns) + " runs");
  return c;
}

std::string shellQuote(const std::string& w) {
  bool plain = !w.empty();
  for (char ch : w) {
    const bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
                    std::string("-_./=,:+@%").find(ch) != std::string::npos;
    plain = plain && ok;
  }
  if (plain) return w;
  std::string q = "'";
  for (char ch : w) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return q + "'";
}

std::string commandLine(const std::vector<std::string>& argv) {
  std::string s;
  for (const std::string& a : argv) s += (s.empty() ? "" : " ") + shellQuote(a);
  return s;
}

std::string jobsText(const std::vector<CampaignRun>& runs) {
  std::string s;
  for (const CampaignRun& r : runs) s += commandLine(r.argv) + "\n";
  return s;
}

std::vector<CampaignRun> expandCampaign(const Campaign& c, const std::string& binary, const std::string& out_dir) {
  // The grid's points: the cross product of the grid axes, the first varying slowest.
  std::vector<std::vector<std::string>> grid;  // per axis (empty for a random axis)
  std::size_t grid_points = 1;
  for (const Axis& x : c.axes) {
    grid.push_back(x.gridValues());
    if (!x.random()) grid_points *= grid.back().size();
  }
  std::vector<CampaignRun> runs;
  const std::size_t points = grid_points * static_cast<std::size_t>(c.samples);
  runs.reserve(points * c.controllers.size());
  for (std::size_t p = 0; p < points; ++p) {
    const std::uint64_t seed = pointSeed(c.base_seed, p);
    std::vector<std::string> values(c.axes.size());
    std::size_t rest = p / static_cast<std::size_t>(c.samples);
    for (std::size_t a = c.axes.size(); a-- > 0;) {
      const Axis& x = c.axes[a];
      if (x.random()) continue;
      values[a] = grid[a][rest % grid[a].size()];
      rest /= grid[a].size();
    }
    for (std::size_t a = 0; a < c.axes.size(); ++a) {
      const Axis& x = c.axes[a];
      const double u = unitDraw(seed, 2 * a);
      if (x.kind == AxisKind::kUniform) {
        values[a] = drawText(x.lo + (x.hi - x.lo) * u);
      } else if (x.kind == AxisKind::kChoice) {
        values[a] = x.values[std::min(x.values.size() - 1, static_cast<std::size_t>(u * static_cast<double>(x.values.size())))];
      } else if (x.kind == AxisKind::kNormal) {
        // Box-Muller from two draws of the point's seed (u in [0, 1): 1 - u in (0, 1]).
        const double u2 = unitDraw(seed, 2 * a + 1);
        const double z = std::sqrt(-2.0 * std::log(1.0 - u)) * std::cos(2.0 * M_PI * u2);
        values[a] = drawText(std::min(x.hi, std::max(x.lo, x.mean + x.stddev * z)));
      }
    }
    for (const std::string& controller : c.controllers) {
      CampaignRun r;
      r.index = runs.size();
      char id[24];
      std::snprintf(id, sizeof id, "r%05zu", r.index);
      r.id = id;
      r.point = p;
      r.controller = controller;
      r.seed = seed;
      r.axis_values = values;
      r.out_dir = out_dir + "/runs/" + r.id;
      r.argv = {binary, "run", c.mission, "--controller", controller};
      for (const std::string& s : c.set) r.argv.insert(r.argv.end(), {"--set", s});
      for (std::size_t a = 0; a < c.axes.size(); ++a)
        for (const std::string& o : c.axes[a].overrides(values[a])) r.argv.insert(r.argv.end(), {"--set", o});
      for (const std::string& sp : c.seed_paths) r.argv.insert(r.argv.end(), {"--set", sp + "=" + std::to_string(seed)});
      r.argv.insert(r.argv.end(), c.run_options.begin(), c.run_options.end());
      r.argv.insert(r.argv.end(), {"--out", r.out_dir});
      runs.push_back(std::move(r));
    }
  }
  return runs;
}

}  // namespace locoman::campaign
