#include "locoman/core/json_check.hpp"

#include <cstdint>
#include <cstdio>
#include <cstdlib>

namespace locoman {
namespace {

class Parser {
 public:
  Parser(std::string_view text, int keep_depth, int max_depth)
      : s_(text), keep_depth_(keep_depth), max_depth_(max_depth) {}

  std::string run(JsonOutline& out) {
    skipSpace();
    if (!value(out, 0, keep_depth_ >= 0)) return error_;
    skipSpace();
    if (i_ != s_.size()) return where() + "unexpected text after the JSON value";
    return "";
  }

 private:
  std::string where() const {
    std::size_t line = 1, column = 1;
    for (std::size_t k = 0; k < i_ && k < s_.size(); ++k) {
      if (s_[k] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    return "line " + std::to_string(line) + ", column " + std::to_string(column) + ": ";
  }
  bool fail(const std::string& what) {
    if (error_.empty()) error_ = where() + what;
    return false;
  }
  bool atEnd() const { return i_ >= s_.size(); }
  void skipSpace() {
    while (!atEnd() && (s_[i_] == ' ' || s_[i_] == '\t' || s_[i_] == '\n' || s_[i_] == '\r')) ++i_;
  }
  bool literal(const char* word) {
    for (std::size_t k = 0; word[k]; ++k, ++i_) {
      // Text that ends inside a literal ("nu") was cut there: said as for a cut inside its container.
      if (atEnd()) return fail(std::string("unexpected end of the text inside ") + container_ + " (truncated?)");
      if (s_[i_] != word[k]) return fail(std::string("invalid literal (expected '") + word + "')");
    }
    return true;
  }
  const char* container_ = "the text";  ///< what the value being read is inside (messages)

  // `keep`: this value's content is kept in the outline (members, string text).
  bool value(JsonOutline& out, int depth, bool keep) {
    if (depth > max_depth_) return fail("nesting deeper than " + std::to_string(max_depth_) + " levels");
    if (atEnd()) return fail("unexpected end of the text (a value is missing: truncated?)");
    switch (s_[i_]) {
      case '{': return object(out, depth, keep);
      case '[': return array(out, depth);
      case '"':
        out.kind = JsonOutline::Kind::kString;
        return string(keep ? &out.text : nullptr);
      case 't':
        out.kind = JsonOutline::Kind::kBool;
        out.boolean = true;
        return literal("true");
      case 'f':
        out.kind = JsonOutline::Kind::kBool;
        return literal("false");
      case 'n':
        out.kind = JsonOutline::Kind::kNull;
        return literal("null");
      default:
        if (s_[i_] == '-' || (s_[i_] >= '0' && s_[i_] <= '9')) {
          out.kind = JsonOutline::Kind::kNumber;
          return number(out);
        }
        return fail(std::string("unexpected character '") + printable(s_[i_]) + "' where a value must start");
    }
  }

  static std::string printable(char c) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7F) return std::string(1, c);
    char b[8];
    std::snprintf(b, sizeof b, "\\x%02x", u);
    return b;
  }

  bool object(JsonOutline& out, int depth, bool keep) {
    struct Inside {  // the container of the values read below, restored on return
      const char*& c;
      const char* saved;
      ~Inside() { c = saved; }
    } inside{container_, container_};
    container_ = "an object";
    out.kind = JsonOutline::Kind::kObject;
    ++i_;
    skipSpace();
    if (!atEnd() && s_[i_] == '}') {
      ++i_;
      return true;
    }
    for (;;) {
      skipSpace();
      if (atEnd() || s_[i_] != '"') return fail(atEnd() ? "unexpected end of the text inside an object (truncated?)"
                                                         : "expected a member name in double quotes");
      std::string key;
      if (!string(keep ? &key : nullptr)) return false;
      skipSpace();
      if (atEnd() || s_[i_] != ':') return fail("expected ':' after a member name");
      ++i_;
      skipSpace();
      JsonOutline member;
      if (!value(member, depth + 1, keep && depth + 1 <= keep_depth_)) return false;
      ++out.size;
      if (keep) out.members.emplace_back(std::move(key), std::move(member));
      skipSpace();
      if (atEnd()) return fail("unexpected end of the text inside an object (truncated?)");
      if (s_[i_] == '}') {
        ++i_;
        return true;
      }
      if (s_[i_] != ',') return fail("expected ',' or '}' in an object");
      ++i_;
    }
  }

  bool array(JsonOutline& out, int depth) {
    struct Inside {
      const char*& c;
      const char* saved;
      ~Inside() { c = saved; }
    } inside{container_, container_};
    container_ = "an array";
    out.kind = JsonOutline::Kind::kArray;
    ++i_;
    skipSpace();
    if (!atEnd() && s_[i_] == ']') {
      ++i_;
      return true;
    }
    for (;;) {
      skipSpace();
      JsonOutline element;  // elements are checked, not kept (a view.json column has 10^5 of them)
      if (!value(element, depth + 1, false)) return false;
      ++out.size;
      skipSpace();
      if (atEnd()) return fail("unexpected end of the text inside an array (truncated?)");
      if (s_[i_] == ']') {
        ++i_;
        return true;
      }
      if (s_[i_] != ',') return fail("expected ',' or ']' in an array");
      ++i_;
    }
  }

  static int hex(char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  }

