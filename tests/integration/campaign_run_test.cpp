// `locoman campaign` end to end (docs/campaigns.md): bad campaign files are
// exit 2 with file:line:key, jobs.txt and the Slurm array script, a tiny
// campaign (4 short runs) through the local and the GNU parallel engines with
// the same results.csv, a campaign stopped by SIGINT and resumed, and a failed
// run's re-run command reproducing its log bit for bit (`locoman diff`).

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>

#include "support/program_runner.hpp"

namespace {

namespace fs = std::filesystem;
using locoman::test::readFile;
using locoman::test::runCommand;
using locoman::test::runLocoman;

const std::string kTiny = "tests/data/campaigns/tiny.yaml";

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream s(text);
  for (std::string l; std::getline(s, l);) out.push_back(l);
  return out;
}

bool haveParallel() { return runCommand("command -v parallel >/dev/null").exit_code == 0; }

TEST(CampaignCommand, BadCampaignFileIsExit2WithFileLineKey) {
  const fs::path d = locoman::test::freshTempDir("campaign_run_test", "bad");
  std::ofstream(d / "bad.yaml") << "name: t\nmission: tests/data/campaigns/stand_short.yaml\ncontrollers: [baseline]\n"
                                   "axes:\n  - path: world.contact.ground_friction\n    range: [0.5, 1.0]\n";
  const auto r = runLocoman("campaign " + (d / "bad.yaml").string() + " --out " + (d / "out").string());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("bad.yaml:5: key 'axes[0].step': missing required key"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(d / "out"));  // nothing ran, nothing written
  const auto m = runLocoman("campaign " + kTiny + " --out " + (d / "o2").string() + " --engine cloud");
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_NE(m.output.find("--engine 'cloud'"), std::string::npos) << m.output;
}

TEST(CampaignCommand, JobsAndSlurmScript) {
  const fs::path d = locoman::test::freshTempDir("campaign_run_test", "expand");
  const std::string out = (d / "c").string();
  const auto r = runLocoman("campaign " + kTiny + " --out " + out + " --engine slurm -j 3 --chunk 3 --expand-only "
                            "--sbatch-option=--partition=short");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto jobs = splitLines(readFile(out + "/jobs.txt"));
  ASSERT_EQ(jobs.size(), 4u);
  const std::regex line("^/\\S+/locoman run tests/data/campaigns/stand_short.yaml --controller baseline "
                        "--set mission_controller.run.post_mission_hold_s=0.2 --set phases.0.timeout_s=0.3 "
                        "--set world.contact.ground_friction=0.9 --set world.solver.seed=[0-9]+ --out " + out +
                        "/runs/r00001$");
  EXPECT_TRUE(std::regex_match(jobs[1], line)) << jobs[1];
  EXPECT_NE(jobs[3].find("--set phases.0.timeout_s=4 --set world.contact.ground_friction=0.9"), std::string::npos);
  // The Slurm array: 4 pending runs in chunks of 3 = 2 tasks, at most 3 at once.
  const std::string script = readFile(out + "/slurm/array.sh");
  EXPECT_NE(script.find("#SBATCH --array=0-1%3\n"), std::string::npos) << script;
  EXPECT_NE(script.find("#SBATCH --chdir=" + fs::current_path().string() + "\n"), std::string::npos);
  EXPECT_NE(script.find("#SBATCH --output=" + fs::absolute(out).string() + "/slurm/task-%A_%a.out\n"), std::string::npos);
  EXPECT_NE(script.find("#SBATCH --partition=short\n"), std::string::npos);
  EXPECT_NE(script.find("first=$(( SLURM_ARRAY_TASK_ID * 3 + 1 ))"), std::string::npos);
  EXPECT_NE(script.find("done < <(sed -n \"${first},${last}p\" " + fs::absolute(out).string() + "/slurm/pending.txt)"),
            std::string::npos) << script;
  EXPECT_NE(script.find("trap 'stop=1' INT TERM"), std::string::npos);
  EXPECT_EQ(readFile(out + "/slurm/pending.txt"), readFile(out + "/jobs.txt"));
  // The script runs the lines it is given (here without Slurm: task 1 = line 4).
  EXPECT_EQ(runCommand("cd " + fs::current_path().string() + " && SLURM_ARRAY_TASK_ID=1 bash " + out +
                       "/slurm/array.sh").exit_code, 0);
  EXPECT_NE(readFile(out + "/runs/r00003/summary.json").find("\"success\": true"), std::string::npos);
  EXPECT_FALSE(fs::exists(out + "/runs/r00000"));
}

