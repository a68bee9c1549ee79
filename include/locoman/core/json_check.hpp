#pragma once
/// @file
/// Reading JSON back, to check files this program wrote before it trusts
/// them (`locoman view` on view.json and summary.json): a strict RFC 8259
/// parser that reports the first syntax error by line and column, and keeps
/// an outline of the top levels (kinds, sizes, the scalars) without storing
/// the bulk of a large file. Set-up time only, never inside a cycle.

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace locoman {

/// One value of the outline: its kind and size always; within the kept
/// depth an object's members and a string's text; arrays only their element
/// count (the bulk of a large file is checked, never stored).
struct JsonOutline {
  enum class Kind { kNull, kBool, kNumber, kString, kArray, kObject };
  Kind kind = Kind::kNull;
  bool boolean = false;
  double number = 0.0;
  std::string text;                                          ///< a string's value (decoded)
  std::size_t size = 0;                                      ///< elements of an array, members of an object
  std::vector<std::pair<std::string, JsonOutline>> members;  ///< an object's members, in order

  /// The member `key` of an object (nullptr if absent or not an object).
  const JsonOutline* find(const std::string& key) const;
};

/// "null", "boolean", "number", "string", "array", "object".
const char* jsonKindName(JsonOutline::Kind k);

/// Parses `text` (one JSON value with optional white space around it) into
/// `out`. A value nested `d` objects deep (the top value: 0) keeps its
/// content (an object's members, a string's text) when d <= `keep_depth`
/// (-1: nothing beyond kinds and sizes); array elements are never kept. Returns the first error as
/// "line L, column C: WHAT" (empty: valid). Nesting deeper than `max_depth`
/// is an error (no unbounded recursion on a hostile file).
std::string parseJsonOutline(std::string_view text, int keep_depth, JsonOutline& out, int max_depth = 64);

/// parseJsonOutline without an outline: the first syntax error, or empty.
std::string jsonSyntaxError(std::string_view text, int max_depth = 64);

}  // namespace locoman
