// The output contract (docs/cli.md, issue 18 items 1, 3, 4, 5, 7, 8): no
// command destroys its input, outputs are written as partial files and
// renamed, one run at a time per output folder, the root is refused also
// through a link, a write failure is exit 1 with the path and errno text and
// leaves no partial or truncated file, and inputs are read before the output
// folder is opened. Run as a subprocess of the binary this build made.

#include <gtest/gtest.h>

#include "locoman/core/error.hpp"
#include "locoman/runtime/output_dir.hpp"
#include "support/program_runner.hpp"

#include <sys/mount.h>
#include <csignal>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using Result = locoman::test::CommandResult;
using locoman::test::readFile;

Result run(const std::string& args) { return locoman::test::runLocoman(args); }

bool exists(const std::string& path) {
  struct stat st {};
  return lstat(path.c_str(), &st) == 0;
}

void writeText(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

// The files of a folder, names sorted (dot files included).
std::vector<std::string> listing(const std::string& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(dir)) v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

std::string firstLine(const std::string& s) { return s.substr(0, s.find('\n')); }

// A short stand run's outputs (run.lmlog, view.json, ...), made once for the suite.
class CliOutputs : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    run_dir_ = locoman::test::freshTempDir("cli_outputs", "stand_run").string();
    const Result r = run("stand --seconds 0.5 --out " + run_dir_);
    // 0.5 s does not reach the holding phase: exit 1, complete outputs.
    ASSERT_EQ(r.exit_code, 1) << r.output;
    ASSERT_TRUE(exists(run_dir_ + "/run.lmlog"));
    ASSERT_TRUE(exists(run_dir_ + "/view.json"));
  }
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir = locoman::test::freshTempDir("cli_outputs", info->name()).string();
  }
  static std::string run_dir_;
  std::string dir;
  std::string log() const { return run_dir_ + "/run.lmlog"; }

  /// Starts `locoman ARGS --out OUT` in the background (output to `text`, exit code to `rc` when it
  /// ends) and returns its pid once it holds the output folder's lock (OUT/.lock holds the pid);
  /// empty if it never did.
  static std::string startHoldingTheLock(const std::string& args, const std::string& out, const std::string& text,
                                         const std::string& rc) {
    EXPECT_EQ(std::system(("(" + std::string(LOCOMAN_BINARY) + " " + args + " --out " + out + " >" + text +
                           " 2>&1; echo $? >" + rc + ") &")
                              .c_str()),
              0);
    std::string pid;
    for (int i = 0; i < 3000 && pid.empty(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      pid = readFile(out + "/.lock");
      if (!pid.empty() && pid.back() != '\n') pid.clear();
    }
    if (!pid.empty()) pid.pop_back();
    return pid;
  }
  /// Waits (at most 120 s) for the background run's exit code file; returns its text.
  static std::string waitForExit(const std::string& rc) {
    for (int i = 0; i < 2400 && readFile(rc).empty(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    return readFile(rc);
  }
};
std::string CliOutputs::run_dir_;

// A tmpfs of `size` mounted at `where` (root only); unmounted by the destructor.
class SmallDisk {
 public:
  SmallDisk(const std::string& where, const std::string& options) : where_(where) {
    fs::create_directories(where);
    mounted_ = ::mount("tmpfs", where.c_str(), "tmpfs", 0, options.c_str()) == 0;
  }
  ~SmallDisk() {
    if (mounted_) ::umount2(where_.c_str(), MNT_DETACH);
  }
  bool mounted() const { return mounted_; }

 private:
  std::string where_;
  bool mounted_ = false;
};

// --- 1. No command destroys its input.

TEST_F(CliOutputs, ExportRefusesToOverwriteItsLog) {
  const std::string bytes = readFile(log());
  ASSERT_FALSE(bytes.empty());
  for (const char* opt : {"--csv", "--candump"}) {
    const Result r = run("export " + log() + " " + opt + " " + log());
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_EQ(r.output, std::string("locoman export: error: ") + opt + " " + log() +
                            " is an input of this command: refusing to overwrite it\n");
    EXPECT_EQ(readFile(log()), bytes) << opt;
  }
  // Through a symlink and a hard link: the same file (device and inode).
  const std::string sym = dir + "/link.csv", hard = dir + "/hard.csv";
  fs::create_symlink(log(), sym);
  fs::create_hard_link(log(), hard);
  for (const std::string& p : {sym, hard}) {
    const Result r = run("export " + log() + " --csv " + p);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_EQ(r.output, "locoman export: error: --csv " + p + " is the same file as the input " + log() +
                            ": refusing to overwrite it\n");
  }
  // Its partial file would truncate the log too.
  const std::string log_copy = dir + "/x.csv.partial";
  fs::copy_file(log(), log_copy);
  const Result r = run("export " + log_copy + " --csv " + dir + "/x.csv");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, "locoman export: error: --csv " + log_copy +
                          " is an input of this command: refusing to overwrite it\n");
  EXPECT_EQ(readFile(log()), bytes);
  EXPECT_EQ(readFile(log_copy), bytes);
}

TEST_F(CliOutputs, ExportChecksEveryArgumentBeforeWriting) {
  const std::string target = dir + "/frames.log";
  writeText(target, "keep\n");
  const Result r = run("export " + log() + " --candump " + target + " --interface 'can 0'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, "locoman export: error: candump: interface name 'can 0' contains a forbidden character\n");
  EXPECT_EQ(readFile(target), "keep\n");
  EXPECT_EQ(listing(dir), std::vector<std::string>{"frames.log"});
}

TEST_F(CliOutputs, ExportWritesAPartialFileAndRenamesIt) {
  const std::string csv = dir + "/run.csv";
  writeText(csv, "old\n");
  const Result r = run("export " + log() + " --csv " + csv);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(readFile(csv).substr(0, 3), "in.");
  EXPECT_EQ(listing(dir), std::vector<std::string>{"run.csv"});
  // Through a symlink the file it points to is replaced; the link stays.
  const std::string link = dir + "/link.csv";
  fs::create_symlink("run.csv", link);
  ASSERT_EQ(run("export " + log() + " --candump " + link).exit_code, 0);
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(readFile(csv).substr(0, 1), "(");
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"link.csv", "run.csv"}));
}

