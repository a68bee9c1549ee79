// Bad input never runs, never hangs, never lies (issue 11), at the level of
// the shared mechanisms: ConfigNode's strict loader, the input-file check,
// the one base tick, OutputDir, RunReport's metrics window, the cycle loop's
// bounded run and the candump reader's line cap. Exact messages.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

#include "locoman/arm/arm_driver.hpp"
#include "locoman/arm/motor_model.hpp"
#include "locoman/can/candump.hpp"
#include "locoman/config/config_node.hpp"
#include "locoman/core/error.hpp"
#include "locoman/core/input_file.hpp"
#include "locoman/locomotion/locomotion_config.hpp"
#include "locoman/runtime/cycle_loop.hpp"
#include "locoman/runtime/output_dir.hpp"
#include "locoman/runtime/run_report.hpp"
#include "locoman/runtime/stand_controller.hpp"

namespace locoman {
namespace {

std::string readFile(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

bool exists(const std::string& path) {
  struct stat st {};
  return stat(path.c_str(), &st) == 0;
}

template <class F>
std::string errorOf(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

std::string tempDir() {
  std::string t = ::testing::TempDir() + "locoman_hardening_XXXXXX";
  EXPECT_NE(mkdtemp(&t[0]), nullptr);
  return t;
}

// --- 5: duplicate keys, in a section and whole sections.
TEST(StrictYaml, DuplicateKeyNamesBothLines) {
  EXPECT_EQ(errorOf([] { ConfigNode::loadString("a: 1\nb:\n  c: 2\n  d: 3\n  c: 4\n", "t.yaml"); }),
            "t.yaml:5: key 'b.c': duplicate key (first at line 3)");
  EXPECT_EQ(errorOf([] { ConfigNode::loadString("s:\n  x: 1\nt: 2\ns:\n  x: 1\n", "t.yaml"); }),
            "t.yaml:4: key 's': duplicate key (first at line 1)");
  EXPECT_EQ(errorOf([] { ConfigNode::loadString("l:\n  - {a: 1, a: 2}\n", "t.yaml"); }),
            "t.yaml:2: key 'l[0].a': duplicate key (first at line 2)");
  // Same key in sibling mappings is fine.
  EXPECT_NO_THROW(ConfigNode::loadString("a: {x: 1}\nb: {x: 1}\n", "t.yaml"));
}

// A long mapping's keys go into a hash index (short ones are scanned): the
// index holds the keys from before it was made, and 60,000 keys cost linear time.
TEST(StrictYaml, DuplicateKeyInALongMapping) {
  std::string twenty;
  for (int i = 0; i < 20; ++i) twenty += "k" + std::to_string(i) + ": " + std::to_string(i) + "\n";
  EXPECT_EQ(errorOf([&] { ConfigNode::loadString(twenty + "k3: 9\n", "t.yaml"); }),
            "t.yaml:21: key 'k3': duplicate key (first at line 4)");
  EXPECT_EQ(errorOf([&] { ConfigNode::loadString(twenty + "k25: 1\nk25: 2\n", "t.yaml"); }),
            "t.yaml:22: key 'k25': duplicate key (first at line 21)");
  std::string many = "m:\n";
  for (int i = 0; i < 60000; ++i) many += "  k" + std::to_string(i) + ": 1\n";
  const ConfigNode ok = ConfigNode::loadString(many, "many.yaml");
  EXPECT_EQ(ok.child("m").keys().size(), 60000u);
  EXPECT_EQ(errorOf([&] { ConfigNode::loadString(many + "  k7: 2\n", "many.yaml"); }),
            "many.yaml:60002: key 'm.k7': duplicate key (first at line 9)");
}

TEST(StrictYaml, EveryTypedLoaderRejectsADuplicatedSection) {
  const std::string stand = readFile("config/controller/stand.yaml");
  EXPECT_EQ(errorOf([&] { loadStandConfigFromString(stand + "arm:\n  q_rad: 0.0\n", "stand.yaml"); }),
            "stand.yaml:17: key 'arm': duplicate key (first at line 13)");
  const std::string driver = readFile("config/arm/driver.yaml");
  EXPECT_EQ(errorOf([&] { loadArmDriverConfigFromString(driver + "reply_length: 6\n", "driver.yaml"); }),
            "driver.yaml:13: key 'reply_length': duplicate key (first at line 3)");
}

// --- 9: deep nesting, complex keys, more than one document.
TEST(StrictYaml, DepthCapAndOddStructures) {
  std::string deep = "a: ";
  for (int i = 0; i < 100; ++i) deep += "[";
  for (int i = 0; i < 100; ++i) deep += "]";
  const std::string e = errorOf([&] { ConfigNode::loadString(deep, "d.yaml"); });
  EXPECT_EQ(e.substr(0, 15), "d.yaml:1: key '") << e;
  EXPECT_NE(e.find("': nested deeper than 64 levels"), std::string::npos) << e;
  EXPECT_EQ(errorOf([] { ConfigNode::loadString("a: 1\n---\nb: 2\n", "m.yaml"); }),
            "m.yaml: more than one YAML document ('---'); a configuration file holds one");
  EXPECT_EQ(errorOf([] { ConfigNode::loadString("a: &x [1, 2]\nb: *x\n", "a.yaml"); }),
            "a.yaml:2: YAML aliases (*name) are not supported");
  EXPECT_EQ(errorOf([] { ConfigNode::loadString("x:\n  ? [1, 2]\n  : 3\n", "k.yaml"); }),
            "k.yaml:2: key 'x.?': a key must be a plain name, not a list or mapping");
}

// --- 10: size cap, before the parser sees the text.
TEST(StrictYaml, SizeCap) {
  const std::string big(kMaxConfigFileBytes + 1, '#');
  EXPECT_EQ(errorOf([&] { ConfigNode::loadString(big, "big.yaml"); }),
            "big.yaml: 1048577 bytes of YAML is larger than the limit of 1048576 bytes");
  const std::string dir = tempDir();
  {
    std::ofstream f(dir + "/big.yaml");
    f << big;
  }
  EXPECT_EQ(errorOf([&] { ConfigNode::loadFile(dir + "/big.yaml"); }),
            dir + "/big.yaml: configuration file of 1048577 bytes is larger than the limit of 1048576 bytes");
}

// --- 4: a folder or a missing file as a configuration file.
TEST(InputFile, FolderMissingAndFifo) {
  EXPECT_EQ(errorOf([] { ConfigNode::loadFile("config/"); }), "config/: is a folder, expected a configuration file");
  EXPECT_EQ(errorOf([] { ConfigNode::loadFile("no/such.yaml"); }),
            "no/such.yaml: cannot open configuration file: No such file or directory");
  const std::string dir = tempDir();
  ASSERT_EQ(mkfifo((dir + "/fifo").c_str(), 0600), 0);
  EXPECT_EQ(errorOf([&] { ConfigNode::loadFile(dir + "/fifo"); }),
            dir + "/fifo: is not a regular file, expected a configuration file");
}

// --- 6: one base tick; the arm driver's reply length against the motor's.
TEST(OneTick, ConfigFilesMustAgreeWithTheBaseTick) {
  std::string loco = readFile("config/controller/locomotion.yaml");
  loco.replace(loco.find("tick_s: 0.001"), 13, "tick_s: 0.002");
  EXPECT_EQ(errorOf([&] { loadLocomotionConfigFromString(loco, "loco.yaml"); }),
            std::string("loco.yaml:3: key 'tick_s': is 0.002 but must be 0.001: ") + kTickWhy);
  std::string stand = readFile("config/controller/stand.yaml");
  stand.replace(stand.find("tick_rate_hz: 1000"), 18, "tick_rate_hz: 100");
  EXPECT_EQ(errorOf([&] { loadStandConfigFromString(stand, "stand.yaml"); }),
            std::string("stand.yaml:2: key 'tick_rate_hz': is 100 but must be 1000: ") + kTickWhy);
  EXPECT_DOUBLE_EQ(loadLocomotionConfig("config/controller/locomotion.yaml").tick_s, kTickSeconds);
  LoopOptions o;
  EXPECT_EQ(o.period_ns, kTickNs);
}

TEST(OneTick, ReplyLengthMustMatchTheMotorModel) {
  const MotorModel m = loadMotorModel("config/arm/motors/ak10-9.yaml");
  EXPECT_NO_THROW(checkReplyLengthMatches(mit::ReplyFormat::kFull8, "d.yaml", m, "m.yaml"));
  EXPECT_EQ(errorOf([&] { checkReplyLengthMatches(mit::ReplyFormat::kVoltage7, "d.yaml", m, "m.yaml"); }),
            "d.yaml: key 'reply_length': 7 bytes, but the motor model m.yaml has firmware.reply_length 8 (the driver "
            "would reject every reply)");
}

// --- 7: outputs that never lie.
TEST(OutputDir, WriteThenRenameAndNothingStale) {
  const std::string dir = tempDir();
  {
    std::ofstream(dir + "/summary.json") << "{\"ok\": true}\n";  // a previous run's
    std::ofstream(dir + "/can.log") << "stale\n";
  }
  {
    OutputDir out(dir, simulationOutputs());
    EXPECT_FALSE(exists(dir + "/summary.json"));
    EXPECT_FALSE(exists(dir + "/can.log"));
    EXPECT_EQ(out.partialPath("can.log"), dir + "/.can.log.partial");
    out.write("summary.json", "{\"ok\": true}\n");
    EXPECT_FALSE(exists(dir + "/summary.json"));  // not before commit
    out.commit();
  }
  EXPECT_EQ(readFile(dir + "/summary.json"), "{\"ok\": true}\n");
  EXPECT_FALSE(exists(dir + "/.summary.json.partial"));
  EXPECT_FALSE(exists(dir + "/can.log"));  // this run wrote none: the stale one is gone
  {
    OutputDir out(dir, simulationOutputs());
    std::ofstream(out.partialPath("can.log")) << "half\n";
    // An exception or early return: the destructor marks the run failed.
  }
  EXPECT_EQ(readFile(dir + "/summary.json"),
            "{\n  \"ok\": false,\n  \"failed\": true,\n  \"error\": \"the run stopped before its outputs were complete "
            "(see the command's error message)\"\n}\n");
  EXPECT_FALSE(exists(dir + "/.can.log.partial"));
  EXPECT_FALSE(exists(dir + "/can.log"));
}

// --- 2: bad output folders.
TEST(OutputDir, RejectsBadPaths) {
  EXPECT_EQ(errorOf([] { validateOutputDir(""); }), "an empty path is not an output folder");
  EXPECT_EQ(errorOf([] { validateOutputDir("/"); }), "refusing to write run outputs into the filesystem root");
  EXPECT_EQ(errorOf([] { validateOutputDir("//./"); }), "refusing to write run outputs into the filesystem root");
  EXPECT_EQ(errorOf([] { validateOutputDir("README.md"); }), "README.md exists and is not a folder");
  EXPECT_EQ(errorOf([] { OutputDir("", simulationOutputs()); }), "an empty path is not an output folder");
}

// --- 7: a run shorter than its metrics window is not ok.
TEST(RunReportHardening, RunShorterThanTheMetricsWindowIsNotOk) {
  RunReport r("walk", 10, kTickSeconds);
  r.setOk(true);
  r.setMetricsWindow(2500);
  r.setTicks(2000);
  EXPECT_FALSE(r.ok());
  const std::string j = r.summaryJson();
  EXPECT_NE(j.find("\"ok\": false"), std::string::npos) << j;
  EXPECT_NE(j.find("\"ok\": \"run too short: it ended before the metrics window starting at 2.5 s\""), std::string::npos)
      << j;
  r.setTicks(2501);
  EXPECT_TRUE(r.ok());
}

// --- 1: zero ticks is never "forever".
class EndlessBackend final : public IoBackend {
 public:
  bool read(std::uint64_t, CycleInput&) override { return true; }
  void write(const CycleOutput&) override {}
};
class NullController final : public Controller {
 public:
  void step(const CycleInput&, CycleOutput&) override {}
};

TEST(CycleLoopHardening, ZeroTicksIsAnErrorUnlessUnboundedIsAskedFor) {
  EndlessBackend b;
  NullController c;
  LoopOptions o;
  o.max_ticks = 0;
  CycleLoop loop(b, c, o);
  EXPECT_EQ(errorOf([&] { loop.run(); }),
            "cycle loop: max_ticks is 0 (a duration shorter than one tick?); set LoopOptions::unbounded to run until "
            "the backend ends");
  o.max_ticks = 7;
  CycleLoop bounded(b, c, o);
  EXPECT_EQ(bounded.run().ticks, 7u);
}

// --- 10: candump lines are capped; messages quote at most 100 characters.
TEST(CandumpHardening, LongLinesAreRejectedWithoutCopyingThem) {
  const std::string huge = "(0.000000) vcan0 123#" + std::string(10'000'000, '0') + "\n";
  std::istringstream is(huge);
  CandumpReader r(is, "big.log");
  CandumpRecord rec;
  const std::string e = errorOf([&] { r.next(rec); });
  EXPECT_EQ(e, "big.log:1: line longer than the limit of 1024 characters (starts '" + huge.substr(0, 100) + "...')");
  const std::string bad = "(0.000000) vcan0 123#" + std::string(200, 'Z');
  EXPECT_EQ(errorOf([&] { parseCandumpLine(bad, "x:1"); }),
            "x:1: data must be pairs of hex digits in '" + bad.substr(0, 100) + "...' (221 characters)");
}

}  // namespace
}  // namespace locoman
