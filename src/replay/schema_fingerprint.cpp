#include "locoman/replay/schema_fingerprint.hpp"

#include "locoman/core/hash.hpp"

namespace locoman::replay {

std::string schemaText(const std::vector<SchemaField>& schema) {
  std::string s;
  for (const SchemaField& f : schema) {
    s += f.path;
    s += ' ';
    s += f.type;
    if (f.capacity) s += ' ' + std::to_string(f.capacity);
    s += '\n';
  }
  return s;
}

std::uint64_t schemaFingerprint(const std::vector<SchemaField>& schema) {
  const std::string text = schemaText(schema);
  std::uint64_t h = kFnvOffsetBasis;
  fnv1a64(h, text.data(), text.size());  // byte-wise: the same on every platform
  return h;
}

}  // namespace locoman::replay