  static void appendUtf8(std::string& o, std::uint32_t cp) {
    if (cp < 0x80) {
      o += static_cast<char>(cp);
    } else if (cp < 0x800) {
      o += static_cast<char>(0xC0 | (cp >> 6));
      o += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      o += static_cast<char>(0xE0 | (cp >> 12));
      o += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      o += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      o += static_cast<char>(0xF0 | (cp >> 18));
      o += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      o += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      o += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  bool hex4(std::uint32_t& cp) {
    cp = 0;
    for (int k = 0; k < 4; ++k, ++i_) {
      const int h = atEnd() ? -1 : hex(s_[i_]);
      if (h < 0) return fail("\\u must be followed by four hex digits");
      cp = cp * 16 + static_cast<std::uint32_t>(h);
    }
    return true;
  }

  // A string literal; its decoded value into `text` (if not null). Raw bytes
  // >= 0x80 are passed through (the UTF-8 is the writer's concern).
  bool string(std::string* text) {
    ++i_;
    for (;;) {
      if (atEnd()) return fail("unexpected end of the text inside a string (truncated?)");
      const char c = s_[i_];
      if (c == '"') {
        ++i_;
        return true;
      }
      if (static_cast<unsigned char>(c) < 0x20) return fail("raw control character in a string (must be escaped)");
      if (c != '\\') {
        if (text) *text += c;
        ++i_;
        continue;
      }
      ++i_;
      if (atEnd()) return fail("unexpected end of the text inside a string (truncated?)");
      const char e = s_[i_++];
      char plain = 0;
      switch (e) {
        case '"': plain = '"'; break;
        case '\\': plain = '\\'; break;
        case '/': plain = '/'; break;
        case 'b': plain = '\b'; break;
        case 'f': plain = '\f'; break;
        case 'n': plain = '\n'; break;
        case 'r': plain = '\r'; break;
        case 't': plain = '\t'; break;
        case 'u': {
          std::uint32_t cp;
          if (!hex4(cp)) return false;
          if (cp >= 0xD800 && cp <= 0xDBFF && i_ + 1 < s_.size() && s_[i_] == '\\' && s_[i_ + 1] == 'u') {
            i_ += 2;
            std::uint32_t low;
            if (!hex4(low)) return false;
            if (low >= 0xDC00 && low <= 0xDFFF) cp = 0x10000 + ((cp - 0xD800) << 10) + (low - 0xDC00);
            else cp = 0xFFFD;
          } else if (cp >= 0xD800 && cp <= 0xDFFF) {
            cp = 0xFFFD;  // a lone surrogate: allowed by the grammar, not a character
          }
          if (text) appendUtf8(*text, cp);
          continue;
        }
        default:
          --i_;
          return fail(std::string("invalid escape '\\") + printable(e) + "' in a string");
      }
      if (text) *text += plain;
    }
  }

  bool number(JsonOutline& out) {
    const std::size_t start = i_;
    if (s_[i_] == '-') ++i_;
    if (atEnd() || !(s_[i_] >= '0' && s_[i_] <= '9')) return fail("a number needs a digit after '-'");
    if (s_[i_] == '0') {
      ++i_;
    } else {
      while (!atEnd() && s_[i_] >= '0' && s_[i_] <= '9') ++i_;
    }
    if (!atEnd() && s_[i_] == '.') {
      ++i_;
      if (atEnd() || !(s_[i_] >= '0' && s_[i_] <= '9')) return fail("a number needs a digit after '.'");
      while (!atEnd() && s_[i_] >= '0' && s_[i_] <= '9') ++i_;
    }
    if (!atEnd() && (s_[i_] == 'e' || s_[i_] == 'E')) {
      ++i_;
      if (!atEnd() && (s_[i_] == '+' || s_[i_] == '-')) ++i_;
      if (atEnd() || !(s_[i_] >= '0' && s_[i_] <= '9')) return fail("a number needs a digit in its exponent");
      while (!atEnd() && s_[i_] >= '0' && s_[i_] <= '9') ++i_;
    }
    out.number = std::strtod(std::string(s_.substr(start, i_ - start)).c_str(), nullptr);
    return true;
  }

  std::string_view s_;
  std::size_t i_ = 0;
  int keep_depth_, max_depth_;
  std::string error_;
};

}  // namespace

const JsonOutline* JsonOutline::find(const std::string& key) const {
  if (kind != Kind::kObject) return nullptr;
  for (const auto& [k, v] : members)
    if (k == key) return &v;
  return nullptr;
}

const char* jsonKindName(JsonOutline::Kind k) {
  switch (k) {
    case JsonOutline::Kind::kNull: return "null";
    case JsonOutline::Kind::kBool: return "boolean";
    case JsonOutline::Kind::kNumber: return "number";
    case JsonOutline::Kind::kString: return "string";
    case JsonOutline::Kind::kArray: return "array";
    case JsonOutline::Kind::kObject: return "object";
  }
  return "?";
}

std::string parseJsonOutline(std::string_view text, int keep_depth, JsonOutline& out, int max_depth) {
  out = JsonOutline{};
  return Parser(text, keep_depth, max_depth).run(out);
}

std::string jsonSyntaxError(std::string_view text, int max_depth) {
  JsonOutline out;
  return parseJsonOutline(text, -1, out, max_depth);
}

}  // namespace locoman
