#include "locoman/config/config_node.hpp"

#include <cmath>
#include <map>
#include <sstream>
#include <vector>

#include <yaml-cpp/eventhandler.h>

#include "locoman/core/error.hpp"
#include "locoman/core/input_file.hpp"

namespace locoman {
namespace {

/// Walks the YAML event stream once before the document is built: rejects
/// duplicate mapping keys (yaml-cpp silently keeps one of them), nesting
/// deeper than kMaxConfigDepth (before the recursive parser goes there) and
/// a second document in the same file, and aliases.
class StrictYamlCheck final : public YAML::EventHandler {
 public:
  explicit StrictYamlCheck(const std::string& file) : file_(file) {}

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { value(mark, "~", false); }
  // An alias repeats a node without copying it: a few kB could stand for an
  // exponentially large document (every loader walks the tree), so none.
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override {
    throw Error(file_ + ":" + std::to_string(mark.line + 1) + ": YAML aliases (*name) are not supported");
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t, const std::string& v) override {
    value(mark, v, true);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    open(mark, false);
  }
  void OnSequenceEnd() override { frames_.pop_back(); }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
    open(mark, true);
  }
  void OnMapEnd() override { frames_.pop_back(); }

 private:
  struct Frame {
    bool map = false;
    bool expect_key = true;        // maps alternate key, value
    std::string path;              // key path of this node ("" at the top)
    std::string key;               // the key whose value comes next (maps)
    std::size_t index = 0;         // next element (sequences)
    std::map<std::string, int> key_lines;
  };

  std::string childPath(Frame& f) {
    if (f.map) return f.path.empty() ? f.key : f.path + "." + f.key;
    return f.path + "[" + std::to_string(f.index++) + "]";
  }

  // A scalar, null or alias: a key or a value of the enclosing node.
  void value(const YAML::Mark& mark, const std::string& text, bool scalar) {
    if (frames_.empty()) return;
    Frame& f = frames_.back();
    if (!f.map) {
      ++f.index;
      return;
    }
    if (f.expect_key) {
      f.expect_key = false;
      f.key = text;
      const int line = mark.line + 1;
      if (!scalar)
        throw Error(file_ + ":" + std::to_string(line) + ": key '" + childPath(f) + "': a key must be a plain name, not empty");
      const auto [it, inserted] = f.key_lines.emplace(text, line);
      if (!inserted)
        throw Error(file_ + ":" + std::to_string(line) + ": key '" + childPath(f) + "': duplicate key (first at line " +
                    std::to_string(it->second) + ")");
    } else {
      f.expect_key = true;
    }
  }

  // A mapping or sequence starts: the value (or, rarely, a complex key) of the enclosing node.
  void open(const YAML::Mark& mark, bool map) {
    std::string path;
    if (!frames_.empty()) {
      Frame& f = frames_.back();
      if (f.map && f.expect_key) {
        throw Error(file_ + ":" + std::to_string(mark.line + 1) + ": key '" + (f.path.empty() ? "" : f.path + ".") +
                    "?': a key must be a plain name, not a list or mapping");
      } else {
        path = childPath(f);
        if (f.map) f.expect_key = true;
      }
    }
    if (frames_.size() >= ConfigNode::kMaxDepth)
      throw Error(file_ + ":" + std::to_string(mark.line + 1) + ": key '" + path + "': nested deeper than " +
                  std::to_string(ConfigNode::kMaxDepth) + " levels");
    Frame n;
    n.map = map;
    n.path = path;
    frames_.push_back(std::move(n));
  }

