#include "locoman/replay/run_log_writer.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "locoman/core/error.hpp"
#include "locoman/replay/codec.hpp"
#include "locoman/replay/header_codec.hpp"

#ifndef LOCOMAN_GIT_COMMIT
#define LOCOMAN_GIT_COMMIT "unknown"
#endif

namespace locoman::replay {

const char* endReasonName(EndReason r) {
  switch (r) {
    case EndReason::kCompleted: return "completed";
    case EndReason::kStopped: return "stopped by a signal";
    case EndReason::kError: return "error";
  }
  return "unknown";
}

const char* buildId() { return "locoman " LOCOMAN_GIT_COMMIT " gcc " __VERSION__; }

std::string joinCommandLine(int argc, char** argv) {
  std::string s;
  for (int i = 0; i < argc; ++i) {
    if (i) s += ' ';
    s += argv[i];
  }
  return s;
}

const std::string& LogHeader::addFile(const std::string& role, const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error("cannot read " + path + " (" + role + " configuration)");
  std::ostringstream s;
  s << f.rdbuf();
  if (f.bad()) throw Error("cannot read " + path);
  files.push_back(LogConfigFile{role, path, s.str(), {}});
  return files.back().text;
}

const std::string& LogHeader::addFile(const std::string& role, const std::string& path,
                                      const std::vector<ConfigOverride>& overrides) {
  addFile(role, path);
  files.back().text = ConfigNode::textWithOverrides(files.back().text, path, overrides);
  return files.back().text;
}

const std::string& LogHeader::addText(const std::string& role, const std::string& path, const std::string& text) {
  files.push_back(LogConfigFile{role, path, text, {}});
  return files.back().text;
}

const LogConfigFile& LogHeader::file(const std::string& role) const {
  for (const auto& f : files)
    if (f.role == role) return f;
  throw Error("the log header has no '" + role + "' configuration (controller " + controller + ")");
}

bool LogHeader::hasFile(const std::string& role) const {
  for (const auto& f : files)
    if (f.role == role) return true;
  return false;
}

void LogHeader::setParam(const std::string& key, const std::string& value) {
  for (auto& p : params)
    if (p.first == key) {
      p.second = value;
      return;
    }
  params.emplace_back(key, value);
}

std::string LogHeader::param(const std::string& key, const std::string& fallback) const {
  for (const auto& p : params)
    if (p.first == key) return p.second;
  return fallback;
}

std::vector<std::uint8_t> encodeHeaderPayload(const LogHeader& h) {
  std::size_t n = 64 + h.build_id.size() + h.command_line.size() + h.controller.size();
  for (const auto& p : h.params) n += 8 + p.first.size() + p.second.size();
  for (const auto& f : h.files) n += 12 + f.role.size() + f.path.size() + f.text.size();
  std::vector<std::uint8_t> buf(n);
  ByteEncoder e(buf.data(), buf.size());
  e.u32(h.format_version);
  e.str(h.build_id);
  e.str(h.command_line);
  e.str(h.controller);
  e.u32(static_cast<std::uint32_t>(h.params.size()));
  for (const auto& p : h.params) {
    e.str(p.first);
    e.str(p.second);
  }
  e.u32(static_cast<std::uint32_t>(h.files.size()));
  for (const auto& f : h.files) {
    e.str(f.role);
    e.str(f.path);
    e.str(f.text);
  }
  buf.resize(e.size());
  return buf;
}

bool decodeHeaderPayload(const std::uint8_t* data, std::size_t size, LogHeader& h) {
  ByteDecoder d(data, size);
  h = LogHeader{};
  h.format_version = d.u32();
  h.build_id = d.str();
  h.command_line = d.str();
  h.controller = d.str();
  const std::uint32_t np = d.u32();
  for (std::uint32_t i = 0; i < np && !d.failed(); ++i) {
    std::string k = d.str();
    std::string v = d.str();
    h.params.emplace_back(std::move(k), std::move(v));
  }
  const std::uint32_t nf = d.u32();
  for (std::uint32_t i = 0; i < nf && !d.failed(); ++i) {
    LogConfigFile f;
    f.role = d.str();
    f.path = d.str();
    f.text = d.str();
    h.files.push_back(std::move(f));
  }
  return !d.failed() && d.atEnd();
}

// --- writer

RunLogWriter::RunLogWriter(const std::string& path, const LogHeader& header, const RunLogOptions& options,
                           SnapshotableController* controller)
    : path_(path), options_(options), controller_(controller) {
  if (options_.cycles_per_block == 0) throw Error("run log: cycles_per_block must be positive");
  if (options_.full_output_every == 0) throw Error("run log: full_output_every must be positive");
  const std::vector<std::uint8_t> head = encodeHeaderPayload(header);
  std::size_t state_bytes = 0;
  if (controller_) {
    std::vector<std::uint8_t> probe(1 << 20);
    ByteEncoder e(probe.data(), probe.size());
    controller_->visitState(e);
    if (e.overflowed()) throw Error("run log: controller state above 1 MiB");
    state_bytes = e.size();
  }
  const std::size_t per_cycle = 12 + maxEncodedInputBytes() + maxEncodedTruthBytes() + maxEncodedOutputBytes();
  const std::size_t block_cap = kBlockHeaderBytes + kBlockTrailerBytes +
                                std::max({per_cycle * options_.cycles_per_block, state_bytes, head.size(),
                                          std::size_t{64}});
  block_.assign(block_cap, 0);
  out_.assign(options_.flush_bytes + block_cap + 64 * 1024, 0);
  const std::uint64_t blocks = options_.expected_cycles / options_.cycles_per_block + 2 +
                               (options_.snapshot_every ? 2 * (options_.expected_cycles / options_.snapshot_every + 1) : 0);
  index_.reserve(blocks + 8);

  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  // An output of a run that has started (its folder is open): a failure of the run, not bad input.
  if (fd_ < 0) throw RunFailure("cannot create " + path + ": " + std::strerror(errno));
  beginBlock(BlockType::kHeader, kHeaderBlockVersion, 0);
  std::memcpy(block_.data() + block_len_, head.data(), head.size());
  block_len_ += head.size();
  block_records_ = 1;
  sealBlock();
  flush();  // the header reaches the file before the first cycle
}

RunLogWriter::~RunLogWriter() { close(EndReason::kError, "the run ended without closing its log"); }

void RunLogWriter::beginBlock(BlockType type, std::uint16_t version, std::uint64_t first_cycle) {
  block_type_ = type;
  block_len_ = kBlockHeaderBytes;
  block_records_ = 0;
  block_open_ = true;
  std::uint8_t* p = block_.data();
  const std::uint16_t t = static_cast<std::uint16_t>(type);
  std::memcpy(p + 0, &kBlockMagic, 4);
  std::memcpy(p + 4, &t, 2);
  std::memcpy(p + 6, &version, 2);
  std::memcpy(p + 12, &first_cycle, 8);
}

void RunLogWriter::sealBlock() {
  if (!block_open_) return;
  std::uint8_t* p = block_.data();
  const auto payload = static_cast<std::uint32_t>(block_len_ - kBlockHeaderBytes);
  std::memcpy(p + 8, &payload, 4);
  std::memcpy(p + 20, &block_records_, 4);
  const std::uint64_t h = hashBytes(p, block_len_);
  std::memcpy(p + block_len_, &h, 8);
  const std::size_t total = block_len_ + kBlockTrailerBytes;
  std::uint64_t first = 0;
  std::memcpy(&first, p + 12, 8);
  if (block_type_ != BlockType::kIndex && block_type_ != BlockType::kEnd)
    index_.push_back(IndexEntry{static_cast<std::uint16_t>(block_type_), first, block_records_, sealed_bytes_});
  if (out_len_ + total > out_.size()) flush();
  std::memcpy(out_.data() + out_len_, p, total);
  out_len_ += total;
  sealed_bytes_ += total;
  block_open_ = false;
  if (out_len_ >= options_.flush_bytes) flush();
}

void RunLogWriter::flush() {
  if (fd_ < 0 || out_len_ == 0) return;
  std::size_t done = 0;
  while (error_.empty() && done < out_len_) {
    const ssize_t n = ::write(fd_, out_.data() + done, out_len_ - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error_ = "cannot write " + path_ + ": " + std::strerror(n < 0 ? errno : ENOSPC) + " (log ends at byte " +
               std::to_string(file_bytes_ + done) + ")";
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  file_bytes_ += done;
  out_len_ = 0;
}

void RunLogWriter::appendRecord(RecordType type, std::uint8_t version, std::size_t bytes) {
  // encode*() returns 0 only if a record outgrew maxEncoded*Bytes(): a codec bug, never silent.
  if (bytes == 0 && error_.empty()) error_ = path_ + ": a record did not fit its encoding bound (codec bug)";
  std::uint8_t* p = block_.data() + block_len_;
  p[0] = static_cast<std::uint8_t>(type);
  p[1] = version;
  const auto n = static_cast<std::uint16_t>(bytes);
  std::memcpy(p + 2, &n, 2);
  block_len_ += 4 + bytes;
  ++block_records_;
}

void RunLogWriter::onCycle(const CycleInput& in, const SimTruth& truth, const CycleOutput& out) {
  if (closed_) return;
  if (!block_open_) {
    beginBlock(BlockType::kCycles, kCyclesBlockVersion, in.tick);
    cycles_in_block_ = 0;
  }
  // Records are encoded in place, after their 4-byte record header: the block
  // keeps room for a cycle's largest records (block_ is sized per_cycle x cycles_per_block).
  appendRecord(RecordType::kInput, kInputRecordVersion,
               encodeInput(in, recordBody(), maxEncodedInputBytes()));
  appendRecord(RecordType::kTruth, kTruthRecordVersion, encodeTruth(truth, recordBody(), maxEncodedTruthBytes()));
  // Every snapshot_every cycles, or at the first cycle after that where the controller's state is whole.
  if (controller_ && options_.snapshot_every) ++since_snapshot_;
  const bool snapshot_due = controller_ && options_.snapshot_every && since_snapshot_ >= options_.snapshot_every &&
                            controller_->snapshotReady();
  const bool full = cycles_ == 0 || out.phase != last_phase_ || ++since_full_ >= options_.full_output_every ||
                    snapshot_due;
  std::uint8_t* body = recordBody();
  const std::size_t n = encodeOutput(out, body, maxEncodedOutputBytes());
  if (full) {
    appendRecord(RecordType::kOutput, kOutputRecordVersion, n);
    since_full_ = 0;
  } else {
    // The hash replaces the encoding it was taken of (0 bytes: the codec-bug path in appendRecord).
    const std::uint64_t h = hashBytes(body, n);
    std::memcpy(body, &h, 8);
    appendRecord(RecordType::kOutputHash, kOutputHashRecordVersion, n == 0 ? 0 : 8);
  }
  last_phase_ = out.phase;
  ++cycles_;
  if (++cycles_in_block_ >= options_.cycles_per_block || snapshot_due) sealBlock();
  if (snapshot_due) {
    writeSnapshot(in.tick);
    since_snapshot_ = 0;
  }
}

void RunLogWriter::writeSnapshot(std::uint64_t cycle) {
  beginBlock(BlockType::kSnapshot, kSnapshotBlockVersion, cycle);
  ByteEncoder e(block_.data() + block_len_, block_.size() - block_len_ - kBlockTrailerBytes);
  controller_->visitState(e);
  if (e.overflowed()) {
    // The state grew beyond what construction measured: skip this snapshot, keep the log valid.
    block_open_ = false;
    return;
  }
  block_len_ += e.size();
  block_records_ = 1;
  sealBlock();
}

bool RunLogWriter::close(EndReason reason, const std::string& message) {
  if (closed_) return ok();
  sealBlock();
  // Index: every data block so far.
  const std::uint64_t index_offset = sealed_bytes_;
  {
    std::vector<std::uint8_t> payload(4 + index_.size() * 22);
    ByteEncoder e(payload.data(), payload.size());
    e.u32(static_cast<std::uint32_t>(index_.size()));
    for (const IndexEntry& x : index_) {
      e.u16(x.type);
      e.u64(x.first_cycle);
      e.u32(x.count);
      e.u64(x.offset);
    }
    if (block_.size() < kBlockHeaderBytes + kBlockTrailerBytes + e.size())
      block_.resize(kBlockHeaderBytes + kBlockTrailerBytes + e.size());
    beginBlock(BlockType::kIndex, kIndexBlockVersion, 0);
    std::memcpy(block_.data() + block_len_, payload.data(), e.size());
    block_len_ += e.size();
    block_records_ = static_cast<std::uint32_t>(index_.size());
    sealBlock();
  }
  {
    std::vector<std::uint8_t> payload(64 + message.size());
    ByteEncoder e(payload.data(), payload.size());
    e.u64(cycles_);
    e.u32(static_cast<std::uint32_t>(reason));
    e.str(message);
    e.u64(index_offset);
    if (block_.size() < kBlockHeaderBytes + kBlockTrailerBytes + e.size())
      block_.resize(kBlockHeaderBytes + kBlockTrailerBytes + e.size());
    beginBlock(BlockType::kEnd, kEndBlockVersion, cycles_);
    std::memcpy(block_.data() + block_len_, payload.data(), e.size());
    block_len_ += e.size();
    block_records_ = 1;
    sealBlock();
  }
  std::uint8_t footer[kFooterBytes];
  std::memcpy(footer, &index_offset, 8);
  std::memcpy(footer + 8, &kFooterMagic, 8);
  if (out_len_ + kFooterBytes > out_.size()) flush();
  std::memcpy(out_.data() + out_len_, footer, kFooterBytes);
  out_len_ += kFooterBytes;
  flush();
  if (fd_ >= 0 && ::close(fd_) != 0 && error_.empty()) error_ = "cannot close " + path_ + ": " + std::strerror(errno);
  fd_ = -1;
  closed_ = true;
  return ok();
}

}  // namespace locoman::replay
