// locoman view: one self-contained HTML page (3D playback, plots, summary) from a run folder.
//
// The page is src/cli/viewer/viewer.{html,css,js}, embedded at build time; the
// JavaScript libraries (three.js r111 and its OrbitControls from the Debian
// package libjs-three) are read from --js-dir when the page is written. Every
// script, style and datum is inlined, and the page's Content-Security-Policy
// (default-src 'none') forbids any network request, so it opens offline from a
// file URL and can be mailed as one file.

#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>
#include <sys/stat.h>

#include "args.hpp"
#include "commands.hpp"
#include "locoman/core/error.hpp"
#include "locoman/core/json_check.hpp"
#include "locoman/core/json_writer.hpp"
#include "locoman/replay/debugger.hpp"
#include "locoman/replay/replay_session.hpp"
#include "locoman/runtime/output_dir.hpp"
#include "run_log_support.hpp"
#include "viewer_assets.hpp"

namespace locoman::cli {
namespace {

bool fileExists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

bool dirExists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}

std::string readFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error("cannot read " + path);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

template <std::size_t N>
std::string joined(const char* const (&chunks)[N]) {
  std::string s;
  for (const char* c : chunks) s += c;
  return s;
}

// Inline <script> text (the JavaScript libraries) must not close its element
// early: "</" becomes "<\/" (the same string inside a JS string literal). The
// JSON data is embedded with jsonForHtmlScript instead.
std::string scriptSafe(const std::string& text) {
  std::string o;
  o.reserve(text.size() + 16);
  for (std::size_t i = 0; i < text.size(); ++i) {
    o += text[i];
    if (text[i] == '<' && i + 1 < text.size() && text[i + 1] == '/') o += '\\';
  }
  return o;
}

// Replaces the placeholder `key` at or after `from` (placeholders are filled in
// document order, so inserted data is never searched); returns the position
// after the inserted text. A missing placeholder is a build defect.
std::size_t fill(std::string& page, std::size_t from, const std::string& key, const std::string& value) {
  const std::size_t at = page.find(key, from);
  if (at == std::string::npos) throw Error("internal: viewer.html has no placeholder " + key);
  page.replace(at, key.size(), value);
  return at + value.size();
}

// The outline of `path`'s text as JSON, or Error "PATH: WHAT" (a truncated or
// damaged file is bad input: nothing is written).
JsonOutline checkedJson(const std::string& path, const std::string& text, int keep_depth) {
  JsonOutline o;
  const std::string error = parseJsonOutline(text, keep_depth, o);
  if (!error.empty())
    throw Error(path + " is not valid JSON (truncated or damaged?): " + error + "; run the simulation again to rewrite it");
  if (o.kind != JsonOutline::Kind::kObject)
    throw Error(path + ": expected a JSON object, found " + jsonKindName(o.kind));
  return o;
}

// view.json beyond its syntax: what the page needs (docs/viewer.md) is there
// and consistent, so a page that cannot work is never written.
void checkViewData(const std::string& path, const JsonOutline& v) {
  auto need = [&](const char* key, JsonOutline::Kind kind) -> const JsonOutline& {
    const JsonOutline* m = v.find(key);
    if (!m) throw Error(path + ": missing member \"" + key + "\"");
    if (m->kind != kind)
      throw Error(path + ": member \"" + key + "\" must be " + jsonKindName(kind) + ", found " + jsonKindName(m->kind));
    return *m;
  };
  const JsonOutline& format = need("format", JsonOutline::Kind::kString);
  const JsonOutline& version = need("version", JsonOutline::Kind::kNumber);
  if (format.text != "locoman-view" || version.number != 1.0)
    throw Error(path + " is not a locoman view file of version 1 (format \"" + format.text + "\", version " +
                std::to_string(version.number) + ")");
  const double tick_s = need("tick_s", JsonOutline::Kind::kNumber).number;
  if (!(tick_s > 0.0)) throw Error(path + ": tick_s must be positive, found " + std::to_string(tick_s));
  const double samples = need("samples", JsonOutline::Kind::kNumber).number;
  if (!(samples >= 1.0) || samples != static_cast<double>(static_cast<std::size_t>(samples)))
    throw Error(path + ": samples must be a whole number >= 1, found " + std::to_string(samples));
  const auto n = static_cast<std::size_t>(samples);
  need("phase_names", JsonOutline::Kind::kArray);
  const JsonOutline& series = need("series", JsonOutline::Kind::kObject);
  for (const char* column : {"t_s", "tick", "phase", "base_p_m", "base_q_xyzw"})
    if (!series.find(column)) throw Error(path + ": series has no column \"" + column + "\"");
  for (const auto& [name, column] : series.members) {
    if (column.kind != JsonOutline::Kind::kArray)
      throw Error(path + ": series column \"" + name + "\" must be an array, found " + jsonKindName(column.kind));
    if (column.size == 0 || column.size % n != 0)
      throw Error(path + ": series column \"" + name + "\" has " + std::to_string(column.size) +
                  " values, not a multiple of the " + std::to_string(n) + " samples");
  }
  if (series.find("t_s")->size != n)
    throw Error(path + ": series column \"t_s\" has " + std::to_string(series.find("t_s")->size) + " values for " +
                std::to_string(n) + " samples");
}

std::string htmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<': o += "&lt;"; break;
      case '>': o += "&gt;"; break;
      case '&': o += "&amp;"; break;
      case '"': o += "&quot;"; break;
      default: o += c;
    }
  }
  return o;
}

