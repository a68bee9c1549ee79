// The run-log reader (src/replay) over arbitrary bytes: the block scan, the
// header, the index and footer checks, then decoding every readable cycle's
// input and output, then the same bytes opened by their index. A damaged log
// is no finding (completeness() says where it broke); a crash, an exception
// other than locoman::Error, a cycle the reader lists but cannot decode, or
// a damaged log reported as whole is.
//
// Two modes, chosen by the first byte:
//  - 'M': the rest are edits (flip, set, cut, erase, insert, append bytes)
//    applied to a known-good log built here once (a small snapshotable
//    controller, blocks of 10 cycles, snapshots). The property: the reader
//    never reports edited bytes as whole (whole => the bytes are the seed's),
//    and every cycle and snapshot it does return, whether opened by checking
//    every block or by the index, is the seed's own (any change of bytes is
//    detected, or it decodes to content identical to the seed).
//  - anything else: the bytes as a log. When the reader says whole, the log
//    must be consistent: closed, indexed, and opened by its index it lists
//    the same cycles, snapshots and records.
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

#include "fuzz_support.hpp"
#include "locoman/replay/codec.hpp"
#include "locoman/replay/run_log_reader.hpp"
#include "locoman/replay/run_log_writer.hpp"
#include "locoman/runtime/sim_truth.hpp"

namespace {

using locoman::CycleInput;
using locoman::CycleOutput;
using locoman::replay::LogOpen;
using locoman::replay::RunLogReader;

/// Integrates its input (so every snapshot differs).
class SeedController final : public locoman::SnapshotableController {
 public:
  void step(const CycleInput& in, CycleOutput& out) override {
    sum_ += in.q_rad[0] * static_cast<double>(in.tick % 5 + 1);
    ++steps_;
    out.joints[0].tau_ff_nm = sum_;
    out.joints[1].q_des_rad = static_cast<double>(steps_);
    out.phase = static_cast<int>((in.tick / 17) % 3);
  }
  void visitState(locoman::FieldVisitor& v) override {
    v.field({"sum"}, sum_);
    v.field({"steps"}, steps_);
  }

