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

std::string ConfigNode::locate(const YAML::Node& n, const std::string& full_path) const {
  // The longest overridden path that is full_path or one of its parents.
  const std::string* origin = nullptr;
  std::size_t best = 0;
  for (const auto& o : state_->overridden) {
    const std::string& p = o.first;
    const bool parent = full_path.size() > p.size() && full_path.compare(0, p.size(), p) == 0 &&
                        (full_path[p.size()] == '.' || full_path[p.size()] == '[');
    if ((p == full_path || parent) && p.size() >= best) {
      origin = &o.second;
      best = p.size();
    }
  }
  if (origin) return state_->file + " (" + *origin + ")";
  return state_->file + ":" + std::to_string(lineOf(n));
}

std::string ConfigNode::where(const std::string& key) const {
  // reset() rebinds; Node::operator= would write into the tree.
  YAML::Node n;
  n.reset(node_);
  if (!key.empty() && node_.IsMap() && node_[key]) n.reset(node_[key]);
  return locate(n, keyPath(key)) + ": key '" + keyPath(key) + "': ";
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

void ConfigNode::collectUnread(const YAML::Node& node, const std::string& path,
                               std::vector<std::pair<std::string, std::string>>& out) const {
  if (node.IsMap()) {
    for (auto it = node.begin(); it != node.end(); ++it) {
      const std::string key = it->first.as<std::string>();
      const std::string p = path.empty() ? key : path + "." + key;
      if (!state_->read_paths.count(p)) {
        out.emplace_back(p, locate(it->first, p) + ": key '" + p + "': unknown key");
        continue;
      }
      collectUnread(it->second, p, out);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      const std::string p = path + "[" + std::to_string(i) + "]";
      if (state_->read_paths.count(p)) collectUnread(node[i], p, out);
    }
  }
}

std::vector<std::pair<std::string, std::string>> ConfigNode::unknownKeys() const {
  std::vector<std::pair<std::string, std::string>> out;
  collectUnread(node_, path_, out);
  return out;
}

void ConfigNode::finish() const {
  const auto unknown = unknownKeys();
  if (!unknown.empty()) throw Error(unknown.front().second);
}

// --- Overrides ---------------------------------------------------------------

namespace {

std::vector<std::string> splitPath(const std::string& path) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : path) {
    if (c == '.') {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  return parts;
}

bool isIndex(const std::string& s) {
  if (s.empty() || s.size() > 9) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  return true;
}

}  // namespace

ConfigOverride parseConfigOverride(const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos)
    throw Error("--set '" + spec + "': expected dotted.path=value");
  ConfigOverride o{spec.substr(0, eq), spec.substr(eq + 1)};
  if (o.path.empty()) throw Error("--set '" + spec + "': empty path before '='");
  for (const auto& part : splitPath(o.path))
    if (part.empty()) throw Error("--set '" + spec + "': empty component in path '" + o.path + "'");
  if (o.value.empty()) throw Error("--set '" + spec + "': empty value after '='");
  return o;
}

std::vector<ConfigOverride> parseConfigOverrides(const std::vector<std::string>& specs) {
  std::vector<ConfigOverride> out;
  for (const auto& s : specs) out.push_back(parseConfigOverride(s));
  return out;
}

std::vector<ConfigOverride> overridesUnder(const std::vector<ConfigOverride>& all, const std::string& prefix) {
  std::vector<ConfigOverride> out;
  const std::string head = prefix + ".";
  for (const auto& o : all)
    if (o.path.compare(0, head.size(), head) == 0 && o.path.size() > head.size())
      out.push_back({o.path.substr(head.size()), o.value});
  return out;
}

std::vector<ConfigOverride> overridesNotUnder(const std::vector<ConfigOverride>& all,
                                              const std::vector<std::string>& prefixes) {
  std::vector<ConfigOverride> out;
  for (const auto& o : all) {
    const std::string first = splitPath(o.path).front();
    bool under = false;
    for (const auto& p : prefixes) under = under || (first == p && o.path.size() > p.size());
    if (!under) out.push_back(o);
  }
  return out;
}

