#pragma once
/// @file
/// A run log's bytes as the layout in replay/log_format.hpp has them, for
/// tests that edit a log on purpose: the blocks of a whole log, a field read
/// at an offset, and a block's checksum recomputed so that an edited block
/// reads as whole (the test then checks what the edit means, not the bytes).

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "locoman/replay/codec.hpp"
#include "locoman/replay/log_format.hpp"

namespace locoman::test {

/// One block of a log.
struct LogBlock {
  replay::BlockType type;
  std::size_t offset, size;  ///< header + payload + checksum
  std::uint64_t first;
  std::uint32_t count;
};

/// The value of type T at byte `off` of `b`.
template <typename T>
T logField(const std::string& b, std::size_t off) {
  T v;
  std::memcpy(&v, b.data() + off, sizeof v);
  return v;
}

/// The blocks of a whole log (the footer follows the last one).
inline std::vector<LogBlock> logBlocks(const std::string& b) {
  std::vector<LogBlock> v;
  std::size_t off = 0;
  while (off + replay::kFooterBytes < b.size()) {
    const std::size_t size =
        replay::kBlockHeaderBytes + logField<std::uint32_t>(b, off + 8) + replay::kBlockTrailerBytes;
    v.push_back(LogBlock{static_cast<replay::BlockType>(logField<std::uint16_t>(b, off + 4)), off, size,
                         logField<std::uint64_t>(b, off + 12), logField<std::uint32_t>(b, off + 20)});
    off += size;
  }
  EXPECT_EQ(off + replay::kFooterBytes, b.size());
  return v;
}

/// Recomputes the checksum of the block at `off`.
inline void resealLogBlock(std::string& b, std::size_t off) {
  const std::size_t body = replay::kBlockHeaderBytes + logField<std::uint32_t>(b, off + 8);
  const std::uint64_t h = replay::hashBytes(reinterpret_cast<const std::uint8_t*>(b.data() + off), body);
  std::memcpy(&b[off + body], &h, 8);
}

}  // namespace locoman::test