 private:
  double sum_ = 0.0;
  std::uint64_t steps_ = 0;
};

/// A closed log of 60 cycles: 6 cycles blocks or more (they also end at snapshots), snapshots every 20 cycles.
std::vector<std::uint8_t> makeSeed() {
  char path[] = "/tmp/locoman_run_log_fuzz_XXXXXX";
  const int fd = mkstemp(path);
  if (fd < 0) locoman::fuzz::finding("cannot create the seed log's temporary file");
  ::close(fd);
  {
    locoman::replay::LogHeader h;
    h.build_id = "fuzz";
    h.command_line = "run_log_fuzz";
    h.controller = "seed";
    h.files.push_back(locoman::replay::LogConfigFile{"cfg", "seed.yaml", "a: 1\n", {}});
    locoman::replay::RunLogOptions o;
    o.cycles_per_block = 10;
    o.full_output_every = 7;
    o.snapshot_every = 20;
    o.expected_cycles = 60;
    SeedController c;
    locoman::replay::RunLogWriter w(path, h, o, &c);
    CycleOutput out;
    for (std::uint64_t t = 0; t < 60; ++t) {
      CycleInput in;
      in.tick = t;
      in.q_rad[0] = 0.01 * static_cast<double>(t);
      c.step(in, out);
      out.tick = t;
      w.onCycle(in, locoman::SimTruth{}, out);
    }
    if (!w.close(locoman::replay::EndReason::kCompleted)) locoman::fuzz::finding("cannot write the seed log");
  }
  std::ifstream f(path, std::ios::binary);
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  std::remove(path);
  return bytes;
}

std::vector<std::uint8_t> encodedInput(const CycleInput& in) {
  std::vector<std::uint8_t> b(locoman::replay::maxEncodedInputBytes());
  b.resize(locoman::replay::encodeInput(in, b.data(), b.size()));
  return b;
}

/// Every cycle `log` lists decodes to the content `truth` has for it (reads may throw Error: detected damage).
void sameAsTruth(const RunLogReader& log, const RunLogReader& truth) {
  if (log.empty()) return;
  CycleInput a, b;
  CycleOutput oa, ob;
  for (std::uint64_t c = log.firstCycle(); c <= log.lastCycle(); ++c) {
    if (!truth.hasCycle(c)) locoman::fuzz::finding("a damaged log lists a cycle the seed does not have");
    try {
      log.input(c, a);
    } catch (const locoman::Error&) {
      continue;  // a bad block found when read (opened by the index): detected
    }
    truth.input(c, b);
    if (encodedInput(a) != encodedInput(b)) locoman::fuzz::finding("a damaged log returned another cycle's input");
    if (log.outputHash(c) != truth.outputHash(c)) locoman::fuzz::finding("a damaged log returned another output hash");
    const bool fa = log.fullOutput(c, oa), fb = truth.fullOutput(c, ob);
    if (fa != fb) locoman::fuzz::finding("a damaged log returned another kind of output record");
  }
  for (const std::uint64_t s : log.snapshotCycles()) {
    std::uint64_t t = 0;
    if (!truth.nearestSnapshot(s, t) || t != s) locoman::fuzz::finding("a damaged log lists a snapshot the seed does not have");
    SeedController x;
    try {
      log.loadSnapshot(s, x);
    } catch (const locoman::Error&) {  // detected when read
    }
  }
}

void mutationMode(const std::string& ops) {
  static const std::vector<std::uint8_t> seed = makeSeed();
  static const RunLogReader truth(seed, "seed.lmlog");
  if (!truth.completeness().whole() || truth.cycleCount() != 60) locoman::fuzz::finding("the seed log is not whole");
  std::vector<std::uint8_t> b = seed;
  // Each edit: u8 kind, u24 position (modulo the current length), u8 value. At most 8 edits: too few
  // to forge a block's 8-byte checksum after changing it (the checksum detects damage; it is no seal).
  for (std::size_t i = 1, n = 0; i + 5 <= ops.size() && n < 8; i += 5, ++n) {
    const auto u = [&](std::size_t k) { return static_cast<std::uint8_t>(ops[i + k]); };
    const std::size_t at = b.empty() ? 0 : (u(1) | u(2) << 8 | u(3) << 16) % b.size();
    const std::uint8_t value = u(4);
    switch (u(0) % 6) {
      case 0: if (!b.empty()) b[at] ^= value ? value : 1; break;
      case 1: if (!b.empty()) b[at] = value; break;
      case 2: b.resize(at); break;
      case 3: if (!b.empty()) b.erase(b.begin() + static_cast<std::ptrdiff_t>(at)); break;
      case 4: b.insert(b.begin() + static_cast<std::ptrdiff_t>(at), value); break;
      case 5: b.push_back(value); break;
    }
  }
  const bool changed = b != seed;
  {
    const RunLogReader log(b, "mutated.lmlog");
    if (changed && log.completeness().whole()) locoman::fuzz::finding("edited bytes reported as a whole log");
    if (!log.completeness().whole() && log.damage().empty()) locoman::fuzz::finding("damage without a message");
    if (log.completeness().whole() && !log.damaged() && changed) locoman::fuzz::finding("damaged() disagrees");
    sameAsTruth(log, truth);
  }
  const RunLogReader indexed(b, "mutated.lmlog", LogOpen::kByIndex);
  sameAsTruth(indexed, truth);
}

/// Arbitrary bytes: what the reader calls whole must hold together.
void rawMode(const std::string& text) {
  const std::vector<std::uint8_t> bytes(text.begin(), text.end());
  const RunLogReader log(bytes, "fuzz.lmlog");
  const locoman::replay::LogCompleteness& c = log.completeness();
  if (c.whole() != !log.damaged() || c.whole() != log.damage().empty())
    locoman::fuzz::finding("completeness() and damage() disagree");
  for (const locoman::replay::LogDamage& d : c.damage)
    if (d.byte > log.fileBytes()) locoman::fuzz::finding("a damage past the end of the file");
  if (c.whole() && (!log.closed() || !log.indexed())) locoman::fuzz::finding("a whole log that is not closed and indexed");
  if (!log.empty()) {
    if (!log.hasCycle(log.firstCycle()) || !log.hasCycle(log.lastCycle()))
      locoman::fuzz::finding("a listed cycle is not in the log");
    CycleInput in;
    CycleOutput out;
    for (std::uint64_t cy = log.firstCycle(); cy <= log.lastCycle(); ++cy) {
      log.input(cy, in);
      log.outputHash(cy);
      log.fullOutput(cy, out);
    }
    std::uint64_t snap = 0;
    log.nearestSnapshot(log.lastCycle(), snap);
  }
  // Opened by its index (the debugger's way): blocks are checked when read, a bad one throws Error.
  const RunLogReader indexed(bytes, "fuzz.lmlog", LogOpen::kByIndex);
  if (c.whole()) {
    // A whole log opens by its index to the same cycles, snapshots and records.
    if (!indexed.openedByIndex() || indexed.cycleCount() != log.cycleCount() ||
        indexed.firstCycle() != log.firstCycle() || indexed.snapshotCycles() != log.snapshotCycles() ||
        indexed.endReason() != log.endReason())
      locoman::fuzz::finding("a whole log opens by its index to something else");
    sameAsTruth(indexed, log);
  } else if (!indexed.empty()) {
    try {
      CycleInput in;
      CycleOutput out;
      indexed.input(indexed.lastCycle(), in);
      indexed.fullOutput(indexed.firstCycle(), out);
    } catch (const locoman::Error&) {
    }
  }
}

}  // namespace

LOCOMAN_FUZZ_TEXT(text) {
  if (!text.empty() && text[0] == 'M') mutationMode(text);
  else rawMode(text);
}
