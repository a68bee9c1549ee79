#include "locoman/config/config_node.hpp"

#include <cmath>
#include <sstream>
#include <unordered_map>
#include <vector>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include "locoman/core/error.hpp"
#include "locoman/core/input_file.hpp"

namespace locoman {

struct ConfigNode::Value {
  enum class Kind { kNull, kScalar, kSequence, kMap };
  Kind kind = Kind::kNull;
  int line = 0;  ///< 1-based; 0 for a node an override created
  YAML::EmitterStyle::value style = YAML::EmitterStyle::Default;  ///< lists and mappings (flow or block)
  std::string text;                ///< a scalar's text, as yaml-cpp read it
  std::string tag;                 ///< an explicit tag (`!name`), kept only to write the tree back
  std::vector<std::string> keys;   ///< a mapping's keys, in file order
  std::vector<int> key_lines;      ///< the line of each key
  std::vector<std::pair<std::size_t, std::string>> key_tags;  ///< (key index, tag) of keys with an explicit tag
  std::vector<Value> items;        ///< list elements, or the value of each key
  /// This node, as a list element or a key's value, was read by a loader.
  mutable bool read = false;
};

struct ConfigNode::State {
  std::string file;
  Value root;
  /// Key path ("phases[2].lift_time_s") -> "--set phases.2.lift_time_s=..." for overridden nodes.
  std::vector<std::pair<std::string, std::string>> overridden;
};

namespace {

using Value = ConfigNode::Value;
using Kind = ConfigNode::Value::Kind;

/// A syntax error of the text: the line to report (1-based) and what is
/// wrong; `parser_message` is the parser's own text (kept for overrides).
struct YamlSyntaxError {
  int line = 0;
  std::string what;
  std::string parser_message;
};

/// Builds the tree from yaml-cpp's event stream, the one pass over the text.
/// On the way it rejects duplicate mapping keys (naming the first line),
/// keys that are not scalars, nesting deeper than kMaxDepth (before the
/// recursive parser goes there) and aliases. A syntax error is named first:
/// those problems are kept (the first one) and the builder stops building,
/// and deferredProblem() holds it once the parser has read the whole text
/// without a syntax error. Only the depth limit throws at once (it guards the
/// parser's recursion). The parser accepts a quoted string that is never
/// closed (it runs to the end of the text); the builder throws a
/// YamlSyntaxError for it, and keeps the collections still open, so that a
/// parser error about an unclosed '[' or '{' names the line that opened it.
class TreeBuilder final : public YAML::EventHandler {
 public:
  TreeBuilder(const std::string& file, const std::string& text, Value& root)
      : file_(file), text_(text), root_(root) {
    // yaml-cpp's marks count from after a UTF-8 byte order mark.
    if (text_.compare(0, 3, "\xEF\xBB\xBF") == 0) mark_base_ = 3;
  }

  const std::string& deferredProblem() const { return problem_; }

  /// The syntax error for a parser exception: an unclosed flow list or
  /// mapping is reported at the line of its opening bracket.
  YamlSyntaxError syntaxError(const YAML::Exception& e) const {
    YamlSyntaxError s{e.mark.line + 1, e.msg, e.msg};
    const bool seq = e.msg == YAML::ErrorMsg::END_OF_SEQ_FLOW;
    const bool map = e.msg == YAML::ErrorMsg::END_OF_MAP_FLOW;
    if (!seq && !map) return s;
    const char open = seq ? '[' : '{';
    for (auto it = open_.rbegin(); it != open_.rend(); ++it) {
      if (it->is_sequence != seq || charAt(it->mark) != open) continue;
      s.line = it->mark.line + 1;
      s.what = std::string("unclosed '") + open + "' (no matching '" + (seq ? ']' : '}') +
               "'; the parser stopped at line " + std::to_string(e.mark.line + 1) + ": " + e.msg + ")";
      break;
    }
    return s;
  }

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override {
    if (problem_.empty()) scalar(mark, nullptr, "");
  }
  // An alias repeats a node without copying it: a few kB could stand for an
  // exponentially large document (every loader walks the tree), so none.
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override {
    if (problem_.empty()) refuse(at(mark) + ": YAML aliases (*name) are not supported");
  }
  void OnScalar(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t, const std::string& v) override {
    checkQuoteClosed(mark);
    if (problem_.empty()) scalar(mark, &v, tag);
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t,
                       YAML::EmitterStyle::value style) override {
    push(mark, true);
    if (problem_.empty()) open(mark, Kind::kSequence, style, tag);
  }
  void OnSequenceEnd() override {
    open_.pop_back();
    if (problem_.empty()) frames_.pop_back();
  }
  void OnMapStart(const YAML::Mark& mark, const std::string& tag, YAML::anchor_t,
                  YAML::EmitterStyle::value style) override {
    push(mark, false);
    if (problem_.empty()) open(mark, Kind::kMap, style, tag);
  }
  void OnMapEnd() override {
    open_.pop_back();
    if (problem_.empty()) frames_.pop_back();
  }

