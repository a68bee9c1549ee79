#pragma once
/// @file
/// The names of an enumeration's values, defined once beside the type: each
/// enum that a record or a controller's state holds declares
///
///     EnumNames enumNames(MyEnum);   // its names by value, 0 .. count - 1
///
/// next to its declaration and defines it (a table of names) in its source
/// file; the type's own name function (subPhaseName, qpStatusName, ...)
/// reads the same table. visitEnum (core/field_visitor.hpp) hands the table
/// to every FieldVisitor, so the replay debugger prints and parses the names
/// (`print`, `break when ... == failed`) and docs/replay.md lists them, from
/// that one definition. The log itself keeps the number (i32).

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace locoman {

struct EnumNames {
  const char* const* names = nullptr;  ///< names[v] is value v's name
  std::int32_t count = 0;

  /// The name of value `v`; null when `v` is not a value of the enum.
  const char* name(std::int64_t v) const { return v >= 0 && v < count ? names[v] : nullptr; }
  const char* nameOr(std::int64_t v, const char* fallback) const {
    const char* n = name(v);
    return n ? n : fallback;
  }
  /// The value named `text`; -1 when no value has that name.
  std::int32_t value(const char* text) const {
    for (std::int32_t i = 0; i < count; ++i)
      if (std::strcmp(names[i], text) == 0) return i;
    return -1;
  }
  bool empty() const { return count == 0; }
};

/// The names of an enum whose values are 0 .. Last: the table must have one
/// name per value (checked at compile time).
template <auto Last, std::size_t N>
EnumNames enumNamesOf(const char* const (&names)[N]) {
  static_assert(N == static_cast<std::size_t>(Last) + 1, "an enum's name table needs one name per value");
  return EnumNames{names, static_cast<std::int32_t>(N)};
}

}  // namespace locoman
