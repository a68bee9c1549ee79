#pragma once
/// @file
/// Strict YAML access. Every error names the file, the line and the full key
/// path ("file.yaml:12: key 'trunk.mass_kg': ..."); keys that a loader never
/// read are reported as unknown by finish(), which catches typos.
///
/// Overrides (`--set a.b.c=value`): one mechanism for every configuration
/// file. A dotted path walks the YAML tree (a component indexes a list when
/// the node there is a list: `phases.2.lift_time_s`); the value is YAML text
/// (`0.5`, `true`, `[0.2, 0.2, 0.25]`). The overrides are applied to the tree
/// before any loader reads it, so the loader validates them exactly like the
/// file's own values; an error on an overridden key names the override
/// instead of a line ("mission.yaml (--set phases.2.lift_time_s=-1): key
/// 'phases[2].lift_time_s': ...").
///
/// A syntax error is reported first, at its line, naming what is wrong (an
/// unclosed '[' or '{' at the line that opened it, an unclosed quote, which
/// the parser itself would take as running to the end of the text).
/// Otherwise, before a document is built, the loader rejects (with file:line and key):
/// duplicate keys in a mapping (naming the line of the first occurrence),
/// nesting deeper than kMaxDepth, more than one document, aliases, and text larger
/// than kMaxConfigFileBytes (core/input_file.hpp). loadFile also rejects a
/// folder, a missing or unreadable file, naming the path. Every loader of
/// YAML in the project goes through here.
///
/// The text is parsed once: yaml-cpp's event parser feeds a builder that
/// makes these checks and builds the tree the accessors read (keys in file
/// order, each node's line, a read flag per key and list element for
/// finish()). Numbers are converted by yaml-cpp's own scalar decoders.

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "locoman/core/tick.hpp"
#include "locoman/core/types.hpp"

namespace locoman {

/// One `dotted.path=value` override.
struct ConfigOverride {
  std::string path;   ///< dotted, e.g. "world.boxes.0.mass_kg"
  std::string value;  ///< YAML text
  /// "--set path=value", as the user wrote it (for messages).
  std::string text() const { return "--set " + path + "=" + value; }
};

/// Parses "dotted.path=value"; throws Error naming the spec when it has no
/// '=', an empty path, an empty path component or an empty value.
ConfigOverride parseConfigOverride(const std::string& spec);
/// Every spec, in order; also throws Error when two name the same path
/// (list indices compared by value), naming both: last-wins would be silent.
std::vector<ConfigOverride> parseConfigOverrides(const std::vector<std::string>& specs);
/// The overrides whose path starts with "`prefix`.", with that prefix removed
/// (for a referenced file: "robot.trunk_mass_kg=12" -> "trunk_mass_kg=12").
std::vector<ConfigOverride> overridesUnder(const std::vector<ConfigOverride>& all, const std::string& prefix);
/// The overrides whose first path component is none of `prefixes`.
std::vector<ConfigOverride> overridesNotUnder(const std::vector<ConfigOverride>& all,
                                              const std::vector<std::string>& prefixes);

/// Reason given when a configuration file contradicts the one base tick.
constexpr const char* kTickWhy =
    "the controller, the simulator step and the CAN bus all run at the one base tick of 1 ms "
    "(include/locoman/core/tick.hpp)";

class ConfigNode {
 public:
  /// Deepest nesting of mappings / lists accepted (the shipped files use 4).
  static constexpr std::size_t kMaxDepth = 64;

