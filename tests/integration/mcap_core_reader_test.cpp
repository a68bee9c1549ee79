// `locoman export LOG --mcap FILE` read back by the format's official library, @mcap/core from the npm
// registry, under node (issue 22, item 7; tests/mcap/read_mcap.mjs, installed by `make deps`: npm ci in
// tests/mcap). The reader's stream and indexed readers go over the whole file (framing, the summary and
// its CRC, the data section's CRC, Statistics, every message's JSON); this test compares every channel
// it found (topic, schema, message count) with what the export said it wrote, both ways. Without the
// library installed the test fails, saying how to install it: it does not skip.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "support/program_runner.hpp"

namespace locoman {
namespace {

namespace fs = std::filesystem;
using test::CommandResult;
using test::runCommand;
using test::runLocoman;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

const char kReader[] = "tests/mcap/read_mcap.mjs";

/// "TOPIC SCHEMA N" per channel, in channel order, from the lines starting with `prefix`
/// ("export: channel " / "channel "), the fields picked by `topic`, `schema`, `count` (0-based words after it).
std::vector<std::string> channels(const std::string& out, const std::string& prefix, int topic, int schema, int count) {
  std::vector<std::string> r;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(prefix, 0) != 0) continue;
    std::istringstream words(line.substr(prefix.size()));
    std::vector<std::string> w;
    for (std::string x; words >> x;) w.push_back(x);
    if (static_cast<int>(w.size()) <= std::max({topic, schema, count})) continue;
    r.push_back(w[topic] + " " + w[schema] + " " + w[count]);
  }
  return r;
}

/// The reader's installation, or a failure that says how to get it.
void requireReader() {
  ASSERT_TRUE(fs::exists("tests/mcap/node_modules/@mcap/core/package.json"))
      << "@mcap/core is not installed: run `make deps` (it runs `npm ci` in tests/mcap; the npm registry must be "
         "reachable once)";
  const CommandResult node = runCommand("node --version");
  ASSERT_EQ(node.exit_code, 0) << "node is not on PATH: " << node.output;
}

CommandResult readMcap(const std::string& file) { return runCommand(std::string("node ") + kReader + " " + file); }

/// Exports `log` every `every` cycles and checks the file with @mcap/core; returns the export's output.
std::string exportAndRead(const fs::path& log, const std::string& file, int every, std::string& reader_output) {
  const CommandResult ex = runLocoman("export " + log.string() + " --mcap " + file + " --every " + std::to_string(every));
  EXPECT_EQ(ex.exit_code, 0) << ex.output;
  const CommandResult rd = readMcap(file);
  EXPECT_EQ(rd.exit_code, 0) << rd.output;
  EXPECT_TRUE(contains(rd.output, "mcap-core: ok")) << rd.output;
  // Every channel the export said it wrote, with its schema and message count, is the reader's, in order.
  const auto said = channels(ex.output, "export: channel ", 0, 2, 4);
  const auto found = channels(rd.output, "channel ", 1, 2, 4);
  EXPECT_GE(said.size(), 7u) << ex.output;
  EXPECT_EQ(said, found) << "export:\n" << ex.output << "\nreader:\n" << rd.output;
  reader_output = rd.output;
  return ex.output;
}

TEST(McapCoreReader, AStandRunsChannelsAndCountsReadBack) {
  ASSERT_NO_FATAL_FAILURE(requireReader());
  const fs::path d = test::freshTempDir("locoman_mcap_core", "stand");
  runLocoman("stand --seconds 0.6 --out " + (d / "out").string());  // exit 1: 0.6 s is too short to stand up
  ASSERT_TRUE(fs::exists(d / "out" / "run.lmlog"));
  std::string rd;
  const std::string ex = exportAndRead(d / "out" / "run.lmlog", (d / "run.mcap").string(), 50, rd);
  // 600 cycles every 50: 12 of each sampled channel; the trunk and the 16 leg frames in each /tf.
  for (const char* c : {"/locoman/input locoman.CycleInput json 12", "/locoman/output locoman.CycleOutput json 12",
                        "/locoman/truth locoman.SimTruth json 12", "/tf foxglove.FrameTransforms json 12",
                        "/locoman/scene foxglove.SceneUpdate json 12", "/locoman/events foxglove.Log json 2"})
    EXPECT_TRUE(contains(rd, std::string(" ") + c + "\n")) << c << "\n" << rd;
  EXPECT_TRUE(contains(rd, " /locoman/can locoman.CanFrame json ")) << rd;
}

TEST(McapCoreReader, ADoorMissionsSceneHoldsTheDoor) {
  ASSERT_NO_FATAL_FAILURE(requireReader());
  const fs::path d = test::freshTempDir("locoman_mcap_core", "door");
  runLocoman("run config/missions/open_door.yaml --max-seconds 0.3 --out " + (d / "out").string());
  ASSERT_TRUE(fs::exists(d / "out" / "run.lmlog"));
  const std::string file = (d / "run.mcap").string();
  std::string rd;
  exportAndRead(d / "out" / "run.lmlog", file, 100, rd);
  std::ifstream in(file, std::ios::binary);
  const std::string b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* id : {R"("id":"door.panel")", R"("id":"door.handle")", R"("id":"door.frame_lintel")",
                         R"("id":"robot.FL_calf")", R"("child_frame_id":"RL_foot")",
                         // the cut at 0.3 s is an operator abort: an error event with the stop reason
                         R"x("level":4,"message":"mission aborted at cycle 300 (operator_abort)")x"})
    EXPECT_TRUE(contains(b, id)) << id;
}

TEST(McapCoreReader, TheReaderFailsADamagedFile) {
  ASSERT_NO_FATAL_FAILURE(requireReader());
  const fs::path d = test::freshTempDir("locoman_mcap_core", "damaged");
  runLocoman("stand --seconds 0.2 --out " + (d / "out").string());
  ASSERT_TRUE(fs::exists(d / "out" / "run.lmlog"));
  const std::string file = (d / "run.mcap").string();
  ASSERT_EQ(runLocoman("export " + (d / "out" / "run.lmlog").string() + " --mcap " + file).exit_code, 0);
  std::string b;
  {
    std::ifstream in(file, std::ios::binary);
    b.assign((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  }
  ASSERT_EQ(readMcap(file).exit_code, 0);
  const auto damaged = [&](const std::string& name, std::size_t at) {
    std::string c = b;
    c[at] = static_cast<char>(c[at] ^ 0x01);
    const std::string f = (d / name).string();
    std::ofstream(f, std::ios::binary) << c;
    return readMcap(f);
  };
  // A bit flipped in a message (its chunk's CRC), in the summary (its CRC), a file cut short.
  const CommandResult data = damaged("data.mcap", b.size() / 3);
  EXPECT_EQ(data.exit_code, 1) << data.output;
  // the library's own check of the chunk's CRC32 fails first
  EXPECT_TRUE(contains(data.output, "Incorrect chunk CRC")) << data.output;
  const CommandResult summary = damaged("summary.mcap", b.size() - 60);
  EXPECT_EQ(summary.exit_code, 1) << summary.output;
  EXPECT_TRUE(contains(summary.output, "summary CRC")) << summary.output;
  const std::string cut = (d / "cut.mcap").string();
  std::ofstream(cut, std::ios::binary) << b.substr(0, b.size() - 30);
  const CommandResult short_file = readMcap(cut);
  EXPECT_EQ(short_file.exit_code, 1) << short_file.output;
  EXPECT_TRUE(contains(short_file.output, "mcap-core: FAILED")) << short_file.output;
}

}  // namespace
}  // namespace locoman
