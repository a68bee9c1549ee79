// A campaign's results: summaries read back, results.csv, report.md (campaign_results.hpp).

#include "locoman/campaign/campaign_results.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "locoman/core/json_check.hpp"

namespace locoman::campaign {
namespace {

std::string num(double v, const char* f = "%.9g") {
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

/// A CSV field: quoted when it holds a comma, a quote or a line break (RFC 4180).
std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

/// A table cell of report.md: no '|' or line break.
std::string cell(std::string s) {
  for (char& ch : s)
    if (ch == '|' || ch == '\n' || ch == '\r') ch = ' ';
  return s;
}

std::string text(const JsonOutline* v) {
  if (!v) return "";
  switch (v->kind) {
    case JsonOutline::Kind::kString: return v->text;
    case JsonOutline::Kind::kNumber: return num(v->number);
    case JsonOutline::Kind::kBool: return v->boolean ? "true" : "false";
    default: return "";
  }
}

bool isTrue(const JsonOutline* v) { return v && v->kind == JsonOutline::Kind::kBool && v->boolean; }

std::string rate(std::size_t k, std::size_t n) {
  if (n == 0) return "-";
  const auto ci = wilsonInterval(k, n);
  return num(100.0 * static_cast<double>(k) / static_cast<double>(n), "%.1f") + " % [" + num(100.0 * ci.first, "%.1f") +
         ", " + num(100.0 * ci.second, "%.1f") + "] (" + std::to_string(k) + "/" + std::to_string(n) + ")";
}

/// The axis's values in the order the runs first met them (numbers sorted when all are numbers).
std::vector<std::string> axisLevels(const std::vector<CampaignRun>& runs, std::size_t a) {
  std::vector<std::string> levels;
  std::set<std::string> seen;
  for (const CampaignRun& r : runs)
    if (seen.insert(r.axis_values[a]).second) levels.push_back(r.axis_values[a]);
  bool numeric = true;
  for (const std::string& l : levels) {
    char* end = nullptr;
    std::strtod(l.c_str(), &end);
    numeric = numeric && end && *end == '\0' && !l.empty();
  }
  if (numeric)
    std::stable_sort(levels.begin(), levels.end(),
                     [](const std::string& x, const std::string& y) { return std::strtod(x.c_str(), nullptr) < std::strtod(y.c_str(), nullptr); });
  return levels;
}

}  // namespace

bool hostTimingMetric(const std::string& name) {
  return name.rfind("tick_compute_", 0) == 0 || name.rfind("tick_cpu_", 0) == 0 || name == "realtime_overruns";
}

RunResult readRunResult(const std::string& summary_json) {
  RunResult r;
  if (summary_json.empty()) {
    r.problem = "no summary.json";
    return r;
  }
  JsonOutline o;
  // Depth 2 keeps the top level's members and "metrics"' values; "phases" is read below.
  const std::string err = parseJsonOutline(summary_json, 2, o);
  if (!err.empty() || o.kind != JsonOutline::Kind::kObject) {
    r.problem = "summary.json does not parse: " + (err.empty() ? std::string("not an object") : err);
    return r;
  }
  if (isTrue(o.find("failed"))) {
    r.problem = "the run's output folder is marked failed: " + text(o.find("reason"));
    return r;
  }
  if (isTrue(o.find("aborted"))) {
    r.problem = "the run was stopped by a signal";
    return r;
  }
  r.complete = true;
  r.success = isTrue(o.find("success"));
  r.status = text(o.find("status"));
  r.reason = text(o.find("reason"));
  r.state_hash = text(o.find("state_hash"));
  if (const JsonOutline* m = o.find("metrics"))
    for (const auto& kv : m->members)
      if (!hostTimingMetric(kv.first)) r.metrics.emplace_back(kv.first, text(&kv.second));
  // The phase reached: arrays are not kept by the outline, so the phases are
  // read from the text: the last "outcome" that is not "not_run".
  r.phase_reached = "-";
  const std::size_t ph = summary_json.find("\"phases\": [");
  if (ph != std::string::npos) {
    int index = 0;
    std::size_t pos = ph;
    while (true) {
      const std::size_t name_at = summary_json.find("{\"name\": ", pos);
      if (name_at == std::string::npos) break;
      const std::size_t outcome_at = summary_json.find("\"outcome\": \"", name_at);
      if (outcome_at == std::string::npos) break;
      const std::size_t end = summary_json.find('"', outcome_at + 12);
      const std::string outcome = summary_json.substr(outcome_at + 12, end - outcome_at - 12);
      const std::size_t n0 = name_at + 10, n1 = summary_json.find('"', n0);
      if (outcome != "not_run") r.phase_reached = std::to_string(index) + ":" + summary_json.substr(n0, n1 - n0);
      pos = end;
      ++index;
    }
  }
  return r;
}

std::pair<double, double> wilsonInterval(std::size_t successes, std::size_t n, double z) {
  if (n == 0) return {0.0, 1.0};
  const double nn = static_cast<double>(n), p = static_cast<double>(successes) / nn, z2 = z * z;
  const double centre = (p + z2 / (2 * nn)) / (1 + z2 / nn);
  const double half = z / (1 + z2 / nn) * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn));
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

std::string failureClass(const RunResult& r) {
  if (r.success) return "";
  auto token = [](const std::string& s, std::size_t from) {
    const std::size_t e = s.find_first_of(":;", from);
    return s.substr(from, e == std::string::npos ? std::string::npos : e - from);
  };
  if (r.status == "failed") {
    // "phase 3 'lift' (lift) failed at t=12.345 s in sub-phase x: fall_pitch: ..."
    const std::size_t f = r.reason.find(" failed");
    const std::size_t colon = r.reason.find(": ", f == std::string::npos ? 0 : f);
    if (f != std::string::npos && colon != std::string::npos)
      return r.reason.substr(0, f) + " failed: " + token(r.reason, colon + 2);
  }
  if (r.status == "fell_after_mission") {
    const std::size_t s = r.reason.find("succeeded: ");
    return "fell_after_mission" + (s == std::string::npos ? std::string() : ": " + token(r.reason, s + 11));
  }
  return r.status + " in phase " + r.phase_reached;
}

std::string resultsCsv(const Campaign& c, const std::vector<CampaignRun>& runs, const std::vector<RunResult>& results) {
  std::set<std::string> names;
  for (const RunResult& r : results)
    for (const auto& m : r.metrics) names.insert(m.first);
  std::string s = "run,point,controller";
  for (const Axis& a : c.axes) s += "," + csvField(a.name);
  s += ",seed,success,status,reason,failure_class,phase_reached,state_hash";
  for (const std::string& n : names) s += "," + csvField(n);
  s += "\n";
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const CampaignRun& run = runs[i];
    const RunResult& r = results[i];
    s += run.id + "," + std::to_string(run.point) + "," + run.controller;
    for (const std::string& v : run.axis_values) s += "," + csvField(v);
    s += "," + std::to_string(run.seed) + "," + (r.success ? "1" : "0") + "," + csvField(r.status) + "," +
         csvField(r.reason) + "," + csvField(failureClass(r)) + "," + csvField(r.phase_reached) + "," + r.state_hash;
    std::map<std::string, std::string> m(r.metrics.begin(), r.metrics.end());
    for (const std::string& n : names) {
      const auto it = m.find(n);
      s += "," + (it == m.end() ? std::string() : csvField(it->second));
    }
    s += "\n";
  }
  return s;
}