TEST_F(CliOutputs, RunCommandsRefuseAnOutputThatIsAnInput) {
  const std::string out = dir + "/out";
  fs::create_directories(out);
  // A stand configuration that sits in --out under an output's name.
  const std::string stand_cfg = readFile("config/controller/stand.yaml");
  writeText(out + "/summary.json", stand_cfg);
  Result r = run("stand --seconds 0.5 --stand-config " + out + "/summary.json --out " + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, "locoman stand: error: " + out + "/summary.json is an input of this command: refusing to "
                      "overwrite it\n");
  EXPECT_EQ(readFile(out + "/summary.json"), stand_cfg);
  // walk: an output that is a symlink to its MPC configuration.
  const std::string mpc = dir + "/mpc.yaml";
  fs::copy_file("config/controller/mpc.yaml", mpc);
  fs::remove(out + "/summary.json");
  fs::create_symlink(mpc, out + "/can.log");
  r = run("walk --seconds 0.5 --mpc " + mpc + " --out " + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, "locoman walk: error: " + out + "/can.log is the same file as the input " + mpc +
                          ": refusing to overwrite it\n");
  EXPECT_EQ(readFile(mpc), readFile("config/controller/mpc.yaml"));
  EXPECT_TRUE(fs::is_symlink(out + "/can.log"));
}

// --- 3. view never writes over the run's own files.

