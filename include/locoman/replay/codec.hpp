#pragma once
/// @file
/// The FieldVisitors of the replay layer, all driven by the records' visit()
/// functions (runtime/cycle_records.hpp, the diagnostics blocks,
/// SnapshotableController::visitState):
///  - ByteEncoder: each scalar little-endian into a caller-owned buffer
///    (bool, u8: 1 byte; i32, u32: 4; u64, f64: 8; a list's size: u16).
///    Allocation-free; an overflow is remembered, never written past the end.
///  - ByteDecoder: the inverse; short data or a list longer than its capacity
///    marks it failed and the remaining fields are left as they are.
///  - FieldFlattener: every scalar as ("in.base.rpy_rad[1]", value), for
///    print, diff and CSV export (allocates; never in the 1 kHz path).
///  - FieldFinder: the value of one path, without building the whole list.
///  - SchemaVisitor: every path a record can have, with its type and enum
///    names (a list's element once, as "name[*]"): the debugger's check of
///    a path that is not there this cycle, docs/replay.md's record tables.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "locoman/core/field_visitor.hpp"
#include "locoman/runtime/controller.hpp"
#include "locoman/runtime/cycle_records.hpp"

namespace locoman::replay {

class ByteEncoder final : public FieldVisitor {
 public:
  ByteEncoder(std::uint8_t* buffer, std::size_t capacity) : buf_(buffer), cap_(capacity) {}
  void field(FieldName, bool& x) override { u8(x ? 1 : 0); }
  void field(FieldName, std::uint8_t& x) override { u8(x); }
  void field(FieldName, std::int32_t& x) override { put(&x, 4); }
  void field(FieldName, std::uint32_t& x) override { put(&x, 4); }
  void field(FieldName, std::uint64_t& x) override { put(&x, 8); }
  void field(FieldName, double& x) override { put(&x, 8); }
  std::size_t listSize(FieldName, std::size_t size, std::size_t) override {
    const auto n = static_cast<std::uint16_t>(size);
    put(&n, 2);
    return size;
  }
  void u8(std::uint8_t v) { put(&v, 1); }
  void u16(std::uint16_t v) { put(&v, 2); }
  void u32(std::uint32_t v) { put(&v, 4); }
  void u64(std::uint64_t v) { put(&v, 8); }
  /// Length-prefixed (u32) bytes.
  void str(const std::string& s);
  std::size_t size() const { return n_; }
  bool overflowed() const { return overflow_; }

 private:
  void put(const void* p, std::size_t n);
  std::uint8_t* buf_;
  std::size_t cap_;
  std::size_t n_ = 0;
  bool overflow_ = false;
};

class ByteDecoder final : public FieldVisitor {
 public:
  ByteDecoder(const std::uint8_t* data, std::size_t size) : p_(data), size_(size) {}
  void field(FieldName, bool& x) override {
    std::uint8_t v = 0;
    get(&v, 1);
    if (!failed_) x = v != 0;
  }
  void field(FieldName, std::uint8_t& x) override { get(&x, 1); }
  void field(FieldName, std::int32_t& x) override { get(&x, 4); }
  void field(FieldName, std::uint32_t& x) override { get(&x, 4); }
  void field(FieldName, std::uint64_t& x) override { get(&x, 8); }
  void field(FieldName, double& x) override { get(&x, 8); }
  std::size_t listSize(FieldName, std::size_t size, std::size_t capacity) override;
  bool failed() const override { return failed_; }
  std::uint8_t u8();
  std::uint16_t u16();
  std::uint32_t u32();
  std::uint64_t u64();
  std::string str();
  std::size_t offset() const { return off_; }
  std::size_t remaining() const { return size_ - off_; }
  bool atEnd() const { return off_ == size_; }

 private:
  void get(void* p, std::size_t n);
  const std::uint8_t* p_;
  std::size_t size_;
  std::size_t off_ = 0;
  bool failed_ = false;
};

/// One scalar's value as printed and compared.
struct FieldValue {
  enum class Kind { kBool, kInt, kUInt, kDouble };
  Kind kind = Kind::kDouble;
  std::int64_t i = 0;
  std::uint64_t u = 0;
  double d = 0.0;
  /// An enum's names (visitEnum; empty for other fields): name() is the value's.
  EnumNames names;
  double asDouble() const;
  /// The enum value's name; null when the field is no enum or the value has no name.
  const char* name() const { return kind == Kind::kInt ? names.name(i) : nullptr; }
  /// Bit-exact equality (doubles compared by their bits: -0 != +0, NaN == same NaN).
  bool identical(const FieldValue& o) const;
  /// Shortest text that reads back to the same value ("0.1", "true", "42").
  std::string text() const;
};

struct FlatField {
  std::string path;
  FieldValue value;
};

/// Collects every scalar under `prefix` ("in", "out", "state").
class FieldFlattener final : public FieldVisitor {
 public:
  /// `list_items` false: lists contribute only "name.size" (a fixed set of paths).
  explicit FieldFlattener(std::vector<FlatField>& out, const std::string& prefix, bool list_items = true);
  bool wantsListItems() const override { return list_items_; }
  void field(FieldName n, bool& x) override;
  void field(FieldName n, std::uint8_t& x) override;
  void field(FieldName n, std::int32_t& x) override;
  void field(FieldName n, std::uint32_t& x) override;
  void field(FieldName n, std::uint64_t& x) override;
  void field(FieldName n, double& x) override;
  void enumField(FieldName n, std::int32_t& x, const EnumNames& names) override;
  void beginGroup(FieldName n) override;
  void endGroup() override;
  std::size_t listSize(FieldName n, std::size_t size, std::size_t capacity) override;

