// locoman campaign CAMPAIGN.yaml --out DIR: a robustness campaign (docs/campaigns.md):
// the campaign file expanded into runs (DIR/jobs.txt), the runs not yet complete
// run by an engine (local processes, GNU parallel, a Slurm job array), then
// DIR/results.csv, DIR/report.md and its plots, DIR/summary.json.

#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include "args.hpp"
#include "campaign_plots_script.hpp"
#include "commands.hpp"
#include "locoman/campaign/campaign.hpp"
#include "locoman/campaign/campaign_results.hpp"
#include "locoman/core/error.hpp"
#include "locoman/core/input_file.hpp"
#include "locoman/core/json_writer.hpp"
#include "locoman/runtime/monotonic_clock.hpp"
#include "locoman/runtime/output_dir.hpp"
#include "run_log_support.hpp"

namespace locoman::cli {
namespace {

using campaign::CampaignRun;
using campaign::RunResult;

// The outputs of a run that a successful run need not keep (keep: failures): its summary.json stays.
const std::vector<std::string> kBulkRunOutputs = {"run.lmlog", "view.json", "timeseries.csv", "can.log"};

double wallSeconds() { return static_cast<double>(monotonicClockNs()) * 1e-9; }

std::string fmt(double v, const char* f = "%.1f") {
  char b[48];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string readWhole(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return "";
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream s(text);
  for (std::string l; std::getline(s, l);) out.push_back(l);
  return out;
}

/// This program's own path (the runs are started with it; absolute, so a cluster node finds it).
std::string selfPath() {
  char b[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", b, sizeof b - 1);
  if (n <= 0) throw Error("cannot find this program's path (/proc/self/exe)");
  return std::string(b, static_cast<std::size_t>(n));
}

std::string hostName() {
  char b[256] = {0};
  ::gethostname(b, sizeof b - 1);
  return b;
}

RunResult readResult(const CampaignRun& r) { return campaign::readRunResult(readWhole(r.out_dir + "/summary.json")); }

/// Terminal progress: runs done, failures, estimated time left; one line redrawn on a terminal.
class Progress {
 public:
  Progress(std::size_t total, std::size_t done_before) : total_(total), before_(done_before), t0_(wallSeconds()) {}
  void update(std::size_t done_now, std::size_t failures, std::size_t running) {
    const double t = wallSeconds() - t0_;
    const std::size_t done = before_ + done_now;
    std::string eta = "-";
    if (done_now > 0) eta = fmt(t / static_cast<double>(done_now) * static_cast<double>(total_ - done), "%.0f") + " s";
    std::ostringstream line;
    line << "campaign: " << done << "/" << total_ << " runs done, " << failures << " failed, " << running
         << " running, " << fmt(t) << " s, about " << eta << " left";
    if (tty_) {
      std::cout << "\r\033[K" << line.str() << std::flush;
    } else if (done != last_printed_ && (done == total_ || t - last_t_ >= 10.0)) {
      std::cout << line.str() << "\n" << std::flush;
      last_t_ = t;
      last_printed_ = done;
    }
  }
  void done() {
    if (tty_) std::cout << "\r\033[K" << std::flush;
  }

 private:
  std::size_t total_, before_;
  double t0_, last_t_ = -1e9;
  std::size_t last_printed_ = static_cast<std::size_t>(-1);
  bool tty_ = ::isatty(1) != 0;
};

/// Starts `argv` with stdout and stderr to `log_path` (stdin /dev/null); the child's pid.
pid_t spawn(const std::vector<std::string>& argv, const std::string& log_path) {
  std::vector<char*> cargv;
  for (const std::string& a : argv) cargv.push_back(const_cast<char*>(a.c_str()));
  cargv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw RunFailure(std::string("cannot start a process: ") + std::strerror(errno));
  if (pid == 0) {
    const int in = ::open("/dev/null", O_RDONLY);
    const int out = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in >= 0) ::dup2(in, 0);
    if (out >= 0) {
      ::dup2(out, 1);
      ::dup2(out, 2);
    }
    // A process group of its own: a terminal's Ctrl-C reaches the campaign only, which
    // passes the stop on to each engine in its way (a run: SIGINT; parallel: SIGINT; Slurm: scancel).
    ::setpgid(0, 0);
    // The default dispositions: the child handles its own stop signals.
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    ::execvp(cargv[0], cargv.data());
    std::fprintf(stderr, "cannot start %s: %s\n", cargv[0], std::strerror(errno));
    ::_exit(127);
  }
  return pid;
}

/// What an engine did: the runs it started, whether a stop signal ended it, a run's bad input.
struct EngineOutcome {
  bool stopped = false;
  std::string bad_input;  ///< a run that exited 2: its id and message
  std::string failure;    ///< the engine itself failed (parallel / sbatch exit status)
  int exit_code = 0;      ///< the engine program's exit status
};

/// local: the runs as child processes of this one, `jobs` at a time.
EngineOutcome runLocal(const std::vector<const CampaignRun*>& pending, int jobs, Progress& progress) {
  EngineOutcome o;
  std::map<pid_t, const CampaignRun*> running;
  std::size_t next = 0, done = 0, failures = 0;
  while (next < pending.size() || !running.empty()) {
    const bool stop = *stopFlag() != 0;
    if (stop && !o.stopped) {
      o.stopped = true;
      // Each run ends as an operator abort (its own SIGINT handler), its outputs saying so.
      for (const auto& kv : running) ::kill(kv.first, SIGINT);
    }
    while (!o.stopped && o.bad_input.empty() && next < pending.size() && static_cast<int>(running.size()) < jobs) {
      const CampaignRun* r = pending[next++];
      std::filesystem::create_directories(r->out_dir);
      running[spawn(r->argv, r->out_dir + "/console.txt")] = r;
    }
    if (running.empty()) break;
    progress.update(done, failures, running.size());
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) continue;  // EINTR: a stop signal
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const CampaignRun* r = it->second;
    running.erase(it);
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (code == kExitBadInput && o.bad_input.empty())
      o.bad_input = r->id + ": " + readWhole(r->out_dir + "/console.txt");
    ++done;
    if (code != 0) ++failures;
  }
  progress.update(done, failures, 0);
  return o;
}

/// Runs an engine program (parallel, sbatch) with its output to `log_path`, polling
/// the pending runs' summaries for the progress line. A stop signal is passed on as
/// `stop_signal` (0: none); `on_stop` runs once then (e.g. scancel). Returns when the
/// engine program has ended.
EngineOutcome runEngineProcess(const std::vector<std::string>& argv, const std::string& log_path,
                               const std::vector<const CampaignRun*>& pending, Progress& progress, int stop_signal,
                               const std::function<void()>& on_stop = {}) {
  EngineOutcome o;
  const pid_t pid = spawn(argv, log_path);
  std::vector<bool> seen(pending.size(), false);
  std::size_t done = 0, failures = 0;
  int status = 0;
  for (bool exited = false; !exited;) {
    exited = ::waitpid(pid, &status, WNOHANG) == pid;  // then one last look at the summaries
    if (!exited && *stopFlag() && !o.stopped) {
      o.stopped = true;
      if (stop_signal != 0) ::kill(pid, stop_signal);
      if (on_stop) on_stop();
    }
    for (std::size_t i = 0; i < pending.size(); ++i) {
      if (seen[i]) continue;
      struct stat st {};
      if (::stat((pending[i]->out_dir + "/summary.json").c_str(), &st) != 0) continue;
      const RunResult r = readResult(*pending[i]);
      if (!r.complete) continue;
      seen[i] = true;
      ++done;
      if (!r.success) ++failures;
    }
    progress.update(done, failures, 0);
    if (!exited) std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  o.exit_code = code;
  if (code != 0 && !o.stopped)
    o.failure = argv[0] + " exited with status " + std::to_string(code) + " (its output: " + log_path + ")";
  return o;
}

/// GNU parallel's job log (--joblog) with one line per complete run, so that
/// `--resume` skips exactly those (whatever engine ran them) and runs the rest.
std::string parallelJoblog(const std::vector<CampaignRun>& runs, const std::vector<bool>& complete,
                           const std::vector<RunResult>& results) {
  std::string s = "Seq\tHost\tStarttime\tJobRuntime\tSend\tReceive\tExitval\tSignal\tCommand\n";
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (complete[i])
      s += std::to_string(i + 1) + "\t:\t0\t0\t0\t0\t" + (results[i].success ? "0" : "1") + "\t0\t" +
           campaign::commandLine(runs[i].argv) + "\n";
  return s;
}

struct SlurmPlan {
  std::string script;
  std::size_t tasks = 0;
};

/// The Slurm batch script of a job array over `pending_file` (one command per line),
/// `chunk` runs per array task, at most `jobs` tasks at once.
SlurmPlan slurmScript(const std::string& name, const std::string& pending_file, std::size_t pending, std::size_t chunk,
                      int jobs, const std::string& workdir, const std::string& log_dir,
                      const std::vector<std::string>& options) {
  SlurmPlan p;
  p.tasks = (pending + chunk - 1) / chunk;
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Written by `locoman campaign` (docs/campaigns.md): one array task runs " << chunk
    << " line(s) of\n# " << pending_file << ", each a `locoman run` command; a failed run is an outcome, not a task failure.\n"
    << "#SBATCH --job-name=" << campaign::shellQuote("locoman-" + name) << "\n"
    << "#SBATCH --array=0-" << (p.tasks == 0 ? 0 : p.tasks - 1) << "%" << jobs << "\n"
    << "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n"
    << "#SBATCH --chdir=" << workdir << "\n"
    << "#SBATCH --output=" << log_dir << "/task-%A_%a.out\n";
  for (const std::string& o : options) s << "#SBATCH " << o << "\n";
  // A stop (scancel --signal=INT --full): the run ends as an operator abort, the script runs no further line.
  s << "set -u\n"
    << "stop=\"\"\n"
    << "trap 'stop=1' INT TERM\n"
    << "first=$(( SLURM_ARRAY_TASK_ID * " << chunk << " + 1 ))\n"
    << "last=$(( first + " << chunk << " - 1 ))\n"
    << "while IFS= read -r cmd; do\n"
    << "  [ -n \"$stop\" ] && break\n"
    << "  bash -c \"$cmd\" </dev/null || echo \"run exited with status $?: $cmd\"\n"
    << "done < <(sed -n \"${first},${last}p\" " << campaign::shellQuote(pending_file) << ")\n";
  p.script = s.str();
  return p;
}

/// The campaign's own summary.json: how many runs, successes per controller.
std::string campaignSummary(const campaign::Campaign& c, const std::vector<CampaignRun>& runs,
                            const std::vector<RunResult>& results, double wall_s, const std::string& engine) {
  std::size_t ok = 0;
  std::ostringstream per;
  for (std::size_t k = 0; k < c.controllers.size(); ++k) {
    std::size_t n = 0, s = 0;
    for (std::size_t i = 0; i < runs.size(); ++i)
      if (runs[i].controller == c.controllers[k]) {
        ++n;
        s += results[i].success ? 1 : 0;
      }
    const auto ci = campaign::wilsonInterval(s, n);
    per << (k ? ", " : "") << jsonString(c.controllers[k]) << ": {\"runs\": " << n << ", \"succeeded\": " << s
        << ", \"rate\": " << jsonNumber(n ? static_cast<double>(s) / static_cast<double>(n) : NAN)
        << ", \"wilson95\": [" << jsonNumber(ci.first) << ", " << jsonNumber(ci.second) << "]}";
  }
  for (const RunResult& r : results) ok += r.success ? 1 : 0;
  std::ostringstream s;
  s << "{\n  \"campaign\": " << jsonString(c.name) << ",\n  \"ok\": true,\n  \"runs\": " << runs.size()
    << ",\n  \"succeeded\": " << ok << ",\n  \"controllers\": {" << per.str() << "},\n  \"engine\": " << jsonString(engine)
    << ",\n  \"wall_s\": " << jsonNumber(wall_s, "%.3f") << "\n}\n";
  return s.str();
}

/// The plots of report.md (matplotlib, the script embedded in this program): each
/// written to the output folder's partial path of its name. Returns why not, or "".
std::string makePlots(const campaign::Campaign& c, OutputDir& out, const std::vector<std::string>& names,
                      const std::string& results_csv_path) {
  std::string spec = "{\"csv\": " + jsonString(results_csv_path) + ", \"controllers\": [";
  for (std::size_t k = 0; k < c.controllers.size(); ++k) spec += (k ? ", " : "") + jsonString(c.controllers[k]);
  spec += "], \"axes\": [";
  for (std::size_t a = 0; a < c.axes.size(); ++a)
    spec += std::string(a ? ", " : "") + "{\"name\": " + jsonString(c.axes[a].name) +
            ", \"random\": " + (c.axes[a].random() && c.axes[a].kind != campaign::AxisKind::kChoice ? "true" : "false") + "}";
  spec += "], \"outputs\": {";
  for (std::size_t i = 0; i < names.size(); ++i)
    spec += std::string(i ? ", " : "") + jsonString(names[i]) + ": " + jsonString(out.partialPath(names[i]));
  spec += "}}";
  const std::string script_path = out.partialPath("plots.py");
  {
    std::string text;
    for (std::size_t i = 0; i < embedded::k_campaign_plots_chunks; ++i) text += embedded::k_campaign_plots[i];
    writeOutputFile(script_path, text);
  }
  const std::string python = ::access("/usr/bin/python3", X_OK) == 0 ? "/usr/bin/python3" : "python3";
  const std::string log = out.partialPath("plots.log");
  const pid_t pid = spawn({python, script_path, spec}, log);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  std::remove(script_path.c_str());
  const std::string text = readWhole(log);
  std::remove(log.c_str());
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    return "the plot script failed (" + python + " with python3-matplotlib, `make deps`): " +
           (text.size() > 400 ? text.substr(text.size() - 400) : text);
  return "";
}

}  // namespace

int campaignCommand(int argc, char** argv) {
  const double t0 = wallSeconds();  // the report's wall time: the whole invocation
  // -j N is the usual spelling of the job count (make, parallel); the parser knows --jobs.
  std::vector<std::string> words;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-j") words.push_back("--jobs");
    else if (a.rfind("-j", 0) == 0 && a.size() > 2 && a[2] != '-') words.push_back("--jobs=" + a.substr(2));
    else words.push_back(a);
  }
  std::vector<char*> wargv;
  for (std::string& w : words) wargv.push_back(w.data());
  Args args("campaign",
            "Run a robustness campaign (docs/campaigns.md): the campaign file expands into `locoman run`\n"
            "commands (DIR/jobs.txt), the runs not yet complete in DIR run on the engine, then DIR/results.csv,\n"
            "DIR/report.md (with PNG plots) and DIR/summary.json are written. Ctrl-C stops the runs cleanly;\n"
            "the same command again resumes. Exit code 0 every run done (whatever their outcome), 1 stopped or\n"
            "an engine failed, 2 bad input (also a run that refused its overrides).",
            {
                {"engine", "NAME", "local | parallel (GNU parallel) | slurm (sbatch job array)", "local"},
                {"jobs", "N", "runs at a time (-j N; slurm: array tasks at a time)", "1"},
                {"sshloginfile", "FILE", "parallel: hosts to run on (GNU parallel --sshloginfile; a shared folder)", "",
                 OptionKind::kInputFile},
                {"chunk", "N", "slurm: runs per array task", "1"},
                {"sbatch-option", "OPTION", "slurm: one more #SBATCH line, e.g. --partition=short; repeatable", "",
                 OptionKind::kRepeatedText},
                {"expand-only", "", "write DIR/jobs.txt (slurm: DIR/slurm/array.sh) and stop: run nothing", ""},
                {"no-plots", "", "report.md without plots (no python3-matplotlib needed)", ""},
                {"out", "DIR", "the campaign folder (runs in DIR/runs/)", "", OptionKind::kOutputDir},
            });
  args.expectPositional("CAMPAIGN.yaml", "the campaign file");
  campaign::Campaign c;
  std::string engine, out_dir;
  long jobs = 1, chunk = 1;
  try {
    if (!args.parse(static_cast<int>(wargv.size()), wargv.data())) return 0;
    if (!args.given("out")) throw Error("--out DIR is required (the campaign folder)");
    out_dir = args.get("out");
    while (out_dir.size() > 1 && out_dir.back() == '/') out_dir.pop_back();
    engine = args.get("engine");
    if (engine != "local" && engine != "parallel" && engine != "slurm")
      throw Error("--engine '" + engine + "': expected local, parallel or slurm");
    jobs = args.getInt("jobs");
    if (jobs < 1 || jobs > 4096) throw Error("--jobs must be in [1, 4096]");
    chunk = args.getInt("chunk");
    if (chunk < 1 || chunk > 1000000) throw Error("--chunk must be in [1, 1000000]");
    if (args.given("sshloginfile") && engine != "parallel") throw Error("--sshloginfile is for --engine parallel");
    checkInputFile(args.positional(), kMaxConfigFileBytes, "campaign file");
    c = campaign::loadCampaign(args.positional());
    checkInputFile(c.mission, kMaxConfigFileBytes, "mission file");
  } catch (const Error& e) {
    std::cerr << "locoman campaign: error: " << e.what() << "\n";
    return kExitBadInput;
  }
  const std::vector<CampaignRun> runs = campaign::expandCampaign(c, selfPath(), out_dir);
  const std::string jobs_text = campaign::jobsText(runs);
  const std::vector<std::string> job_lines = lines(jobs_text);