TEST_F(CliOutputs, ViewRefusesTheRunFoldersOwnFiles) {
  const std::string summary = readFile(run_dir_ + "/summary.json");
  const std::string view = readFile(run_dir_ + "/view.json");
  for (const char* name : {"view.json", "summary.json", "run.lmlog", "timeseries.csv", "can.log"}) {
    const std::string target = run_dir_ + "/" + name;
    const std::string before = readFile(target);
    const Result r = run("view " + run_dir_ + " --out " + target);
    EXPECT_EQ(r.exit_code, 2) << name << "\n" << r.output;
    EXPECT_EQ(r.output, "locoman view: error: --out " + target + " is an input of this command: refusing to "
                        "overwrite it\n");
    EXPECT_EQ(readFile(target), before) << name;
  }
  EXPECT_EQ(readFile(run_dir_ + "/summary.json"), summary);
  EXPECT_EQ(readFile(run_dir_ + "/view.json"), view);
  // The same file by another name.
  const std::string link = dir + "/page.html";
  fs::create_symlink(run_dir_ + "/view.json", link);
  const Result r = run("view " + run_dir_ + " --out " + link);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, "locoman view: error: --out " + link + " is the same file as the input " + run_dir_ +
                          "/view.json: refusing to overwrite it\n");
  EXPECT_EQ(readFile(run_dir_ + "/view.json"), view);
  // The default page is written as a partial file and renamed.
  const Result ok = run("view " + run_dir_ + " --out " + dir + "/v.html");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_EQ(listing(dir), (std::vector<std::string>{"page.html", "v.html"}));
}

// --- 4. One run at a time in an output folder.

TEST_F(CliOutputs, SecondRunIntoALockedFolderIsRefused) {
  const std::string out = dir + "/out";
  const std::string first_rc = dir + "/first.rc", first_log = dir + "/first.txt";
  // The first run in the background, a few seconds long, holding the lock.
  const std::string pid = startHoldingTheLock("stand --seconds 10", out, first_log, first_rc);
  ASSERT_FALSE(pid.empty()) << readFile(first_log);
  // Paused while the others try (so a fast host cannot finish it first), resumed after.
  ASSERT_EQ(::kill(std::stoi(pid), SIGSTOP), 0);
  ASSERT_TRUE(readFile(first_rc).empty()) << "the first run ended before the second started: " << readFile(first_log);
  const std::string busy = "is in use by another locoman run (pid " + pid + ") that holds " + out +
                           "/.lock: two runs into one folder would mix their files; wait for it to end or choose "
                           "another --out\n";
  for (const std::string cmd : {"stand", "walk"}) {
    const Result r = run(cmd + " --seconds 0.5 --out " + out);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_EQ(r.output, "locoman " + cmd + ": error: output folder " + out + " " + busy);
  }
  const Result r = run("run config/missions/default.yaml --max-seconds 0.5 --out " + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, "locoman run: error: --out '" + out + "': output folder " + out + " " + busy);
  // The first run is not disturbed: its outputs are its own and complete.
  ASSERT_EQ(::kill(std::stoi(pid), SIGCONT), 0);
  EXPECT_EQ(waitForExit(first_rc), "0\n") << readFile(first_log);
  EXPECT_NE(readFile(out + "/summary.json").find("\"ok\": true"), std::string::npos);
  EXPECT_EQ(listing(out), (std::vector<std::string>{".lock", "can.log", "run.lmlog", "summary.json",
                                                    "timeseries.csv", "view.json"}));
  // Released when the run ends (the file stays): the next run may use the folder.
  const Result next = run("stand --seconds 0.5 --out " + out);
  EXPECT_EQ(next.exit_code, 1) << next.output;
  EXPECT_NE(readFile(out + "/summary.json").find("\"ok\": false"), std::string::npos);
}