 private:
  struct Open {
    YAML::Mark mark;
    bool is_sequence = false;
  };

  // The character a mark points at ('\0' past the end).
  char charAt(const YAML::Mark& mark) const {
    const std::size_t i = mark_base_ + static_cast<std::size_t>(mark.pos < 0 ? 0 : mark.pos);
    return i < text_.size() ? text_[i] : '\0';
  }

  // A list or mapping opens: kept (even after a problem) for syntax messages;
  // the depth limit applies here, before the parser recurses further.
  void push(const YAML::Mark& mark, bool is_sequence) {
    if (open_.size() >= ConfigNode::kMaxDepth) {
      if (!problem_.empty()) throw Error(problem_);  // the first problem, as it would have been reported
      throw Error(at(mark) + ": key '" + nextPath() + "': nested deeper than " +
                  std::to_string(ConfigNode::kMaxDepth) + " levels");
    }
    open_.push_back({mark, is_sequence});
  }

  // A quoted scalar that is never closed: the parser takes the rest of the
  // text as its content; that is a syntax error at the line it opens.
  void checkQuoteClosed(const YAML::Mark& mark) const {
    std::size_t i = mark_base_ + static_cast<std::size_t>(mark.pos < 0 ? 0 : mark.pos);
    // Skip node properties (a tag `!x`, an anchor `&a`) before the scalar itself.
    while (i < text_.size() && (text_[i] == '!' || text_[i] == '&')) {
      while (i < text_.size() && text_[i] != ' ' && text_[i] != '\t' && text_[i] != '\n') ++i;
      while (i < text_.size() && (text_[i] == ' ' || text_[i] == '\t')) ++i;
    }
    if (i >= text_.size() || (text_[i] != '"' && text_[i] != '\'')) return;
    const char quote = text_[i];
    for (std::size_t k = i + 1; k < text_.size(); ++k) {
      if (quote == '"' && text_[k] == '\\') {
        ++k;  // an escape: the next character is content
      } else if (text_[k] == quote) {
        if (quote == '\'' && k + 1 < text_.size() && text_[k + 1] == '\'') {
          ++k;  // '' is a quote inside a single-quoted string
          continue;
        }
        return;
      }
    }
    const std::string q(1, quote);
    const std::string what = "unclosed " + std::string(quote == '"' ? "double" : "single") + " quote (the " + q +
                             " opened on this line is never closed: the string would run to the end of the text)";
    throw YamlSyntaxError{mark.line + 1, what, what};
  }

  struct Frame {
    Value* node = nullptr;
    bool expect_key = true;  // maps alternate key, value
    std::unordered_map<std::string, int> key_lines;  // a long mapping's keys -> line
  };

