#include "locoman/replay/run_log_reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "locoman/core/error.hpp"
#include "locoman/replay/codec.hpp"
#include "locoman/replay/header_codec.hpp"

namespace locoman::replay {

namespace {

template <typename T>
T loadAs(const std::uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

const char* blockName(std::uint16_t t) {
  switch (static_cast<BlockType>(t)) {
    case BlockType::kHeader: return "header";
    case BlockType::kCycles: return "cycles";
    case BlockType::kSnapshot: return "snapshot";
    case BlockType::kIndex: return "index";
    case BlockType::kEnd: return "end";
  }
  return "unknown";
}

std::uint16_t knownVersion(std::uint16_t t) {
  switch (static_cast<BlockType>(t)) {
    case BlockType::kHeader: return kHeaderBlockVersion;
    case BlockType::kCycles: return kCyclesBlockVersion;
    case BlockType::kSnapshot: return kSnapshotBlockVersion;
    case BlockType::kIndex: return kIndexBlockVersion;
    case BlockType::kEnd: return kEndBlockVersion;
  }
  return 0;
}

}  // namespace

RunLogReader::RunLogReader(const std::string& path, LogOpen open) : path_(path) {
  openFile();
  if (open != LogOpen::kByIndex || !openByIndex()) scan();
  nameStoredTexts();
}

RunLogReader::RunLogReader(std::vector<std::uint8_t> bytes, const std::string& source_name, LogOpen open)
    : path_(source_name), mem_(std::move(bytes)), in_memory_(true) {
  size_ = mem_.size();
  if (open != LogOpen::kByIndex || !openByIndex()) scan();
  nameStoredTexts();
}

void RunLogReader::nameStoredTexts() {
  // A replay's config errors must not name the file on disk as if it had been read from there.
  for (LogConfigFile& f : header_.files) f.source = "the " + f.role + " config stored in " + path_ + " (from " + f.path + ")";
}

RunLogReader::~RunLogReader() {
  if (fd_ >= 0) ::close(fd_);
}

void RunLogReader::openFile() {
  // Only a regular file has the size and offsets a log needs. O_NONBLOCK: the
  // open() of a named pipe (FIFO) with no writer would block forever, and
  // fstat() then refuses it; reads of a regular file ignore the flag.
  fd_ = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd_ < 0) throw Error("cannot open " + path_ + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0) throw Error("cannot read " + path_ + ": " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw Error("cannot read " + path_ + ": it is a directory");
  if (!S_ISREG(st.st_mode)) {
    ::close(fd_);  // the constructor throws: no destructor closes it
    fd_ = -1;
    throw Error("cannot read " + path_ + ": not a regular file (a named pipe, device or socket); a run log is a file");
  }
  size_ = st.st_size > 0 ? static_cast<std::uint64_t>(st.st_size) : 0;
}

bool RunLogReader::readAt(std::uint64_t off, std::size_t n, std::uint8_t* dst) const {
  if (off > size_ || n > size_ - off) return false;
  if (in_memory_) {
    std::memcpy(dst, mem_.data() + off, n);
    return true;
  }
  std::size_t done = 0;
  while (done < n) {
    const ssize_t r = ::pread(fd_, dst + done, n - done, static_cast<off_t>(off + done));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    done += static_cast<std::size_t>(r);
  }
  return true;
}

std::string RunLogReader::lastGood() const {
  if (cycle_count_ == 0) return "no cycle is readable";
  return "read up to cycle " + std::to_string(lastCycle()) + ", the last good one";
}

std::string RunLogReader::readBlock(std::uint64_t off, std::vector<std::uint8_t>& buf) const {
  if (off > size_ || size_ - off < kBlockHeaderBytes) return "truncated block";
  buf.resize(kBlockHeaderBytes);
  if (!readAt(off, kBlockHeaderBytes, buf.data())) return "truncated block";
  const std::uint8_t* p = buf.data();
  if (loadAs<std::uint32_t>(p) != kBlockMagic) return "no block marker";
  const std::uint16_t type = loadAs<std::uint16_t>(p + 4);
  const std::uint32_t payload = loadAs<std::uint32_t>(p + 8);
  if (size_ - off < kBlockHeaderBytes + kBlockTrailerBytes || payload > size_ - off - kBlockHeaderBytes - kBlockTrailerBytes)
    return "truncated " + std::string(blockName(type)) + " block";
  const std::size_t body = kBlockHeaderBytes + payload;
  buf.resize(body + kBlockTrailerBytes);
  if (!readAt(off + kBlockHeaderBytes, payload + kBlockTrailerBytes, buf.data() + kBlockHeaderBytes))
    return "truncated " + std::string(blockName(type)) + " block";
  if (hashBytes(buf.data(), body) != loadAs<std::uint64_t>(buf.data() + body))
    return std::string("checksum mismatch in ") + (static_cast<BlockType>(type) == BlockType::kIndex || static_cast<BlockType>(type) == BlockType::kEnd ? "an " : "a ") +
           blockName(type) + " block";
  return "";
}

void RunLogReader::addDamage(std::uint64_t byte, const std::string& what, bool cycles_lost, const std::string& cycles) {
  completeness_.damage.push_back(LogDamage{byte, what, cycles_lost, cycles});
  if (!damage_.empty()) damage_ += "\n";
  damage_ += path_ + ": damaged at byte " + std::to_string(byte) + " (" + what + "); " + cycles;
}

std::string RunLogReader::allCyclesText() const {
  return "no cycle lost: every one of the log's " + std::to_string(cycle_count_) + " cycles was read";
}

void RunLogReader::addStop(std::uint64_t byte, const std::string& what, std::uint64_t hint, bool all_read) {
  std::string cycles = lastGood();
  bool lost = true;
  EndRecord e;
  if (all_read) {
    // The index (written after the last cycle) matched the blocks found: no cycle is missing.
    lost = false;
    cycles = allCyclesText();
  } else if (findEnd(hint, e) && e.cycles >= cycle_count_) {
    if (e.cycles == cycle_count_) {
      lost = false;
      cycles = allCyclesText();
    } else if (cycle_count_ == 0) {
      cycles += "; all " + std::to_string(e.cycles) + " of the log's cycles are unreadable";
    } else {
      const std::uint64_t n = e.cycles - cycle_count_;
      cycles += "; cycles " + std::to_string(lastCycle() + 1) + ".." + std::to_string(lastCycle() + n) + " (" +
                std::to_string(n) + " of " + std::to_string(e.cycles) + ") are unreadable";
    }
  } else {
    cycles += cycle_count_ == 0 ? "; how many cycles the log held is unknown (its end is lost)"
                                : "; the cycles after " + std::to_string(lastCycle()) +
                                      " are unreadable (how many is unknown: the log's end is lost)";
  }
  addDamage(byte, what, lost, cycles);
}

bool RunLogReader::listedBlocks(std::vector<BlockRef>& listed, std::uint64_t& index_offset) const {
  std::uint8_t footer[kFooterBytes];
  if (size_ < kFooterBytes || !readAt(size_ - kFooterBytes, kFooterBytes, footer) ||
      loadAs<std::uint64_t>(footer + 8) != kFooterMagic)
    return false;
  index_offset = loadAs<std::uint64_t>(footer);
  std::vector<std::uint8_t> buf;
  if (!readBlock(index_offset, buf).empty() ||
      static_cast<BlockType>(loadAs<std::uint16_t>(buf.data() + 4)) != BlockType::kIndex ||
      loadAs<std::uint16_t>(buf.data() + 6) != kIndexBlockVersion)
    return false;
  return decodeIndex(buf.data() + kBlockHeaderBytes, buf.size() - kBlockHeaderBytes - kBlockTrailerBytes, listed);
}

bool RunLogReader::findEnd(std::uint64_t hint, EndRecord& e) const {
  std::vector<std::uint8_t> buf;
  const auto endAt = [&](std::uint64_t off) {
    return off < size_ && readBlock(off, buf).empty() &&
           static_cast<BlockType>(loadAs<std::uint16_t>(buf.data() + 4)) == BlockType::kEnd &&
           loadAs<std::uint16_t>(buf.data() + 6) == kEndBlockVersion &&
           decodeEnd(buf.data() + kBlockHeaderBytes, buf.size() - kBlockHeaderBytes - kBlockTrailerBytes, e);
  };
  if (hint != 0 && endAt(hint)) return true;
  // From the footer: the index block's header gives its length, the end block follows it.
  std::uint8_t footer[kFooterBytes], head[kBlockHeaderBytes];
  if (size_ < kFooterBytes || !readAt(size_ - kFooterBytes, kFooterBytes, footer) ||
      loadAs<std::uint64_t>(footer + 8) != kFooterMagic)
    return false;
  const std::uint64_t io = loadAs<std::uint64_t>(footer);
  if (!readAt(io, kBlockHeaderBytes, head) || loadAs<std::uint32_t>(head) != kBlockMagic) return false;
  const std::uint64_t end = io + kBlockHeaderBytes + loadAs<std::uint32_t>(head + 8) + kBlockTrailerBytes;
  return endAt(end) && e.index_offset == io;
}

bool RunLogReader::skipDamagedSnapshot(std::uint64_t off, const std::string& why, std::uint64_t& next,
                                       BlockRef& skipped) {
  if (cycle_count_ == 0) return false;  // a snapshot follows the cycle it was taken after
  std::uint8_t head[kBlockHeaderBytes];
  const bool have_head = readAt(off, kBlockHeaderBytes, head);
  bool snapshot = have_head && static_cast<BlockType>(loadAs<std::uint16_t>(head + 4)) == BlockType::kSnapshot;
  bool from_index = false;
  std::vector<std::uint64_t> candidates;  // where the block after it may start
  std::vector<BlockRef> listed;
  std::uint64_t index_offset = 0;
  if (listedBlocks(listed, index_offset))
    for (std::size_t i = 0; i < listed.size(); ++i)
      if (listed[i].offset == off && static_cast<BlockType>(listed[i].type) == BlockType::kSnapshot) {
        snapshot = from_index = true;
        skipped = listed[i];
        candidates.push_back(i + 1 < listed.size() ? listed[i + 1].offset : index_offset);
      }
  if (!snapshot) return false;
  if (have_head) {
    const std::uint64_t payload = loadAs<std::uint32_t>(head + 8);
    if (payload <= size_) candidates.push_back(off + kBlockHeaderBytes + payload + kBlockTrailerBytes);
  }
  std::vector<std::uint8_t> buf;
  for (const std::uint64_t c : candidates) {
    if (c <= off || c >= size_ || !readBlock(c, buf).empty()) continue;
    const auto type = static_cast<BlockType>(loadAs<std::uint16_t>(buf.data() + 4));
    // The block after it must carry on where the cycles stopped: then no cycle was in the bad block.
    if (!((type == BlockType::kCycles && loadAs<std::uint64_t>(buf.data() + 12) == lastCycle() + 1) ||
          type == BlockType::kIndex))
      continue;
    if (!from_index)
      skipped = BlockRef{static_cast<std::uint16_t>(BlockType::kSnapshot), loadAs<std::uint64_t>(head + 12),
                         loadAs<std::uint32_t>(head + 20), off};
    next = c;
    const std::string which = hasCycle(skipped.first_cycle)
                                  ? "the snapshot after cycle " + std::to_string(skipped.first_cycle)
                                  : std::string("a snapshot (its cycle is unreadable)");
    addDamage(off, why, false,
              "no cycle lost (verify, diff and export do not need snapshots); " + which +
                  " is unusable: the debugger's goto falls back to an earlier snapshot");
    return true;
  }
  return false;
}

void RunLogReader::scan() {
  std::uint64_t off = 0;
  bool have_header = false;
  std::vector<BlockRef> blocks;
  std::uint64_t index_offset = 0;
  bool have_index = false;
  bool stopped = false;  // a damage ended the readable part
  std::vector<std::uint8_t> buf;
  std::vector<Cycle> cycles;
  // The offset after the block at `at` by its own header (0 if unreadable): where an end block may be found.
  const auto nextByHeader = [&](std::uint64_t at) -> std::uint64_t {
    std::uint8_t head[kBlockHeaderBytes];
    if (!readAt(at, kBlockHeaderBytes, head)) return 0;
    return at + kBlockHeaderBytes + loadAs<std::uint32_t>(head + 8) + kBlockTrailerBytes;
  };
  // The header block: a damaged one (cut, flipped byte) is a damaged log; a file that never was a log is bad input.
  {
    std::uint8_t head[kBlockHeaderBytes] = {};
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(size_, kBlockHeaderBytes));
    if (n > 0) readAt(0, n, head);
    std::uint8_t magic[4];
    std::memcpy(magic, &kBlockMagic, 4);
    const bool magic_ok = std::memcmp(head, magic, std::min<std::size_t>(n, 4)) == 0;
    const bool header_type = n >= 8 && static_cast<BlockType>(loadAs<std::uint16_t>(head + 4)) == BlockType::kHeader;
    if (size_ == 0)
      throw RunFailure(path_ + ": damaged at byte 0 (the file is empty: the log was cut before its header block); no "
                               "cycle is readable");
    if (!magic_ok && !header_type) throw Error(path_ + ": not a locoman run log (no block marker at byte 0)");
    // The version first: a log of another format version has another checksum, and must be named as such
    // (both the block's version and the payload's format version say so; a flipped byte changes only one).
    if (n == kBlockHeaderBytes && header_type) {
      const std::uint16_t version = loadAs<std::uint16_t>(head + 6);
      std::uint8_t format[4];
      if (version != kHeaderBlockVersion && readAt(kBlockHeaderBytes, 4, format) &&
          loadAs<std::uint32_t>(format) == version)
        throw Error(path_ + ": run log of format version " + std::to_string(version) + ", this build reads version " +
                    std::to_string(kFormatVersion) + " (replay it with the build that wrote it: its header names it)");
    }
    const std::string bad = readBlock(0, buf);
    if (!bad.empty() || loadAs<std::uint16_t>(buf.data() + 6) != kHeaderBlockVersion)
      throw RunFailure(path_ + ": damaged at byte 0 (" + (bad.empty() ? "header block version" : bad) +
                       ": the header block, which holds the configs, is unreadable); no cycle is readable");
    const std::uint32_t payload = loadAs<std::uint32_t>(buf.data() + 8);
    if (static_cast<BlockType>(loadAs<std::uint16_t>(buf.data() + 4)) != BlockType::kHeader ||
        !decodeHeaderPayload(buf.data() + kBlockHeaderBytes, payload, header_))
      throw Error(path_ + ": not a locoman run log (no valid header block)");
    if (header_.format_version != kFormatVersion)
      throw Error(path_ + ": log format version " + std::to_string(header_.format_version) +
                  ", this build reads version " + std::to_string(kFormatVersion));
    have_header = true;
    blocks.push_back(BlockRef{static_cast<std::uint16_t>(BlockType::kHeader), loadAs<std::uint64_t>(buf.data() + 12),
                              loadAs<std::uint32_t>(buf.data() + 20), 0});
    off = buf.size();
  }
  bool tail_checked = false;
  while (off < size_) {
    if (closed_) {
      // A closed log ends with the footer right after the end block, and nothing after it.
      tail_checked = true;
      std::uint8_t footer[kFooterBytes];
      const bool has_footer = size_ - off >= kFooterBytes && readAt(off, kFooterBytes, footer) &&
                              loadAs<std::uint64_t>(footer + 8) == kFooterMagic;
      if (!has_footer)
        addDamage(off,
                  size_ - off == kFooterBytes
                      ? std::string("a damaged footer")
                      : "no footer after the end block but " + std::to_string(size_ - off) + " other bytes",
                  false, allCyclesText());
      else if (!have_index || loadAs<std::uint64_t>(footer) != index_offset)
        addDamage(off, "the footer's index offset does not match the index block", false, allCyclesText());
      else {
        indexed_ = true;
        if (size_ - off > kFooterBytes)
          addDamage(off + kFooterBytes,
                    std::to_string(size_ - off - kFooterBytes) + " bytes after the footer (appended data)", false,
                    allCyclesText());
      }
      break;
    }
    std::string why = readBlock(off, buf);
    if (why.empty()) {
      const std::uint8_t* p = buf.data();
      const std::uint16_t type = loadAs<std::uint16_t>(p + 4);
      const std::uint16_t version = loadAs<std::uint16_t>(p + 6);
      const std::uint32_t payload = loadAs<std::uint32_t>(p + 8);
      const std::uint64_t first = loadAs<std::uint64_t>(p + 12);
      const std::uint32_t count = loadAs<std::uint32_t>(p + 20);
      const std::uint8_t* pl = p + kBlockHeaderBytes;
      if (knownVersion(type) == 0) {
        why = "unknown block type " + std::to_string(type);
      } else if (version != knownVersion(type)) {
        why = std::string(blockName(type)) + " block version " + std::to_string(version) +
              " (this build reads version " + std::to_string(knownVersion(type)) + ")";
      } else if (have_index && static_cast<BlockType>(type) != BlockType::kEnd) {
        why = std::string("a ") + blockName(type) + " block after the index block (only the end block may follow it)";
      } else {
        switch (static_cast<BlockType>(type)) {
          case BlockType::kHeader: why = "a second header block"; break;
          case BlockType::kCycles: {
            if (cycle_count_ > 0 && first != lastCycle() + 1)
              why = "cycles block starts at cycle " + std::to_string(first) + ", expected " +
                    std::to_string(lastCycle() + 1);
            else if (parseCycles(buf, count, cycles, why)) {
              if (cycle_count_ == 0) first_cycle_ = first;
              cycle_blocks_.push_back(BlockRef{type, first, count, off});
              cycle_count_ += cycles.size();
            }
            break;
          }
          case BlockType::kSnapshot:
            if (!hasCycle(first)) why = "a snapshot of a cycle not in the log";
            else {
              snapshots_.push_back(SnapshotRef{first, off});
              snapshot_cycles_.push_back(first);
            }
            break;
          case BlockType::kIndex: {
            std::vector<BlockRef> listed;
            if (!decodeIndex(pl, payload, listed)) why = "a malformed index block";
            else if (listed.size() != blocks.size()) why = "the index lists " + std::to_string(listed.size()) + " blocks, the log has " + std::to_string(blocks.size());
            else
              for (std::size_t i = 0; i < listed.size() && why.empty(); ++i)
                if (listed[i].type != blocks[i].type || listed[i].first_cycle != blocks[i].first_cycle ||
                    listed[i].count != blocks[i].count || listed[i].offset != blocks[i].offset)
                  why = "the index disagrees with block " + std::to_string(i);
            if (why.empty()) {
              have_index = true;
              index_offset = off;
            }
            break;
          }
          case BlockType::kEnd: {
            EndRecord e;
            const bool decoded = decodeEnd(pl, payload, e);
            end_message_ = e.message;
            if (!decoded) why = "a malformed end block";
            else if (e.cycles != cycle_count_) why = "the end block counts " + std::to_string(e.cycles) + " cycles, the log holds " + std::to_string(cycle_count_);
            else if (have_index && e.index_offset != index_offset)
              why = "the end block's index offset does not match the index block";
            else {
              closed_ = true;
              end_reason_ = static_cast<EndReason>(e.reason);
            }
            break;
          }
        }
      }
      if (why.empty()) {
        if (static_cast<BlockType>(type) != BlockType::kIndex && static_cast<BlockType>(type) != BlockType::kEnd)
          blocks.push_back(BlockRef{type, first, count, off});
        off += buf.size();
        continue;
      }
    }
    // A bad block: a snapshot is skipped when what follows it is whole; anything else ends the readable part.
    std::uint64_t next = 0;
    BlockRef skipped{};
    if (skipDamagedSnapshot(off, why, next, skipped)) {
      blocks.push_back(skipped);
      off = next;
      continue;
    }
    const std::uint64_t after = nextByHeader(off);
    addStop(off, why, why.rfind("the end block counts", 0) == 0 ? off : after, have_index);
    stopped = true;
    break;
  }
  if (!have_header) throw Error(path_ + ": not a locoman run log (empty or no header block)");
  if (!stopped && !tail_checked) {
    if (!closed_)
      addStop(size_, "the log ends without its end block: run killed?", 0, have_index);
    else
      addDamage(size_, "the log ends after its end block, without its footer", false, allCyclesText());
  }
  // A snapshot past a damaged block's cut is unusable.
  while (!snapshot_cycles_.empty() && !hasCycle(snapshot_cycles_.back())) {
    snapshot_cycles_.pop_back();
    snapshots_.pop_back();
  }
}

bool RunLogReader::openByIndex() {
  // Footer -> index block -> end block -> footer: all must agree, else the caller scans.
  if (size_ < kFooterBytes + 3 * (kBlockHeaderBytes + kBlockTrailerBytes)) return false;
  std::uint8_t footer[kFooterBytes];
  if (!readAt(size_ - kFooterBytes, kFooterBytes, footer) || loadAs<std::uint64_t>(footer + 8) != kFooterMagic)
    return false;
  const std::uint64_t index_offset = loadAs<std::uint64_t>(footer);
  std::vector<std::uint8_t> head, index, end;
  if (!readBlock(0, head).empty() || !readBlock(index_offset, index).empty()) return false;
  if (static_cast<BlockType>(loadAs<std::uint16_t>(head.data() + 4)) != BlockType::kHeader ||
      loadAs<std::uint16_t>(head.data() + 6) != kHeaderBlockVersion ||
      static_cast<BlockType>(loadAs<std::uint16_t>(index.data() + 4)) != BlockType::kIndex ||
      loadAs<std::uint16_t>(index.data() + 6) != kIndexBlockVersion)
    return false;
  const std::uint64_t end_offset = index_offset + index.size();
  if (!readBlock(end_offset, end).empty() || end_offset + end.size() + kFooterBytes != size_ ||
      static_cast<BlockType>(loadAs<std::uint16_t>(end.data() + 4)) != BlockType::kEnd ||
      loadAs<std::uint16_t>(end.data() + 6) != kEndBlockVersion)
    return false;
  LogHeader header;
  if (!decodeHeaderPayload(head.data() + kBlockHeaderBytes, head.size() - kBlockHeaderBytes - kBlockTrailerBytes,
                           header) ||
      header.format_version != kFormatVersion)
    return false;
  EndRecord e;
  if (!decodeEnd(end.data() + kBlockHeaderBytes, end.size() - kBlockHeaderBytes - kBlockTrailerBytes, e) ||
      e.index_offset != index_offset)
    return false;
  std::vector<BlockRef> listed;
  if (!decodeIndex(index.data() + kBlockHeaderBytes, index.size() - kBlockHeaderBytes - kBlockTrailerBytes, listed))
    return false;
  std::vector<BlockRef> data_blocks;
  std::vector<SnapshotRef> snapshots;
  std::uint64_t first_cycle = 0, count = 0, previous_offset = 0;
  for (std::size_t i = 0; i < listed.size(); ++i) {
    const BlockRef& b = listed[i];
    // The blocks are listed in file order, before the index; cycles blocks are contiguous in cycles.
    if (i == 0 ? (b.offset != 0 || static_cast<BlockType>(b.type) != BlockType::kHeader)
               : (b.offset <= previous_offset || b.offset >= index_offset))
      return false;
    previous_offset = b.offset;
    if (static_cast<BlockType>(b.type) == BlockType::kCycles) {
      if (b.count == 0 || b.count % kRecordsPerCycle != 0) return false;
      if (count == 0) first_cycle = b.first_cycle;
      else if (b.first_cycle != first_cycle + count) return false;
      data_blocks.push_back(b);
      count += b.count / kRecordsPerCycle;
    } else if (static_cast<BlockType>(b.type) == BlockType::kSnapshot) {
      if (count == 0 || b.first_cycle < first_cycle || b.first_cycle >= first_cycle + count) return false;
      snapshots.push_back(SnapshotRef{b.first_cycle, b.offset});
    } else if (i != 0) {
      return false;
    }
  }
  if (count != e.cycles) return false;
  header_ = std::move(header);
  first_cycle_ = first_cycle;
  cycle_count_ = count;
  cycle_blocks_ = std::move(data_blocks);
  snapshots_ = std::move(snapshots);
  snapshot_cycles_.clear();
  for (const SnapshotRef& s : snapshots_) snapshot_cycles_.push_back(s.cycle);
  closed_ = true;
  indexed_ = true;
  by_index_ = true;
  end_reason_ = static_cast<EndReason>(e.reason);
  end_message_ = std::move(e.message);
  return true;
}

bool RunLogReader::decodeIndex(const std::uint8_t* payload, std::size_t size, std::vector<BlockRef>& blocks) {
  ByteDecoder d(payload, size);
  const std::uint32_t n = d.u32();
  blocks.clear();
  for (std::uint32_t i = 0; i < n && !d.failed(); ++i) {
    BlockRef b;
    b.type = d.u16();
    b.first_cycle = d.u64();
    b.count = d.u32();
    b.offset = d.u64();
    blocks.push_back(b);
  }
  return !d.failed() && d.atEnd();
}

bool RunLogReader::decodeEnd(const std::uint8_t* payload, std::size_t size, EndRecord& e) {
  ByteDecoder d(payload, size);
  e.cycles = d.u64();
  e.reason = d.u32();
  e.message = d.str();
  e.index_offset = d.u64();
  return !d.failed() && d.atEnd();
}

bool RunLogReader::parseCycles(const std::vector<std::uint8_t>& buf, std::uint32_t count, std::vector<Cycle>& cycles,
                               std::string& why) const {
  cycles.clear();
  const std::uint32_t payload_len = loadAs<std::uint32_t>(buf.data() + 8);
  std::size_t off = kBlockHeaderBytes;
  const std::size_t end = kBlockHeaderBytes + payload_len;
  std::uint32_t records = 0;
  while (off < end) {
    if (end - off < 4) {
      why = "a truncated record";
      return false;
    }
    const auto type = static_cast<RecordType>(buf[off]);
    const std::uint8_t version = buf[off + 1];
    const std::uint16_t len = loadAs<std::uint16_t>(&buf[off + 2]);
    const std::size_t body = off + 4;
    if (len > end - body) {
      why = "a truncated record";
      return false;
    }
    ++records;
    if (type == RecordType::kInput) {
      if (version != kInputRecordVersion) {
        why = "input record version " + std::to_string(version);
        return false;
      }
      if (!cycles.empty() && cycles.back().out_off == 0) {
        why = "a cycle without its output record";
        return false;
      }
      cycles.push_back(Cycle{static_cast<std::uint32_t>(body), len, 0, 0, 0, 0, 0});
    } else if (type == RecordType::kTruth) {
      if (version != kTruthRecordVersion) {
        why = "truth record version " + std::to_string(version);
        return false;
      }
      if (cycles.empty() || cycles.back().truth_off != 0 || cycles.back().out_off != 0) {
        why = "a truth record without its input";
        return false;
      }
      cycles.back().truth_off = static_cast<std::uint32_t>(body);
      cycles.back().truth_len = len;
    } else if (type == RecordType::kOutputHash || type == RecordType::kOutput) {
      if (cycles.empty() || cycles.back().out_off != 0 || cycles.back().truth_off == 0) {
        why = cycles.empty() || cycles.back().out_off != 0 ? "an output record without its input"
                                                           : "a cycle without its truth record";
        return false;
      }
      Cycle& c = cycles.back();
      if (type == RecordType::kOutputHash) {
        if (version != kOutputHashRecordVersion || len != 8) {
          why = "a malformed output hash record";
          return false;
        }
        c.out_off = static_cast<std::uint32_t>(body);
        c.out_hash = loadAs<std::uint64_t>(&buf[body]);
      } else {
        if (version != kOutputRecordVersion) {
          why = "output record version " + std::to_string(version);
          return false;
        }
        c.out_off = static_cast<std::uint32_t>(body);
        c.out_len = len;
        c.out_hash = hashBytes(&buf[body], len);
      }
    } else {
      why = "unknown record type " + std::to_string(static_cast<int>(type));
      return false;
    }
    off = body + len;
  }
  if (records != count) {
    why = "record count " + std::to_string(records) + " != " + std::to_string(count);
    return false;
  }
  if (cycles.empty() || cycles.back().out_off == 0) {
    why = cycles.empty() ? "a cycles block without cycles" : "a cycle without its output record";
    return false;
  }
  return true;
}

const RunLogReader::LoadedBlock& RunLogReader::load(std::size_t block) const {
  ++uses_;
  LoadedBlock* victim = &cache_[0];
  for (LoadedBlock& c : cache_) {
    if (c.block == block) {
      c.last_use = uses_;
      return c;
    }
    if (c.last_use < victim->last_use) victim = &c;
  }
  const BlockRef& ref = cycle_blocks_[block];
  const std::uint64_t last = ref.first_cycle + ref.count / kRecordsPerCycle - 1;
  auto fail = [&](const std::string& why) {
    victim->block = SIZE_MAX;
    throw Error(path_ + ": damaged at byte " + std::to_string(ref.offset) + " (" + why + ", the block of cycles " +
                std::to_string(ref.first_cycle) + ".." + std::to_string(last) +
                "); `locoman replay LOG --verify` names the last good cycle");
  };
  ++block_reads_;
  std::string why = readBlock(ref.offset, victim->bytes);
  if (why.empty() && (loadAs<std::uint16_t>(victim->bytes.data() + 4) != ref.type ||
                      loadAs<std::uint64_t>(victim->bytes.data() + 12) != ref.first_cycle ||
                      loadAs<std::uint32_t>(victim->bytes.data() + 20) != ref.count))
    why = "the block is not the one the index lists";
  if (why.empty() && loadAs<std::uint16_t>(victim->bytes.data() + 6) != kCyclesBlockVersion)
    why = "cycles block version " + std::to_string(loadAs<std::uint16_t>(victim->bytes.data() + 6));
  if (why.empty()) parseCycles(victim->bytes, ref.count, victim->cycles, why);
  if (why.empty() && victim->cycles.size() != ref.count / kRecordsPerCycle) why = "the block holds another number of cycles";
  if (!why.empty()) fail(why);
  victim->block = block;
  victim->last_use = uses_;
  return *victim;
}

const RunLogReader::Cycle& RunLogReader::at(std::uint64_t cycle, const LoadedBlock*& block) const {
  if (!hasCycle(cycle))
    throw Error(path_ + ": cycle " + std::to_string(cycle) + " is not in the log" +
                (cycle_count_ == 0 ? std::string(" (no cycles)")
                                   : " (cycles " + std::to_string(first_cycle_) + ".." + std::to_string(lastCycle()) + ")"));
  // The last cycles block that starts at or before `cycle`.
  auto it = std::upper_bound(cycle_blocks_.begin(), cycle_blocks_.end(), cycle,
                             [](std::uint64_t c, const BlockRef& b) { return c < b.first_cycle; });
  const std::size_t index = static_cast<std::size_t>(it - cycle_blocks_.begin()) - 1;
  block = &load(index);
  return block->cycles[cycle - cycle_blocks_[index].first_cycle];
}

void RunLogReader::input(std::uint64_t cycle, CycleInput& in) const {
  const LoadedBlock* b = nullptr;
  const Cycle& c = at(cycle, b);
  if (!decodeInput(&b->bytes[c.in_off], c.in_len, in))
    throw Error(path_ + ": cycle " + std::to_string(cycle) + ": malformed input record");
}

void RunLogReader::truth(std::uint64_t cycle, SimTruth& truth) const {
  const LoadedBlock* b = nullptr;
  const Cycle& c = at(cycle, b);
  if (!decodeTruth(&b->bytes[c.truth_off], c.truth_len, truth))
    throw Error(path_ + ": cycle " + std::to_string(cycle) + ": malformed truth record");
}

std::uint64_t RunLogReader::outputHash(std::uint64_t cycle) const {
  const LoadedBlock* b = nullptr;
  return at(cycle, b).out_hash;
}

bool RunLogReader::fullOutput(std::uint64_t cycle, CycleOutput& out) const {
  const LoadedBlock* b = nullptr;
  const Cycle& c = at(cycle, b);
  if (c.out_len == 0) return false;
  if (!decodeOutput(&b->bytes[c.out_off], c.out_len, out))
    throw Error(path_ + ": cycle " + std::to_string(cycle) + ": malformed output record");
  return true;
}

bool RunLogReader::nearestSnapshot(std::uint64_t cycle, std::uint64_t& snapshot_cycle) const {
  auto it = std::upper_bound(snapshot_cycles_.begin(), snapshot_cycles_.end(), cycle);
  if (it == snapshot_cycles_.begin()) return false;
  snapshot_cycle = *(it - 1);
  return true;
}

void RunLogReader::loadSnapshot(std::uint64_t snapshot_cycle, SnapshotableController& controller) const {
  for (const SnapshotRef& s : snapshots_) {
    if (s.cycle != snapshot_cycle) continue;
    std::vector<std::uint8_t> buf;
    std::string why = readBlock(s.offset, buf);
    if (why.empty() && (static_cast<BlockType>(loadAs<std::uint16_t>(buf.data() + 4)) != BlockType::kSnapshot ||
                        loadAs<std::uint16_t>(buf.data() + 6) != kSnapshotBlockVersion ||
                        loadAs<std::uint64_t>(buf.data() + 12) != snapshot_cycle))
      why = "not the snapshot block the index lists";
    if (!why.empty())
      throw Error(path_ + ": damaged at byte " + std::to_string(s.offset) + " (" + why + ", the snapshot of cycle " +
                  std::to_string(snapshot_cycle) + ")");
    const std::size_t len = buf.size() - kBlockHeaderBytes - kBlockTrailerBytes;
    ByteDecoder d(buf.data() + kBlockHeaderBytes, len);
    controller.visitState(d);
    if (d.failed() || !d.atEnd())
      throw Error(path_ + ": the snapshot of cycle " + std::to_string(snapshot_cycle) +
                  " does not fit this controller (" + std::to_string(len) + " bytes)");
    return;
  }
  throw Error(path_ + ": no snapshot of cycle " + std::to_string(snapshot_cycle));
}

}  // namespace locoman::replay