// docs/cli.md: after SIGINT the run ends after the current cycle and its outputs are complete (exit 1).
TEST_F(CliOutputs, AfterASignalTheOutputsAreCompleteAndSaySo) {
  const std::string out = dir + "/out", rc = dir + "/rc", text = dir + "/out.txt";
  const std::string pid = startHoldingTheLock("stand --seconds 60", out, text, rc);
  ASSERT_FALSE(pid.empty()) << readFile(text);
  ASSERT_EQ(::kill(std::stoi(pid), SIGINT), 0);
  EXPECT_EQ(waitForExit(rc), "1\n") << readFile(text);
  EXPECT_EQ(listing(out), (std::vector<std::string>{".lock", "can.log", "run.lmlog", "summary.json",
                                                    "timeseries.csv", "view.json"}));
  const std::string summary = readFile(out + "/summary.json");
  EXPECT_NE(summary.find("\"ok\": false"), std::string::npos) << summary;
  EXPECT_NE(summary.find("\"stopped\": \"by a signal\""), std::string::npos) << summary;
}

// --- 5. The filesystem root is refused also through a link.

TEST_F(CliOutputs, OutThroughALinkToTheRootIsRefused) {
  const std::string link = dir + "/root";
  fs::create_symlink("/", link);
  for (const std::string& out : {link, link + "/", std::string("/proc/self/root")}) {
    const Result r = run("stand --seconds 0.5 --out " + out);
    EXPECT_EQ(r.exit_code, 2) << out << "\n" << r.output;
    EXPECT_EQ(r.output, "locoman stand: error: --out '" + out +
                            "': refusing to write run outputs into the filesystem root (" + out + " resolves to /)\n")
        << out;
  }
  for (const char* name : {"/summary.json", "/timeseries.csv", "/can.log", "/view.json", "/run.lmlog", "/.lock"})
    EXPECT_FALSE(exists(name)) << name;
}

// --- 7. A write failure is exit 1 with the path and the errno text; nothing partial survives.

TEST_F(CliOutputs, FullDiskDuringARunIsARunFailure) {
  SmallDisk disk(dir + "/disk", "size=64k");
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs (needs root)";
  const std::string out = dir + "/disk/out";
  const Result r = run("stand --seconds 3 --out " + out);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(r.output.rfind("locoman stand: run failed: cannot write " + out + "/.", 0), 0u) << r.output;
  EXPECT_NE(r.output.find(": No space left on device"), std::string::npos) << r.output;
  // Every output and partial file removed: only the failure marker (and the lock file).
  EXPECT_EQ(listing(out), (std::vector<std::string>{".lock", "summary.json"}));
  EXPECT_NE(readFile(out + "/summary.json").find("\"failed\": true"), std::string::npos);
}

TEST_F(CliOutputs, FullDiskDuringExportAndViewIsARunFailure) {
  SmallDisk disk(dir + "/disk", "size=64k");
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs (needs root)";
  const std::string csv = dir + "/disk/run.csv";
  writeText(csv, "the previous export\n");
  Result r = run("export " + log() + " --csv " + csv);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(r.output, "locoman export: run failed: cannot write " + csv + ".partial: No space left on device (" + csv +
                          ".partial removed; " + csv + " is unchanged)\n");
  EXPECT_EQ(readFile(csv), "the previous export\n");
  const std::string page = dir + "/disk/view.html";
  r = run("view " + run_dir_ + " --out " + page);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(r.output, "locoman view: run failed: cannot write " + page + ".partial: No space left on device (" +
                          page + ".partial removed; " + page + " is unchanged)\n");
  EXPECT_EQ(listing(dir + "/disk"), std::vector<std::string>{"run.csv"});
  // A device that is always full: written in place (it cannot be renamed onto).
  r = run("export " + log() + " --candump /dev/full");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(r.output, "locoman export: run failed: cannot write /dev/full: No space left on device\n");
}

