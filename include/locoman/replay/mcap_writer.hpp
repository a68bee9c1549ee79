#pragma once
/// @file
/// A writer of the MCAP container format (mcap.dev/spec, major version 0),
/// enough for a viewer to open a run and seek in it: the magic, a Header,
/// Schema and Channel records, the messages in uncompressed Chunks (about
/// kChunkBytes each, with their CRC32) each followed by its Message Index
/// records (per channel: each message's time and offset in the chunk), Data
/// End with the data section's CRC32, a summary section (the schemas and
/// channels again, Statistics, a Chunk Index per chunk) with Summary Offset
/// records, the Footer with the summary's CRC32, the magic. Written once, in
/// order, to a stream (set-up and export time only).
///
/// CRC32 is the one the format names (ISO-HDLC: reflected polynomial
/// 0xEDB88320, initial and final value 0xFFFFFFFF); it is the format's, not
/// a second project hash (core/hash.hpp).

#include <cstdint>
#include <iosfwd>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace locoman::replay {

/// CRC32 of `size` bytes, continuing from `crc` (0 to start).
std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc = 0);

class McapWriter {
 public:
  /// Writes the magic and the Header record.
  McapWriter(std::ostream& out, const std::string& profile, const std::string& library);
  /// A Schema record; returns its id (1, 2, ...).
  std::uint16_t addSchema(const std::string& name, const std::string& encoding, const std::string& data);
  /// A Channel record; returns its id (0, 1, ...).
  std::uint16_t addChannel(std::uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                           const std::vector<std::pair<std::string, std::string>>& metadata = {});
  /// A Message record on `channel` at `log_time_ns` (also its publish time).
  void message(std::uint16_t channel, std::uint64_t log_time_ns, const std::string& data);
  /// Data End, the summary, the Footer, the magic. Nothing may be written after it.
  void finish();
  std::uint64_t messages() const { return message_count_; }
  /// What was written per channel, in channel id order (what `export --mcap` reports).
  struct ChannelCount {
    std::string topic, schema;  ///< the schema's name
    std::uint64_t messages = 0;
  };
  std::vector<ChannelCount> channelCounts() const;
  /// A chunk is closed once its records reach this size.
  static constexpr std::size_t kChunkBytes = 1u << 20;

 private:
  /// One record: opcode, u64 length, content; counted in the offset and the running CRCs.
  void record(std::uint8_t opcode, const std::string& content);
  void raw(const std::string& bytes);
  /// Writes the open chunk (if it holds messages) and its message indexes.
  void closeChunk();

  std::ostream& out_;
  std::uint64_t offset_ = 0;
  std::uint32_t data_crc_ = 0;     ///< every byte from the file's start to Data End
  bool in_summary_ = false;
  std::uint32_t summary_crc_ = 0;  ///< every byte from the summary's start
  std::vector<std::string> schemas_, channels_;  ///< record contents, repeated in the summary
  std::map<std::uint16_t, std::uint64_t> channel_counts_;
  std::vector<std::string> schema_names_, channel_topics_;
  std::vector<std::uint16_t> channel_schemas_;
  std::uint64_t message_count_ = 0, first_time_ = 0, last_time_ = 0;
  std::uint32_t sequence_ = 0;
  // The open chunk: its records, each channel's (time, offset in the chunk), its time range.
  std::string chunk_;
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> chunk_index_;
  std::uint64_t chunk_start_time_ = 0, chunk_end_time_ = 0;
  std::vector<std::string> chunk_indexes_;  ///< Chunk Index record contents, for the summary
};

}  // namespace locoman::replay