// Series from the run's log for the page (`--series`, and for a mission the planner's published
// manipulation force, which view.json does not hold): each path's value at every cycle, from a
// replay (the debugger's paths: replay/debugger.hpp). "null" when the folder has no log.
std::string logSeriesJson(const std::string& run_dir, const std::vector<std::string>& chosen) {
  const std::string log_path = run_dir + "/run.lmlog";
  if (!fileExists(log_path)) {
    if (!chosen.empty()) throw Error("--series: " + log_path + " not found (the series come from the run log)");
    return "null";
  }
  const replay::RunLogReader log(log_path);
  if (log.empty()) {
    if (!chosen.empty()) throw Error("--series: " + log_path + " holds no readable cycle");
    return "null";
  }
  replay::ReplaySession s(log, controllerRegistry());
  std::ostringstream sink;
  replay::Debugger dbg(s, sink);
  std::vector<std::string> paths;
  if (log.header().controller == "mission")
    for (int k = 0; k < 3; ++k) {
      const std::string p = "state.pipeline.published.force_on_robot_n[0].xyz[" + std::to_string(k) + "]";
      if (!dbg.resolve(p).empty()) paths.push_back(p);
    }
  for (const std::string& c : chosen) {
    const std::string full = dbg.resolve(c);
    if (full.empty()) throw Error("--series: no field '" + replay::clipEcho(c) + "' (`locoman replay LOG --exec fields` lists them)");
    paths.push_back(full);
  }
  if (paths.empty()) return "null";
  std::vector<std::string> values(paths.size());
  std::uint64_t n = 0;
  while (s.step()) {
    for (std::size_t i = 0; i < paths.size(); ++i) {
      replay::FieldValue v;
      values[i] += (n ? "," : "") + (s.lookup(paths[i], v) ? jsonNumber(v.asDouble(), "%.7g") : std::string("null"));
    }
    ++n;
  }
  std::string json = "{\"first_tick\":" + std::to_string(log.firstCycle()) + ",\"series\":[";
  for (std::size_t i = 0; i < paths.size(); ++i)
    json += std::string(i ? "," : "") + "{\"path\":" + jsonString(paths[i]) + ",\"values\":[" + values[i] + "]}";
  return json + "]}";
}

}  // namespace