std::string reportMarkdown(const Campaign& c, const std::vector<CampaignRun>& runs, const std::vector<RunResult>& results,
                           const ReportContext& ctx) {
  std::ostringstream s;
  s << "# Campaign " << c.name << "\n\n";
  if (!c.description.empty()) s << c.description << "\n\n";
  s << "- campaign file: `" << c.file << "`, mission `" << c.mission << "`, base seed " << c.base_seed << "\n";
  s << "- " << runs.size() << " runs (" << (runs.empty() ? 0 : runs.back().point + 1) << " points x "
    << c.controllers.size() << " controllers); this invocation ran " << ctx.runs_this_time << " of them, engine "
    << ctx.engine << ", " << ctx.jobs << " at a time, on " << ctx.host << ", in " << num(ctx.wall_s, "%.1f") << " s\n";
  s << "- every row: `results.csv`; success rates with their 95 % Wilson score interval\n\n";

  s << "## Success rate per controller\n\n| controller | success |\n|---|---|\n";
  for (const std::string& ctl : c.controllers) {
    std::size_t k = 0, n = 0;
    for (std::size_t i = 0; i < runs.size(); ++i)
      if (runs[i].controller == ctl) {
        ++n;
        k += results[i].success ? 1 : 0;
      }
    s << "| " << ctl << " | " << rate(k, n) << " |\n";
  }
  s << "\n";
  for (std::size_t a = 0; a < c.axes.size(); ++a) {
    const Axis& axis = c.axes[a];
    const std::string where = axis.kind == AxisKind::kSets ? " (labelled override sets)"
                              : axis.name != axis.path   ? " (`" + axis.path + "`)"
                                                         : std::string();
    s << "## Along " << axis.name << where << "\n\n";
    if (axis.random()) {
      // A random axis: the runs in 5 bins of equal width between its extreme draws.
      s << "(random axis: binned)\n\n";
    }
    s << "| " << cell(axis.name);
    for (const std::string& ctl : c.controllers) s << " | " << ctl;
    s << " |\n|---";
    for (std::size_t k = 0; k < c.controllers.size(); ++k) s << "|---";
    s << "|\n";
    std::vector<std::string> levels;
    std::vector<std::pair<double, double>> bins;
    bool numeric_bins = false;
    if (axis.random() && axis.kind != AxisKind::kChoice) {
      double lo = 1e300, hi = -1e300;
      for (const CampaignRun& r : runs) {
        const double v = std::strtod(r.axis_values[a].c_str(), nullptr);
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      const int nb = 5;
      for (int b = 0; b < nb && !runs.empty(); ++b) {
        const double b0 = lo + (hi - lo) * b / nb, b1 = lo + (hi - lo) * (b + 1) / nb;
        bins.emplace_back(b0, b1);
        levels.push_back("[" + num(b0, "%.4g") + ", " + num(b1, "%.4g") + (b + 1 == nb ? "]" : ")"));
      }
      numeric_bins = true;
    } else {
      levels = axisLevels(runs, a);
    }
    for (std::size_t l = 0; l < levels.size(); ++l) {
      s << "| " << cell(levels[l]);
      for (const std::string& ctl : c.controllers) {
        std::size_t k = 0, n = 0;
        for (std::size_t i = 0; i < runs.size(); ++i) {
          if (runs[i].controller != ctl) continue;
          bool in = false;
          if (numeric_bins) {
            const double v = std::strtod(runs[i].axis_values[a].c_str(), nullptr);
            in = v >= bins[l].first && (v < bins[l].second || (l + 1 == levels.size() && v <= bins[l].second));
          } else {
            in = runs[i].axis_values[a] == levels[l];
          }
          if (!in) continue;
          ++n;
          k += results[i].success ? 1 : 0;
        }
        s << " | " << rate(k, n);
      }
      s << " |\n";
    }
    s << "\n";
  }
  if (!ctx.plots.empty()) {
    s << "## Plots\n\n";
    for (const std::string& p : ctx.plots) s << "![" << p << "](" << p << ")\n\n";
  } else {
    s << "## Plots\n\nnone: " << (ctx.plots_problem.empty() ? "nothing to plot" : ctx.plots_problem) << "\n\n";
  }
  // Failure classes, most frequent first (ties by name), per controller.
  std::map<std::string, std::map<std::string, std::size_t>> classes;
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (!results[i].success) ++classes[failureClass(results[i])][runs[i].controller];
  std::vector<std::pair<std::size_t, std::string>> order;
  for (const auto& kv : classes) {
    std::size_t n = 0;
    for (const auto& cn : kv.second) n += cn.second;
    order.emplace_back(n, kv.first);
  }
  std::stable_sort(order.begin(), order.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
  s << "## Failure reasons\n\n";
  if (order.empty()) s << "none: every run succeeded\n\n";
  else {
    s << "| failure class | runs";
    for (const std::string& ctl : c.controllers) s << " | " << ctl;
    s << " |\n|---|---";
    for (std::size_t k = 0; k < c.controllers.size(); ++k) s << "|---";
    s << "|\n";
    for (const auto& o : order) {
      s << "| " << cell(o.second) << " | " << o.first;
      for (const std::string& ctl : c.controllers) {
        const auto it = classes[o.second].find(ctl);
        s << " | " << (it == classes[o.second].end() ? 0 : it->second);
      }
      s << " |\n";
    }
    s << "\n";
  }
  s << "## Failed runs: re-run commands\n\n";
  s << "Each command re-runs the run bit for bit (same overrides, same seed); `locoman diff` of its run.lmlog\n"
       "against the one kept here finds no differing cycle.\n\n";
  std::size_t failed = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (results[i].success) continue;
    ++failed;
    const CampaignRun& r = runs[i];
    s << "### " << r.id << " (" << r.controller << ", seed " << r.seed << ")\n\n";
    s << cell(results[i].reason.empty() ? results[i].status : results[i].reason) << "\n\n";
    s << "- run log: `" << r.out_dir << "/run.lmlog`\n";
    std::vector<std::string> argv = r.argv;
    argv.back() = r.out_dir + "-rerun";
    s << "- re-run: `" << commandLine(argv) << "`\n\n";
  }
  if (failed == 0) s << "none\n";
  return s.str();
}

}  // namespace locoman::campaign