 private:
  void add(FieldName n, const FieldValue& v);
  std::vector<FlatField>& out_;
  std::string path_;
  std::vector<std::size_t> marks_;
  bool list_items_;
};

/// Finds the value at one full path (lists: "in.can_rx.size" is the length).
class FieldFinder final : public FieldVisitor {
 public:
  explicit FieldFinder(const std::string& prefix, const std::string& target);
  void field(FieldName n, bool& x) override;
  void field(FieldName n, std::uint8_t& x) override;
  void field(FieldName n, std::int32_t& x) override;
  void field(FieldName n, std::uint32_t& x) override;
  void field(FieldName n, std::uint64_t& x) override;
  void field(FieldName n, double& x) override;
  void enumField(FieldName n, std::int32_t& x, const EnumNames& names) override;
  void beginGroup(FieldName n) override;
  void endGroup() override;
  std::size_t listSize(FieldName n, std::size_t size, std::size_t capacity) override;
  bool found() const { return found_; }
  const FieldValue& value() const { return value_; }
  /// Starts a new search under another prefix (keeps the target).
  void reset(const std::string& prefix);

 private:
  void check(FieldName n, const FieldValue& v);
  std::string target_;
  std::string path_;
  std::vector<std::size_t> marks_;
  bool found_ = false;
  FieldValue value_;
};

/// One path of a record's schema.
struct SchemaField {
  std::string path;          ///< "in.can_rx[*].id": a list's element is "[*]"
  const char* type = "";     ///< bool, u8, i32, u32, u64, f64, enum (an i32), list (its u16 size: "name.size")
  EnumNames names;           ///< type enum: the names of its values
  std::size_t capacity = 0;  ///< type list: the most elements it holds
};

/// Collects the schema under `prefix`: every scalar a visit reaches, and each
/// list's elements once whatever the list holds (wantsListSchema). Reads
/// only: visiting a live controller's state with it changes nothing.
class SchemaVisitor final : public FieldVisitor {
 public:
  SchemaVisitor(std::vector<SchemaField>& out, const std::string& prefix) : out_(out), path_(prefix) {}
  bool wantsListSchema() const override { return true; }
  void field(FieldName n, bool&) override { add(n, "bool"); }
  void field(FieldName n, std::uint8_t&) override { add(n, "u8"); }
  void field(FieldName n, std::int32_t&) override { add(n, "i32"); }
  void field(FieldName n, std::uint32_t&) override { add(n, "u32"); }
  void field(FieldName n, std::uint64_t&) override { add(n, "u64"); }
  void field(FieldName n, double&) override { add(n, "f64"); }
  void enumField(FieldName n, std::int32_t& x, const EnumNames& names) override;
  void beginGroup(FieldName n) override;
  void endGroup() override;
  std::size_t listSize(FieldName n, std::size_t size, std::size_t capacity) override;

 private:
  void add(FieldName n, const char* type, EnumNames names = {}, std::size_t capacity = 0);
  std::vector<SchemaField>& out_;
  std::string path_;
  std::vector<std::size_t> marks_;
};

std::vector<SchemaField> inputSchema();
std::vector<SchemaField> outputSchema();
std::vector<SchemaField> truthSchema();
std::vector<SchemaField> stateSchema(SnapshotableController& controller);

/// The schema field a concrete path stands for: `path`'s list indices
/// ("outcomes[3]") match the schema's "[*]" when below the list's capacity.
/// Null when the schema has no such path.
const SchemaField* findInSchema(const std::vector<SchemaField>& schema, const std::string& path);

/// docs/replay.md's record tables, generated from the records' visit
/// functions (`locoman replay --fields`; a test compares them with the doc):
/// for CycleInput and CycleOutput their encoded size and one row per field,
/// arrays of the same fields folded into one row ("joints[12].tau_ff_nm").
std::string recordTablesMarkdown();

/// Encoded size bounds, from records at their largest (full CAN lists).
std::size_t maxEncodedInputBytes();
std::size_t maxEncodedOutputBytes();
std::size_t maxEncodedTruthBytes();

std::size_t encodeInput(const CycleInput& in, std::uint8_t* buf, std::size_t capacity);
std::size_t encodeOutput(const CycleOutput& out, std::uint8_t* buf, std::size_t capacity);
std::size_t encodeTruth(const SimTruth& truth, std::uint8_t* buf, std::size_t capacity);
/// Decodes a whole record; false if the bytes are short, long or malformed.
bool decodeInput(const std::uint8_t* data, std::size_t size, CycleInput& in);
bool decodeOutput(const std::uint8_t* data, std::size_t size, CycleOutput& out);
bool decodeTruth(const std::uint8_t* data, std::size_t size, SimTruth& truth);

/// The run log's hash of bytes (block checksums, output hashes; format 2):
/// FNV-1a 64 (the project's one hash, core/hash.hpp) in four interleaved
/// lanes, byte i folded into lane i mod 4, then the four lane values and the
/// length folded in order into one FNV-1a 64. The lanes' multiplies overlap
/// in the CPU: about 3.5x the speed of one chain on the same bytes.
std::uint64_t hashBytes(const std::uint8_t* data, std::size_t size);

/// Every field of a record, as "in.*", "out.*", "state.*".
std::vector<FlatField> flattenInput(const CycleInput& in);
std::vector<FlatField> flattenOutput(const CycleOutput& out);
/// The truth record's fields, as "truth.*".
std::vector<FlatField> flattenTruth(const SimTruth& truth);
std::vector<FlatField> flattenState(SnapshotableController& controller);

/// The fields that differ between two flattened records of the same type
/// (a path missing on one side counts as different; its value prints as "-").
struct FieldDifference {
  std::string path;
  std::string a, b;
};
std::vector<FieldDifference> differences(const std::vector<FlatField>& a, const std::vector<FlatField>& b);

}  // namespace locoman::replay