ConfigNode ConfigNode::withOverrides(YAML::Node root, std::shared_ptr<State> state,
                                     const std::vector<ConfigOverride>& overrides) {
  std::vector<std::string> problems;
  for (const auto& o : overrides) {
    const std::vector<std::string> parts = splitPath(o.path);
    YAML::Node value;
    try {
      value = YAML::Load(o.value);
    } catch (const YAML::Exception& e) {
      problems.push_back(state->file + " (" + o.text() + "): value is not valid YAML: " + e.msg);
      continue;
    }
    // Walk to the parent of the last component; `cur.reset` rebinds without
    // assigning into the tree (Node::operator= would overwrite the node).
    YAML::Node cur;
    cur.reset(root);
    std::string walked;     // dotted, as the user wrote it
    std::string key_path;   // ConfigNode form: a.b[2].c
    bool ok = true;
    for (std::size_t i = 0; i < parts.size() && ok; ++i) {
      const std::string& part = parts[i];
      const bool last = i + 1 == parts.size();
      const std::string parent = walked.empty() ? "the top level" : "'" + walked + "'";
      if (cur.IsSequence()) {
        if (!isIndex(part)) {
          problems.push_back(state->file + " (" + o.text() + "): " + parent + " is a list; '" + part +
                             "' is not an index");
          ok = false;
          break;
        }
        const std::size_t idx = std::stoul(part);
        if (idx >= cur.size()) {
          problems.push_back(state->file + " (" + o.text() + "): path '" +
                             (walked.empty() ? part : walked + "." + part) + "' does not exist (" + parent +
                             " has " + std::to_string(cur.size()) + " elements)");
          ok = false;
          break;
        }
        key_path += "[" + part + "]";
        if (last) {
          cur[idx] = value;
        } else {
          YAML::Node next = cur[idx];
          cur.reset(next);
        }
      } else if (cur.IsMap() || cur.IsNull()) {
        key_path += (key_path.empty() ? "" : ".") + part;
        if (last) {
          cur[part] = value;
        } else {
          if (!cur[part]) cur[part] = YAML::Node(YAML::NodeType::Map);
          YAML::Node next = cur[part];
          cur.reset(next);
        }
      } else {
        problems.push_back(state->file + " (" + o.text() + "): path '" + walked + "." + part +
                           "' does not exist ('" + walked + "' is a value, not a mapping or list)");
        ok = false;
      }
      walked += (walked.empty() ? "" : ".") + part;
    }
    if (ok) state->overridden.emplace_back(key_path, o.text());
  }
  if (!problems.empty()) {
    std::string msg;
    for (const auto& p : problems) msg += (msg.empty() ? "" : "\n") + p;
    throw Error(msg);
  }
  return ConfigNode(root, state, "");
}

ConfigNode ConfigNode::loadFile(const std::string& path, const std::vector<ConfigOverride>& overrides) {
  ConfigNode n = loadFile(path);
  return withOverrides(n.node_, n.state_, overrides);
}

ConfigNode ConfigNode::loadString(const std::string& text, const std::string& source_name,
                                  const std::vector<ConfigOverride>& overrides) {
  ConfigNode n = loadString(text, source_name);
  return withOverrides(n.node_, n.state_, overrides);
}

std::string ConfigNode::textWithOverrides(const std::string& text, const std::string& source_name,
                                          const std::vector<ConfigOverride>& overrides) {
  if (overrides.empty()) return text;
  const ConfigNode n = loadString(text, source_name, overrides);
  std::string head = "# " + source_name + " with";
  for (const auto& o : overrides) head += " " + o.text();
  for (char& c : head)
    if (c == '\n') c = ' ';
  YAML::Emitter e;
  e << n.node_;
  return head + "\n" + e.c_str() + "\n";
}

}  // namespace locoman