  // The previous expansion (a resume): a run whose command changed is not complete.
  const std::vector<std::string> old_lines = lines(readWhole(out_dir + "/jobs.txt"));

  std::vector<std::string> plot_names;
  for (std::size_t a = 0; a < c.axes.size(); ++a) plot_names.push_back("plot_axis" + std::to_string(a) + ".png");
  if (c.axes.size() >= 2) plot_names.push_back("plot_heatmap.png");
  plot_names.push_back("plot_failures.png");
  // jobs.txt, parallel.joblog, engine.log and the runs are not declared: they outlive a stopped
  // campaign, whose re-run compares its jobs with the previous ones and resumes.
  std::vector<std::string> names = {"results.csv", "report.md", "summary.json", "plots.py", "plots.log"};
  names.insert(names.end(), plot_names.begin(), plot_names.end());
  std::unique_ptr<OutputDir> out;
  try {
    out = std::make_unique<OutputDir>(out_dir, names, std::vector<std::string>{args.positional(), c.mission});
  } catch (const Error& e) {
    std::cerr << "locoman campaign: error: --out '" << out_dir << "': " << e.what() << "\n";
    return kExitBadInput;
  }
  // jobs.txt now, not at commit: the engines read it.
  writeFileAtomically((out_dir + "/jobs.txt"), jobs_text);
  std::filesystem::create_directories(out_dir + "/runs");

