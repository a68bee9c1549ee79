#include "locoman/can/candump.hpp"

#include <cerrno>
#include <cstring>
#include <istream>
#include <ostream>

#include "locoman/core/error.hpp"

namespace locoman {

namespace {

constexpr std::uint32_t kErrFlag = 0x20000000;  // CAN_ERR_FLAG as candump prints it
constexpr std::size_t kMaxInterfaceName = 15;   // IFNAMSIZ - 1
const char kHex[] = "0123456789ABCDEF";

void checkInterfaceName(const std::string& name) {
  if (name.empty() || name.size() > kMaxInterfaceName)
    throw Error("candump: interface name '" + name + "' must have 1.." + std::to_string(kMaxInterfaceName) +
                " characters");
  for (char c : name)
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '#' || c == '(' || c == ')')
      throw Error("candump: interface name '" + name + "' contains a forbidden character");
}

void putHex(char*& p, std::uint32_t v, int digits) {
  for (int i = digits - 1; i >= 0; --i) *p++ = kHex[(v >> (4 * i)) & 0xF];
}

void putDec(char*& p, std::uint64_t v, int min_digits) {
  char tmp[24];
  int n = 0;
  do {
    tmp[n++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v);
  while (n < min_digits) tmp[n++] = '0';
  while (n) *p++ = tmp[--n];
}

int hexValue(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  return -1;
}

}  // namespace

std::size_t formatCandumpLine(char* buf, std::size_t capacity, std::uint64_t ts, const std::string& iface,
                              const CanFrame& f) {
  checkInterfaceName(iface);
  if (!isValidCanFrame(f)) throw Error("candump: invalid frame (id 0x" + std::to_string(f.id) + ", dlc " +
                                       std::to_string(f.dlc) + ")");
  if (capacity < kCandumpMaxLine + 1) throw Error("candump: line buffer too small");
  char* p = buf;
  *p++ = '(';
  putDec(p, ts / 1000000, 10);  // candump pads seconds to 10 digits
  *p++ = '.';
  putDec(p, ts % 1000000, 6);
  *p++ = ')';
  *p++ = ' ';
  std::memcpy(p, iface.data(), iface.size());
  p += iface.size();
  *p++ = ' ';
  if (f.error)
    putHex(p, (f.id & CanFrame::kExtendedMask) | kErrFlag, 8);
  else if (f.extended)
    putHex(p, f.id, 8);
  else
    putHex(p, f.id, 3);
  *p++ = '#';
  if (f.rtr && !f.error) {
    *p++ = 'R';
    if (f.dlc > 0) *p++ = kHex[f.dlc];
  } else {
    for (int i = 0; i < f.dlc; ++i) {
      *p++ = kHex[f.data[i] >> 4];
      *p++ = kHex[f.data[i] & 0xF];
    }
  }
  *p = '\0';
  return static_cast<std::size_t>(p - buf);
}

std::string formatCandumpLine(std::uint64_t ts, const std::string& iface, const CanFrame& f) {
  char buf[kCandumpMaxLine + 1];
  const std::size_t n = formatCandumpLine(buf, sizeof(buf), ts, iface, f);
  return std::string(buf, n);
}

CandumpRecord parseCandumpLine(const std::string& raw, const std::string& where) {
  auto fail = [&](const std::string& what) -> void {
    const bool cut = raw.size() > kCandumpQuoteMax;
    throw Error(where + ": " + what + " in '" + raw.substr(0, kCandumpQuoteMax) + (cut ? "...' (" + std::to_string(raw.size()) + " characters)" : "'"));
  };
  if (raw.size() > kCandumpReadMaxLine)
    fail("line of " + std::to_string(raw.size()) + " characters is longer than the limit of " +
         std::to_string(kCandumpReadMaxLine));
  std::string line = raw;
  while (!line.empty() && (line.back() == '\r' || line.back() == '\n')) line.pop_back();
  CandumpRecord rec;
  std::size_t i = 0;
  if (line.empty() || line[0] != '(') fail("a frame line must start with '('");
  ++i;
  // Timestamp: seconds '.' six digits ')'.
  std::uint64_t sec = 0;
  std::size_t digits = 0;
  while (i < line.size() && line[i] >= '0' && line[i] <= '9') {
    if (digits >= 19) fail("timestamp seconds too long");
    sec = sec * 10 + static_cast<std::uint64_t>(line[i] - '0');
    ++i;
    ++digits;
  }
  if (digits == 0) fail("timestamp: expected seconds after '('");
  if (i >= line.size() || line[i] != '.') fail("timestamp: expected '.' after the seconds");
  ++i;
  std::uint64_t usec = 0;
  digits = 0;
  while (i < line.size() && line[i] >= '0' && line[i] <= '9') {
    usec = usec * 10 + static_cast<std::uint64_t>(line[i] - '0');
    ++i;
    ++digits;
  }
  if (digits != 6) fail("timestamp: expected exactly 6 digits of microseconds");
  if (i >= line.size() || line[i] != ')') fail("timestamp: expected ')'");
  ++i;
  if (sec > (UINT64_MAX - usec) / 1000000) fail("timestamp out of range");
  rec.timestamp_us = sec * 1000000 + usec;
  auto skipSpace = [&] {
    std::size_t n = 0;
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i, ++n;
    return n;
  };
  if (skipSpace() == 0) fail("expected a space after the timestamp");
  const std::size_t name_start = i;
  while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
  rec.interface = line.substr(name_start, i - name_start);
  if (rec.interface.empty()) fail("missing interface name");
  if (rec.interface.size() > kMaxInterfaceName) fail("interface name longer than 15 characters");
  if (skipSpace() == 0) fail("missing frame after the interface name");
  // Frame: ID '#' payload.
  const std::size_t id_start = i;
  std::uint32_t id = 0;
  while (i < line.size() && hexValue(line[i]) >= 0) {
    if (i - id_start >= 8) fail("CAN ID longer than 8 hex digits");
    id = (id << 4) | static_cast<std::uint32_t>(hexValue(line[i]));
    ++i;
  }
  const std::size_t id_len = i - id_start;
  if (i >= line.size() || line[i] != '#') fail("expected '#' after the CAN ID");
  CanFrame& f = rec.frame;
  if (id_len == 3) {
    if (id > CanFrame::kStandardMask) fail("standard CAN ID above 0x7FF");
    f.id = id;
  } else if (id_len == 8) {
    if (id & kErrFlag) {
      f.error = true;
      if (id & ~(kErrFlag | CanFrame::kExtendedMask)) fail("error frame ID has flag bits other than CAN_ERR_FLAG");
      f.id = id & CanFrame::kExtendedMask;
    } else {
      if (id > CanFrame::kExtendedMask) fail("extended CAN ID above 0x1FFFFFFF");
      f.extended = true;
      f.id = id;
    }
  } else {
    fail("CAN ID must have 3 (standard) or 8 (extended) hex digits, got " + std::to_string(id_len));
  }
  ++i;  // '#'
  if (i < line.size() && line[i] == '#') fail("CAN FD frames ('##') are not supported");
  if (i < line.size() && (line[i] == 'R' || line[i] == 'r')) {
    if (f.error) fail("an error frame cannot be a remote frame");
    f.rtr = true;
    ++i;
    if (i < line.size() && line[i] >= '0' && line[i] <= '9') {
      const int dlc = line[i] - '0';
      if (dlc > 8) fail("remote frame DLC above 8");
      f.dlc = static_cast<std::uint8_t>(dlc);
      ++i;
    }
  } else {
    int n = 0;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') {
      if (line[i] == '.') {
        ++i;
        continue;
      }
      if (line[i] == '_') fail("DLC above 8 ('_' suffix) is not supported");
      const int hi = hexValue(line[i]);
      const int lo = i + 1 < line.size() ? hexValue(line[i + 1]) : -1;
      if (hi < 0 || lo < 0) fail("data must be pairs of hex digits");
      if (n >= 8) fail("more than 8 data bytes");
      f.data[n++] = static_cast<std::uint8_t>(hi << 4 | lo);
      i += 2;
    }
    f.dlc = static_cast<std::uint8_t>(n);
  }
  // candump -x may append a direction marker (R = received, T = transmitted).
  skipSpace();
  if (i < line.size()) {
    const std::size_t tok = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    const std::string marker = line.substr(tok, i - tok);
    if (marker != "R" && marker != "T") fail("unexpected text '" + marker + "' after the frame");
    skipSpace();
    if (i < line.size()) fail("unexpected text after the frame");
  }
  return rec;
}

