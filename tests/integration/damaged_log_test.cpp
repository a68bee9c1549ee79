// Issue 18, items 2, 14 and 17: a damaged run log never verifies, and the
// commands that trust a log say what is known.
//
// The damaged-log corpus is made here from one short fresh run (`stand
// --seconds 3`: 3000 cycles in blocks of 100, snapshots after cycles 999
// and 1999, index, end block, footer): cuts at several points (an empty
// file, inside the header, a log with no cycle, inside the first cycles
// block, inside a later one, at a block boundary, inside the index, the
// footer removed), a flipped byte in every block kind (header, cycles,
// snapshot, index, end) and in the footer, bytes appended. `replay --verify`,
// `diff` and `export` all reject each with exit 1 and a message naming the
// first damaged byte; the cycles affected are named too. Then
// --allow-damaged, the debugger's goto past a damaged snapshot, a hash-only
// divergence (verify and diff name what is known, never an empty list), a
// config difference named by key and both values, and a config stored in
// the log named as such when it does not load.

#include <gtest/gtest.h>

#include "support/program_runner.hpp"
#include "support/run_log_bytes.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "locoman/core/error.hpp"
#include "locoman/replay/codec.hpp"
#include "locoman/replay/log_format.hpp"
#include "locoman/replay/run_log_reader.hpp"
#include "locoman/replay/run_log_writer.hpp"

namespace locoman {
namespace {

namespace fs = std::filesystem;
using test::CommandResult;
using test::readFile;

CommandResult run(const std::string& args) { return test::runLocoman(args); }

using Block = test::LogBlock;
using test::logBlocks;
using test::logField;
using test::resealLogBlock;

class DamagedLog : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(test::freshTempDir("locoman_damaged_log", "corpus"));
    const CommandResult r = run("stand --seconds 3 --out " + (*dir_ / "run").string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    good_ = new std::string(readFile((*dir_ / "run" / "run.lmlog").string()));
    blocks_ = new std::vector<Block>(logBlocks(*good_));
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete good_;
    delete blocks_;
  }

  static const std::string& good() { return *good_; }
  static std::string goodPath() { return (*dir_ / "run" / "run.lmlog").string(); }
  /// The n-th block of `type` (n < 0: from the end).
  static const Block& block(replay::BlockType type, int n = 0) {
    std::vector<const Block*> of;
    for (const Block& b : *blocks_)
      if (b.type == type) of.push_back(&b);
    EXPECT_FALSE(of.empty());
    return *of.at(n >= 0 ? static_cast<std::size_t>(n) : of.size() - static_cast<std::size_t>(-n));
  }
  /// Writes a damaged variant of the log.
  static std::string write(const std::string& name, const std::string& bytes) {
    const std::string p = (*dir_ / (name + ".lmlog")).string();
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  }
  static std::string cut(std::size_t n) { return good().substr(0, n); }
  static std::string flip(std::size_t off) {
    std::string b = good();
    b[off] = static_cast<char>(b[off] ^ 0x04);
    return b;
  }

  /// replay --verify, diff (against the good log, both ways round) and export all exit 1 naming `message`.
  static void expectRejected(const std::string& log, const std::string& message) {
    SCOPED_TRACE(log);
    const CommandResult v = run("replay " + log + " --verify");
    EXPECT_EQ(v.exit_code, 1) << v.output;
    EXPECT_NE(v.output.find(message), std::string::npos) << v.output;
    EXPECT_EQ(v.output.find("identical\n"), std::string::npos) << v.output;
    const CommandResult d = run("diff " + goodPath() + " " + log);
    EXPECT_EQ(d.exit_code, 1) << d.output;
    EXPECT_NE(d.output.find(message), std::string::npos) << d.output;
    const CommandResult d2 = run("diff " + log + " " + log);
    EXPECT_EQ(d2.exit_code, 1) << d2.output;
    EXPECT_NE(d2.output.find(message), std::string::npos) << d2.output;
    const std::string csv = log + ".csv";
    fs::remove(csv);
    const CommandResult e = run("export " + log + " --csv " + csv);
    EXPECT_EQ(e.exit_code, 1) << e.output;
    EXPECT_NE(e.output.find(message), std::string::npos) << e.output;
    EXPECT_FALSE(fs::exists(csv)) << "export of a damaged log without --allow-damaged writes nothing";
  }