TEST(CampaignCommand, LocalAndParallelGiveTheSameResults) {
  const fs::path d = locoman::test::freshTempDir("campaign_run_test", "engines");
  const std::string local = (d / "local").string(), par = (d / "parallel").string();
  const auto a = runLocoman("campaign " + kTiny + " --out " + local + " -j 2");
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const std::string csv = readFile(local + "/results.csv");
  const auto rows = splitLines(csv);
  ASSERT_EQ(rows.size(), 5u) << csv;
  EXPECT_EQ(rows[0].substr(0, rows[0].find(",arm_exit_frames")),
            "run,point,controller,stand_timeout_s,world.contact.ground_friction,seed,success,status,reason,"
            "failure_class,phase_reached,state_hash");
  EXPECT_EQ(rows[0].find("tick_cpu"), std::string::npos);  // host timing is not a result
  EXPECT_NE(rows[0].find(",max_com_height_error_m"), std::string::npos);
  // 0.3 s is shorter than the stand-up: those runs fail (timeout); 4 s succeeds.
  EXPECT_NE(rows[1].find("r00000,0,baseline,0.3,0.6,"), std::string::npos) << rows[1];
  EXPECT_NE(rows[1].find(",0,failed,phase 0 'stand' (stand) failed at t="), std::string::npos) << rows[1];
  EXPECT_NE(rows[1].find(",phase 0 'stand' (stand) failed: timeout,0:stand,"), std::string::npos) << rows[1];
  EXPECT_NE(rows[3].find(",1,succeeded,,,0:stand,"), std::string::npos) << rows[3];
  const std::string report = readFile(local + "/report.md");
  EXPECT_NE(report.find("| baseline | 50.0 % [15.0, 85.0] (2/4) |"), std::string::npos) << report;
  EXPECT_NE(report.find("### r00000 (baseline, seed "), std::string::npos);
  EXPECT_NE(report.find("- run log: `" + local + "/runs/r00000/run.lmlog`"), std::string::npos);
  EXPECT_NE(report.find("![plot_heatmap.png](plot_heatmap.png)"), std::string::npos) << report;
  for (const char* png : {"plot_axis0.png", "plot_axis1.png", "plot_heatmap.png", "plot_failures.png"})
    EXPECT_EQ(readFile(local + "/" + png).substr(0, 4), "\x89PNG") << png;
  EXPECT_NE(readFile(local + "/summary.json").find("\"succeeded\": 2"), std::string::npos);
  // keep: failures: a failed run keeps its log, a successful one only its summary.
  EXPECT_TRUE(fs::exists(local + "/runs/r00000/run.lmlog"));
  EXPECT_FALSE(fs::exists(local + "/runs/r00002/run.lmlog"));
  EXPECT_TRUE(fs::exists(local + "/runs/r00002/summary.json"));

  if (!haveParallel()) GTEST_SKIP() << "GNU parallel is not installed (make deps)";
  // Another engine and another job count: the same results.csv, byte for byte.
  const auto b = runLocoman("campaign " + kTiny + " --out " + par + " --engine parallel -j 1 --no-plots");
  ASSERT_EQ(b.exit_code, 0) << b.output;
  EXPECT_EQ(readFile(par + "/results.csv"), csv);
  EXPECT_EQ(splitLines(readFile(par + "/parallel.joblog")).size(), 5u);  // its header and the 4 runs
  // Everything complete: a second invocation runs nothing (and parallel's --resume skips every line).
  const auto again = runLocoman("campaign " + kTiny + " --out " + par + " --engine parallel -j 2 --no-plots");
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("4 runs (4 complete in"), std::string::npos) << again.output;
  EXPECT_EQ(readFile(par + "/results.csv"), csv);
}

TEST(CampaignCommand, RunRefusingItsOverrideIsExit2) {
  const fs::path d = locoman::test::freshTempDir("campaign_run_test", "refused");
  std::ofstream(d / "typo.yaml") << "name: t\nmission: tests/data/campaigns/stand_short.yaml\ncontrollers: [baseline]\n"
                                    "axes:\n  - path: world.contact.ground_fricton\n    values: [0.5]\n";
  const auto a = runLocoman("campaign " + (d / "typo.yaml").string() + " --out " + (d / "l").string());
  EXPECT_EQ(a.exit_code, 2) << a.output;
  EXPECT_NE(a.output.find("run r00000: locoman run: error: config/world/default.yaml (--set contact.ground_fricton=0.5): "
                          "key 'contact.ground_fricton': unknown key"),
            std::string::npos)
      << a.output;
  if (!haveParallel()) GTEST_SKIP() << "GNU parallel is not installed (make deps)";
  const auto b = runLocoman("campaign " + (d / "typo.yaml").string() + " --out " + (d / "p").string() + " --engine parallel");
  EXPECT_EQ(b.exit_code, 2) << b.output;
  EXPECT_NE(b.output.find("run r00000: exit 2, bad input"), std::string::npos) << b.output;
}

