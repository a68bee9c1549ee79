#include "locoman/core/json_writer.hpp"

#include <cmath>
#include <cstdint>
#include <cstdio>

namespace locoman {
namespace {

// The length of the valid UTF-8 sequence starting at s[i] (1..4), or 0 if the
// bytes there are not one (a stray continuation byte, a truncated or overlong
// sequence, a surrogate, a code point above U+10FFFF). Sets `cp`.
std::size_t utf8Sequence(std::string_view s, std::size_t i, std::uint32_t& cp) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char b0 = byte(i);
  std::size_t n;
  std::uint32_t min;
  if (b0 < 0x80) {
    cp = b0;
    return 1;
  } else if ((b0 & 0xE0) == 0xC0) {
    n = 2, min = 0x80, cp = b0 & 0x1Fu;
  } else if ((b0 & 0xF0) == 0xE0) {
    n = 3, min = 0x800, cp = b0 & 0x0Fu;
  } else if ((b0 & 0xF8) == 0xF0) {
    n = 4, min = 0x10000, cp = b0 & 0x07u;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (byte(i + k) & 0x3Fu);
  }
  if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return 0;
  return n;
}

void appendEscape(std::string& out, std::uint32_t cp) {
  char b[8];
  std::snprintf(b, sizeof b, "\\u%04x", static_cast<unsigned>(cp));
  out += b;
}

}  // namespace

void appendJsonString(std::string& out, std::string_view s) {
  out += '"';
  for (std::size_t i = 0; i < s.size();) {
    std::uint32_t cp = 0;
    const std::size_t n = utf8Sequence(s, i, cp);
    if (n == 0) {  // not UTF-8: the replacement character, then resynchronise at the next byte
      out += "\\ufffd";
      ++i;
      continue;
    }
    switch (cp) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      default:
        if (cp < 0x20 || cp == 0x7F || cp == 0x2028 || cp == 0x2029)
          appendEscape(out, cp);
        else
          out.append(s.data() + i, n);
    }
    i += n;
  }
  out += '"';
}

std::string jsonString(const std::string& s) {
  std::string o;
  o.reserve(s.size() + 2);
  appendJsonString(o, s);
  return o;
}

std::string jsonNumber(double v, const char* format) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string jsonForHtmlScript(std::string_view json) {
  std::string o;
  o.reserve(json.size() + 64);
  for (char c : json) {
    switch (c) {
      case '<': o += "\\u003c"; break;
      case '>': o += "\\u003e"; break;
      case '&': o += "\\u0026"; break;
      default: o += c;
    }
  }
  return o;
}

}  // namespace locoman