  std::vector<bool> complete(runs.size(), false);
  std::vector<RunResult> results(runs.size());
  std::vector<const CampaignRun*> pending;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const bool same = i < old_lines.size() && old_lines[i] == job_lines[i];
    if (same) results[i] = readResult(runs[i]);
    complete[i] = same && results[i].complete;
    if (!complete[i]) pending.push_back(&runs[i]);
  }
  std::cout << "campaign " << c.name << ": " << runs.size() << " runs (" << runs.size() - pending.size()
            << " complete in " << out_dir << ", " << pending.size() << " to run), engine " << engine << ", " << jobs
            << " at a time; jobs: " << (out_dir + "/jobs.txt") << "\n";

  const std::string workdir = std::filesystem::current_path().string();
  const std::string slurm_dir = out_dir + "/slurm";
  const std::string pending_file = slurm_dir + "/pending.txt";
  if (engine == "slurm") {
    std::filesystem::create_directories(slurm_dir);
    std::string text;
    for (const CampaignRun* r : pending) text += campaign::commandLine(r->argv) + "\n";
    writeFileAtomically(pending_file, text);
    const SlurmPlan plan =
        slurmScript(c.name, std::filesystem::absolute(pending_file).string(), pending.size(), static_cast<std::size_t>(chunk),
                    static_cast<int>(jobs), workdir, std::filesystem::absolute(slurm_dir).string(), args.getAll("sbatch-option"));
    writeFileAtomically(slurm_dir + "/array.sh", plan.script);
  }
  if (args.flag("expand-only")) {
    out->commit();
    std::cout << "campaign " << c.name << ": expanded only (--expand-only); nothing run\n";
    return 0;
  }