TEST(CampaignCommand, RandomAxesBinnedInTheReportAndPlots) {
  // Every run fails (a stand timeout shorter than the stand-up): success rates of 0 in every
  // bin, and 0/7 at the one choice (whose rounded Wilson interval starts at 2.8e-17).
  const fs::path d = locoman::test::freshTempDir("campaign_run_test", "random");
  std::ofstream(d / "r.yaml") << "name: r\nmission: tests/data/campaigns/stand_short.yaml\ncontrollers: [baseline]\n"
                                  "set: [mission_controller.run.post_mission_hold_s=0.2]\n"
                                  "axes:\n  - path: phases.0.timeout_s\n    uniform: [0.2, 0.4]\n"
                                  "  - path: world.contact.ground_friction\n    choice: [0.8]\n"
                                  "  - path: world.contact.robot_friction\n    normal: {mean: 1.0, stddev: 0.1, min: 0.8, max: 1.2}\n"
                                  "samples: 7\nseed: {base: 5}\n";
  const std::string out = (d / "c").string();
  const auto a = runLocoman("campaign " + (d / "r.yaml").string() + " --out " + out);
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const std::string report = readFile(out + "/report.md");
  EXPECT_NE(report.find("| baseline | 0.0 % [0.0, 35.4] (0/7) |"), std::string::npos) << report;
  EXPECT_NE(report.find("(random axis: binned)"), std::string::npos);
  for (const char* png : {"plot_axis0.png", "plot_axis1.png", "plot_axis2.png", "plot_heatmap.png", "plot_failures.png"})
    EXPECT_EQ(readFile(out + "/" + png).substr(0, 4), "\x89PNG") << png << "\n" << report;
}

TEST(CampaignCommand, FailedRunsReRunCommandReproducesItsLog) {
  const fs::path d = locoman::test::freshTempDir("campaign_run_test", "rerun");
  const std::string out = (d / "c").string();
  const auto a = runLocoman("campaign " + kTiny + " --out " + out + " --no-plots");
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const std::string report = readFile(out + "/report.md");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(report, m, std::regex("- re-run: `([^`]*runs/r00001-rerun)`"))) << report;
  const auto rerun = runCommand(m[1]);
  EXPECT_EQ(rerun.exit_code, 1) << rerun.output;  // the run fails again, the same way
  const auto diff = runLocoman("diff " + out + "/runs/r00001/run.lmlog " + out + "/runs/r00001-rerun/run.lmlog");
  EXPECT_EQ(diff.exit_code, 0) << diff.output;
  EXPECT_NE(diff.output.find("identical inputs and outputs"), std::string::npos) << diff.output;
}

TEST(CampaignCommand, StoppedCampaignResumes) {
  // Real-time runs (1.3 s each) so that the stop finds the campaign running.
  const fs::path d = locoman::test::freshTempDir("campaign_run_test", "resume");
  std::ofstream(d / "slow.yaml") << "name: slow\nmission: tests/data/campaigns/stand_short.yaml\ncontrollers: [baseline]\n"
                                     "set: [mission_controller.run.post_mission_hold_s=0.2]\nrun_options: [--realtime]\n"
                                     "axes:\n  - path: world.contact.ground_friction\n    values: [0.7, 0.8, 0.9]\n";
  const std::string out = (d / "c").string(), cmd = "campaign " + (d / "slow.yaml").string() + " --out " + out + " --no-plots";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string log = (d / "first.txt").string();
    freopen(log.c_str(), "w", stdout);
    dup2(fileno(stdout), 2);
    execl("/bin/sh", "sh", "-c", ("exec " + std::string(LOCOMAN_BINARY) + " " + cmd).c_str(), nullptr);
    _exit(127);
  }
  // Wait for the first run to be complete, then stop the campaign (SIGINT, as Ctrl-C).
  const std::string first = out + "/runs/r00000/summary.json";
  for (int i = 0; i < 200 && readFile(first).find("\"success\"") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_NE(readFile(first).find("\"success\": true"), std::string::npos);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // into the second run (not required)
  ASSERT_EQ(kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1) << readFile((d / "first.txt").string());
  EXPECT_NE(readFile((d / "first.txt").string()).find("stopped by signal SIGINT"), std::string::npos);
  // The run stopped: aborted (its operator abort), or no summary (stopped before it installed its handler).
  const std::string stopped = readFile(out + "/runs/r00001/summary.json");
  EXPECT_TRUE(stopped.empty() || stopped.find("\"aborted\": true") != std::string::npos) << stopped;
  EXPECT_FALSE(fs::exists(out + "/results.csv"));
  struct stat before {};
  ASSERT_EQ(stat(first.c_str(), &before), 0);
  const auto again = runLocoman(cmd);
  ASSERT_EQ(again.exit_code, 0) << again.output;
  EXPECT_NE(again.output.find("3 runs (1 complete in " + out + ", 2 to run)"), std::string::npos) << again.output;
  struct stat after {};
  ASSERT_EQ(stat(first.c_str(), &after), 0);
  EXPECT_EQ(before.st_ino, after.st_ino);  // the complete run was not run again
  EXPECT_EQ(splitLines(readFile(out + "/results.csv")).size(), 4u);
  EXPECT_NE(readFile(out + "/results.csv").find("r00001,1,baseline,0.8,"), std::string::npos);
}

}  // namespace
