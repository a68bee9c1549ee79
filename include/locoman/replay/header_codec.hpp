#pragma once
/// @file
/// The header block's payload (docs/replay.md): u32 format version, then
/// strings (u32 length + bytes) build id, command line, controller kind,
/// u32 parameter count and (key, value) pairs, u32 file count and
/// (role, path, text) triples.

#include <cstdint>
#include <vector>

#include "locoman/replay/run_log_writer.hpp"

namespace locoman::replay {

std::vector<std::uint8_t> encodeHeaderPayload(const LogHeader& header);
/// False if the payload is short or has trailing bytes.
bool decodeHeaderPayload(const std::uint8_t* data, std::size_t size, LogHeader& header);

}  // namespace locoman::replay
