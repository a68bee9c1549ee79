#pragma once
/// @file
/// A record's or a state's schema fingerprint: FNV-1a 64 over the text of its
/// fields in visit order, one line per field ("path type" and, for a list, its
/// capacity), so it is the same on every platform (no sizeof, no byte order).
/// log_format.hpp keeps the expected value of each next to its version: a
/// field added, removed, renamed or retyped changes the fingerprint, and
/// schema_fingerprint_test fails until the version is bumped and the new
/// value recorded.

#include <cstdint>
#include <string>
#include <vector>

#include "locoman/replay/codec.hpp"

namespace locoman::replay {

/// The text the fingerprint is taken over (one line per field; shown by the test when it fails).
std::string schemaText(const std::vector<SchemaField>& schema);
std::uint64_t schemaFingerprint(const std::vector<SchemaField>& schema);

}  // namespace locoman::replay