  static fs::path* dir_;
  static std::string* good_;
  static std::vector<Block>* blocks_;
};

fs::path* DamagedLog::dir_ = nullptr;
std::string* DamagedLog::good_ = nullptr;
std::vector<Block>* DamagedLog::blocks_ = nullptr;

TEST_F(DamagedLog, TheFreshRunIsWholeAndHasEveryBlockKind) {
  const CommandResult v = run("replay " + goodPath() + " --verify");
  EXPECT_EQ(v.exit_code, 0) << v.output;
  EXPECT_EQ(v.output, "3000 cycles replayed, identical\n");
  EXPECT_EQ(block(replay::BlockType::kSnapshot, 0).first, 999u);
  EXPECT_EQ(block(replay::BlockType::kSnapshot, 1).first, 1999u);
  EXPECT_EQ(block(replay::BlockType::kEnd).offset + block(replay::BlockType::kEnd).size + replay::kFooterBytes,
            good().size());
}

// Cuts: the first unreadable byte is where the cut block starts (or the end of the file), and the cycles
// after the last good one are unreadable, how many unknown (the end block is gone).
TEST_F(DamagedLog, CutLogsNeverVerify) {
  expectRejected(write("cut_empty", ""), "damaged at byte 0 (the file is empty");
  expectRejected(write("cut_in_header", cut(10)), "damaged at byte 0 (truncated");
  const Block& first = block(replay::BlockType::kCycles, 0);
  // A log with no cycle: the header alone.
  const std::string header_only = write("cut_no_cycle", cut(first.offset));
  expectRejected(header_only, "damaged at byte " + std::to_string(first.offset) +
                                  " (the log ends without its end block: run killed?); no cycle is readable");
  expectRejected(write("cut_in_first_block", cut(first.offset + 100)),
                 "damaged at byte " + std::to_string(first.offset) + " (truncated cycles block); no cycle is readable");
  const Block& b7 = block(replay::BlockType::kCycles, 7);
  ASSERT_EQ(b7.first, 700u);
  expectRejected(write("cut_in_block_7", cut(b7.offset + b7.size / 2)),
                 "damaged at byte " + std::to_string(b7.offset) +
                     " (truncated cycles block); read up to cycle 699, the last good one; the cycles after 699 are "
                     "unreadable (how many is unknown: the log's end is lost)");
  expectRejected(write("cut_at_boundary", cut(b7.offset)),
                 "damaged at byte " + std::to_string(b7.offset) + " (the log ends without its end block: run killed?); "
                 "read up to cycle 699, the last good one");
  const Block& index = block(replay::BlockType::kIndex);
  expectRejected(write("cut_in_index", cut(index.offset + 30)),
                 "damaged at byte " + std::to_string(index.offset) + " (truncated index block)");
  expectRejected(write("cut_footer", cut(good().size() - replay::kFooterBytes)),
                 "damaged at byte " + std::to_string(good().size() - replay::kFooterBytes) +
                     " (the log ends after its end block, without its footer); no cycle lost");
  expectRejected(write("cut_in_footer", cut(good().size() - 5)),
                 "damaged at byte " + std::to_string(good().size() - replay::kFooterBytes) +
                     " (no footer after the end block but 11 other bytes)");
}

// A flipped byte in a cycles block: the block's start is the first bad byte; the end block (found from the
// footer) says how many cycles are lost.
TEST_F(DamagedLog, AFlippedByteInACyclesBlockNamesTheCyclesLost) {
  const Block& b = block(replay::BlockType::kCycles, 14);
  ASSERT_EQ(b.first, 1400u);
  const std::string log = write("flip_cycles", flip(b.offset + b.size / 2));
  expectRejected(log, "damaged at byte " + std::to_string(b.offset) +
                          " (checksum mismatch in a cycles block); read up to cycle 1399, the last good one; cycles "
                          "1400..2999 (1600 of 3000) are unreadable");
  const CommandResult v = run("replay " + log + " --verify");
  EXPECT_NE(v.output.find("1400 cycles replayed, identical up to the damage: NOT VERIFIED, only cycles 0..1399"),
            std::string::npos)
      << v.output;
  // The first cycles block's header (its first-cycle field): the same, from cycle 0.
  const Block& b0 = block(replay::BlockType::kCycles, 0);
  expectRejected(write("flip_first_cycles_header", flip(b0.offset + 12)),
                 "damaged at byte " + std::to_string(b0.offset) +
                     " (checksum mismatch in a cycles block); no cycle is readable; all 3000 of the log's cycles are "
                     "unreadable");
}

TEST_F(DamagedLog, AFlippedByteInTheHeaderIsADamagedLog) {
  for (const std::size_t off : {std::size_t{1}, std::size_t{6}, std::size_t{40}}) {
    const std::string log = write("flip_header_" + std::to_string(off), flip(off));
    expectRejected(log, "damaged at byte 0 (");
    const CommandResult v = run("replay " + log + " --verify");
    EXPECT_NE(v.output.find("the header block, which holds the configs, is unreadable); no cycle is readable"),
              std::string::npos)
        << v.output;
  }
}

// Damage outside the cycles: every cycle is still read and compared, but the log is not whole: exit 1.
TEST_F(DamagedLog, DamageBesideTheCyclesIsStillDamage) {
  const Block& index = block(replay::BlockType::kIndex);
  expectRejected(write("flip_index", flip(index.offset + replay::kBlockHeaderBytes + 40)),
                 "damaged at byte " + std::to_string(index.offset) +
                     " (checksum mismatch in an index block); no cycle lost: every one of the log's 3000 cycles was read");
  const Block& end = block(replay::BlockType::kEnd);
  expectRejected(write("flip_end", flip(end.offset + replay::kBlockHeaderBytes + 2)),
                 "damaged at byte " + std::to_string(end.offset) +
                     " (checksum mismatch in an end block); no cycle lost: every one of the log's 3000 cycles was read");
  expectRejected(write("flip_footer", flip(good().size() - 3)),
                 "damaged at byte " + std::to_string(good().size() - replay::kFooterBytes) + " (a damaged footer)");
  expectRejected(write("flip_footer_offset", flip(good().size() - replay::kFooterBytes + 1)),
                 "damaged at byte " + std::to_string(good().size() - replay::kFooterBytes) +
                     " (the footer's index offset does not match the index block)");
  expectRejected(write("appended", good() + "garbage"),
                 "damaged at byte " + std::to_string(good().size()) + " (7 bytes after the footer (appended data))");
  const CommandResult v = run("replay " + write("appended", good() + "garbage") + " --verify");
  EXPECT_NE(v.output.find("3000 cycles replayed, identical: every cycle was compared, but the log is damaged at byte " +
                          std::to_string(good().size())),
            std::string::npos)
      << v.output;
  EXPECT_NE(v.output.find("the log is not whole, so it is not verified (--allow-damaged accepts it)"), std::string::npos)
      << v.output;
}

// A damaged snapshot: verify still compares every cycle (it needs no snapshot) and reports the damage.
TEST_F(DamagedLog, ADamagedSnapshotDoesNotStopVerifyButIsReported) {
  const Block& s = block(replay::BlockType::kSnapshot, 1);
  const std::string log = write("flip_snapshot", flip(s.offset + s.size / 2));
  const std::string message = "damaged at byte " + std::to_string(s.offset) +
                              " (checksum mismatch in a snapshot block); no cycle lost (verify, diff and export do not "
                              "need snapshots); the snapshot after cycle 1999 is unusable";
  expectRejected(log, message);
  const CommandResult v = run("replay " + log + " --verify");
  EXPECT_NE(v.output.find("3000 cycles replayed, identical: every cycle was compared, but the log is damaged"),
            std::string::npos)
      << v.output;
  const CommandResult a = run("replay " + log + " --verify --allow-damaged");
  EXPECT_EQ(a.exit_code, 0) << a.output;
  EXPECT_NE(a.output.find("3000 cycles replayed, identical: every cycle was compared, but the log is damaged at byte " +
                          std::to_string(s.offset) + " (checksum mismatch in a snapshot block); accepted by "
                          "--allow-damaged"),
            std::string::npos)
      << a.output;
  // The debugger's goto into the damaged snapshot's range falls back to the one before it.
  const CommandResult g = run("replay " + log + " --exec 'goto 2300;print tick'");
  EXPECT_NE(g.output.find("reached cycle 2300 from the snapshot after cycle 999 (passed over: " + log +
                          ": damaged at byte " + std::to_string(s.offset) + " (checksum mismatch"),
            std::string::npos)
      << g.output;
  EXPECT_NE(g.output.find("in.tick = 2300"), std::string::npos) << g.output;
  // And a goto before it still uses the good one.
  const CommandResult g1 = run("replay " + log + " --exec 'goto 1500'");
  EXPECT_NE(g1.output.find("reached cycle 1500 from the snapshot after cycle 999\n"), std::string::npos) << g1.output;
}

TEST_F(DamagedLog, AllowDamagedVerifiesOnlyTheReadablePrefixAndSaysSo) {
  const Block& b = block(replay::BlockType::kCycles, 7);
  const std::string log = write("allow_cut", cut(b.offset + 50));
  const CommandResult v = run("replay " + log + " --verify --allow-damaged");
  EXPECT_EQ(v.exit_code, 0) << v.output;
  EXPECT_NE(v.output.find("700 cycles replayed, identical: ONLY A PREFIX WAS VERIFIED, cycles 0..699 (the log is "
                          "damaged at byte " + std::to_string(b.offset) + " (truncated cycles block)"),
            std::string::npos)
      << v.output;
  // No readable cycle: nothing to accept.
  const CommandResult none = run("replay " + write("allow_none", cut(block(replay::BlockType::kCycles, 0).offset)) +
                                 " --verify --allow-damaged");
  EXPECT_EQ(none.exit_code, 1) << none.output;
  EXPECT_NE(none.output.find("0 cycles replayed: no cycle is readable, nothing was verified"), std::string::npos)
      << none.output;
  // --allow-damaged is a --verify option.
  const CommandResult bad = run("replay " + log + " --allow-damaged");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("--allow-damaged goes with --verify"), std::string::npos) << bad.output;
  // export --allow-damaged writes the readable cycles and says that is all it wrote.
  const std::string csv = (*dir_ / "allow_cut.csv").string();
  const CommandResult e = run("export " + log + " --csv " + csv + " --allow-damaged");
  EXPECT_EQ(e.exit_code, 0) << e.output;
  EXPECT_NE(e.output.find("ONLY cycles 0..699 were exported (accepted by --allow-damaged)"), std::string::npos)
      << e.output;
  const std::string text = readFile(csv);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 701) << "a header row and 700 cycles";
}