TEST_F(CliOutputs, UnwritableOutPrintsThePrimaryErrorFirst) {
  SmallDisk disk(dir + "/ro", "size=64k,mode=0755");
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs (needs root)";
  ASSERT_EQ(::mount("tmpfs", (dir + "/ro").c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, "size=64k"), 0);
  Result r = run("stand --seconds 0.5 --out " + dir + "/ro");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, "locoman stand: error: cannot create the lock file " + dir +
                          "/ro/.lock: Read-only file system\n");
  r = run("walk --seconds 0.5 --out " + dir + "/ro/sub");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(firstLine(r.output), "locoman walk: error: cannot create output folder " + dir +
                                     "/ro/sub: Read-only file system");
  r = run("export " + log() + " --csv " + dir + "/ro/x.csv");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, "locoman export: error: --csv " + dir + "/ro/x.csv: cannot create " + dir +
                          "/ro/x.csv.partial: Read-only file system\n");
}

// What the output folder cannot do while the command's error is on its way (the failure marker on a
// folder turned read-only) is kept for the command's handler to print after that error.
TEST_F(CliOutputs, ASecondaryErrorIsReportedAfterThePrimaryOne) {
  const std::string out = dir + "/disk";
  SmallDisk disk(out, "size=64k");
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs (needs root)";
  try {
    locoman::OutputDir o(out, locoman::simulationOutputs());
    // The lock file is held open read-only, so the folder can be made read-only under it.
    ASSERT_EQ(::mount("tmpfs", out.c_str(), "tmpfs", MS_REMOUNT | MS_RDONLY, "size=64k"), 0);
    throw locoman::RunFailure("the primary error");
  } catch (const locoman::RunFailure& e) {
    EXPECT_STREQ(e.what(), "the primary error");
  }
  EXPECT_EQ(locoman::takeDeferredOutputMessages(),
            std::vector<std::string>{"output folder " + out + ": cannot mark the run failed: " + out +
                                     "/summary.json: cannot create " + out +
                                     "/summary.json.partial: Read-only file system"});
  EXPECT_TRUE(locoman::takeDeferredOutputMessages().empty());
}

// --- 8. Inputs are read and validated before the output folder is opened.

TEST_F(CliOutputs, InputsAreReadBeforeTheOutputFolderIsOpened) {
  const std::string out = dir + "/out";
  fs::create_directories(out);
  // A mission file inside --out named like an output: read, then refused, never deleted.
  const std::string mission = readFile("config/missions/default.yaml");
  writeText(out + "/view.json", mission);
  Result r = run("run " + out + "/view.json --max-seconds 0.5 --out " + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, "locoman run: error: --out '" + out + "': " + out +
                          "/view.json is an input of this command: refusing to overwrite it\n");
  EXPECT_EQ(readFile(out + "/view.json"), mission);
  // Bad input leaves a previous run's outputs as they were (nothing ran).
  fs::remove(out + "/view.json");
  writeText(out + "/summary.json", "{\"ok\": true}\n");
  writeText(out + "/can.log", "previous\n");
  const std::string bad = dir + "/bad.yaml";
  writeText(bad, "name: [\n");
  r = run("run " + bad + " --out " + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  const std::string stand = dir + "/stand.yaml";
  std::string text = readFile("config/controller/stand.yaml");
  text.replace(text.find("  height_m: 0.38"), 16, "  height_m: 5");
  writeText(stand, text);
  r = run("stand --seconds 1 --stand-config " + stand + " --out " + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, "locoman stand: error: " + stand + ":7: key 'stand.height_m': value 5 out of range [0.1, 1]\n");
  r = run("walk --seconds 1 --mpc " + bad + " --out " + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  // A file only the simulated plant reads (the motor model the robot file names).
  r = run("run config/missions/default.yaml --set robot.arm.actuator.model=nosuch --out " + out);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(r.output, "locoman run: error: config/arm/motors/nosuch.yaml: cannot open configuration file: No such "
                      "file or directory\n");
  EXPECT_EQ(readFile(out + "/summary.json"), "{\"ok\": true}\n");
  EXPECT_EQ(readFile(out + "/can.log"), "previous\n");
  EXPECT_EQ(listing(out), (std::vector<std::string>{"can.log", "summary.json"}));
}

}  // namespace
