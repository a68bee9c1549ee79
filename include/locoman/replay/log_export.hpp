#pragma once
/// @file
/// `locoman export`: a log's cycles as CSV or as a candump log. Both replay
/// the controller (ReplaySession), since most cycles log only the output's
/// hash; the replayed outputs are checked against it.
///  - CSV: one row per cycle; the columns are every field of the input and
///    output records (in.*, out.*; lists as their size only), so a field added
///    to a record's visit() becomes a column.
///  - candump: per cycle the frames received (in.can_rx) then the frames sent
///    (out.can_tx), time-stamped tick * 1 ms, on `interface`.

#include <cstdint>
#include <iosfwd>
#include <string>

#include "locoman/replay/replay_session.hpp"

namespace locoman::replay {

struct ExportStats {
  std::uint64_t cycles = 0;
  std::uint64_t divergent_cycles = 0;  ///< replayed outputs that differ from the log
  std::uint64_t frames = 0;            ///< candump only
};

ExportStats exportCsv(ReplaySession& session, std::ostream& out);
ExportStats exportCandump(ReplaySession& session, std::ostream& out, const std::string& interface);

}  // namespace locoman::replay