// A whole log that holds no cycle (closed at once): nothing was verified or exported, exit 1.
TEST_F(DamagedLog, AWholeLogWithNoCycleVerifiesNothing) {
  const replay::RunLogReader good_log(goodPath());
  const std::string path = (*dir_ / "closed_empty.lmlog").string();
  {
    replay::RunLogWriter w(path, good_log.header());
    ASSERT_TRUE(w.close(replay::EndReason::kCompleted)) << w.error();
  }
  const replay::RunLogReader empty(path);
  ASSERT_TRUE(empty.completeness().whole()) << empty.damage();
  const CommandResult v = run("replay " + path + " --verify");
  EXPECT_EQ(v.exit_code, 1) << v.output;
  EXPECT_EQ(v.output, "0 cycles replayed: the log holds no cycle, nothing was verified\n");
  const CommandResult e = run("export " + path + " --csv " + path + ".csv");
  EXPECT_EQ(e.exit_code, 1) << e.output;
  EXPECT_EQ(e.output, "locoman export: nothing exported: the log holds no cycle\n");
  EXPECT_FALSE(fs::exists(path + ".csv"));
  const CommandResult d = run("diff " + goodPath() + " " + path);
  EXPECT_EQ(d.exit_code, 1) << d.output;
  EXPECT_NE(d.output.find("B has no cycles"), std::string::npos) << d.output;
}

