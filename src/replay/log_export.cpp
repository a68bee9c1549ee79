#include "locoman/replay/log_export.hpp"

#include <ostream>

#include "locoman/can/candump.hpp"
#include "locoman/core/error.hpp"

namespace locoman::replay {

namespace {

std::vector<FlatField> row(const ReplaySession& s) {
  std::vector<FlatField> v;
  FieldFlattener fi(v, "in", false);
  visit(fi, asMutable(s.input()));
  FieldFlattener fo(v, "out", false);
  visit(fo, asMutable(s.output()));
  return v;
}

}  // namespace

ExportStats exportCsv(ReplaySession& s, std::ostream& out) {
  ExportStats st;
  bool header = false;
  while (s.step()) {
    const std::vector<FlatField> v = row(s);
    if (!header) {
      for (std::size_t i = 0; i < v.size(); ++i) out << (i ? "," : "") << v[i].path;
      out << "\n";
      header = true;
    }
    for (std::size_t i = 0; i < v.size(); ++i) out << (i ? "," : "") << v[i].value.text();
    out << "\n";
    ++st.cycles;
    if (!s.outputMatches()) ++st.divergent_cycles;
  }
  if (!out) throw Error("writing the CSV failed");
  return st;
}

ExportStats exportCandump(ReplaySession& s, std::ostream& out, const std::string& interface) {
  ExportStats st;
  CandumpWriter w(out, interface);
  while (s.step()) {
    const std::uint64_t t = tickTimestampUs(s.cycle());
    for (const CanFrame& f : s.input().can_rx) {
      w.write(t, f);
      ++st.frames;
    }
    for (const CanFrame& f : s.output().can_tx) {
      w.write(t, f);
      ++st.frames;
    }
    ++st.cycles;
    if (!s.outputMatches()) ++st.divergent_cycles;
  }
  w.flush();
  return st;
}

}  // namespace locoman::replay