CandumpWriter::CandumpWriter(const std::string& path, std::string interface)
    : file_(std::make_unique<std::ofstream>(path, std::ios::out | std::ios::trunc | std::ios::binary)),
      os_(file_.get()),
      interface_(std::move(interface)),
      name_(path) {
  // An output of a run that has started (its folder is open): a failure of the run, not bad input.
  if (!*file_) throw RunFailure("candump: cannot create '" + path + "': " + std::strerror(errno));
  checkInterfaceName(interface_);
}

CandumpWriter::CandumpWriter(std::ostream& os, std::string interface)
    : os_(&os), interface_(std::move(interface)), name_("<stream>") {
  checkInterfaceName(interface_);
}

CandumpWriter::~CandumpWriter() {
  if (os_) os_->flush();
}

void CandumpWriter::write(std::uint64_t ts, const CanFrame& frame) { write(ts, interface_, frame); }

void CandumpWriter::write(std::uint64_t ts, const std::string& iface, const CanFrame& frame) {
  char buf[kCandumpMaxLine + 2];
  std::size_t n = formatCandumpLine(buf, sizeof(buf), ts, iface, frame);
  buf[n++] = '\n';
  errno = 0;
  os_->write(buf, static_cast<std::streamsize>(n));
  if (!*os_) throwWriteFailure();
  ++lines_;
}