// The reader itself, over many flipped bytes (every block's first bytes, and positions spread over the
// whole log): never whole, and what it still returns is the good log's own.
TEST_F(DamagedLog, TheReaderNeverReportsAFlippedByteAsWhole) {
  const std::vector<std::uint8_t> bytes(good().begin(), good().end());
  const replay::RunLogReader truth(bytes, "good.lmlog");
  ASSERT_TRUE(truth.completeness().whole()) << truth.damage();
  std::vector<std::size_t> positions;
  for (const Block& b : *blocks_)
    for (std::size_t k = 0; k < replay::kBlockHeaderBytes + 2; ++k) positions.push_back(b.offset + k);
  for (std::size_t k = 0; k < replay::kFooterBytes; ++k) positions.push_back(bytes.size() - 1 - k);
  for (std::size_t p = 0; p < bytes.size(); p += bytes.size() / 401) positions.push_back(p);
  for (const std::size_t p : positions) {
    std::vector<std::uint8_t> b = bytes;
    b[p] ^= 0x20;
    try {
      const replay::RunLogReader r(b, "flipped.lmlog");
      ASSERT_FALSE(r.completeness().whole()) << "byte " << p;
      ASSERT_FALSE(r.damage().empty()) << "byte " << p;
      ASSERT_LE(r.completeness().firstBadByte(), p) << "the damage starts at or before the flipped byte";
      if (r.empty()) continue;
      ASSERT_EQ(r.firstCycle(), truth.firstCycle());
      ASSERT_LE(r.lastCycle(), truth.lastCycle());
      for (std::uint64_t c = r.firstCycle(); c <= r.lastCycle(); c += 37)
        ASSERT_EQ(r.outputHash(c), truth.outputHash(c)) << "byte " << p << ", cycle " << c;
      ASSERT_EQ(r.outputHash(r.lastCycle()), truth.outputHash(r.lastCycle()));
    } catch (const locoman::Error& e) {
      // Only a damaged header stops the reader (exit 1), naming byte 0.
      ASSERT_LT(p, block(replay::BlockType::kHeader).size) << e.what();
      ASSERT_NE(std::string(e.what()).find("damaged at byte 0"), std::string::npos) << e.what();
    }
  }
}

