// candump log writer and reader: exact line format, round trip, a log written
// by can-utils' candump, and errors with line numbers.

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "locoman/can/candump.hpp"
#include "locoman/can/candump_bus_logger.hpp"
#include "locoman/core/error.hpp"

namespace locoman {
namespace {

CanFrame data(std::uint32_t id, std::initializer_list<std::uint8_t> bytes, bool extended = false) {
  CanFrame f;
  f.id = id;
  f.extended = extended;
  for (auto b : bytes) f.data[f.dlc++] = b;
  return f;
}

std::string errorOf(const std::string& text) {
  std::istringstream is(text);
  CandumpReader r(is, "t.log");
  CandumpRecord rec;
  try {
    while (r.next(rec)) {
    }
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Candump, FormatsLinesLikeCandump) {
  EXPECT_EQ(formatCandumpLine(1700000000123456ULL, "vcan0", data(0x141, {0x01, 0x23, 0x45, 0x67, 0x89, 0xAB, 0xCD, 0xEF})),
            "(1700000000.123456) vcan0 141#0123456789ABCDEF");
  // Simulation time: tick 1234 at 1 ms -> 1.234 s, seconds padded to 10 digits like candump.
  EXPECT_EQ(formatCandumpLine(tickTimestampUs(1234), "sim", data(0x7FF, {})), "(0000000001.234000) sim 7FF#");
  EXPECT_EQ(formatCandumpLine(5, "can0", data(0x1ABCDEF0, {0x11}, true)), "(0000000000.000005) can0 1ABCDEF0#11");
  CanFrame r;
  r.id = 0x124;
  r.rtr = true;
  EXPECT_EQ(formatCandumpLine(0, "vcan0", r), "(0000000000.000000) vcan0 124#R");
  r.dlc = 3;
  EXPECT_EQ(formatCandumpLine(0, "vcan0", r), "(0000000000.000000) vcan0 124#R3");
  CanFrame e;
  e.error = true;
  e.id = 0x40;
  e.dlc = 8;
  EXPECT_EQ(formatCandumpLine(0, "vcan0", e), "(0000000000.000000) vcan0 20000040#0000000000000000");
  EXPECT_EQ(tickTimestampUs(10, 1000, 1700000000000000ULL), 1700000000010000ULL);
}

TEST(Candump, WriterRejectsBadInput) {
  std::ostringstream os;
  EXPECT_THROW(CandumpWriter(os, ""), Error);
  EXPECT_THROW(CandumpWriter(os, "a name"), Error);
  EXPECT_THROW(CandumpWriter(os, "sixteen_chars_xx"), Error);
  CandumpWriter w(os, "vcan0");
  CanFrame bad = data(0x800, {1});
  EXPECT_THROW(w.write(0, bad), Error);
  EXPECT_THROW(CandumpWriter("/nonexistent-dir/x.log", "vcan0"), Error);
}

TEST(Candump, RoundTripThroughAFile) {
  std::vector<CanFrame> frames;
  for (int k = 0; k < 50; ++k) {
    CanFrame f;
    f.extended = (k % 5 == 1);
    f.id = f.extended ? (0x1F000000u + 977u * k) & CanFrame::kExtendedMask : (0x10u + 37u * k) & 0x7FFu;
    f.dlc = static_cast<std::uint8_t>(k % 9);
    for (int i = 0; i < f.dlc; ++i) f.data[i] = static_cast<std::uint8_t>(k * 31 + i * 7);
    if (k % 7 == 3) {
      f.rtr = true;
    }
    if (k % 11 == 4) {
      f = CanFrame{};
      f.error = true;
      f.id = 0x04;
      f.dlc = 8;
      f.data[1] = 0x20;
    }
    frames.push_back(f);
  }
  const std::string path = ::testing::TempDir() + "locoman_candump_roundtrip.log";
  {
    CandumpWriter w(path, "vcan0");
    for (std::size_t k = 0; k < frames.size(); ++k) w.write(tickTimestampUs(k), frames[k]);
    w.write(tickTimestampUs(99), "can1", frames[0]);
    w.flush();
    EXPECT_EQ(w.linesWritten(), frames.size() + 1);
  }
  const auto recs = readCandumpFile(path);
  ASSERT_EQ(recs.size(), frames.size() + 1);
  for (std::size_t k = 0; k < frames.size(); ++k) {
    EXPECT_EQ(recs[k].timestamp_us, k * 1000) << k;
    EXPECT_EQ(recs[k].interface, "vcan0");
    EXPECT_EQ(recs[k].line, static_cast<int>(k + 1));
    // An RTR frame carries no data: the log keeps its DLC only.
    CanFrame expect = frames[k];
    if (expect.rtr) expect.data = {};
    EXPECT_EQ(recs[k].frame, expect) << k << ": " << formatCandumpLine(0, "x", frames[k]);
    EXPECT_EQ(recs[k].frame.rtr, frames[k].rtr);
  }
  EXPECT_EQ(recs.back().interface, "can1");
  EXPECT_EQ(recs.back().timestamp_us, 99000u);
  std::remove(path.c_str());
}

// tests/data/can/candump_vcan0.log was written by can-utils 2020.11
// `candump -L vcan0,0:0,#FFFFFFFF` inside the UML vcan (see docs/can.md),
// from cansend frames including two error frames.
TEST(Candump, ReadsALogWrittenByCandump) {
  const auto recs = readCandumpFile("tests/data/can/candump_vcan0.log");
  ASSERT_EQ(recs.size(), 11u);
  EXPECT_EQ(recs[0].timestamp_us, 1797053609783649ULL);
  EXPECT_EQ(recs[0].interface, "vcan0");
  EXPECT_EQ(recs[0].frame, data(0x141, {0x01, 0x23, 0x45, 0x67, 0x89, 0xAB, 0xCD, 0xEF}));
  EXPECT_EQ(recs[1].frame, data(0x001, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFC}));  // MIT "enter motor mode"
  EXPECT_EQ(recs[2].frame, data(0x7FF, {}));
  EXPECT_EQ(recs[3].frame, data(0x000, {0x00}));
  EXPECT_EQ(recs[4].frame, data(0x1ABCDEF0, {0x11, 0x22, 0x33}, true));
  EXPECT_TRUE(recs[5].frame.rtr);
  EXPECT_EQ(recs[5].frame.id, 0x124u);
  EXPECT_EQ(recs[5].frame.dlc, 0);
  EXPECT_TRUE(recs[6].frame.rtr);
  EXPECT_EQ(recs[6].frame.dlc, 3);
  EXPECT_TRUE(recs[7].frame.rtr);
  EXPECT_TRUE(recs[7].frame.extended);
  EXPECT_EQ(recs[7].frame.id, 1u);
  EXPECT_TRUE(recs[8].frame.error);
  EXPECT_EQ(recs[8].frame.id, can_error::kBusOff);
  EXPECT_EQ(recs[8].frame.dlc, 8);
  EXPECT_TRUE(recs[9].frame.error);
  EXPECT_EQ(recs[9].frame.id, can_error::kController);
  EXPECT_EQ(recs[9].frame.data[1], can_error::kCtrlRxWarning);
  EXPECT_EQ(recs[10].frame, data(0x123, {0xDE, 0xAD, 0xBE, 0xEF}));
  // Writing the records again reproduces candump's lines byte for byte.
  std::ifstream in("tests/data/can/candump_vcan0.log");
  std::string line;
  for (const auto& r : recs) {
    ASSERT_TRUE(std::getline(in, line));
    EXPECT_EQ(formatCandumpLine(r.timestamp_us, r.interface, r.frame), line);
  }
}

TEST(Candump, BusLoggerWritesWireTrafficWithTickTimestamps) {
  std::ostringstream os;
  CandumpWriter w(os, "sim");
  CandumpBusLogger logger(w);
  VirtualCanBus bus;
  bus.setObserver(&logger);
  CanEndpointFaults f;
  f.tx.drop_every_n = 2;  // dropped frames never reach the wire, nor the log
  bus.setFaults(1, f);
  bus.endpoint(0).send(data(0x001, {0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFC}));
  bus.advance();
  bus.advance();
  bus.endpoint(1).send(data(0x000, {0x01, 0x80}));
  bus.endpoint(1).send(data(0x000, {0x01, 0x81}));
  EXPECT_EQ(os.str(),
            "(0000000000.000000) sim 001#FFFFFFFFFFFFFFFC\n"
            "(0000000000.002000) sim 000#0180\n");
}

TEST(Candump, SkipsLinesNotStartingWithParenLikeCanplayer) {
  std::istringstream is(
      "# comment\n"
      "\n"
      "  (1.000000) vcan0 123#00\n"
      "(0000000001.000000) vcan0 123#11.22\r\n"
      "garbage\n"
      "(0000000002.500000) vcan0 456#33 R\n");
  CandumpReader r(is, "t.log");
  CandumpRecord rec;
  ASSERT_TRUE(r.next(rec));
  EXPECT_EQ(rec.line, 4);
  EXPECT_EQ(rec.frame, data(0x123, {0x11, 0x22}));
  ASSERT_TRUE(r.next(rec));
  EXPECT_EQ(rec.line, 6);
  EXPECT_EQ(rec.timestamp_us, 2500000u);
  EXPECT_FALSE(r.next(rec));
  EXPECT_EQ(r.skipped(), 4);
}

TEST(Candump, ReportsMalformedLinesWithFileAndLine) {
  const std::string ok = "(0000000001.000000) vcan0 123#00\n";
  struct Case {
    std::string line;
    std::string expect;
  };
  const Case cases[] = {
      {"(1.00000) vcan0 123#00", "6 digits of microseconds"},
      {"(x.000000) vcan0 123#00", "expected seconds"},
      {"(1.000000 vcan0 123#00", "expected ')'"},
      {"(1.000000)vcan0 123#00", "space after the timestamp"},
      {"(1.000000) vcan0", "missing frame"},
      {"(1.000000) vcan0 1234#00", "3 (standard) or 8 (extended)"},
      {"(1.000000) vcan0 800#00", "above 0x7FF"},
      {"(1.000000) vcan0 40000000#00", "above 0x1FFFFFFF"},
      {"(1.000000) vcan0 60000000#00", "flag bits other than CAN_ERR_FLAG"},
      {"(1.000000) vcan0 123-00", "expected '#'"},
      {"(1.000000) vcan0 123#0", "pairs of hex digits"},
      {"(1.000000) vcan0 123#0G", "pairs of hex digits"},
      {"(1.000000) vcan0 123#000000000000000000", "more than 8 data bytes"},
      {"(1.000000) vcan0 123##1112233", "CAN FD"},
      {"(1.000000) vcan0 123#R9", "DLC above 8"},
      {"(1.000000) vcan0 123#00 extra", "unexpected text 'extra'"},
      {"(1.000000) vcan0 123#0011223344556677_9", "'_' suffix"},
      {"(1.000000) averyveryverylongname 123#00", "longer than 15"},
  };
  for (const auto& c : cases) {
    const std::string msg = errorOf(ok + ok + c.line + "\n" + ok);
    EXPECT_NE(msg.find("t.log:3: "), std::string::npos) << c.line << " -> " << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.line << " -> " << msg;
  }
  EXPECT_EQ(errorOf(ok + ok), "");
  EXPECT_THROW(CandumpReader("/nonexistent/file.log"), Error);
}

}  // namespace
}  // namespace locoman
