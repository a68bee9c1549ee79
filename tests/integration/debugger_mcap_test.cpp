// `locoman export LOG --mcap FILE` (issue 22, item 7), read back by a reader
// written here from the format's specification (mcap.dev/spec), independent of
// the writer: the magic at both ends, every record's framing (opcode, u64
// length, within the file), the known opcodes in their sections, the Data End
// CRC32 over the data section and the Footer's CRC32 over the summary, the
// Summary Offset groups, the chunks (their CRC32, their records) with their message indexes and the
// summary's chunk indexes, Statistics against the messages counted, each
// channel's schema, messages in time order with the cycle's time, JSON that
// parses (core/json_check.hpp).

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "locoman/core/json_check.hpp"
#include "support/program_runner.hpp"

namespace locoman {
namespace {

namespace fs = std::filesystem;
using test::CommandResult;
using test::readFile;
using test::runLocoman;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// CRC-32 (ISO-HDLC), bit by bit: a second implementation, not the writer's table.
std::uint32_t crcBitwise(const std::string& b, std::size_t from, std::size_t to) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = from; i < to; ++i) {
    c ^= static_cast<std::uint8_t>(b[i]);
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

struct Reader {
  const std::string& b;
  std::size_t p;
  std::size_t end;
  bool ok = true;
  std::uint64_t le(int n) {
    if (p + n > end) {
      ok = false;
      return 0;
    }
    std::uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(static_cast<std::uint8_t>(b[p + i])) << (8 * i);
    p += n;
    return v;
  }
  std::string str() {
    const std::uint64_t n = le(4);
    if (!ok || p + n > end) {
      ok = false;
      return {};
    }
    std::string s = b.substr(p, n);
    p += n;
    return s;
  }
};

struct Record {
  std::uint8_t op;
  std::size_t offset;  ///< of the opcode
  std::size_t content, length;
};

struct Parsed {
  std::vector<Record> records;
  std::map<std::uint16_t, std::string> schema_name, schema_encoding, schema_data;
  std::map<std::uint16_t, std::uint16_t> channel_schema;
  std::map<std::uint16_t, std::string> channel_topic, channel_encoding;
  std::map<std::uint16_t, std::uint64_t> messages;
  std::map<std::uint16_t, std::vector<std::string>> data;
  std::map<std::uint16_t, std::vector<std::uint64_t>> times;
};

const char kMagic[] = "\x89MCAP0\r\n";

/// Parses the whole file; every failed expectation is reported.
Parsed parse(const std::string& b) {
  Parsed r;
  EXPECT_GE(b.size(), 16u + 9u);
  EXPECT_EQ(b.substr(0, 8), std::string(kMagic, 8)) << "leading magic";
  EXPECT_EQ(b.substr(b.size() - 8), std::string(kMagic, 8)) << "trailing magic";
  std::size_t p = 8;
  const std::size_t end = b.size() - 8;
  bool data_end = false;
  std::uint64_t chunks = 0, chunk_indexes = 0, indexed = 0;
  std::size_t chunk_records = 0;
  std::map<std::uint64_t, std::pair<std::uint16_t, std::uint64_t>> chunk_messages;  // offset in the chunk -> channel, time
  std::map<std::uint64_t, std::uint64_t> chunk_at;                                  // chunk record offset -> its length
  while (p < end) {
    Reader h{b, p, end};
    Record rec;
    rec.op = static_cast<std::uint8_t>(h.le(1));
    rec.length = h.le(8);
    rec.offset = p;
    rec.content = h.p;
    EXPECT_TRUE(h.ok && rec.content + rec.length <= end) << "record at " << p << " runs past the file";
    if (!h.ok || rec.content + rec.length > end) return r;
    r.records.push_back(rec);
    Reader c{b, rec.content, rec.content + rec.length};
    switch (rec.op) {
      case 0x01:  // Header
        EXPECT_EQ(p, 8u) << "the header is the first record";
        c.str();
        EXPECT_TRUE(contains(c.str(), "locoman"));
        break;
      case 0x03: {  // Schema
        const auto id = static_cast<std::uint16_t>(c.le(2));
        EXPECT_NE(id, 0);
        const std::string name = c.str(), enc = c.str(), data = c.str();
        if (!data_end) {
          r.schema_name[id] = name;
          r.schema_encoding[id] = enc;
          r.schema_data[id] = data;
        } else {
          EXPECT_EQ(r.schema_data[id], data) << "the summary's copy of schema " << id;
        }
        break;
      }
      case 0x04: {  // Channel
        const auto id = static_cast<std::uint16_t>(c.le(2));
        const auto schema = static_cast<std::uint16_t>(c.le(2));
        const std::string topic = c.str(), enc = c.str();
        c.str();  // metadata map
        EXPECT_TRUE(r.schema_name.count(schema)) << "channel " << id << " names schema " << schema << " before it";
        if (!data_end) {
          r.channel_schema[id] = schema;
          r.channel_topic[id] = topic;
          r.channel_encoding[id] = enc;
        } else {
          EXPECT_EQ(r.channel_topic[id], topic) << "the summary's copy of channel " << id;
        }
        break;
      }
      case 0x05:  // Message (the writer puts them in chunks)
        ADD_FAILURE() << "a message outside a chunk at " << p;
        break;
      case 0x06: {  // Chunk: its time range, size, CRC, no compression, then records (messages only)
        EXPECT_FALSE(data_end) << "a chunk after Data End";
        const std::uint64_t start_time = c.le(8), end_time = c.le(8), size = c.le(8);
        const auto crc = static_cast<std::uint32_t>(c.le(4));
        EXPECT_EQ(c.str(), "") << "uncompressed";
        const std::uint64_t records = c.le(8);
        EXPECT_EQ(records, size);
        EXPECT_EQ(c.p + records, rec.content + rec.length) << "the chunk's records fill it";
        EXPECT_EQ(crc, crcBitwise(b, c.p, c.p + records)) << "chunk CRC32";
        chunk_records = c.p;
        chunk_messages.clear();
        ++chunks;
        std::size_t q = c.p;
        while (q < rec.content + rec.length) {
          Reader h2{b, q, rec.content + rec.length};
          const auto op = static_cast<std::uint8_t>(h2.le(1));
          const std::uint64_t len = h2.le(8);
          EXPECT_EQ(op, 0x05) << "a chunk holds messages";
          EXPECT_TRUE(h2.ok && h2.p + len <= rec.content + rec.length) << "chunk record at " << q;
          if (!h2.ok || h2.p + len > rec.content + rec.length) break;
          Reader m{b, h2.p, h2.p + len};
          const auto ch = static_cast<std::uint16_t>(m.le(2));
          m.le(4);
          const std::uint64_t log_time = m.le(8), publish_time = m.le(8);
          EXPECT_TRUE(r.channel_topic.count(ch)) << "message on channel " << ch << " before its Channel record";
          EXPECT_EQ(log_time, publish_time);
          EXPECT_TRUE(log_time >= start_time && log_time <= end_time) << "a message outside its chunk's time range";
          ++r.messages[ch];
          r.times[ch].push_back(log_time);
          r.data[ch].push_back(b.substr(m.p, h2.p + len - m.p));
          chunk_messages[q - chunk_records] = {ch, log_time};
          q = h2.p + len;
        }
        chunk_at[p] = rec.length + 9;
        break;
      }
      case 0x07: {  // Message Index: each (time, offset) names a message of the chunk before it
        const auto ch = static_cast<std::uint16_t>(c.le(2));
        const std::uint64_t bytes = c.le(4);
        EXPECT_EQ(bytes % 16, 0u);
        for (std::uint64_t i = 0; i < bytes / 16; ++i) {
          const std::uint64_t time = c.le(8), at = c.le(8);
          const auto it = chunk_messages.find(at);
          EXPECT_TRUE(it != chunk_messages.end() && it->second.first == ch && it->second.second == time)
              << "message index of channel " << ch << ": no such message at offset " << at;
          ++indexed;
        }
        break;
      }
      case 0x08: {  // Chunk Index (summary): where each chunk is, its length
        EXPECT_TRUE(data_end);
        c.le(8);
        c.le(8);
        const std::uint64_t start = c.le(8), length = c.le(8);
        EXPECT_TRUE(chunk_at.count(start) && chunk_at[start] == length) << "chunk index: no chunk of that length at " << start;
        ++chunk_indexes;
        break;
      }
      case 0x0F: {  // Data End: the CRC of every byte before it
        const std::uint32_t crc = static_cast<std::uint32_t>(c.le(4));
        EXPECT_EQ(crc, crcBitwise(b, 0, p)) << "data section CRC32";
        data_end = true;
        break;
      }
      case 0x0B: {  // Statistics
        EXPECT_TRUE(data_end);
        const std::uint64_t count = c.le(8);
        std::uint64_t counted = 0;
        for (const auto& [ch, n] : r.messages) counted += n;
        EXPECT_EQ(count, counted) << "statistics: message count";
        EXPECT_EQ(c.le(2), r.schema_name.size());
        EXPECT_EQ(c.le(4), r.channel_topic.size());
        c.le(4);
        c.le(4);
        EXPECT_EQ(c.le(4), chunks) << "statistics: chunks";
        const std::uint64_t first = c.le(8), last = c.le(8);
        EXPECT_LE(first, last);
        Reader m{b, c.p + 4, c.p + 4 + static_cast<std::size_t>(c.le(4))};
        while (m.p < m.end) {
          const auto ch = static_cast<std::uint16_t>(m.le(2));
          EXPECT_EQ(m.le(8), r.messages[ch]) << "statistics: messages of channel " << ch;
        }
        break;
      }
      case 0x0E: {  // Summary Offset: a group of records of one opcode
        const auto op = static_cast<std::uint8_t>(c.le(1));
        const std::uint64_t start = c.le(8), length = c.le(8);
        std::uint64_t covered = 0;
        for (const Record& x : r.records)
          if (x.offset >= start && x.offset < start + length) {
            EXPECT_EQ(x.op, op) << "summary offset group of opcode " << int(op);
            covered += 9 + x.length;
          }
        EXPECT_EQ(covered, length);
        break;
      }
      case 0x02: {  // Footer: the last record
        const std::uint64_t summary_start = c.le(8), summary_offset_start = c.le(8);
        const std::uint32_t crc = static_cast<std::uint32_t>(c.le(4));
        EXPECT_EQ(rec.content + rec.length, end) << "the footer is the last record";
        EXPECT_GT(summary_start, 8u);
        EXPECT_GT(summary_offset_start, summary_start);
        EXPECT_EQ(static_cast<std::uint8_t>(b[summary_start]), 0x03) << "the summary starts with the schemas";
        EXPECT_EQ(static_cast<std::uint8_t>(b[summary_offset_start]), 0x0E);
        EXPECT_EQ(crc, crcBitwise(b, summary_start, rec.content + 16)) << "summary CRC32";
        break;
      }
      default:
        ADD_FAILURE() << "unexpected opcode " << int(rec.op) << " at " << p;
    }
    EXPECT_TRUE(c.ok) << "record of opcode " << int(rec.op) << " at " << p << " is shorter than its fields";
    p = rec.content + rec.length;
  }
  EXPECT_EQ(p, end);
  EXPECT_TRUE(data_end);
  EXPECT_GT(chunks, 0u);
  EXPECT_EQ(chunk_indexes, chunks) << "a chunk index per chunk";
  std::uint64_t counted = 0;
  for (const auto& [ch, n] : r.messages) counted += n;
  EXPECT_EQ(indexed, counted) << "every message in a message index";
  return r;
}

TEST(DebuggerMcap, AStandRunReadsBackRecordByRecord) {
  const fs::path d = test::freshTempDir("locoman_debugger_mcap", "stand");
  const CommandResult run = runLocoman("stand --seconds 0.6 --out " + (d / "out").string());
  ASSERT_TRUE(fs::exists(d / "out" / "run.lmlog")) << run.output;
  const std::string file = (d / "run.mcap").string();
  const CommandResult r = runLocoman("export " + (d / "out" / "run.lmlog").string() + " --mcap " + file + " --every 50");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // 600 cycles: input, output and the simulator's truth at cycles 0, 50, ..., 550; the phases crouch (0) and
  // standing_up (500); the trunk's transform from the truth.
  EXPECT_TRUE(contains(r.output, "export: 600 cycles, 36 input, output and truth messages (every 50 cycles), 12 transforms, 12 scene updates, "))
      << r.output;
  EXPECT_TRUE(contains(r.output, " CAN frames, 2 events -> ")) << r.output;
  // The CAN frames of every cycle, counted from the CSV export's list sizes (in.can_rx.size, out.can_tx.size).
  const std::string csv = (d / "run.csv").string();
  ASSERT_EQ(runLocoman("export " + (d / "out" / "run.lmlog").string() + " --csv " + csv).exit_code, 0);
  std::uint64_t frames = 0;
  {
    const std::string t = readFile(csv);
    std::vector<std::string> header;
    std::size_t line_end = t.find('\n'), rx = 0, tx = 0;
    std::string cell;
    for (std::size_t i = 0; i <= line_end; ++i) {
      if (i == line_end || t[i] == ',') {
        if (cell == "in.can_rx.size") rx = header.size();
        if (cell == "out.can_tx.size") tx = header.size();
        header.push_back(cell);
        cell.clear();
      } else {
        cell += t[i];
      }
    }
    ASSERT_GT(rx + tx, 0u);
    for (std::size_t at = line_end + 1; at < t.size();) {
      const std::size_t e = t.find('\n', at);
      std::vector<std::string> cells(1);
      for (std::size_t i = at; i < e; ++i) {
        if (t[i] == ',') cells.emplace_back();
        else cells.back() += t[i];
      }
      frames += std::stoul(cells.at(rx)) + std::stoul(cells.at(tx));
      at = e + 1;
    }
  }
  EXPECT_GT(frames, 600u);
  EXPECT_TRUE(contains(r.output, ", " + std::to_string(frames) + " CAN frames, ")) << r.output;
  const std::string b = readFile(file);
  const Parsed p = parse(b);
  std::map<std::string, std::uint16_t> by_topic;
  for (const auto& [id, topic] : p.channel_topic) by_topic[topic] = id;
  ASSERT_EQ(by_topic.size(), 7u);
  const std::uint16_t scene = by_topic.at("/locoman/scene");
  EXPECT_EQ(p.messages.at(scene), 12u);
  EXPECT_EQ(p.schema_name.at(p.channel_schema.at(scene)), "foxglove.SceneUpdate");
  EXPECT_TRUE(contains(p.data.at(scene)[0], R"("frame_id":"base","id":"robot.trunk","lifetime":)")) << p.data.at(scene)[0];
  const std::uint16_t in = by_topic.at("/locoman/input"), out = by_topic.at("/locoman/output"),
                      ev = by_topic.at("/locoman/events");
  EXPECT_EQ(p.messages.at(in), 12u);
  EXPECT_EQ(p.messages.at(by_topic.at("/locoman/truth")), 12u);
  EXPECT_EQ(p.messages.at(out), 12u);
  EXPECT_EQ(p.messages.at(ev), 2u);
  const std::uint16_t can = by_topic.at("/locoman/can");
  EXPECT_EQ(p.messages.at(can), frames);
  EXPECT_EQ(p.schema_name.at(p.channel_schema.at(can)), "locoman.CanFrame");
  EXPECT_TRUE(contains(p.data.at(can)[0], R"({"direction":")")) << p.data.at(can)[0];
  EXPECT_TRUE(contains(p.data.at(can)[0], R"(","frame":{"id":)")) << p.data.at(can)[0];
  for (std::size_t i = 1; i < p.times.at(can).size(); ++i) EXPECT_LE(p.times.at(can)[i - 1], p.times.at(can)[i]);
  const std::uint16_t tf = by_topic.at("/tf");
  EXPECT_EQ(p.messages.at(tf), 12u);
  EXPECT_EQ(p.schema_name.at(p.channel_schema.at(tf)), "foxglove.FrameTransforms");
  EXPECT_TRUE(contains(p.data.at(tf)[1], R"({"transforms":[{"timestamp":{"sec":0,"nsec":50000000},"parent_frame_id":)"
                                         R"("world","child_frame_id":"base","translation":{"x":)"))
      << p.data.at(tf)[1];
  EXPECT_EQ(p.schema_name.at(p.channel_schema.at(in)), "locoman.CycleInput");
  EXPECT_EQ(p.schema_name.at(p.channel_schema.at(ev)), "foxglove.Log");
  for (const auto& [id, enc] : p.channel_encoding) EXPECT_EQ(enc, "json");
  for (const auto& [id, enc] : p.schema_encoding) EXPECT_EQ(enc, "jsonschema");
  for (const auto& [id, schema] : p.schema_data) EXPECT_EQ(jsonSyntaxError(schema), "") << schema.substr(0, 200);
  // Times: the cycle x 1 ms in ns, in order.
  for (std::size_t i = 0; i < p.times.at(in).size(); ++i) EXPECT_EQ(p.times.at(in)[i], i * 50u * 1000000u);
  EXPECT_EQ(p.times.at(ev), (std::vector<std::uint64_t>{0u, 500u * 1000000u}));
  for (const auto& [ch, msgs] : p.data)
    for (const std::string& m : msgs) EXPECT_EQ(jsonSyntaxError(m), "") << m.substr(0, 200);
  // The messages hold the records' fields, nested as in visit(); the schema names them.
  EXPECT_TRUE(contains(p.data.at(in)[1], "\"tick\":50,")) << p.data.at(in)[1].substr(0, 200);
  EXPECT_TRUE(contains(p.data.at(in)[1], "\"imu\":{\"orientation\":")) << p.data.at(in)[1].substr(0, 400);
  const std::uint16_t truth = by_topic.at("/locoman/truth");
  EXPECT_TRUE(contains(p.data.at(truth)[1], "\"base\":{\"position_m\":[")) << p.data.at(truth)[1].substr(0, 400);
  EXPECT_TRUE(contains(p.data.at(out)[0], "\"joints\":[{\"tau_ff_nm\":")) << p.data.at(out)[0].substr(0, 200);
  EXPECT_TRUE(contains(p.schema_data.at(p.channel_schema.at(truth)), "\"rpy_rad\":{\"type\":\"array\",\"items\":{\"type\":"
                                                                   "\"number\"}}"));
  EXPECT_TRUE(contains(p.data.at(ev)[1], "\"message\":\"phase standing_up (index 1) from cycle 500\""))
      << p.data.at(ev)[1];
}

TEST(DebuggerMcap, ADamagedFileFailsTheReader) {
  // The reader's checks can fail: one flipped byte in a message breaks the data CRC.
  const fs::path d = test::freshTempDir("locoman_debugger_mcap", "damaged");
  runLocoman("stand --seconds 0.2 --out " + (d / "out").string());
  const std::string file = (d / "run.mcap").string();
  ASSERT_EQ(runLocoman("export " + (d / "out" / "run.lmlog").string() + " --mcap " + file).exit_code, 0);
  std::string b = readFile(file);
  b[b.size() / 3] = static_cast<char>(b[b.size() / 3] ^ 0x20);
  testing::TestPartResultArray failures;
  {
    testing::ScopedFakeTestPartResultReporter reporter(testing::ScopedFakeTestPartResultReporter::INTERCEPT_ONLY_CURRENT_THREAD,
                                                       &failures);
    parse(b);
  }
  bool crc = false;
  for (int i = 0; i < failures.size(); ++i) crc = crc || contains(failures.GetTestPartResult(i).message(), "CRC32");
  EXPECT_TRUE(crc) << failures.size() << " failures, none about the CRC";
  const CommandResult bad = runLocoman("export " + (d / "out" / "run.lmlog").string() + " --mcap " + file + " --every 0");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
}

}  // namespace
}  // namespace locoman