/// The good log with the output hash of the first hash-only cycle in the 4th cycles block changed (and
/// the block resealed, so the log is whole): a divergence only the hash shows. Returns that cycle.
std::uint64_t forgeHashOnlyDivergence(std::string& b, const Block& blk) {
  std::size_t off = blk.offset + replay::kBlockHeaderBytes;
  std::uint64_t cycle = blk.first;
  bool input_seen = false;
  while (off < blk.offset + blk.size - replay::kBlockTrailerBytes) {
    const auto type = static_cast<replay::RecordType>(static_cast<std::uint8_t>(b[off]));
    const std::uint16_t len = logField<std::uint16_t>(b, off + 2);
    if (type == replay::RecordType::kOutputHash && cycle > blk.first + 3) {
      b[off + 4] = static_cast<char>(b[off + 4] ^ 0x01);
      resealLogBlock(b, blk.offset);
      return cycle;
    }
    if (type == replay::RecordType::kInput) input_seen = true;
    else if (input_seen && type != replay::RecordType::kTruth) ++cycle;
    off += 4 + len;
  }
  ADD_FAILURE() << "no hash-only cycle in the block";
  return 0;
}

TEST_F(DamagedLog, AHashOnlyDivergenceSaysWhatIsKnown) {
  std::string b = good();
  const std::uint64_t n = forgeHashOnlyDivergence(b, block(replay::BlockType::kCycles, 3));
  const std::string log = write("hash_only", b);
  const CommandResult v = run("replay " + log + " --verify");
  EXPECT_EQ(v.exit_code, 1) << v.output;
  const std::string c = std::to_string(n);
  EXPECT_NE(v.output.find("cycle " + c + ": the replayed output differs from the log (" + std::to_string(n + 1) +
                          " cycles replayed)\n  the log holds the input and only the output's hash for cycle " + c +
                          ": the output hash differs, which fields differ cannot be told there\n  at cycle "),
            std::string::npos)
      << v.output;
  EXPECT_NE(v.output.find(", the next cycle with a full output record, the replayed output equals the logged one in "
                          "every field\n"),
            std::string::npos)
      << v.output;
  EXPECT_EQ(v.output.find("fields that differ"), std::string::npos) << "never a heading over an empty list\n" << v.output;
  // diff: never "the outputs differ" with no field under it.
  const CommandResult d = run("diff " + goodPath() + " " + log);
  EXPECT_EQ(d.exit_code, 1) << d.output;
  EXPECT_NE(d.output.find("cycle " + c + ": the outputs differ: the logged output hashes differ, but the outputs "
                          "rebuilt by replaying both logs are equal in every field (A logs only the output's hash, B "
                          "logs only the output's hash at cycle " + c + "); warning: the replay of B does not "
                          "reproduce its own logged hash here: run replay --verify\n"),
            std::string::npos)
      << d.output;
  EXPECT_EQ(d.output.find("differ\n"), std::string::npos) << d.output;
}