  const std::string& file_;
  std::vector<Frame> frames_;
};

YAML::Node parseStrict(const std::string& text, const std::string& source_name) {
  if (text.size() > kMaxConfigFileBytes)
    throw Error(source_name + ": " + std::to_string(text.size()) + " bytes of YAML is larger than the limit of " +
                std::to_string(kMaxConfigFileBytes) + " bytes");
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    StrictYamlCheck check(source_name);
    if (parser.HandleNextDocument(check) && parser.HandleNextDocument(check))
      throw Error(source_name + ": more than one YAML document ('---'); a configuration file holds one");
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(source_name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
}

int lineOf(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

std::string scalarText(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a mapping";
  return "nothing";
}

std::string numText(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

ConfigNode::ConfigNode(YAML::Node node, std::shared_ptr<State> state, std::string path)
    : node_(std::move(node)), state_(std::move(state)), path_(std::move(path)) {}

ConfigNode ConfigNode::loadFile(const std::string& path) {
  return loadString(readInputFile(path, kMaxConfigFileBytes, "configuration file"), path);
}

ConfigNode ConfigNode::loadString(const std::string& text, const std::string& source_name) {
  auto state = std::make_shared<State>();
  state->file = source_name;
  YAML::Node root = parseStrict(text, source_name);
  if (!root.IsMap()) throw Error(source_name + ":1: expected a mapping at the top level");
  return ConfigNode(root, state, "");
}

int ConfigNode::line() const { return lineOf(node_); }

std::string ConfigNode::keyPath(const std::string& key) const {
  if (key.empty()) return path_;
  return path_.empty() ? key : path_ + "." + key;
}

std::string ConfigNode::where(const std::string& key) const {
  int line = lineOf(node_);
  if (!key.empty() && node_.IsMap() && node_[key]) line = lineOf(node_[key]);
  return state_->file + ":" + std::to_string(line) + ": key '" + keyPath(key) + "': ";
}

void ConfigNode::fail(const std::string& key, const std::string& message) const {
  throw Error(where(key) + message);
}

void ConfigNode::markRead(const std::string& full_path) const { state_->read_paths.insert(full_path); }

bool ConfigNode::has(const std::string& key) const { return node_.IsMap() && node_[key]; }

bool ConfigNode::isMap() const { return node_.IsMap(); }
bool ConfigNode::isSequence() const { return node_.IsSequence(); }

YAML::Node ConfigNode::require(const std::string& key) const {
  if (!node_.IsMap()) fail("", "expected a mapping");
  YAML::Node n = node_[key];
  if (!n) fail(key, "missing required key");
  markRead(keyPath(key));
  return n;
}

ConfigNode ConfigNode::child(const std::string& key) const {
  YAML::Node n = require(key);
  if (!n.IsMap() && !n.IsSequence()) fail(key, "expected a mapping or a list, got '" + scalarText(n) + "'");
  return ConfigNode(n, state_, keyPath(key));
}

std::vector<ConfigNode> ConfigNode::elements() const {
  if (!node_.IsSequence()) fail("", "expected a list");
  std::vector<ConfigNode> out;
  for (std::size_t i = 0; i < node_.size(); ++i) {
    const std::string p = path_ + "[" + std::to_string(i) + "]";
    markRead(p);
    out.push_back(ConfigNode(node_[i], state_, p));
  }
  return out;
}

std::vector<std::string> ConfigNode::keys() const {
  if (!node_.IsMap()) fail("", "expected a mapping");
  std::vector<std::string> out;
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    out.push_back(it->first.as<std::string>());
    markRead(keyPath(out.back()));
  }
  return out;
}

static double parseNumber(const ConfigNode& self, const YAML::Node& n, const std::string& key) {
  if (!n.IsScalar()) self.fail(key, "expected a number, got " + scalarText(n));
  try {
    const double v = n.as<double>();
    if (!std::isfinite(v)) self.fail(key, "expected a finite number, got '" + n.Scalar() + "'");
    return v;
  } catch (const YAML::Exception&) {
    self.fail(key, "expected a number, got '" + n.Scalar() + "'");
  }
}

double ConfigNode::getDouble(const std::string& key, double min, double max) const {
  const double v = parseNumber(*this, require(key), key);
  if (v < min || v > max)
    fail(key, "value " + numText(v) + " out of range [" + numText(min) + ", " + numText(max) + "]");
  return v;
}

double ConfigNode::getFixed(const std::string& key, double required, const std::string& why) const {
  const double v = parseNumber(*this, require(key), key);
  if (std::abs(v - required) > 1e-9 * std::abs(required))
    fail(key, "is " + numText(v) + " but must be " + numText(required) + ": " + why);
  return v;
}

double ConfigNode::getDouble(const std::string& key, double min, double max, double fallback) const {
  return has(key) ? getDouble(key, min, max) : fallback;
}

int ConfigNode::getInt(const std::string& key, int min, int max) const {
  YAML::Node n = require(key);
  if (!n.IsScalar()) fail(key, "expected an integer, got " + scalarText(n));
  int v = 0;
  try {
    v = n.as<int>();
  } catch (const YAML::Exception&) {
    fail(key, "expected an integer, got '" + n.Scalar() + "'");
  }
  if (v < min || v > max)
    fail(key, "value " + std::to_string(v) + " out of range [" + std::to_string(min) + ", " +
                  std::to_string(max) + "]");
  return v;
}

int ConfigNode::getInt(const std::string& key, int min, int max, int fallback) const {
  return has(key) ? getInt(key, min, max) : fallback;
}

bool ConfigNode::getBool(const std::string& key) const {
  YAML::Node n = require(key);
  if (!n.IsScalar()) fail(key, "expected true or false, got " + scalarText(n));
  const std::string& s = n.Scalar();
  if (s == "true") return true;
  if (s == "false") return false;
  fail(key, "expected true or false, got '" + s + "'");
}

bool ConfigNode::getBool(const std::string& key, bool fallback) const {
  return has(key) ? getBool(key) : fallback;
}

std::string ConfigNode::getString(const std::string& key) const {
  YAML::Node n = require(key);
  if (!n.IsScalar()) fail(key, "expected a string, got " + scalarText(n));
  return n.Scalar();
}

std::string ConfigNode::getString(const std::string& key, const std::string& fallback) const {
  return has(key) ? getString(key) : fallback;
}

std::string ConfigNode::getEnum(const std::string& key, const std::vector<std::string>& allowed) const {
  const std::string v = getString(key);
  for (const auto& a : allowed)
    if (a == v) return v;
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  fail(key, "'" + v + "' is not one of: " + list);
}

std::vector<double> ConfigNode::getDoubleList(const std::string& key, int size, double min,
                                              double max) const {
  YAML::Node n = require(key);
  if (!n.IsSequence()) fail(key, "expected a list of numbers, got " + scalarText(n));
  if (size >= 0 && static_cast<int>(n.size()) != size)
    fail(key, "expected " + std::to_string(size) + " numbers, got " + std::to_string(n.size()));
  if (size < 0 && n.size() == 0) fail(key, "expected at least one number");
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const double v = parseNumber(*this, n[i], key);
    if (v < min || v > max)
      fail(key, "element " + std::to_string(i) + " = " + numText(v) + " out of range [" + numText(min) +
                    ", " + numText(max) + "]");
    out.push_back(v);
  }
  return out;
}

Vec3 ConfigNode::getVec3(const std::string& key, double min, double max) const {
  const auto v = getDoubleList(key, 3, min, max);
  return Vec3(v[0], v[1], v[2]);
}

double ConfigNode::asDouble(double min, double max) const {
  const double v = parseNumber(*this, node_, "");
  if (v < min || v > max)
    fail("", "value " + numText(v) + " out of range [" + numText(min) + ", " + numText(max) + "]");
  return v;
}

void ConfigNode::checkUnread(const YAML::Node& node, const std::string& path) const {
  if (node.IsMap()) {
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string key = it->first.as<std::string>();
      const std::string p = path.empty() ? key : path + "." + key;
      if (!state_->read_paths.count(p))
        throw Error(state_->file + ":" + std::to_string(lineOf(it->first)) + ": key '" + p +
                    "': unknown key");
      checkUnread(it->second, p);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string p = path + "[" + std::to_string(i) + "]";
      if (state_->read_paths.count(p)) checkUnread(node[i], p);
    }
  }
}

void ConfigNode::finish() const { checkUnread(node_, path_); }

}  // namespace locoman