  // The line of an earlier key of the innermost mapping equal to its last
  // key, or 0. Short mappings are scanned; long ones use a hash index, so a
  // mapping of many keys costs linear time.
  static int earlierKeyLine(Frame& f) {
    const std::vector<std::string>& keys = f.node->keys;
    const std::size_t earlier = keys.size() - 1;
    constexpr std::size_t kScanUpTo = 16;
    if (earlier < kScanUpTo) {
      for (std::size_t i = 0; i < earlier; ++i)
        if (keys[i] == keys.back()) return f.node->key_lines[i];
      return 0;
    }
    if (f.key_lines.empty())
      for (std::size_t i = 0; i < earlier; ++i) f.key_lines.emplace(keys[i], f.node->key_lines[i]);
    const auto [it, inserted] = f.key_lines.emplace(keys.back(), f.node->key_lines.back());
    return inserted ? 0 : it->second;
  }

  // Key path ("a.b[2].c", for messages) through the outermost `levels` open
  // nodes, each to its current child (the innermost of all: the child it
  // takes next). All levels: the next node's path; all but one: the
  // innermost open node's own.
  std::string pathThrough(std::size_t levels) const {
    std::string path;
    for (std::size_t k = 0; k < levels; ++k) {
      const Value& n = *frames_[k].node;
      if (n.kind == Kind::kMap) {
        if (n.keys.empty()) break;
        path += (path.empty() ? "" : ".") + n.keys.back();
      } else {
        path += "[" + std::to_string(n.items.size() - (k + 1 == frames_.size() ? 0 : 1)) + "]";
      }
    }
    return path;
  }
  std::string nextPath() const { return pathThrough(frames_.size()); }

  std::string at(const YAML::Mark& mark) const { return file_ + ":" + std::to_string(mark.line + 1); }

  // "?" (plain) and "!" (quoted) are no tags; yaml-cpp writes no others back either.
  static bool isTag(const std::string& tag) { return !tag.empty() && tag != "?" && tag != "!"; }
  static void keepTag(Value& v, const std::string& tag) {
    if (isTag(tag)) v.tag = tag;
  }

  // A problem: kept (the first one), after which the tree is no longer built;
  // parseTree throws it once the text has no syntax error.
  void refuse(std::string message) { problem_ = std::move(message); }

  // Where the next node goes: the document's root, a list element or a key's value.
  Value& place(const YAML::Mark& mark) {
    Value* v = &root_;
    if (!frames_.empty()) {
      Value& parent = *frames_.back().node;
      if (parent.kind == Kind::kMap) frames_.back().expect_key = true;
      parent.items.emplace_back();
      v = &parent.items.back();
    }
    v->line = mark.line + 1;
    return *v;
  }

  // A scalar (text) or null (nullptr): a key or a value of the enclosing node.
  void scalar(const YAML::Mark& mark, const std::string* text, const std::string& tag) {
    if (!frames_.empty() && frames_.back().node->kind == Kind::kMap && frames_.back().expect_key) {
      Frame& f = frames_.back();
      const int line = mark.line + 1;
      f.node->keys.push_back(text ? *text : "~");  // before any message: it names the key's path
      if (!text) return refuse(at(mark) + ": key '" + nextPath() + "': a key must be a plain name, not empty");
      f.node->key_lines.push_back(line);
      if (isTag(tag)) f.node->key_tags.emplace_back(f.node->keys.size() - 1, tag);
      if (const int first = earlierKeyLine(f))
        return refuse(at(mark) + ": key '" + nextPath() + "': duplicate key (first at line " +
                    std::to_string(first) + ")");
      f.expect_key = false;
      return;
    }
    Value& v = place(mark);
    keepTag(v, tag);
    if (text) {
      v.kind = Kind::kScalar;
      v.text = *text;
    }
  }

  // A mapping or sequence starts: the value (or, rarely, a complex key) of the enclosing node.
  void open(const YAML::Mark& mark, Kind kind, YAML::EmitterStyle::value style, const std::string& tag) {
    if (!frames_.empty() && frames_.back().node->kind == Kind::kMap && frames_.back().expect_key) {
      const std::string parent = pathThrough(frames_.size() - 1);
      return refuse(at(mark) + ": key '" + (parent.empty() ? "" : parent + ".") +
                  "?': a key must be a plain name, not a list or mapping");
    }
    Value& v = place(mark);
    keepTag(v, tag);
    v.kind = kind;
    v.style = style;
    Frame f;
    f.node = &v;
    frames_.push_back(std::move(f));
  }