TEST_F(DamagedLog, DiffNamesTheConfigTheKeyAndBothValues) {
  std::string stand = readFile("config/controller/stand.yaml");
  const std::string from = "settle_time_s: 0.5", to = "settle_time_s: 0.4";
  ASSERT_NE(stand.find(from), std::string::npos);
  stand.replace(stand.find(from), from.size(), to);
  const std::string cfg = (*dir_ / "stand_b.yaml").string();
  std::ofstream(cfg) << stand;
  const std::string a = (*dir_ / "cfg_a").string(), b = (*dir_ / "cfg_b").string();
  // Runs too short to hold (exit 1) still write their logs.
  run("stand --seconds 0.5 --out " + a);
  run("stand --seconds 0.5 --stand-config " + cfg + " --out " + b);
  ASSERT_TRUE(fs::exists(a + "/run.lmlog") && fs::exists(b + "/run.lmlog"));
  const CommandResult d = run("diff " + a + "/run.lmlog " + b + "/run.lmlog");
  EXPECT_EQ(d.exit_code, 1) << d.output;
  EXPECT_NE(d.output.find("header: config 'stand' differs (config/controller/stand.yaml vs " + cfg +
                          "): key 'crouch.settle_time_s': A 0.5, B 0.4\n"),
            std::string::npos)
      << d.output;
}

TEST_F(DamagedLog, AStoredConfigThatDoesNotLoadIsNamedAsStoredInTheLog) {
  std::string b = good();
  const std::string from = "mass_kg: 11.644", to = "mass_kg: -1.644";
  const std::size_t pos = b.find(from);
  ASSERT_NE(pos, std::string::npos);
  ASSERT_LT(pos, block(replay::BlockType::kHeader).size);
  b.replace(pos, from.size(), to);
  resealLogBlock(b, 0);
  const std::string log = write("bad_stored_robot", b);
  const CommandResult v = run("replay " + log + " --verify");
  EXPECT_EQ(v.exit_code, 2) << v.output;
  EXPECT_NE(v.output.find("the robot config stored in " + log + " (from config/robot/aliengo.yaml)"), std::string::npos)
      << v.output;
}

}  // namespace
}  // namespace locoman
