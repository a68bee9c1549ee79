#include "locoman/replay/codec.hpp"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <map>

#include "locoman/can/virtual_can_bus.hpp"

namespace locoman::replay {

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the log format is little-endian; add byte swaps here");

void ByteEncoder::put(const void* p, std::size_t n) {
  if (overflow_ || n > cap_ - n_) {
    overflow_ = true;
    return;
  }
  std::memcpy(buf_ + n_, p, n);
  n_ += n;
}

void ByteEncoder::str(const std::string& s) {
  u32(static_cast<std::uint32_t>(s.size()));
  put(s.data(), s.size());
}

void ByteDecoder::get(void* p, std::size_t n) {
  if (failed_ || n > size_ - off_) {
    failed_ = true;
    return;
  }
  std::memcpy(p, p_ + off_, n);
  off_ += n;
}

std::size_t ByteDecoder::listSize(FieldName, std::size_t, std::size_t capacity) {
  std::uint16_t n = 0;
  get(&n, 2);
  if (n > capacity) failed_ = true;
  return failed_ ? 0 : n;
}

std::uint8_t ByteDecoder::u8() {
  std::uint8_t v = 0;
  get(&v, 1);
  return v;
}
std::uint16_t ByteDecoder::u16() {
  std::uint16_t v = 0;
  get(&v, 2);
  return v;
}
std::uint32_t ByteDecoder::u32() {
  std::uint32_t v = 0;
  get(&v, 4);
  return v;
}
std::uint64_t ByteDecoder::u64() {
  std::uint64_t v = 0;
  get(&v, 8);
  return v;
}
std::string ByteDecoder::str() {
  const std::uint32_t n = u32();
  if (failed_ || n > size_ - off_) {
    failed_ = true;
    return {};
  }
  std::string s(reinterpret_cast<const char*>(p_ + off_), n);
  off_ += n;
  return s;
}

// --- values

double FieldValue::asDouble() const {
  switch (kind) {
    case Kind::kBool:
    case Kind::kUInt: return static_cast<double>(u);
    case Kind::kInt: return static_cast<double>(i);
    case Kind::kDouble: return d;
  }
  return d;
}

bool FieldValue::identical(const FieldValue& o) const {
  if (kind != o.kind) return false;
  switch (kind) {
    case Kind::kBool:
    case Kind::kUInt: return u == o.u;
    case Kind::kInt: return i == o.i;
    case Kind::kDouble: return std::memcmp(&d, &o.d, sizeof d) == 0;
  }
  return false;
}

std::string FieldValue::text() const {
  char buf[64];
  switch (kind) {
    case Kind::kBool: return u ? "true" : "false";
    case Kind::kUInt: return std::to_string(u);
    case Kind::kInt: return std::to_string(i);
    case Kind::kDouble: {
      const auto r = std::to_chars(buf, buf + sizeof buf, d);
      return std::string(buf, r.ptr);
    }
  }
  return {};
}

namespace {

FieldValue boolValue(bool x) {
  FieldValue v;
  v.kind = FieldValue::Kind::kBool;
  v.u = x ? 1 : 0;
  return v;
}
FieldValue uintValue(std::uint64_t x) {
  FieldValue v;
  v.kind = FieldValue::Kind::kUInt;
  v.u = x;
  return v;
}
FieldValue intValue(std::int64_t x) {
  FieldValue v;
  v.kind = FieldValue::Kind::kInt;
  v.i = x;
  return v;
}
FieldValue doubleValue(double x) {
  FieldValue v;
  v.kind = FieldValue::Kind::kDouble;
  v.d = x;
  return v;
}

void appendName(std::string& path, FieldName n) {
  if (!path.empty()) path += '.';
  path += n.name;
  if (n.index == kAnyListIndex) {
    path += "[*]";
  } else if (n.index >= 0) {
    path += '[';
    path += std::to_string(n.index);
    path += ']';
  }
}

}  // namespace

// --- flattener

FieldFlattener::FieldFlattener(std::vector<FlatField>& out, const std::string& prefix, bool list_items)
    : out_(out), path_(prefix), list_items_(list_items) {}

void FieldFlattener::add(FieldName n, const FieldValue& v) {
  const std::size_t mark = path_.size();
  appendName(path_, n);
  out_.push_back(FlatField{path_, v});
  path_.resize(mark);
}
void FieldFlattener::field(FieldName n, bool& x) { add(n, boolValue(x)); }
void FieldFlattener::field(FieldName n, std::uint8_t& x) { add(n, uintValue(x)); }
void FieldFlattener::field(FieldName n, std::int32_t& x) { add(n, intValue(x)); }
void FieldFlattener::field(FieldName n, std::uint32_t& x) { add(n, uintValue(x)); }
void FieldFlattener::field(FieldName n, std::uint64_t& x) { add(n, uintValue(x)); }
void FieldFlattener::field(FieldName n, double& x) { add(n, doubleValue(x)); }
void FieldFlattener::enumField(FieldName n, std::int32_t& x, const EnumNames& names) {
  FieldValue v = intValue(x);
  v.names = names;
  add(n, v);
}
void FieldFlattener::beginGroup(FieldName n) {
  marks_.push_back(path_.size());
  appendName(path_, n);
}
void FieldFlattener::endGroup() {
  path_.resize(marks_.back());
  marks_.pop_back();
}
std::size_t FieldFlattener::listSize(FieldName n, std::size_t size, std::size_t) {
  const std::size_t mark = path_.size();
  appendName(path_, n);
  path_ += ".size";
  out_.push_back(FlatField{path_, uintValue(size)});
  path_.resize(mark);
  return size;
}

// --- finder

FieldFinder::FieldFinder(const std::string& prefix, const std::string& target) : target_(target), path_(prefix) {}

void FieldFinder::reset(const std::string& prefix) {
  path_ = prefix;
  marks_.clear();
  found_ = false;
}

void FieldFinder::check(FieldName n, const FieldValue& v) {
  if (found_) return;
  const std::size_t mark = path_.size();
  appendName(path_, n);
  if (path_ == target_) {
    found_ = true;
    value_ = v;
  }
  path_.resize(mark);
}
void FieldFinder::field(FieldName n, bool& x) { check(n, boolValue(x)); }
void FieldFinder::field(FieldName n, std::uint8_t& x) { check(n, uintValue(x)); }
void FieldFinder::field(FieldName n, std::int32_t& x) { check(n, intValue(x)); }
void FieldFinder::field(FieldName n, std::uint32_t& x) { check(n, uintValue(x)); }
void FieldFinder::field(FieldName n, std::uint64_t& x) { check(n, uintValue(x)); }
void FieldFinder::field(FieldName n, double& x) { check(n, doubleValue(x)); }
void FieldFinder::enumField(FieldName n, std::int32_t& x, const EnumNames& names) {
  FieldValue v = intValue(x);
  v.names = names;
  check(n, v);
}
void FieldFinder::beginGroup(FieldName n) {
  marks_.push_back(path_.size());
  appendName(path_, n);
}
void FieldFinder::endGroup() {
  path_.resize(marks_.back());
  marks_.pop_back();
}
std::size_t FieldFinder::listSize(FieldName n, std::size_t size, std::size_t) {
  if (!found_) {
    const std::size_t mark = path_.size();
    appendName(path_, n);
    path_ += ".size";
    if (path_ == target_) {
      found_ = true;
      value_ = uintValue(size);
    }
    path_.resize(mark);
  }
  return size;
}

// --- schema

void SchemaVisitor::add(FieldName n, const char* type, EnumNames names, std::size_t capacity) {
  const std::size_t mark = path_.size();
  appendName(path_, n);
  out_.push_back(SchemaField{path_, type, names, capacity});
  path_.resize(mark);
}
void SchemaVisitor::enumField(FieldName n, std::int32_t&, const EnumNames& names) { add(n, "enum", names); }
void SchemaVisitor::beginGroup(FieldName n) {
  marks_.push_back(path_.size());
  appendName(path_, n);
}
void SchemaVisitor::endGroup() {
  path_.resize(marks_.back());
  marks_.pop_back();
}
std::size_t SchemaVisitor::listSize(FieldName n, std::size_t size, std::size_t capacity) {
  const std::size_t mark = path_.size();
  appendName(path_, n);
  path_ += ".size";
  out_.push_back(SchemaField{path_, "list", {}, capacity});
  path_.resize(mark);
  return size;
}

std::vector<SchemaField> inputSchema() {
  std::vector<SchemaField> v;
  SchemaVisitor s(v, "in");
  CycleInput in;
  visit(s, in);
  return v;
}

std::vector<SchemaField> outputSchema() {
  std::vector<SchemaField> v;
  SchemaVisitor s(v, "out");
  CycleOutput out;
  visit(s, out);
  return v;
}

std::vector<SchemaField> truthSchema() {
  std::vector<SchemaField> v;
  SchemaVisitor s(v, "truth");
  SimTruth t;
  visit(s, t);
  return v;
}

std::vector<SchemaField> stateSchema(SnapshotableController& controller) {
  std::vector<SchemaField> v;
  SchemaVisitor s(v, "state");
  controller.visitState(s);
  return v;
}

namespace {

/// Whether `path` is an instance of the schema path `pattern`: each "[*]" of
/// the pattern matches "[i]" with i below the capacity of that list.
bool instanceOf(const std::vector<SchemaField>& schema, const std::string& pattern, const std::string& path) {
  std::size_t i = 0, j = 0;
  while (i < pattern.size() && j < path.size()) {
    if (pattern.compare(i, 3, "[*]") == 0) {
      if (path[j] != '[') return false;
      std::size_t k = j + 1;
      std::uint64_t index = 0;
      const auto r = std::from_chars(path.data() + k, path.data() + path.size(), index);
      if (r.ec != std::errc() || r.ptr == path.data() + k || *r.ptr != ']') return false;
      // The list's capacity: its "name.size" entry.
      const std::string size_path = pattern.substr(0, i) + ".size";
      bool below = false;
      for (const SchemaField& f : schema)
        if (f.path == size_path) below = index < f.capacity;
      if (!below) return false;
      i += 3;
      j = static_cast<std::size_t>(r.ptr - path.data()) + 1;
      continue;
    }
    if (pattern[i] != path[j]) return false;
    ++i;
    ++j;
  }
  return i == pattern.size() && j == path.size();
}

}  // namespace

const SchemaField* findInSchema(const std::vector<SchemaField>& schema, const std::string& path) {
  for (const SchemaField& f : schema) {
    if (f.path == path) return &f;
    if (f.path.find("[*]") != std::string::npos && instanceOf(schema, f.path, path)) return &f;
  }
  return nullptr;
}

namespace {

/// One table row: fields that differ only in their array indices share a row.
struct Row {
  std::string pattern;              // the path with each "[i]" as "[#]"
  std::vector<std::int64_t> count;  // per "[#]": the largest index + 1
  const SchemaField* field = nullptr;
};

std::string typeText(const SchemaField& f) {
  if (std::string(f.type) == "list") return "u16: the list's size (at most " + std::to_string(f.capacity) + ")";
  if (std::string(f.type) != "enum") return f.type;
  std::string t = "i32 enum:";
  for (std::int32_t v = 0; v < f.names.count; ++v)
    t += std::string(v ? "," : "") + " " + std::to_string(v) + " " + f.names.name(v);
  return t;
}

std::string table(const std::vector<SchemaField>& schema) {
  std::vector<Row> rows;
  std::map<std::string, std::size_t> row_of;
  for (const SchemaField& f : schema) {
    Row r;
    r.field = &f;
    std::vector<std::int64_t> index;
    for (std::size_t i = 0; i < f.path.size(); ++i) {
      if (f.path[i] == '[' && f.path.compare(i, 3, "[*]") != 0) {
        const std::size_t close = f.path.find(']', i);
        index.push_back(std::stoll(f.path.substr(i + 1, close - i - 1)));
        r.pattern += "[#]";
        i = close;
      } else {
        r.pattern += f.path[i];
      }
    }
    const auto it = row_of.find(r.pattern);
    if (it == row_of.end()) {
      for (const std::int64_t x : index) r.count.push_back(x + 1);
      row_of[r.pattern] = rows.size();
      rows.push_back(r);
    } else {
      Row& row = rows[it->second];
      for (std::size_t k = 0; k < index.size(); ++k) row.count[k] = std::max(row.count[k], index[k] + 1);
    }
  }
  std::string md = "| field | type |\n|---|---|\n";
  for (const Row& r : rows) {
    std::string path;
    std::size_t k = 0;
    for (std::size_t i = 0; i < r.pattern.size(); ++i) {
      if (r.pattern.compare(i, 3, "[#]") == 0) {
        path += "[" + std::to_string(r.count[k++]) + "]";
        i += 2;
      } else {
        path += r.pattern[i];
      }
    }
    md += "| `" + path + "` | " + typeText(*r.field) + " |\n";
  }
  return md;
}

template <typename Record>
std::size_t encodedBytes(Record& r) {
  std::vector<std::uint8_t> scratch(1 << 16);
  ByteEncoder e(scratch.data(), scratch.size());
  visit(e, r);
  return e.size();
}

}  // namespace

std::string recordTablesMarkdown() {
  CycleInput in;
  CycleOutput out;
  const std::size_t in_bytes = encodedBytes(in), out_bytes = encodedBytes(out);
  const std::size_t frame_bytes = (maxEncodedInputBytes() - in_bytes) / kMaxCanFramesPerCycle;
  std::string md;
  md += "**CycleInput** (" + std::to_string(in_bytes) + " bytes + " + std::to_string(frame_bytes) +
        " per received frame)\n\n" + table(inputSchema()) + "\n";
  md += "**CycleOutput** (" + std::to_string(out_bytes) + " bytes + " + std::to_string(frame_bytes) +
        " per sent frame)\n\n" + table(outputSchema()) + "\n";
  SimTruth truth;
  md += "**SimTruth** (" + std::to_string(encodedBytes(truth)) +
        " bytes; the simulator's truth, for observers only: never fed to the controller)\n\n" + table(truthSchema());
  return md;
}

// --- whole records

namespace {

template <typename Record>
std::size_t maxBytes(Record& r, CanFrameList& list) {
  while (!list.full()) list.push_back(CanFrame{});
  std::vector<std::uint8_t> scratch(1 << 16);
  ByteEncoder e(scratch.data(), scratch.size());
  visit(e, r);
  return e.size();
}

}  // namespace

std::size_t maxEncodedInputBytes() {
  static const std::size_t n = [] {
    CycleInput in;
    return maxBytes(in, in.can_rx);
  }();
  return n;
}

std::size_t maxEncodedTruthBytes() {
  static const std::size_t n = [] {
    SimTruth t;
    return encodedBytes(t);
  }();
  return n;
}

std::size_t maxEncodedOutputBytes() {
  static const std::size_t n = [] {
    CycleOutput out;
    return maxBytes(out, out.can_tx);
  }();
  return n;
}

std::size_t encodeInput(const CycleInput& in, std::uint8_t* buf, std::size_t capacity) {
  ByteEncoder e(buf, capacity);
  visit(e, asMutable(in));
  return e.overflowed() ? 0 : e.size();
}

std::size_t encodeOutput(const CycleOutput& out, std::uint8_t* buf, std::size_t capacity) {
  ByteEncoder e(buf, capacity);
  visit(e, asMutable(out));
  return e.overflowed() ? 0 : e.size();
}

std::size_t encodeTruth(const SimTruth& truth, std::uint8_t* buf, std::size_t capacity) {
  ByteEncoder e(buf, capacity);
  visit(e, asMutable(truth));
  return e.overflowed() ? 0 : e.size();
}

bool decodeTruth(const std::uint8_t* data, std::size_t size, SimTruth& truth) {
  ByteDecoder d(data, size);
  truth = SimTruth{};
  visit(d, truth);
  return !d.failed() && d.atEnd();
}

bool decodeInput(const std::uint8_t* data, std::size_t size, CycleInput& in) {
  ByteDecoder d(data, size);
  in = CycleInput{};
  visit(d, in);
  return !d.failed() && d.atEnd();
}

bool decodeOutput(const std::uint8_t* data, std::size_t size, CycleOutput& out) {
  ByteDecoder d(data, size);
  out = CycleOutput{};
  visit(d, out);
  return !d.failed() && d.atEnd();
}

namespace {

std::uint64_t loadLittleEndian64(const std::uint8_t* p) {
  std::uint64_t w;
  std::memcpy(&w, p, 8);
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
  w = __builtin_bswap64(w);
#endif
  return w;
}

/// One lane step over an 8-byte word: the rotation carries the word's high
/// bits down, where the next multiply spreads them over the whole lane.
std::uint64_t laneStep(std::uint64_t lane, std::uint64_t word) {
  const std::uint64_t x = lane ^ word;
  return ((x << 31) | (x >> 33)) * kFnvPrime;
}

}  // namespace

std::uint64_t hashBytes(const std::uint8_t* data, std::size_t size) {
  // Format 3: four lanes over 8-byte words (word w into lane w mod 4), one
  // multiply per 8 bytes in four chains the CPU overlaps (docs/replay.md).
  std::uint64_t lane[4] = {kFnvOffsetBasis, kFnvOffsetBasis, kFnvOffsetBasis, kFnvOffsetBasis};
  std::size_t i = 0;
  for (; i + 32 <= size; i += 32) {
    lane[0] = laneStep(lane[0], loadLittleEndian64(data + i));
    lane[1] = laneStep(lane[1], loadLittleEndian64(data + i + 8));
    lane[2] = laneStep(lane[2], loadLittleEndian64(data + i + 16));
    lane[3] = laneStep(lane[3], loadLittleEndian64(data + i + 24));
  }
  for (int l = 0; i + 8 <= size; i += 8, ++l) lane[l] = laneStep(lane[l], loadLittleEndian64(data + i));
  for (; i < size; ++i) lane[0] = (lane[0] ^ data[i]) * kFnvPrime;  // the last 0-7 bytes, FNV-1a
  // The lanes, then the length, folded in order into one FNV-1a 64.
  std::uint64_t h = kFnvOffsetBasis;
  for (const std::uint64_t l : lane) fnv1a64(h, &l, sizeof l);
  const std::uint64_t n = size;
  fnv1a64(h, &n, sizeof n);
  return h;
}

std::vector<FlatField> flattenInput(const CycleInput& in) {
  std::vector<FlatField> v;
  FieldFlattener f(v, "in");
  visit(f, asMutable(in));
  return v;
}

std::vector<FlatField> flattenTruth(const SimTruth& truth) {
  std::vector<FlatField> v;
  FieldFlattener f(v, "truth");
  visit(f, asMutable(truth));
  return v;
}

std::vector<FlatField> flattenOutput(const CycleOutput& out) {
  std::vector<FlatField> v;
  FieldFlattener f(v, "out");
  visit(f, asMutable(out));
  return v;
}

std::vector<FlatField> flattenState(SnapshotableController& controller) {
  std::vector<FlatField> v;
  FieldFlattener f(v, "state");
  controller.visitState(f);
  return v;
}

std::vector<FieldDifference> differences(const std::vector<FlatField>& a, const std::vector<FlatField>& b) {
  std::vector<FieldDifference> d;
  std::map<std::string, const FieldValue*> in_b;
  for (const FlatField& f : b) in_b[f.path] = &f.value;
  std::map<std::string, bool> seen;
  for (const FlatField& f : a) {
    seen[f.path] = true;
    const auto it = in_b.find(f.path);
    if (it == in_b.end()) d.push_back({f.path, f.value.text(), "-"});
    else if (!f.value.identical(*it->second)) d.push_back({f.path, f.value.text(), it->second->text()});
  }
  for (const FlatField& f : b)
    if (!seen.count(f.path)) d.push_back({f.path, "-", f.value.text()});
  return d;
}

}  // namespace locoman::replay