void CandumpWriter::flush() {
  errno = 0;
  os_->flush();
  if (!*os_) throwWriteFailure();
}

void CandumpWriter::throwWriteFailure() const {
  // An output that cannot be written (a full disk) is a failed run, not bad input:
  // RunFailure (exit 1) with the errno of the failed write(2), when the stream kept it.
  const int e = errno;
  throw RunFailure("cannot write " + name_ + ": " + (e ? std::strerror(e) : "write failed"));
}

void validateCandumpInterfaceName(const std::string& name) { checkInterfaceName(name); }

CandumpReader::CandumpReader(const std::string& path)
    : file_(std::make_unique<std::ifstream>(path, std::ios::in | std::ios::binary)), is_(file_.get()), name_(path) {
  if (!*file_) throw Error("candump: cannot open '" + path + "': " + std::strerror(errno));
}

CandumpReader::CandumpReader(std::istream& is, std::string source_name) : is_(&is), name_(std::move(source_name)) {}

CandumpReader::~CandumpReader() = default;

namespace {

// std::getline with a cap: reads at most `max` characters of a line into
// `line`; returns false at the end of input. A longer line sets `too_long`
// and its rest is skipped without being stored.
bool getBoundedLine(std::istream& is, std::string& line, std::size_t max, bool& too_long) {
  line.clear();
  too_long = false;
  std::streambuf* sb = is.rdbuf();
  bool any = false;
  for (;;) {
    const int c = sb->sbumpc();
    if (c == std::char_traits<char>::eof()) {
      if (!any) is.setstate(std::ios::eofbit);
      return any;
    }
    any = true;
    if (c == '\n') return true;
    if (line.size() < max)
      line.push_back(static_cast<char>(c));
    else
      too_long = true;
  }
}

}  // namespace

bool CandumpReader::next(CandumpRecord& rec) {
  std::string line;
  bool too_long = false;
  while (getBoundedLine(*is_, line, kCandumpReadMaxLine, too_long)) {
    ++line_;
    if (too_long)
      throw Error(name_ + ":" + std::to_string(line_) + ": line longer than the limit of " +
                  std::to_string(kCandumpReadMaxLine) + " characters (starts '" + line.substr(0, kCandumpQuoteMax) +
                  "...')");
    if (line.empty() || line[0] != '(') {
      ++skipped_;
      continue;
    }
    rec = parseCandumpLine(line, name_ + ":" + std::to_string(line_));
    rec.line = line_;
    return true;
  }
  if (is_->bad()) throw Error("candump: read error in '" + name_ + "' after line " + std::to_string(line_));
  return false;
}

std::vector<CandumpRecord> readCandumpFile(const std::string& path) {
  CandumpReader r(path);
  std::vector<CandumpRecord> out;
  CandumpRecord rec;
  while (r.next(rec)) out.push_back(rec);
  return out;
}

}  // namespace locoman
