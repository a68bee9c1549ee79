#pragma once
/// @file
/// One field-by-field description of a record serves every consumer: the run
/// log's encoder and decoder, snapshots, the printer, the differ and the CSV
/// exporter. A record type lists its fields once, in a free function
///
///     void visit(FieldVisitor& v, MyRecord& r) {
///       v.field("tick", r.tick);
///       visitVec3(v, "rpy_rad", r.rpy_rad);
///       visitStruct(v, "base", r.base);          // calls visit(v, r.base)
///     }
///
/// and a FieldVisitor does something with each scalar: the encoder reads it,
/// the decoder overwrites it, the flattener records "base.rpy_rad[1]" and its
/// value. Adding a field to a record is one line in its visit function; the
/// log format, printer, diff and export follow. The order of the lines is the
/// binary layout: append new fields at the end of a record and bump its
/// version (docs/replay.md).
///
/// Visitors take non-const references so one function serves reading and
/// writing; an encoder never modifies what it visits (see asMutable()).

#include <array>
#include <cstddef>
#include <cstdint>

#include "locoman/core/enum_names.hpp"
#include "locoman/core/fixed_vector.hpp"
#include "locoman/core/types.hpp"

namespace locoman {

/// A field's name inside its parent: "rpy_rad" with index 1 is "rpy_rad[1]".
struct FieldName {
  const char* name;
  int index = -1;  ///< -1: not an array element; kAnyListIndex: "name[*]", a list's element in a schema
};

/// The index of a list's one element in a schema visit (wantsListSchema): printed "[*]".
constexpr int kAnyListIndex = -2;

class FieldVisitor {
 public:
  virtual ~FieldVisitor() = default;
  virtual void field(FieldName n, bool& x) = 0;
  virtual void field(FieldName n, std::uint8_t& x) = 0;
  virtual void field(FieldName n, std::int32_t& x) = 0;
  virtual void field(FieldName n, std::uint32_t& x) = 0;
  virtual void field(FieldName n, std::uint64_t& x) = 0;
  virtual void field(FieldName n, double& x) = 0;
  /// An enumeration's value (i32 in every encoding) with its names (visitEnum); default: field(n, x).
  virtual void enumField(FieldName n, std::int32_t& x, const EnumNames& names) {
    (void)names;
    field(n, x);
  }
  /// A nested record or array element begins / ends.
  virtual void beginGroup(FieldName n) {}
  virtual void endGroup() {}
  /// A variable-length list with `size` elements now (at most `capacity`):
  /// returns the size the caller must use (a decoder returns the stored size,
  /// checked against the capacity; others return `size`).
  virtual std::size_t listSize(FieldName n, std::size_t size, std::size_t capacity) = 0;
  /// False: visitList reports only a list's size, not its elements (fixed CSV columns).
  virtual bool wantsListItems() const { return true; }
  /// True: visitList visits one default element as "name[*]" whatever the list holds (the
  /// fields a list's elements have, for a schema of the paths); the list is not changed.
  virtual bool wantsListSchema() const { return false; }
  /// True while decoding failed (short or malformed data); later fields are then skipped.
  virtual bool failed() const { return false; }
};

/// For visitors that only read: one visit function serves const records too.
template <typename T>
T& asMutable(const T& x) {
  return const_cast<T&>(x);
}

inline void field(FieldVisitor& v, FieldName n, int& x) {
  std::int32_t y = static_cast<std::int32_t>(x);
  v.field(n, y);
  x = static_cast<int>(y);
}

/// An enum through its int32 value, with its names (enumNames(E), declared beside E;
/// the log keeps the number).
template <typename E>
void visitEnum(FieldVisitor& v, const char* name, E& e) {
  std::int32_t x = static_cast<std::int32_t>(e);
  v.enumField({name}, x, enumNames(E{}));
  e = static_cast<E>(x);
}

/// An int32 field that holds an E (the diagnostics blocks keep enums as int32).
template <typename E>
void visitEnumAs(FieldVisitor& v, FieldName n, std::int32_t& x) {
  v.enumField(n, x, enumNames(E{}));
}

inline void visitVec3(FieldVisitor& v, const char* name, Vec3& x) {
  for (int i = 0; i < 3; ++i) v.field(FieldName{name, i}, x[i]);
}

/// Quaternion as w, x, y, z.
inline void visitQuat(FieldVisitor& v, const char* name, Quat& q) {
  v.beginGroup(FieldName{name});
  v.field(FieldName{"w"}, q.w());
  v.field(FieldName{"x"}, q.x());
  v.field(FieldName{"y"}, q.y());
  v.field(FieldName{"z"}, q.z());
  v.endGroup();
}

/// A nested record: calls visit(v, x) found by argument-dependent lookup.
template <typename T>
void visitStruct(FieldVisitor& v, const char* name, T& x, int index = -1) {
  v.beginGroup(FieldName{name, index});
  visit(v, x);
  v.endGroup();
}

/// A fixed array of scalars (bool, integers, double).
template <typename T, std::size_t N>
void visitArray(FieldVisitor& v, const char* name, std::array<T, N>& a) {
  for (std::size_t i = 0; i < N; ++i) v.field(FieldName{name, static_cast<int>(i)}, a[i]);
}

/// A fixed array of records.
template <typename T, std::size_t N>
void visitStructArray(FieldVisitor& v, const char* name, std::array<T, N>& a) {
  for (std::size_t i = 0; i < N; ++i) visitStruct(v, name, a[i], static_cast<int>(i));
}

/// A FixedVector of records: its size, then each element "name[i]".
template <typename T, std::size_t N>
void visitList(FieldVisitor& v, const char* name, FixedVector<T, N>& list) {
  const std::size_t n = v.listSize(FieldName{name}, list.size(), N);
  if (v.failed() || !v.wantsListItems()) return;
  if (v.wantsListSchema()) {
    T element{};
    visitStruct(v, name, element, kAnyListIndex);
    return;
  }
  list.resize(n);
  for (std::size_t i = 0; i < n; ++i) visitStruct(v, name, list[i], static_cast<int>(i));
}

}  // namespace locoman