  installStopSignals();
  Progress progress(runs.size(), runs.size() - pending.size());
  EngineOutcome eo;
  if (!pending.empty()) {
    if (engine == "local") {
      eo = runLocal(pending, static_cast<int>(jobs), progress);
    } else if (engine == "parallel") {
      writeFileAtomically((out_dir + "/parallel.joblog"), parallelJoblog(runs, complete, results));
      std::vector<std::string> cmd = {"parallel", "--joblog", (out_dir + "/parallel.joblog"), "--resume",
                                      "-j", std::to_string(jobs), "--halt", "never",
                                      // A stop: each run gets SIGINT (its operator abort), time to end cleanly.
                                      "--termseq", "INT,10000,TERM,2000,KILL,25"};
      if (args.given("sshloginfile"))
        cmd.insert(cmd.end(), {"--sshloginfile", args.get("sshloginfile"), "--workdir", workdir});
      cmd.insert(cmd.end(), {"::::", (out_dir + "/jobs.txt")});
      eo = runEngineProcess(cmd, (out_dir + "/engine.log"), pending, progress, SIGINT);
      // GNU parallel's exit status counts the jobs that failed (1-101): those are runs' outcomes.
      if (eo.exit_code >= 1 && eo.exit_code <= 101) eo.failure.clear();
    } else {
      // sbatch --wait: submits the array and returns when every task has ended.
      const std::string log = (out_dir + "/engine.log");
      eo = runEngineProcess({"sbatch", "--parsable", "--wait", slurm_dir + "/array.sh"}, log, pending, progress, 0, [&] {
        // A stop: the tasks not started are cancelled, the running ones get SIGINT (the batch
        // script and its runs: each run's operator abort; the script then runs no further line);
        // sbatch --wait returns once they have ended. The job id is sbatch's first output line
        // (--parsable: "ID" or "ID;cluster").
        const std::vector<std::string> l = lines(readWhole(log));
        if (l.empty()) return;
        const std::string id = campaign::shellQuote(l[0].substr(0, l[0].find(';')));
        (void)std::system(("scancel --state=PENDING " + id + " >/dev/null 2>&1; scancel --signal=INT --full " + id +
                           " >/dev/null 2>&1").c_str());
      });
    }
  }
  progress.done();
  std::size_t started = 0;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (complete[i]) continue;
    ++started;
    results[i] = readResult(runs[i]);
  }
  std::vector<std::string> incomplete;
  for (std::size_t i = 0; i < runs.size(); ++i)
    if (!results[i].complete) incomplete.push_back(runs[i].id + ": " + results[i].problem);
  if (eo.bad_input.empty() && !incomplete.empty() && engine != "local") {
    // A run that refused its input (exit 2) under parallel or Slurm: its exit status in
    // parallel's job log (Exitval, Command) or in the array script's line in a task's output.
    std::map<std::string, std::string> id_of;
    for (const CampaignRun& r : runs) id_of[campaign::commandLine(r.argv)] = r.id;
    std::vector<std::pair<int, std::string>> ended;  // exit status, command line
    if (engine == "parallel") {
      for (const std::string& l : lines(readWhole(out_dir + "/parallel.joblog"))) {
        std::vector<std::string> f;
        std::size_t a = 0;
        for (int k = 0; k < 8; ++k) {
          const std::size_t b = l.find('\t', a);
          if (b == std::string::npos) break;
          f.push_back(l.substr(a, b - a));
          a = b + 1;
        }
        if (f.size() == 8) ended.emplace_back(std::atoi(f[6].c_str()), l.substr(a));
      }
    } else {
      const std::string tag = "run exited with status ";
      for (const auto& e : std::filesystem::directory_iterator(slurm_dir))
        if (e.path().filename().string().rfind("task-", 0) == 0)
          for (const std::string& l : lines(readWhole(e.path().string())))
            if (l.rfind(tag, 0) == 0) {
              const std::size_t colon = l.find(": ", tag.size());
              if (colon != std::string::npos) ended.emplace_back(std::atoi(l.c_str() + tag.size()), l.substr(colon + 2));
            }
    }
    for (const auto& [code, cmd] : ended)
      if (code == kExitBadInput && id_of.count(cmd)) {
        eo.bad_input = id_of[cmd] + ": exit 2, bad input (its message: " +
                       (engine == "parallel" ? out_dir + "/engine.log" : slurm_dir + "/task-*.out") + ")\n";
        break;
      }
  }
  if (!eo.bad_input.empty()) {
    std::cerr << "locoman campaign: error: run " << eo.bad_input;
    out->fail("a run refused its input");
    return kExitBadInput;
  }
  if (eo.stopped || !eo.failure.empty() || !incomplete.empty()) {
    std::cerr << "locoman campaign: " << (eo.stopped ? "stopped by signal " + stopSignalName() : eo.failure) << ": "
              << runs.size() - incomplete.size() << " of " << runs.size()
              << " runs complete; the same command again resumes (complete runs are not run again)\n";
    for (std::size_t i = 0; i < incomplete.size() && i < 5; ++i) std::cerr << "  incomplete: " << incomplete[i] << "\n";
    out->fail(eo.stopped ? "stopped by a signal" : "runs incomplete");
    return kExitRunFailed;
  }
  // Successful runs keep only their summary (keep: failures).
  if (!c.keep_all_outputs)
    for (std::size_t i = 0; i < runs.size(); ++i)
      if (results[i].success)
        for (const std::string& n : kBulkRunOutputs) std::remove((runs[i].out_dir + "/" + n).c_str());

  out->write("results.csv", campaign::resultsCsv(c, runs, results));
  campaign::ReportContext ctx;
  ctx.engine = engine;
  ctx.jobs = static_cast<int>(jobs);
  ctx.host = hostName();
  ctx.runs_this_time = started;
  if (args.flag("no-plots")) {
    ctx.plots_problem = "--no-plots";
  } else {
    ctx.plots_problem = makePlots(c, *out, plot_names, out->partialPath("results.csv"));
    if (ctx.plots_problem.empty()) ctx.plots = plot_names;
  }
  ctx.wall_s = wallSeconds() - t0;
  out->write("report.md", campaign::reportMarkdown(c, runs, results, ctx));
  out->write("summary.json", campaignSummary(c, runs, results, ctx.wall_s, engine));
  out->commit();
  std::size_t ok = 0;
  for (const RunResult& r : results) ok += r.success ? 1 : 0;
  std::cout << "campaign " << c.name << ": " << runs.size() << " runs, " << ok << " succeeded, "
            << runs.size() - ok << " failed, " << fmt(ctx.wall_s) << " s -> " << out->finalPath("report.md") << "\n";
  return 0;
}

}  // namespace locoman::cli
