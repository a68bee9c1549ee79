// The candump reader on arbitrary logs. Property: a parsed line formats and
// parses back to the same frame.
#include <sstream>

#include "fuzz_support.hpp"
#include "locoman/can/candump.hpp"

LOCOMAN_FUZZ_TEXT(text) {
  std::istringstream in(text);
  locoman::CandumpReader reader(in, "fuzz.log");
  locoman::CandumpRecord rec;
  while (reader.next(rec)) {
    const std::string line = locoman::formatCandumpLine(rec.timestamp_us, rec.interface, rec.frame);
    const locoman::CandumpRecord back = locoman::parseCandumpLine(line, "round trip");
    if (!(back.frame == rec.frame) || back.timestamp_us != rec.timestamp_us || back.interface != rec.interface)
      locoman::fuzz::finding("candump line does not survive format + parse");
  }
}
