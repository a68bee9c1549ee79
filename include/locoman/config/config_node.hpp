#pragma once
/// @file
/// Strict YAML access. Every error names the file, the line and the full key
/// path ("file.yaml:12: key 'trunk.mass_kg': ..."); keys that a loader never
/// read are reported as unknown by finish(), which catches typos.
///
/// Before a document is built, the loader rejects (with file:line and key):
/// duplicate keys in a mapping (naming the line of the first occurrence),
/// nesting deeper than kMaxDepth, more than one document, aliases, and text larger
/// than kMaxConfigFileBytes (core/input_file.hpp). loadFile also rejects a
/// folder, a missing or unreadable file, naming the path. Every loader of
/// YAML in the project goes through here.

#include <memory>
#include <set>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "locoman/core/tick.hpp"
#include "locoman/core/types.hpp"

namespace locoman {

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

  /// Throws if any key below this node was never read.
  void finish() const;

  /// "file:line: key 'a.b': " prefix for a key of this node, for loaders' own checks.
  std::string where(const std::string& key) const;
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;
  const std::string& file() const { return state_->file; }
  const std::string& path() const { return path_; }
  int line() const;

 private:
  struct State {
    std::string file;
    std::set<std::string> read_paths;
  };
  ConfigNode(YAML::Node node, std::shared_ptr<State> state, std::string path);
  YAML::Node require(const std::string& key) const;
  std::string keyPath(const std::string& key) const;
  void markRead(const std::string& full_path) const;
  void checkUnread(const YAML::Node& node, const std::string& path) const;

  YAML::Node node_;
  std::shared_ptr<State> state_;
  std::string path_;
};

}  // namespace locoman
