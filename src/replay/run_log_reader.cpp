#include "locoman/replay/run_log_reader.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>

#include "locoman/core/error.hpp"
#include "locoman/replay/codec.hpp"
#include "locoman/replay/header_codec.hpp"

namespace locoman::replay {

namespace {

template <typename T>
T load(const std::uint8_t* p) {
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

RunLogReader::RunLogReader(const std::string& path) : path_(path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error("cannot open " + path);
  f.seekg(0, std::ios::end);
  const std::streamoff n = f.tellg();
  f.seekg(0);
  data_.resize(static_cast<std::size_t>(n > 0 ? n : 0));
  if (!data_.empty() && !f.read(reinterpret_cast<char*>(data_.data()), n)) throw Error("cannot read " + path);
  scan();
}

RunLogReader::RunLogReader(std::vector<std::uint8_t> bytes, const std::string& source_name)
    : path_(source_name), data_(std::move(bytes)) {
  scan();
}

std::string RunLogReader::lastGood() const {
  if (cycles_.empty()) return "no cycle is readable";
  return "read up to cycle " + std::to_string(lastCycle()) + ", the last good one";
}

void RunLogReader::scan() {
  std::size_t off = 0;
  bool have_header = false;
  std::vector<BlockRef> blocks;
  std::uint64_t index_offset = 0;
  bool have_index = false;
  const std::size_t size = data_.size();
  auto damaged = [&](const std::string& why) {
    damage_ = path_ + ": damaged at byte " + std::to_string(off) + " (" + why + "); " + lastGood();
  };
  while (off < size) {
    // A closed log ends with the footer right after the end block.
    if (closed_ && size - off == kFooterBytes && load<std::uint64_t>(&data_[off + 8]) == kFooterMagic) {
      const std::uint64_t io = load<std::uint64_t>(&data_[off]);
      if (have_index && io == index_offset) indexed_ = true;
      else damaged("the footer's index offset does not match the index block");
      off = size;
      break;
    }
    if (closed_) {
      damaged("data after the end block");
      break;
    }
    if (size - off < kBlockHeaderBytes + kBlockTrailerBytes) {
      damaged("truncated block");
      break;
    }
    const std::uint8_t* p = &data_[off];
    if (load<std::uint32_t>(p) != kBlockMagic) {
      damaged("no block marker");
      break;
    }
    const std::uint16_t type = load<std::uint16_t>(p + 4);
    const std::uint16_t version = load<std::uint16_t>(p + 6);
    const std::uint32_t payload = load<std::uint32_t>(p + 8);
    const std::uint64_t first = load<std::uint64_t>(p + 12);
    const std::uint32_t count = load<std::uint32_t>(p + 20);
    if (payload > size - off - kBlockHeaderBytes - kBlockTrailerBytes) {
      damaged("truncated " + std::string(blockName(type)) + " block");
      break;
    }
    // The version first: a log of another format version has another checksum, and must be named as such.
    if (!have_header && static_cast<BlockType>(type) == BlockType::kHeader && version != kHeaderBlockVersion)
      throw Error(path_ + ": run log of format version " + std::to_string(version) + ", this build reads version " +
                  std::to_string(kFormatVersion) + " (replay it with the build that wrote it: its header names it)");
    const std::size_t body = kBlockHeaderBytes + payload;
    if (hashBytes(p, body) != load<std::uint64_t>(p + body)) {
      damaged("checksum mismatch in a " + std::string(blockName(type)) + " block");
      break;
    }
    if (knownVersion(type) == 0) {
      damaged("unknown block type " + std::to_string(type));
      break;
    }
    if (version != knownVersion(type)) {
      damaged(std::string(blockName(type)) + " block version " + std::to_string(version) +
              " (this build reads version " + std::to_string(knownVersion(type)) + ")");
      break;
    }
    const std::size_t pl = off + kBlockHeaderBytes;
    std::string why;
    if (!have_header) {
      if (static_cast<BlockType>(type) != BlockType::kHeader ||
          !decodeHeaderPayload(&data_[pl], payload, header_)) {
        throw Error(path_ + ": not a locoman run log (no valid header block)");
      }
      if (header_.format_version != kFormatVersion)
        throw Error(path_ + ": log format version " + std::to_string(header_.format_version) +
                    ", this build reads version " + std::to_string(kFormatVersion));
      have_header = true;
    } else {
      switch (static_cast<BlockType>(type)) {
        case BlockType::kHeader: why = "a second header block"; break;
        case BlockType::kCycles: {
          const std::size_t before = cycles_.size();
          if (!parseCycles(pl, payload, first, count, why)) cycles_.resize(before);
          break;
        }
        case BlockType::kSnapshot:
          if (!hasCycle(first)) why = "a snapshot of a cycle not in the log";
          else {
            snapshots_.push_back(SnapshotRef{first, pl, payload});
            snapshot_cycles_.push_back(first);
          }
          break;
        case BlockType::kIndex: {
          ByteDecoder d(&data_[pl], payload);
          const std::uint32_t n = d.u32();
          std::vector<BlockRef> listed;
          for (std::uint32_t i = 0; i < n && !d.failed(); ++i) {
            BlockRef b;
            b.type = d.u16();
            b.first_cycle = d.u64();
            b.count = d.u32();
            b.offset = d.u64();
            listed.push_back(b);
          }
          if (d.failed() || !d.atEnd()) why = "a malformed index block";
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
          ByteDecoder d(&data_[pl], payload);
          const std::uint64_t n = d.u64();
          const std::uint32_t reason = d.u32();
          end_message_ = d.str();
          d.u64();
          if (d.failed() || !d.atEnd()) why = "a malformed end block";
          else if (n != cycles_.size()) why = "the end block counts " + std::to_string(n) + " cycles, the log holds " + std::to_string(cycles_.size());
          else {
            closed_ = true;
            end_reason_ = static_cast<EndReason>(reason);
          }
          break;
        }
      }
    }
    if (!why.empty()) {
      damaged(why);
      break;
    }
    if (static_cast<BlockType>(type) != BlockType::kIndex && static_cast<BlockType>(type) != BlockType::kEnd)
      blocks.push_back(BlockRef{type, first, count, off});
    off += body + kBlockTrailerBytes;
  }
  if (!have_header) throw Error(path_ + ": not a locoman run log (empty or no header block)");
  if (damage_.empty() && !closed_)
    damage_ = path_ + ": the log ends without its end block (run killed?); " + lastGood();
  else if (damage_.empty() && !indexed_)
    damage_ = path_ + ": the log's footer is missing; " + lastGood();
  // A snapshot past a damaged block's cut is unusable.
  while (!snapshot_cycles_.empty() && !hasCycle(snapshot_cycles_.back())) {
    snapshot_cycles_.pop_back();
    snapshots_.pop_back();
  }
}

bool RunLogReader::parseCycles(std::size_t payload_off, std::size_t payload_len, std::uint64_t first,
                               std::uint32_t count, std::string& why) {
  if (cycles_.empty()) first_cycle_ = first;
  else if (first != lastCycle() + 1) {
    why = "cycles block starts at cycle " + std::to_string(first) + ", expected " + std::to_string(lastCycle() + 1);
    return false;
  }
  std::size_t off = payload_off;
  const std::size_t end = payload_off + payload_len;
  std::uint32_t records = 0;
  while (off < end) {
    if (end - off < 4) {
      why = "a truncated record";
      return false;
    }
    const auto type = static_cast<RecordType>(data_[off]);
    const std::uint8_t version = data_[off + 1];
    const std::uint16_t len = load<std::uint16_t>(&data_[off + 2]);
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
      Cycle c{static_cast<std::uint32_t>(body), len, 0, 0, 0};
      cycles_.push_back(c);
    } else if (type == RecordType::kOutputHash || type == RecordType::kOutput) {
      if (cycles_.empty() || cycles_.back().out_off != 0) {
        why = "an output record without its input";
        return false;
      }
      Cycle& c = cycles_.back();
      if (type == RecordType::kOutputHash) {
        if (version != kOutputHashRecordVersion || len != 8) {
          why = "a malformed output hash record";
          return false;
        }
        c.out_off = static_cast<std::uint32_t>(body);
        c.out_hash = load<std::uint64_t>(&data_[body]);
      } else {
        if (version != kOutputRecordVersion) {
          why = "output record version " + std::to_string(version);
          return false;
        }
        c.out_off = static_cast<std::uint32_t>(body);
        c.out_len = len;
        c.out_hash = hashBytes(&data_[body], len);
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
  if (!cycles_.empty() && cycles_.back().out_off == 0) {
    why = "a cycle without its output record";
    return false;
  }
  return true;
}

const RunLogReader::Cycle& RunLogReader::at(std::uint64_t cycle) const {
  if (!hasCycle(cycle))
    throw Error(path_ + ": cycle " + std::to_string(cycle) + " is not in the log" +
                (cycles_.empty() ? std::string(" (no cycles)")
                                 : " (cycles " + std::to_string(first_cycle_) + ".." + std::to_string(lastCycle()) + ")"));
  return cycles_[cycle - first_cycle_];
}

void RunLogReader::input(std::uint64_t cycle, CycleInput& in) const {
  const Cycle& c = at(cycle);
  if (!decodeInput(&data_[c.in_off], c.in_len, in))
    throw Error(path_ + ": cycle " + std::to_string(cycle) + ": malformed input record");
}

std::uint64_t RunLogReader::outputHash(std::uint64_t cycle) const { return at(cycle).out_hash; }

bool RunLogReader::fullOutput(std::uint64_t cycle, CycleOutput& out) const {
  const Cycle& c = at(cycle);
  if (c.out_len == 0) return false;
  if (!decodeOutput(&data_[c.out_off], c.out_len, out))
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
    ByteDecoder d(&data_[s.off], s.len);
    controller.visitState(d);
    if (d.failed() || !d.atEnd())
      throw Error(path_ + ": the snapshot of cycle " + std::to_string(snapshot_cycle) +
                  " does not fit this controller (" + std::to_string(s.len) + " bytes)");
    return;
  }
  throw Error(path_ + ": no snapshot of cycle " + std::to_string(snapshot_cycle));
}

}  // namespace locoman::replay