int viewCommand(int argc, char** argv) {
  Args args("view",
            "Write one self-contained HTML page for a run folder: 3D playback of the robot, boxes and door\n"
            "with contact and manipulation forces and the MPC's planned CoM path, plots synced to the time\n"
            "slider, and the run's summary. Reads RUN_DIR/view.json (written by stand, walk and run) and\n"
            "RUN_DIR/summary.json; every script, style and datum is inlined (opens offline from a file URL).",
            {{"out", "FILE", "output HTML file (default: RUN_DIR/view.html)", "", OptionKind::kText},
             {"js-dir", "DIR", "Debian JavaScript packages (libjs-three)", "/usr/share/javascript"},
             {"series", "PATHS", "','-separated paths of the run log to plot (any input, output or state field, as "
              "the replay debugger names them); a mission's page always gets the planner's published force", "",
              OptionKind::kText}});
  args.expectPositional("RUN_DIR", "a run's output folder (--out of stand, walk or run)");
  if (!args.parse(argc, argv)) return 0;
  std::string run_dir = args.positional();
  while (run_dir.size() > 1 && run_dir.back() == '/') run_dir.pop_back();
  if (!dirExists(run_dir)) throw Error("run folder '" + run_dir + "' does not exist");
  const std::string view_path = run_dir + "/view.json";
  if (!fileExists(view_path))
    throw Error(view_path + " not found: the run folder must come from a simulation command that writes view.json "
                "(locoman stand / walk --out " + run_dir + ")");
  const std::string view = readFile(view_path);
  const std::string kMagic = "{\"format\":\"locoman-view\",\"version\":1,";
  if (view.compare(0, kMagic.size(), kMagic) != 0)
    throw Error(view_path + " is not a locoman view file of version 1 (it must start with " + kMagic + ")");
  // Both inputs are checked whole before anything is written: a truncated or
  // garbage file is bad input (exit 2), never a page that cannot load.
  checkViewData(view_path, checkedJson(view_path, view, 1));
  const std::string summary_path = run_dir + "/summary.json";
  std::string summary = "null";
  if (fileExists(summary_path)) {
    summary = readFile(summary_path);
    if (summary.find_first_not_of(" \t\r\n") == std::string::npos)
      throw Error(summary_path + " is empty");
    const JsonOutline so = checkedJson(summary_path, summary, 0);
    const JsonOutline* ok = so.find("ok");
    if (!ok || ok->kind != JsonOutline::Kind::kBool)
      throw Error(summary_path + ": no boolean member \"ok\" (not a run summary)");
  } else {
    std::cerr << "locoman view: warning: " << summary_path << " not found; the summary panel stays empty\n";
  }

  const std::string js_dir = args.get("js-dir");
  const std::string three_path = js_dir + "/three/three.min.js";
  const std::string orbit_path = js_dir + "/three/examples/js/controls/OrbitControls.js";
  for (const std::string& p : {three_path, orbit_path})
    if (!fileExists(p))
      throw Error(p + " not found: install the Debian package libjs-three (make deps), or point --js-dir at it");

  std::vector<std::string> chosen;
  {
    std::string cur;
    for (const char c : args.get("series") + ",") {
      if (c != ',') {
        cur += c;
        continue;
      }
      if (!cur.empty()) chosen.push_back(cur);
      cur.clear();
    }
  }
  // The default series are a bonus: a log that cannot be read (damaged, another format) leaves them
  // out with a warning; series the user asked for are required.
  std::string log_series = "null";
  try {
    log_series = logSeriesJson(run_dir, chosen);
  } catch (const Error& e) {
    if (!chosen.empty()) throw;
    std::cerr << "locoman view: warning: the run log's series are left out: " << e.what() << "\n";
  }

  std::string page = joined(viewer::k_html);
  std::size_t at = 0;
  at = fill(page, at, "<!--LOCOMAN_TITLE-->", htmlEscape("locoman view: " + run_dir));
  at = fill(page, at, "/*LOCOMAN_CSS*/", joined(viewer::k_css));
  // The data (checked JSON) with <, >, & escaped: no name in it can end or reinterpret its <script>.
  at = fill(page, at, "<!--LOCOMAN_VIEW_DATA-->", jsonForHtmlScript(view));
  at = fill(page, at, "<!--LOCOMAN_SUMMARY_DATA-->", jsonForHtmlScript(summary));
  at = fill(page, at, "<!--LOCOMAN_LOG_SERIES-->", jsonForHtmlScript(log_series));
  at = fill(page, at, "/*LOCOMAN_THREE*/", scriptSafe(readFile(three_path)));
  at = fill(page, at, "/*LOCOMAN_ORBIT*/", scriptSafe(readFile(orbit_path)));
  fill(page, at, "/*LOCOMAN_VIEWER_JS*/", scriptSafe(joined(viewer::k_js)));

  const std::string out = args.get("out").empty() ? run_dir + "/view.html" : args.get("out");
  // Never one of the files read, nor the run's own files (runtime/output_dir.hpp); written to
  // OUT.partial and renamed at the end.
  std::vector<std::string> inputs = {view_path, summary_path, three_path, orbit_path};
  for (const std::string& name : simulationOutputs()) inputs.push_back(run_dir + "/" + name);
  AtomicFile f(out, inputs, "--out ");
  f.stream() << page;
  f.commit();
  std::cout << "view: " << out << " (" << page.size() / 1024 << " KiB)\n";
  return 0;
}

}  // namespace locoman::cli