  /// Parses a YAML file; a syntax error names file and line.
  static ConfigNode loadFile(const std::string& path);
  /// Parses YAML text; `source_name` stands in for the file name in errors.
  static ConfigNode loadString(const std::string& text, const std::string& source_name);
  /// Same, then applies `overrides` in order (see the file comment). A path
  /// that cannot exist (an index past a list's end, a component below a
  /// scalar, a non-number indexing a list) is an error; a missing last map
  /// key (or missing intermediate map) is created, and the strict loader
  /// then rejects it if it is unknown. All bad paths are reported in one Error.
  static ConfigNode loadFile(const std::string& path, const std::vector<ConfigOverride>& overrides);
  static ConfigNode loadString(const std::string& text, const std::string& source_name,
                               const std::vector<ConfigOverride>& overrides);
  /// The text a run log stores for a file loaded with `overrides` (so that a
  /// replay loads it without them): `text` itself when there are none, else
  /// a comment line naming the overrides and the YAML of the tree after them
  /// (scalars as written, so it loads to the same values; comments dropped).
  /// Throws like loadString.
  static std::string textWithOverrides(const std::string& text, const std::string& source_name,
                                       const std::vector<ConfigOverride>& overrides);

  bool has(const std::string& key) const;
  /// A required mapping or sequence child.
  ConfigNode child(const std::string& key) const;
  /// Elements of a sequence node.
  std::vector<ConfigNode> elements() const;
  bool isMap() const;
  bool isSequence() const;
  /// Keys of a mapping node in file order (all marked as read).
  std::vector<std::string> keys() const;

  double getDouble(const std::string& key, double min, double max) const;
  double getDouble(const std::string& key, double min, double max, double fallback) const;
  /// A number that must equal `required` (e.g. a tick period fixed elsewhere);
  /// the error says "is X but must be Y: <why>".
  double getFixed(const std::string& key, double required, const std::string& why) const;
  int getInt(const std::string& key, int min, int max) const;
  int getInt(const std::string& key, int min, int max, int fallback) const;
  bool getBool(const std::string& key) const;
  bool getBool(const std::string& key, bool fallback) const;
  std::string getString(const std::string& key) const;
  std::string getString(const std::string& key, const std::string& fallback) const;
  /// A string that must be one of `allowed`.
  std::string getEnum(const std::string& key, const std::vector<std::string>& allowed) const;
  Vec3 getVec3(const std::string& key, double min, double max) const;
  /// A list of exactly `size` numbers (size < 0: any length >= 1).
  std::vector<double> getDoubleList(const std::string& key, int size, double min, double max) const;

  /// This node as a number (for sequences of scalars).
  double asDouble(double min, double max) const;
  /// This node as a scalar's text (for sequences of scalars).
  std::string asString() const;

  /// Throws if any key below this node was never read.
  void finish() const;
  /// Every key below this node that was never read, in file order: the full
  /// key path and the "file:line: key 'p': unknown key" message (for loaders
  /// that report all problems at once).
  std::vector<std::pair<std::string, std::string>> unknownKeys() const;

  /// "file:line: key 'a.b': " prefix for a key of this node, for loaders' own checks.
  std::string where(const std::string& key) const;
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  const std::string& file() const;
  const std::string& path() const { return path_; }
  int line() const;

  /// One node of the parsed tree (defined in config_node.cpp).
  struct Value;

 private:
  /// The file name, the tree, and which paths overrides replaced (shared by
  /// every ConfigNode of one load).
  struct State;
  static ConfigNode withOverrides(std::shared_ptr<State> state, const std::vector<ConfigOverride>& overrides);
  /// "file:line" for a node at `line`, or "file (--set ...)" when `full_path` (or a parent) was overridden.
  std::string locate(int line, const std::string& full_path) const;
  ConfigNode(const Value* node, std::shared_ptr<State> state, std::string path);
  /// The value of a required key of this mapping, marked as read.
  const Value& require(const std::string& key) const;
  /// The value of `key` in this mapping, or nullptr.
  const Value* find(const std::string& key) const;
  std::string keyPath(const std::string& key) const;
  void collectUnread(const Value& node, const std::string& path,
                     std::vector<std::pair<std::string, std::string>>& out) const;

  const Value* node_;
  std::shared_ptr<State> state_;
  std::string path_;
};

}  // namespace locoman
