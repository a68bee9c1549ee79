#include "locoman/replay/mcap_writer.hpp"

#include <algorithm>
#include <array>
#include <ostream>

#include "locoman/core/error.hpp"

namespace locoman::replay {

namespace {

constexpr char kMagic[] = {'\x89', 'M', 'C', 'A', 'P', '0', '\r', '\n'};

enum Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// Little-endian fields and the format's length-prefixed strings and maps (spec: Serialization).
void u8(std::string& s, std::uint8_t v) { s += static_cast<char>(v); }
void u16(std::string& s, std::uint16_t v) {
  for (int i = 0; i < 2; ++i) s += static_cast<char>((v >> (8 * i)) & 0xff);
}
void u32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s += static_cast<char>((v >> (8 * i)) & 0xff);
}
void u64(std::string& s, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) s += static_cast<char>((v >> (8 * i)) & 0xff);
}
void str(std::string& s, const std::string& v) {
  u32(s, static_cast<std::uint32_t>(v.size()));
  s += v;
}

const std::array<std::uint32_t, 256>& crcTable() {
  static const std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  return table;
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  const auto& t = crcTable();
  crc = ~crc;
  for (std::size_t i = 0; i < size; ++i) crc = t[(crc ^ p[i]) & 0xff] ^ (crc >> 8);
  return ~crc;
}

McapWriter::McapWriter(std::ostream& out, const std::string& profile, const std::string& library) : out_(out) {
  raw(std::string(kMagic, sizeof kMagic));
  std::string h;
  str(h, profile);
  str(h, library);
  record(kHeader, h);
}

void McapWriter::raw(const std::string& bytes) {
  out_.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  offset_ += bytes.size();
  if (in_summary_) summary_crc_ = crc32(bytes.data(), bytes.size(), summary_crc_);
  else data_crc_ = crc32(bytes.data(), bytes.size(), data_crc_);
}

void McapWriter::record(std::uint8_t opcode, const std::string& content) {
  std::string r;
  u8(r, opcode);
  u64(r, content.size());
  r += content;
  raw(r);
}

std::uint16_t McapWriter::addSchema(const std::string& name, const std::string& encoding, const std::string& data) {
  if (schemas_.size() >= 0xfffe) throw Error("mcap: too many schemas");
  closeChunk();  // records outside chunks stay in file order
  const auto id = static_cast<std::uint16_t>(schemas_.size() + 1);  // 0 means "no schema"
  std::string c;
  u16(c, id);
  str(c, name);
  str(c, encoding);
  str(c, data);
  record(kSchema, c);
  schemas_.push_back(c);
  schema_names_.push_back(name);
  return id;
}

std::uint16_t McapWriter::addChannel(std::uint16_t schema_id, const std::string& topic, const std::string& encoding,
                                     const std::vector<std::pair<std::string, std::string>>& metadata) {
  if (channels_.size() >= 0xffff) throw Error("mcap: too many channels");
  closeChunk();
  const auto id = static_cast<std::uint16_t>(channels_.size());
  std::string c;
  u16(c, id);
  u16(c, schema_id);
  str(c, topic);
  str(c, encoding);
  std::string map;
  for (const auto& [k, v] : metadata) {
    str(map, k);
    str(map, v);
  }
  str(c, map);  // Map<string, string>: its byte length, then the pairs
  record(kChannel, c);
  channels_.push_back(c);
  channel_topics_.push_back(topic);
  channel_schemas_.push_back(schema_id);
  channel_counts_[id] = 0;
  return id;
}

void McapWriter::message(std::uint16_t channel, std::uint64_t log_time_ns, const std::string& data) {
  std::string c;
  u16(c, channel);
  u32(c, sequence_++);
  u64(c, log_time_ns);
  u64(c, log_time_ns);
  c += data;
  if (chunk_index_.empty()) chunk_start_time_ = chunk_end_time_ = log_time_ns;
  chunk_start_time_ = std::min(chunk_start_time_, log_time_ns);
  chunk_end_time_ = std::max(chunk_end_time_, log_time_ns);
  chunk_index_[channel].emplace_back(log_time_ns, chunk_.size());
  u8(chunk_, kMessage);
  u64(chunk_, c.size());
  chunk_ += c;
  if (message_count_ == 0 || log_time_ns < first_time_) first_time_ = log_time_ns;
  if (message_count_ == 0 || log_time_ns > last_time_) last_time_ = log_time_ns;
  ++message_count_;
  ++channel_counts_[channel];
  if (chunk_.size() >= kChunkBytes) closeChunk();
}