  const std::string& file_;
  const std::string& text_;
  std::size_t mark_base_ = 0;
  Value& root_;
  std::string problem_;  // the deferred problem
  std::vector<Frame> frames_;
  std::vector<Open> open_;  // every list and mapping still open, outermost first
};

// Parses one YAML document into `root` (a Null root for text without one).
// `where_name` names the text in messages. Throws YamlSyntaxError for a
// syntax error, else Error for the first problem the builder found.
void parseTree(const std::string& text, const std::string& where_name, Value& root) {
  std::istringstream in(text);
  YAML::Parser parser(in);
  TreeBuilder builder(where_name, text, root);
  try {
    if (parser.HandleNextDocument(builder)) {
      if (!builder.deferredProblem().empty()) throw Error(builder.deferredProblem());
      Value scratch;  // a second document is read (and checked) only to be refused
      TreeBuilder second(where_name, text, scratch);
      bool more = false;
      try {
        more = parser.HandleNextDocument(second);
      } catch (const YAML::Exception& e) {
        throw second.syntaxError(e);
      }
      if (!second.deferredProblem().empty()) throw Error(second.deferredProblem());
      if (more) throw Error(where_name + ": more than one YAML document ('---'); a configuration file holds one");
    }
  } catch (const YAML::Exception& e) {
    throw builder.syntaxError(e);
  }
}

void parseStrict(const std::string& text, const std::string& source_name, Value& root) {
  if (text.size() > kMaxConfigFileBytes)
    throw Error(source_name + ": " + std::to_string(text.size()) + " bytes of YAML is larger than the limit of " +
                std::to_string(kMaxConfigFileBytes) + " bytes");
  try {
    parseTree(text, source_name, root);
  } catch (const YamlSyntaxError& e) {
    throw Error(source_name + ":" + std::to_string(e.line) + ": YAML syntax error: " + e.what);
  }
}

std::string scalarText(const Value& n) {
  switch (n.kind) {
    case Kind::kScalar: return n.text;
    case Kind::kSequence: return "a list";
    case Kind::kMap: return "a mapping";
    case Kind::kNull: break;
  }
  return "nothing";
}

// The value of `key` in a mapping, or nullptr (also when `map` is no mapping).
const Value* valueOf(const Value& map, const std::string& key) {
  if (map.kind != Kind::kMap) return nullptr;
  for (std::size_t i = 0; i < map.keys.size(); ++i)
    if (map.keys[i] == key) return &map.items[i];
  return nullptr;
}
Value* valueOf(Value& map, const std::string& key) {
  return const_cast<Value*>(valueOf(static_cast<const Value&>(map), key));
}

// A scalar's value through yaml-cpp's own decoder (the YAML number forms, .inf, ...).
template <typename T>
bool decodeScalar(const Value& n, T& out) {
  return n.kind == Kind::kScalar && YAML::convert<T>::decode(YAML::Node(n.text), out);
}

std::string numText(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

ConfigNode::ConfigNode(const Value* node, std::shared_ptr<State> state, std::string path)
    : node_(node), state_(std::move(state)), path_(std::move(path)) {}

ConfigNode ConfigNode::loadFile(const std::string& path) {
  return loadString(readInputFile(path, kMaxConfigFileBytes, "configuration file"), path);
}

ConfigNode ConfigNode::loadString(const std::string& text, const std::string& source_name) {
  auto state = std::make_shared<State>();
  state->file = source_name;
  parseStrict(text, source_name, state->root);
  if (state->root.kind != Kind::kMap) throw Error(source_name + ":1: expected a mapping at the top level");
  const Value* root = &state->root;
  return ConfigNode(root, std::move(state), "");
}

const std::string& ConfigNode::file() const { return state_->file; }

int ConfigNode::line() const { return node_->line; }

std::string ConfigNode::keyPath(const std::string& key) const {
  if (key.empty()) return path_;
  return path_.empty() ? key : path_ + "." + key;
}

std::string ConfigNode::locate(int line, const std::string& full_path) const {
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
  // A mapping an override created on its way down (`--set belief.boxes.crate.mass_kg=1` makes
  // belief.boxes.crate) has no line of its own: name the override below it.
  if (line == 0)
    for (const auto& o : state_->overridden) {
      const std::string& p = o.first;
      if (p.size() > full_path.size() && p.compare(0, full_path.size(), full_path) == 0 &&
          (p[full_path.size()] == '.' || p[full_path.size()] == '['))
        return state_->file + " (" + o.second + ")";
    }
  return state_->file + ":" + std::to_string(line);
}

const Value* ConfigNode::find(const std::string& key) const { return valueOf(*node_, key); }

std::string ConfigNode::where(const std::string& key) const {
  const Value* n = key.empty() ? nullptr : find(key);
  return locate(n ? n->line : node_->line, keyPath(key)) + ": key '" + keyPath(key) + "': ";
}

void ConfigNode::fail(const std::string& key, const std::string& message) const {
  throw Error(where(key) + message);
}

bool ConfigNode::has(const std::string& key) const { return find(key) != nullptr; }

bool ConfigNode::isMap() const { return node_->kind == Kind::kMap; }
bool ConfigNode::isSequence() const { return node_->kind == Kind::kSequence; }

const Value& ConfigNode::require(const std::string& key) const {
  if (node_->kind != Kind::kMap) fail("", "expected a mapping");
  const Value* n = find(key);
  if (!n) fail(key, "missing required key");
  n->read = true;
  return *n;
}

ConfigNode ConfigNode::child(const std::string& key) const {
  const Value& n = require(key);
  if (n.kind != Kind::kMap && n.kind != Kind::kSequence)
    fail(key, "expected a mapping or a list, got '" + scalarText(n) + "'");
  return ConfigNode(&n, state_, keyPath(key));
}

std::vector<ConfigNode> ConfigNode::elements() const {
  if (node_->kind != Kind::kSequence) fail("", "expected a list");
  std::vector<ConfigNode> out;
  out.reserve(node_->items.size());
  for (std::size_t i = 0; i < node_->items.size(); ++i) {
    node_->items[i].read = true;
    out.push_back(ConfigNode(&node_->items[i], state_, path_ + "[" + std::to_string(i) + "]"));
  }
  return out;
}

std::vector<std::string> ConfigNode::keys() const {
  if (node_->kind != Kind::kMap) fail("", "expected a mapping");
  for (const Value& v : node_->items) v.read = true;
  return node_->keys;
}

static double parseNumber(const ConfigNode& self, const Value& n, const std::string& key) {
  if (n.kind != Kind::kScalar) self.fail(key, "expected a number, got " + scalarText(n));
  double v = 0.0;
  if (!decodeScalar(n, v)) self.fail(key, "expected a number, got '" + n.text + "'");
  if (!std::isfinite(v)) self.fail(key, "expected a finite number, got '" + n.text + "'");
  return v;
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
  const Value& n = require(key);
  if (n.kind != Kind::kScalar) fail(key, "expected an integer, got " + scalarText(n));
  int v = 0;
  if (!decodeScalar(n, v)) fail(key, "expected an integer, got '" + n.text + "'");
  if (v < min || v > max)
    fail(key, "value " + std::to_string(v) + " out of range [" + std::to_string(min) + ", " +
                  std::to_string(max) + "]");
  return v;
}

int ConfigNode::getInt(const std::string& key, int min, int max, int fallback) const {
  return has(key) ? getInt(key, min, max) : fallback;
}

bool ConfigNode::getBool(const std::string& key) const {
  const Value& n = require(key);
  if (n.kind != Kind::kScalar) fail(key, "expected true or false, got " + scalarText(n));
  if (n.text == "true") return true;
  if (n.text == "false") return false;
  fail(key, "expected true or false, got '" + n.text + "'");
}

bool ConfigNode::getBool(const std::string& key, bool fallback) const {
  return has(key) ? getBool(key) : fallback;
}

std::string ConfigNode::getString(const std::string& key) const {
  const Value& n = require(key);
  if (n.kind != Kind::kScalar) fail(key, "expected a string, got " + scalarText(n));
  return n.text;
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
  const Value& n = require(key);
  if (n.kind != Kind::kSequence) fail(key, "expected a list of numbers, got " + scalarText(n));
  if (size >= 0 && static_cast<int>(n.items.size()) != size)
    fail(key, "expected " + std::to_string(size) + " numbers, got " + std::to_string(n.items.size()));
  if (size < 0 && n.items.empty()) fail(key, "expected at least one number");
  std::vector<double> out;
  for (std::size_t i = 0; i < n.items.size(); ++i) {
    const double v = parseNumber(*this, n.items[i], key);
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
  const double v = parseNumber(*this, *node_, "");
  if (v < min || v > max)
    fail("", "value " + numText(v) + " out of range [" + numText(min) + ", " + numText(max) + "]");
  return v;
}

std::string ConfigNode::asString() const {
  if (node_->kind != Kind::kScalar) fail("", "expected a scalar, got " + scalarText(*node_));
  return node_->text;
}

void ConfigNode::collectUnread(const Value& node, const std::string& path,
                               std::vector<std::pair<std::string, std::string>>& out) const {
  if (node.kind == Kind::kMap) {
    for (std::size_t i = 0; i < node.keys.size(); ++i) {
      const std::string p = path.empty() ? node.keys[i] : path + "." + node.keys[i];
      if (!node.items[i].read) {
        out.emplace_back(p, locate(node.key_lines[i], p) + ": key '" + p + "': unknown key");
        continue;
      }
      collectUnread(node.items[i], p, out);
    }
  } else if (node.kind == Kind::kSequence) {
    for (std::size_t i = 0; i < node.items.size(); ++i)
      if (node.items[i].read) collectUnread(node.items[i], path + "[" + std::to_string(i) + "]", out);
  }
}

std::vector<std::pair<std::string, std::string>> ConfigNode::unknownKeys() const {
  std::vector<std::pair<std::string, std::string>> out;
  collectUnread(*node_, path_, out);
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
  for (const auto& s : specs) {
    ConfigOverride o = parseConfigOverride(s);
    // Two values for one path: the user meant one of them, and which one
    // would win (the last) is invisible in the results. A list index is
    // compared by value ("phases.02" is "phases.2").
    const std::vector<std::string> parts = splitPath(o.path);
    for (const auto& earlier : out) {
      const std::vector<std::string> e = splitPath(earlier.path);
      bool same = e.size() == parts.size();
      for (std::size_t i = 0; same && i < e.size(); ++i)
        same = e[i] == parts[i] || (isIndex(e[i]) && isIndex(parts[i]) && std::stoul(e[i]) == std::stoul(parts[i]));
      if (same)
        throw Error("--set " + o.path + " given twice ('" + earlier.text() + "' and '" + o.text() +
                    "'): give each path once");
    }
    out.push_back(std::move(o));
  }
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

namespace {

// Sets `node` (a mapping, or null: it becomes one) at `key` to `value`, adding the key if it is new;
// returns the value now there.
Value& setKey(Value& node, const std::string& key, Value value) {
  if (Value* there = valueOf(node, key)) return *there = std::move(value);
  node.kind = Kind::kMap;
  node.keys.push_back(key);
  node.key_lines.push_back(0);
  node.items.push_back(std::move(value));
  return node.items.back();
}

// Writes a tree with yaml-cpp's emitter, node by node as yaml-cpp writes its own nodes.
void emit(YAML::Emitter& e, const Value& v) {
  if (!v.tag.empty()) e << YAML::VerbatimTag(v.tag);
  switch (v.kind) {
    case Kind::kNull: e << YAML::Null; return;
    case Kind::kScalar: e << v.text; return;
    case Kind::kSequence:
    case Kind::kMap: break;
  }
  if (v.style == YAML::EmitterStyle::Flow) e << YAML::Flow;
  if (v.style == YAML::EmitterStyle::Block) e << YAML::Block;
  if (v.kind == Kind::kSequence) {
    e << YAML::BeginSeq;
    for (const Value& item : v.items) emit(e, item);
    e << YAML::EndSeq;
    return;
  }
  e << YAML::BeginMap;
  for (std::size_t i = 0; i < v.keys.size(); ++i) {
    e << YAML::Key;
    for (const auto& [index, tag] : v.key_tags)
      if (index == i) e << YAML::VerbatimTag(tag);
    e << v.keys[i] << YAML::Value;
    emit(e, v.items[i]);
  }
  e << YAML::EndMap;
}

}  // namespace

ConfigNode ConfigNode::withOverrides(std::shared_ptr<State> state, const std::vector<ConfigOverride>& overrides) {
  std::vector<std::string> problems;
  for (const auto& o : overrides) {
    const std::vector<std::string> parts = splitPath(o.path);
    const std::string origin = state->file + " (" + o.text() + ")";
    Value value;
    try {
      parseTree(o.value, origin, value);
    } catch (const YamlSyntaxError& e) {
      problems.push_back(origin + ": value is not valid YAML: " + e.parser_message);
      continue;
    } catch (const Error& e) {
      problems.push_back(e.what());
      continue;
    }
    // Walk to the parent of the last component.
    Value* cur = &state->root;
    std::string walked;     // dotted, as the user wrote it
    std::string key_path;   // ConfigNode form: a.b[2].c
    bool ok = true;
    for (std::size_t i = 0; i < parts.size() && ok; ++i) {
      const std::string& part = parts[i];
      const bool last = i + 1 == parts.size();
      const std::string parent = walked.empty() ? "the top level" : "'" + walked + "'";
      if (cur->kind == Kind::kSequence) {
        if (!isIndex(part)) {
          problems.push_back(origin + ": " + parent + " is a list; '" + part + "' is not an index");
          ok = false;
          break;
        }
        const std::size_t idx = std::stoul(part);
        if (idx >= cur->items.size()) {
          problems.push_back(origin + ": path '" + (walked.empty() ? part : walked + "." + part) +
                             "' does not exist (" + parent + " has " + std::to_string(cur->items.size()) +
                             " elements)");
          ok = false;
          break;
        }
        key_path += "[" + part + "]";
        if (last)
          cur->items[idx] = std::move(value);
        else
          cur = &cur->items[idx];
      } else if (cur->kind == Kind::kMap || cur->kind == Kind::kNull) {
        key_path += (key_path.empty() ? "" : ".") + part;
        if (last) {
          setKey(*cur, part, std::move(value));
        } else {
          Value* next = valueOf(*cur, part);
          if (!next) {
            Value map;
            map.kind = Kind::kMap;
            next = &setKey(*cur, part, std::move(map));
          }
          cur = next;
        }
      } else {
        problems.push_back(origin + ": path '" + walked + "." + part + "' does not exist ('" + walked +
                           "' is a value, not a mapping or list)");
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
  const Value* root = &state->root;
  return ConfigNode(root, std::move(state), "");
}

ConfigNode ConfigNode::loadFile(const std::string& path, const std::vector<ConfigOverride>& overrides) {
  return withOverrides(loadFile(path).state_, overrides);
}

ConfigNode ConfigNode::loadString(const std::string& text, const std::string& source_name,
                                  const std::vector<ConfigOverride>& overrides) {
  return withOverrides(loadString(text, source_name).state_, overrides);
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
  emit(e, *n.node_);
  return head + "\n" + e.c_str() + "\n";
}

}  // namespace locoman
