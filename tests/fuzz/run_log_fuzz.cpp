// The run-log reader (src/replay) over arbitrary bytes: the block scan, the
// header, the index and footer checks, then decoding every readable cycle's
// input and output, then the same bytes opened by their index. A damaged log is no finding (damage() says where it
// broke); a crash, an exception other than locoman::Error or a cycle the
// reader lists but cannot decode is.
#include <vector>

#include "fuzz_support.hpp"
#include "locoman/replay/run_log_reader.hpp"

LOCOMAN_FUZZ_TEXT(text) {
  const locoman::replay::RunLogReader log(std::vector<std::uint8_t>(text.begin(), text.end()), "fuzz.lmlog");
  if (log.empty()) return;
  if (!log.hasCycle(log.firstCycle()) || !log.hasCycle(log.lastCycle()))
    locoman::fuzz::finding("a listed cycle is not in the log");
  locoman::CycleInput in;
  locoman::CycleOutput out;
  for (std::uint64_t c = log.firstCycle(); c <= log.lastCycle(); ++c) {
    log.input(c, in);
    log.outputHash(c);
    log.fullOutput(c, out);
  }
  std::uint64_t snap = 0;
  log.nearestSnapshot(log.lastCycle(), snap);
  // Opened by its index (the debugger's way): blocks are checked when read, a bad one throws Error.
  const locoman::replay::RunLogReader indexed(std::vector<std::uint8_t>(text.begin(), text.end()), "fuzz.lmlog",
                                               locoman::replay::LogOpen::kByIndex);
  if (!indexed.empty()) {
    indexed.input(indexed.lastCycle(), in);
    indexed.fullOutput(indexed.firstCycle(), out);
  }
}