void McapWriter::closeChunk() {
  if (chunk_index_.empty()) return;
  const std::uint64_t chunk_start = offset_;
  std::string c;
  u64(c, chunk_start_time_);
  u64(c, chunk_end_time_);
  u64(c, chunk_.size());                         // uncompressed size
  u32(c, crc32(chunk_.data(), chunk_.size()));   // uncompressed CRC
  str(c, "");                                    // no compression
  u64(c, chunk_.size());                         // the records' length
  c += chunk_;
  record(kChunk, c);
  const std::uint64_t chunk_length = offset_ - chunk_start;
  // The chunk's message indexes, a record per channel, right after it.
  const std::uint64_t index_start = offset_;
  std::string offsets;
  for (const auto& [channel, entries] : chunk_index_) {
    u16(offsets, channel);
    u64(offsets, offset_);
    std::string m;
    u16(m, channel);
    u32(m, static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [time, at] : entries) {
      u64(m, time);
      u64(m, at);
    }
    record(kMessageIndex, m);
  }
  std::string ci;
  u64(ci, chunk_start_time_);
  u64(ci, chunk_end_time_);
  u64(ci, chunk_start);
  u64(ci, chunk_length);
  str(ci, offsets);  // Map<uint16, uint64>: its byte length, then the pairs
  u64(ci, offset_ - index_start);
  str(ci, "");
  u64(ci, chunk_.size());  // compressed size (= uncompressed: none)
  u64(ci, chunk_.size());
  chunk_indexes_.push_back(ci);
  chunk_.clear();
  chunk_index_.clear();
}

std::vector<McapWriter::ChannelCount> McapWriter::channelCounts() const {
  std::vector<ChannelCount> r;
  for (std::size_t i = 0; i < channel_topics_.size(); ++i) {
    const std::uint16_t schema = channel_schemas_[i];
    r.push_back({channel_topics_[i], schema == 0 ? "" : schema_names_.at(schema - 1u),
                 channel_counts_.at(static_cast<std::uint16_t>(i))});
  }
  return r;
}

void McapWriter::finish() {
  closeChunk();
  std::string end;
  u32(end, data_crc_);  // every byte from the file's first (the magic) up to this record
  record(kDataEnd, end);
  // The summary: the schemas, the channels, the statistics, each group's place (Summary Offset).
  in_summary_ = true;
  const std::uint64_t summary_start = offset_;
  struct Group {
    std::uint8_t opcode;
    std::uint64_t start, length;
  };
  std::vector<Group> groups;
  const auto group = [&](std::uint8_t opcode, const std::vector<std::string>& contents) {
    if (contents.empty()) return;
    const std::uint64_t start = offset_;
    for (const std::string& c : contents) record(opcode, c);
    groups.push_back({opcode, start, offset_ - start});
  };
  group(kSchema, schemas_);
  group(kChannel, channels_);
  std::string st;
  u64(st, message_count_);
  u16(st, static_cast<std::uint16_t>(schemas_.size()));
  u32(st, static_cast<std::uint32_t>(channels_.size()));
  u32(st, 0);  // attachments
  u32(st, 0);  // metadata
  u32(st, static_cast<std::uint32_t>(chunk_indexes_.size()));
  u64(st, message_count_ ? first_time_ : 0);
  u64(st, message_count_ ? last_time_ : 0);
  std::string counts;
  for (const auto& [id, n] : channel_counts_) {
    u16(counts, id);
    u64(counts, n);
  }
  str(st, counts);
  group(kStatistics, {st});
  group(kChunkIndex, chunk_indexes_);
  const std::uint64_t summary_offset_start = offset_;
  for (const Group& g : groups) {
    std::string c;
    u8(c, g.opcode);
    u64(c, g.start);
    u64(c, g.length);
    record(kSummaryOffset, c);
  }
  // The footer's CRC covers the summary from its start through the footer's own fields before it.
  std::string f;
  u8(f, kFooter);
  u64(f, 8 + 8 + 4);
  u64(f, summary_start);
  u64(f, summary_offset_start);
  const std::uint32_t crc = crc32(f.data(), f.size(), summary_crc_);
  u32(f, crc);
  raw(f);
  in_summary_ = false;
  raw(std::string(kMagic, sizeof kMagic));
  out_.flush();
}

}  // namespace locoman::replay
